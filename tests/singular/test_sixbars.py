"""Issue 9, item 2: the six-bars' all-joints components, eliminated by the structure
(kcm_cli/singular/elimination.py), checked against facts that do not come from kcm.

- Watt I (frame binary): the base holds coupler + output by the pin J3 and the crank only,
  so the crank's line runs through J3 (two forces); the coupler then turns about J2 relative
  to the output, held by the dyad J4-J5-J6 and the virtual bar J1-J3 — the pinned
  resultant. Its polynomial is the facts' two-triangle condition (tests/literature/facts.py,
  hand-derived, oracle-verified) exactly, at seeded random designs; a design solved onto a
  factor lies on facts.watt1_all and has a configuration (placed by hand from the facts'
  geometry, not from kcm's) where σ_min/σ_max of JF vanishes; the file design is off every
  factor; the oracle's construction with a self-stress on every joint lies on a factor.
- Stephenson I–III: closed forms too (a forward-kinematics polynomial with a double real
  root): tests/singular/test_stephenson_closed.py.
"""
from __future__ import annotations

import math
import random
import sys

import numpy as np
import pytest
import sympy

from kcm_cli.io.loader import load_mechanism
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.singular.analyse import analyse
from kcm_cli.singular.conditions import Vanishes

from paths import LITERATURE

sys.path.insert(0, str(LITERATURE))
sys.path.insert(0, str(LITERATURE.parent / "oracle"))

import facts  # noqa: E402


def _all(name):
    mech = load_mechanism(LITERATURE / f"{name}.yaml")
    a = analyse(mech)
    (c,) = [c for c in a.conditions if c.corank == 1 and len(c.support) == 7]
    return mech, c


@pytest.fixture(scope="module")
def watt1():
    return _all("watt1")


def _sym(mech, name):
    return mech.parameter(name).symbol


def _subs(mech, d):
    return {p.symbol: d[p.name] for p in mech.parameters}


def test_watt1_all_is_explicit(watt1):
    mech, c = watt1
    assert c.system is None and len(c.factors) == 4
    (part,) = c.compact_form.parts
    assert isinstance(part, Vanishes)
    lets = {str(x.symbol): set(x.value.terms) for x in c.compact_form.let}
    g, l1, l3, l4 = (_sym(mech, n) for n in ("g", "l1", "l3", "l4"))
    assert lets == {"s1": {g, l1}, "s2": {l3, l4}}
    assert "with s1 = g ± l1, s2 = l3 ± l4" in c.compact
    assert "J0, J1, J3 collinear" in c.reading and "J4–J5–J6 is straight or folded" in c.reading
    assert len(sympy.sstr(part.expr)) < 400  # the compact shape, not multiplied out


def test_watt1_polynomial_is_the_two_triangle_condition(watt1):
    """kcm's polynomial in (design, s1, s2) equals facts.two_triangle_condition with
    triangles (b, c, s1), (p, q, s2) and offset κ − ω, up to one constant factor."""
    mech, c = watt1
    poly = c.compact_form.parts[0].expr
    s1, s2 = (x.symbol for x in c.compact_form.let)
    rng = random.Random(7)
    ratios = []
    for _ in range(6):
        d = {p.name: rng.uniform(0.5, 3) if p.positive else rng.uniform(-3, 3)
             for p in mech.parameters}
        S1, S2 = rng.uniform(0.5, 4), rng.uniform(0.5, 4)
        u = d["b"] ** 2 + d["c"] ** 2 - S1 ** 2
        w = d["p"] ** 2 + d["q"] ** 2 - S2 ** 2
        gam = d["kappa"] - d["omega"]
        ref = (d["q"] ** 2 * d["p"] ** 2 * u * u + d["c"] ** 2 * d["b"] ** 2 * w * w
               - 2 * d["b"] * d["c"] * d["p"] * d["q"] * u * w * math.cos(gam)
               - 4 * (d["b"] * d["c"] * d["p"] * d["q"] * math.sin(gam)) ** 2)
        # the facts' function, relative to its largest term, has the same zero set and sign
        rel = facts.two_triangle_condition(d["b"], d["c"], S1, d["p"], d["q"], S2, gam)
        assert math.copysign(1, rel) == math.copysign(1, ref)
        val = float(poly.subs(_subs(mech, d)).subs({s1: S1, s2: S2}))
        ratios.append(val / ref)
    assert max(ratios) - min(ratios) < 1e-9 * abs(ratios[0]) and abs(ratios[0]) > 1e-9


def _roots_in(mech, factor, design, name):
    x = _sym(mech, name)
    subs = {p.symbol: design[p.name] for p in mech.parameters if p.name != name}
    poly = sympy.Poly(sympy.expand(factor.subs(subs)), x)
    roots = np.roots([float(v) for v in poly.all_coeffs()])
    return [r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 0]


def _watt1_configurations(d):
    """Configurations of watt1.yaml with A0, B, O collinear and P-M-Q straight or folded,
    placed from the facts' geometry (frames as in the file's comment), as pose dicts."""
    out = []
    E_out = np.array([d["c"], 0.0])
    for s1 in (d["g"] + d["l1"], abs(d["g"] - d["l1"])):
        x = (d["b"] ** 2 + d["c"] ** 2 - s1 ** 2) / (2 * d["b"] * d["c"])
        if abs(x) > 1:
            continue
        for psi in (math.acos(x), -math.acos(x)):
            # the coupler in the output's frame: turned by psi about E, B = E + R(psi)(-b, 0)
            rot = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
            B_o = E_out + rot @ np.array([-d["b"], 0.0])
            P_o = E_out + rot @ np.array([-d["p"] * math.cos(d["kappa"]),
                                          d["p"] * math.sin(d["kappa"])])
            Q_o = E_out + np.array([-d["q"] * math.cos(d["omega"]), d["q"] * math.sin(d["omega"])])
            for xb in (d["l1"], -d["l1"]):
                if abs(abs(xb - d["g"]) - s1) > 1e-9:
                    continue
                O = np.array([d["g"], 0.0])
                th_o = math.atan2(0.0 - O[1], xb - O[0]) - math.atan2(B_o[1], B_o[0])
                R = np.array([[math.cos(th_o), -math.sin(th_o)], [math.sin(th_o), math.cos(th_o)]])
                B, P, Q = (O + R @ v for v in (B_o, P_o, Q_o))
                pq = np.linalg.norm(Q - P)
                u = (Q - P) / pq
                for M in (P + d["l3"] * u, P - d["l3"] * u):
                    if abs(np.linalg.norm(Q - M) - d["l4"]) > 1e-7 * max(1, d["l4"]):
                        continue
                    out.append({
                        "input": (math.atan2(B[1], B[0]), 0.0, 0.0),
                        "coupler": (th_o + psi, B[0], B[1]),
                        "output": (th_o, O[0], O[1]),
                        "link3": (math.atan2(*(M - P)[::-1]), P[0], P[1]),
                        "link4": (math.atan2(*(Q - M)[::-1]), M[0], M[1])})
    return out


def _min_sigma(nk, d, poses):
    best = 1.0
    delta = nk.design_vector(d)
    for pose in poses:
        u = [pose[n.split("_", 1)[1]][{"theta": 0, "x": 1, "y": 2}[n.split("_", 1)[0]]]
             for n in nk.kcm.pose.names]
        if np.max(np.abs(nk.F(u, delta))) > 1e-8:
            continue
        best = min(best, nk.relative_sigma_min(u, delta))
    return best


def test_watt1_factor_designs_are_singular(watt1):
    """Designs solved onto each factor (for l4) lie on facts.watt1_all and have a
    configuration (A0, B, O collinear, the dyad straight or folded) with σ_min/σ_max ≈ 0."""
    import cases

    mech, c = watt1
    d0 = cases.file_design("watt1.yaml")
    nk = NumericKCM(compile_kcm(mech))
    hits = 0
    for f in c.factors:
        for v in _roots_in(mech, f, d0, "l4"):
            d = dict(d0, l4=v)
            assert facts.watt1_all(d) < 1e-8
            sig = _min_sigma(nk, d, _watt1_configurations(d))
            assert sig < 1e-7, (v, sig)
            hits += 1
    assert hits >= 2


def test_watt1_file_design_is_off_every_factor_and_regular(watt1):
    import cases

    mech, c = watt1
    d0 = cases.file_design("watt1.yaml")
    vals = [abs(float(f.subs(_subs(mech, d0)))) for f in c.factors]
    assert min(vals) > 1e-2 * max(vals)
    assert facts.watt1_all(d0) > 1e-3
    nk = NumericKCM(compile_kcm(mech))
    assert _min_sigma(nk, d0, _watt1_configurations(d0)) > 1e-4


def test_watt1_oracle_construction_lies_on_a_factor(watt1):
    """The oracle's design with a self-stress on all seven joints (only F and its
    derivatives, no kcm result) makes one factor vanish, relative to its terms."""
    import cases

    mech, c = watt1
    k = cases.construction("watt1.yaml", "all")
    assert k is not None
    subs = _subs(mech, k.design)
    rel = sorted(_relative(f, subs) for f in c.factors)
    assert rel[0] < 1e-9 and rel[1] > 1e-4


def test_stephenson3_all_joints_is_a_double_assembly():
    """Stephenson III's coupler is a platform on three legs (two cranks, one dyad): its
    all-joints component is P(t) with a double real root (singular/platforms.py). It
    vanishes at the oracle's constructed singular design, not at the file's design; the
    reading says the facts' geometry."""
    import cases
    import linesearch
    from kcm_cli.numeric.platform_check import double_root_of

    mech, c = _all("stephenson3")
    assert double_root_of(c) is not None and c.system is None
    for phrase in ("J6–J5–J4 straight or folded", "meet in one point"):
        assert phrase in c.reading, (phrase, c.reading)
    k = cases.construction("stephenson3.yaml", "all")
    rng = np.random.default_rng(5)
    on = linesearch.numeric_value(c, mech, k.design, rng)
    off = linesearch.numeric_value(c, mech, cases.file_design("stephenson3.yaml"), rng)
    assert on < 1e-9 and off > 1e-4, (on, off)


def _relative(f, subs):
    ts = [float(t.subs(subs)) for t in sympy.Add.make_args(sympy.expand(f))]
    return abs(sum(ts)) / max(sum(abs(t) for t in ts), 1e-300)


@pytest.mark.parametrize("m", [2, 3])
def test_chain_supports_explicit_at_oracle_construction(m):
    """Chains of four-bars (tests/literature/generate.py; parameters named s1, s2, … of
    their own): the two-loop supports are explicit (a rocker held by its two neighbours,
    the far one a two-force link), their abbreviations do not take a parameter's name, and
    the oracle's design with a self-stress on exactly that support makes a factor vanish
    while the file's design does not."""
    import cases
    import generate
    from kcm_cli.io.loader import load_mechanism_text

    mech = load_mechanism_text(generate.fourbar_chain(m))
    names = {p.name for p in mech.parameters}
    multi = [c for c in analyse(mech).conditions if c.corank == 1 and len(c.loops) > 1]
    explicit = [c for c in multi if c.system is None]
    assert len(explicit) == m - 1
    d0 = {p.symbol: p.value for p in mech.parameters}
    for c in explicit:
        assert not names.intersection(str(x.symbol) for x in c.compact_form.let)
        k = cases.construction_support(f"gen:chain:{m}", tuple(c.support))
        assert k is not None
        subs = {p.symbol: k.design[p.name] for p in mech.parameters}
        assert min(_relative(f, subs) for f in c.factors) < 1e-10
        assert min(_relative(f, d0) for f in c.factors) > 1e-4


def test_pair_trig_is_exact_and_reads_the_offset():
    """singular/trig.py: the angle-sum identities read backwards, checked at seeded points;
    a sum with nothing to pair is returned as it was."""
    from kcm_cli.singular.trig import pair_trig

    a, b, c = sympy.symbols("a b c", positive=True)
    k, w = sympy.symbols("kappa omega")
    sin, cos = sympy.sin, sympy.cos
    cases = [
        (a ** 2 - 2 * a * b * cos(k) * cos(w) - 2 * a * b * sin(k) * sin(w), cos(k - w)),
        (3 * sin(k) * cos(w) - 3 * cos(k) * sin(w) + c, sin(k - w)),
        (2 * c * cos(k) * cos(w) - 2 * c * sin(k) * sin(w) + sin(w) * cos(k), cos(k + w)),
        (-a * sin(w) * cos(k) - a * sin(k) * cos(w), sin(k + w)),
    ]
    rng = random.Random(5)
    for e, shape in cases:
        r = pair_trig(e)
        assert r.has(shape) and r != e
        for _ in range(3):
            at = ({x: rng.uniform(-3, 3) for x in (k, w)}
                  | {x: rng.uniform(0.5, 3) for x in (a, b, c)})
            assert abs(float((r - e).subs(at))) < 1e-12
    lone = a * cos(k) * cos(w) + b * sin(k) * sin(w)
    assert pair_trig(lone) == lone


def test_chain_of_three_all_loops_system_at_oracle_construction():
    """Three chained four-bars, all three loops loaded: two rockers pinned to the base on
    three bars — left implicit in their two angles (3 equations), zero at the oracle's
    design and configuration with a self-stress on every joint."""
    import cases
    import generate
    from kcm_cli.io.loader import load_mechanism_text

    mech = load_mechanism_text(generate.fourbar_chain(3))
    (c,) = [c for c in analyse(mech).conditions if c.corank == 1 and c.system is not None]
    assert len(c.support) == 10 and len(c.system.unknowns) == 2 and len(c.system.equations) == 3
    k = cases.construction_support("gen:chain:3", tuple(c.support))
    assert k is not None
    subs = {p.symbol: k.design[p.name] for p in mech.parameters}
    subs.update({s: k.pose[s.name] for s in compile_kcm(mech).pose.symbols})
    assert max(abs(float(sympy.sympify(e).subs(subs))) for e in c.system.equations) < 1e-9


def test_watt1_factor_designs_are_oracle_singular(watt1):
    """No region qualifies Watt I's closed form (a real angle exists wherever it vanishes,
    and every link then places): each design solved onto a factor is singular by the
    independent oracle (tests/oracle: F and its derivatives only)."""
    import cases

    mech, c = watt1
    d0 = cases.file_design("watt1.yaml")
    model = cases.model("watt1.yaml")
    # The root nearest the file's l4: far roots can leave a C-space of one isolated point
    # (|P Q| at its maximum equal to l4 − l3), singular but out of reach of sampling.
    assert _oracle_singular_on_factors(mech, c.factors, model, d0, "l4") == len(c.factors)


def _oracle_singular_on_factors(mech, factors, model, d0, name: str) -> int:
    """For each factor with a real root in the parameter `name`, the design with the root
    nearest d0's value is singular by the oracle (600 samples); how many factors had one."""
    import oracle as O

    n = 0
    for f in factors:
        roots = _roots_in(mech, f, d0, name)
        if not roots:
            continue
        v = min(roots, key=lambda r: abs(r - d0[name]))
        ok, verdict = O.is_singular(model, dict(d0, **{name: v}), samples=600)
        assert ok, (v, verdict.reason)
        n += 1
    return n


def test_chain_of_two_factor_designs_are_oracle_singular():
    """Two chained four-bars (a Watt II whose rocker arm is the parameter s1): a design on
    each factor of the explicit both-loops condition (the root in c2 nearest the file's) is
    singular by the oracle — the case the old abbreviation s1 got wrong."""
    import cases
    import generate
    import oracle as O
    from kcm_cli.io.loader import load_mechanism_text

    mech = load_mechanism_text(generate.fourbar_chain(2))
    (c,) = [c for c in analyse(mech).conditions
            if c.corank == 1 and len(c.loops) > 1 and c.system is None]
    model = cases.model("gen:chain:2")
    d0 = oracle_design = O.design_dict(model, O.design_vector(model))
    assert oracle_design == {p.name: p.value for p in mech.parameters}
    assert _oracle_singular_on_factors(mech, c.factors, model, d0, "c2") >= 2
