"""Issue 9, item 2: a branching link pinned to the base and held by two straight chains
(Watt II's rocker and its two dyads) gets an explicit polynomial, derived by eliminating the
link's angle (elimination.explicit_form), never typed in.

Checked three ways: at ζ − η = π/2 it is issue 9's both-dyads formula c²g2²(g1² + a² −
s1²)² + a²g1²(g2² + c² − s2²)² − 4a²c²g1²g2² (up to a constant factor, at seeded random
designs); it vanishes at designs the literature facts solve onto the component
(facts.watt2_all); and a design solved onto one of its factors has a configuration where
σ_min/σ_max of JF vanishes (kcm_cli.numeric), while a design off it does not (the oracle).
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


@pytest.fixture(scope="module")
def watt2():
    mech = load_mechanism(LITERATURE / "watt2.yaml")
    a = analyse(mech)
    (c,) = [c for c in a.conditions if len(c.support) == 7 and c.corank == 1]
    return mech, c


def sym(mech, name):
    return mech.parameter(name).symbol


def test_watt2_both_dyads_is_explicit(watt2):
    mech, c = watt2
    assert c.system is None and len(c.factors) == 4
    (part,) = c.compact_form.parts
    assert isinstance(part, Vanishes)
    lets = {str(x.symbol): x.value.terms for x in c.compact_form.let}
    l1, l2, l3, l4 = (sym(mech, n) for n in ("l1", "l2", "l3", "l4"))
    assert set(lets["s1"]) == {l1, l2} and set(lets["s2"]) == {l3, l4}
    assert "with s1 = " in c.compact


def test_watt2_at_right_angle_is_issue9_formula(watt2):
    mech, c = watt2
    poly = c.compact_form.parts[0].expr
    s1, s2 = (x.symbol for x in c.compact_form.let)
    g1, a, g2, cc, eta, zeta = (sym(mech, n) for n in ("g1", "a", "g2", "c", "eta", "zeta"))
    rng = random.Random(4)
    ratios = []
    for _ in range(5):
        d = {g1: rng.uniform(1, 3), a: rng.uniform(1, 3), g2: rng.uniform(1, 3),
             cc: rng.uniform(1, 3), eta: rng.uniform(-3, 3), s1: rng.uniform(0.5, 4),
             s2: rng.uniform(0.5, 4)}
        d[zeta] = d[eta] + math.pi / 2
        issue = (d[cc] ** 2 * d[g2] ** 2 * (d[g1] ** 2 + d[a] ** 2 - d[s1] ** 2) ** 2
                 + d[a] ** 2 * d[g1] ** 2 * (d[g2] ** 2 + d[cc] ** 2 - d[s2] ** 2) ** 2
                 - 4 * d[a] ** 2 * d[cc] ** 2 * d[g1] ** 2 * d[g2] ** 2)
        ratios.append(float(poly.subs(d)) / issue)
    assert max(ratios) - min(ratios) < 1e-9 * abs(ratios[0]) and abs(ratios[0]) > 1e-6


def _solve_l4(mech, factor, design):
    """The design with l4 moved so that `factor` vanishes (a root of the polynomial in l4
    nearest the file's value)."""
    l4 = sym(mech, "l4")
    subs = {p.symbol: design[p.name] for p in mech.parameters if p.name != "l4"}
    poly = sympy.Poly(sympy.expand(factor.subs(subs)), l4)
    roots = [complex(r) for r in np.roots([float(x) for x in poly.all_coeffs()])]
    real = [r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 0]
    return real


def test_watt2_factor_designs_are_singular(watt2):
    """Each design solved onto a factor (for l4) lies on the facts' component and has a
    configuration with σ_min/σ_max ≈ 0: found by the numeric Newton from the rocker angle
    the two dyads fix (every link placed by hand)."""
    import cases

    mech, c = watt2
    d0 = cases.file_design("watt2.yaml")
    kcm = compile_kcm(mech)
    nk = NumericKCM(kcm)
    hits = 0
    for f in c.factors:
        for v in _solve_l4(mech, f, d0):
            d = dict(d0, l4=v)
            assert facts.watt2_all(d) < 1e-8 * max(1, v ** 4)
            sig = _min_sigma_over_rocker(mech, nk, d)
            assert sig < 1e-7, (sympy.sstr(f)[:60], v, sig)
            hits += 1
    assert hits >= 2


def _min_sigma_over_rocker(mech, nk, d):
    """Smallest σ_min/σ_max of JF over configurations with both dyads straight or folded:
    the rocker angles where |A A0| = l1 ± l2, every link placed from it."""
    best = 1.0
    O = np.zeros(2)
    A0 = np.array([d["g1"], 0.0])
    C0 = d["g2"] * np.array([math.cos(d["eta"]), math.sin(d["eta"])])
    for s1 in (d["l1"] + d["l2"], abs(d["l1"] - d["l2"])):
        x = (d["g1"] ** 2 + d["a"] ** 2 - s1 ** 2) / (2 * d["g1"] * d["a"])
        if abs(x) > 1:
            continue
        for phi in (math.acos(x), -math.acos(x)):
            A = d["a"] * np.array([math.cos(phi), math.sin(phi)])
            C = d["c"] * np.array([math.cos(phi + d["zeta"]), math.sin(phi + d["zeta"])])
            pose = {}
            pose["rocker"] = (phi, 0.0, 0.0)
            u = (A - A0) / np.linalg.norm(A - A0)
            B = min((A0 + d["l1"] * u, A0 - d["l1"] * u),
                    key=lambda b: abs(np.linalg.norm(A - b) - d["l2"]))
            th_c1 = math.atan2(*(A - B)[::-1])
            th_in = math.atan2(*(B - A0)[::-1])
            pose["input"] = (th_in, *A0)
            pose["coupler1"] = (th_c1, *B)
            for M in _circle_points(C, d["l3"], C0, d["l4"]):
                pose["coupler2"] = (math.atan2(*(M - C)[::-1]), *C)
                pose["output"] = (math.atan2(*(M - C0)[::-1]), *C0)
                uvec = [pose[_link(n)][_k(n)] for n in nk.kcm.pose.names]
                delta = nk.design_vector(d)
                if np.max(np.abs(nk.F(uvec, delta))) > 1e-8:
                    continue
                best = min(best, nk.relative_sigma_min(uvec, delta))
    return best


def _link(name):
    return name.split("_", 1)[1]


def _k(name):
    return {"theta": 0, "x": 1, "y": 2}[name.split("_", 1)[0]]


def _circle_points(c1, r1, c2, r2):
    d = float(np.linalg.norm(c2 - c1))
    x = (d ** 2 + r1 ** 2 - r2 ** 2) / (2 * d)
    h2 = r1 ** 2 - x ** 2
    if h2 < -1e-9:
        return []
    h = math.sqrt(max(h2, 0.0))
    e = (c2 - c1) / d
    n = np.array([-e[1], e[0]])
    return [c1 + x * e + h * n, c1 + x * e - h * n]


def test_watt2_file_design_is_off_every_factor_and_regular(watt2):
    """The file's design (regular by the oracle, tests/oracle) is on no factor, and where its
    dyad 1 is straight or folded, JF is far from singular."""
    import cases

    mech, c = watt2
    d0 = cases.file_design("watt2.yaml")
    subs = {p.symbol: d0[p.name] for p in mech.parameters}
    assert min(abs(float(f.subs(subs))) for f in c.factors) > 1e-3
    nk = NumericKCM(compile_kcm(mech))
    assert _min_sigma_over_rocker(mech, nk, d0) > 1e-4
