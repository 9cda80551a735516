"""Issue 9, item 2: the Stephenson six-bars' all-joints components in closed form — a
forward-kinematics polynomial P(t) with a double real root (`DoubleRoot`), checked against
facts that do not come from kcm.

- Stephenson I: input and output each turn about their pins on the base, held by the
  coupler and the dyad J4-J5-J6 straight: the output's angle eliminated (Cramer + cos² +
  sin² = 1) leaves P in tan(θ_input/2), degree ≤ 8.
- Stephenson II: after the two-force step (the crank's line through J0: a virtual bar
  J5-J0 of length g ± l3) tern2 is a platform on three bars to tern1 (degree 6).
- Stephenson III: a platform on three legs to the base (singular/platforms.py).

Facts: the oracle's constructed designs with a self-stress on every joint (tests/oracle,
σ_min/σ_max of its own Jacobian) lie on the condition; the file designs do not; P's real
roots are the assemblies found by an independent solve (tests/literature/fk.py's
forward kinematics for the platforms, a multi-start least-squares solve of the hand-written
bar equations for Stephenson I), at seeded random designs.
"""
from __future__ import annotations

import math
import sys
from functools import lru_cache

import numpy as np
import pytest
import sympy

from kcm_cli.io.loader import load_mechanism
from kcm_cli.numeric.distance import Space, first_order
from kcm_cli.numeric.platform_check import (assemblies, critical_fns, double_root_of,
                                            double_root_value)
from kcm_cli.singular.analyse import analyse
from kcm_cli.singular.factors import sign_family

from paths import LITERATURE

sys.path.insert(0, str(LITERATURE))
sys.path.insert(0, str(LITERATURE.parent / "oracle"))

import cases  # noqa: E402
import fk  # noqa: E402
import oracle as O  # noqa: E402

NAMES = ["stephenson1", "stephenson2", "stephenson3"]
READS = {  # the facts' geometry (facts.COMPONENTS[...]["all"].reading), in kcm's joint names
    "stephenson1": ("J4–J5–J6 is straight or folded", "meet on the line J0 J3",
                    "double assembly"),
    "stephenson2": ("the line of J6–J5 runs through J0", "three lines meet in one point",
                    "double assembly"),
    "stephenson3": ("J6–J5–J4 straight or folded", "meet in one point", "double assembly"),
}


@lru_cache(maxsize=None)
def _all(name):
    mech = load_mechanism(LITERATURE / f"{name}.yaml")
    a = analyse(mech)
    (c,) = [c for c in a.conditions if c.corank == 1 and len(c.support) == 7]
    return mech, c


def _vec(mech, design):
    return np.array([design[p.name] for p in mech.parameters], float)


@pytest.mark.parametrize("name", NAMES)
def test_all_joints_is_a_double_root(name):
    """A closed form, not a system: P(t) of degree ≤ 8 whose coefficients are in the
    design and the bars' lengths only; the reading says the facts' geometry."""
    mech, c = _all(name)
    part = double_root_of(c)
    assert part is not None and c.system is None
    assert 1 <= part.degree <= 8
    allowed = {p.symbol for p in mech.parameters} | {x.symbol for x in c.compact_form.let}
    names = {s.name for s in allowed}
    for k in part.coefficients:
        assert {s.name for s in sympy.sympify(k).free_symbols} <= names
    for phrase in READS[name]:
        assert phrase in c.reading, (phrase, c.reading)


@pytest.mark.parametrize("name", NAMES)
def test_oracle_construction_lies_on_it_and_file_design_does_not(name):
    """At the oracle's design with a self-stress on every joint (σ_min/σ_max of the oracle's
    own Jacobian < 1e-7 at its configuration) a critical value of P's trigonometric form
    vanishes; at the file's regular design none comes near."""
    mech, c = _all(name)
    k = cases.construction(f"{name}.yaml", "all")
    assert k is not None
    m = cases.model(f"{name}.yaml")
    delta = O.design_vector(m, k.design)
    sc = O.Scaled(m, delta)
    u = np.array([k.pose[s.name] for s in m.pose_symbols])
    assert sc.sigma_ratio(sc.ut_of(u), delta) < 1e-7  # independent of kcm
    assert double_root_value(c, mech, _vec(mech, k.design)) < 1e-9
    # ... at the oracle's angle (relative to the reference body for Stephenson II)
    part = double_root_of(c)
    by_name = {p.name: p.symbol for p in mech.parameters}
    space = Space(mech, _vec(mech, k.design))
    fns = critical_fns(c, space, by_name)
    f = min(fns, key=lambda f: abs(f(space.x0)))
    want = k.pose[part.angle] if part.relative_to is None else eval(  # noqa: S307
        part.angle.replace("theta_", "P_theta_"), {}, {f"P_{n}": v for n, v in k.pose.items()})
    assert abs(np.angle(np.exp(1j * (f.phi(space.x0) - want)))) < 1e-5
    # the file design: every critical value's first-order distance (|g| / |∇g|, in the
    # check's metric) is far from 0
    d0 = {p.name: float(p.value) for p in mech.parameters}
    space0 = Space(mech, _vec(mech, d0))
    far = min(first_order(f, space0.x0, space0) for f in critical_fns(c, space0, by_name))
    near = first_order(f, space.x0, space)
    assert near < 1e-8 and far > 1e-2, (near, far)


@pytest.mark.parametrize("name", NAMES)
def test_scale_free(name):
    """Lengths ×1000: the condition's value (a relative measure) is unchanged."""
    mech, c = _all(name)
    k = cases.construction(f"{name}.yaml", "all")
    for d in (k.design, {p.name: float(p.value) for p in mech.parameters}):
        big = {p.name: d[p.name] * (1 if p.angle else 1000.0) for p in mech.parameters}
        v1 = double_root_value(c, mech, _vec(mech, d))
        v2 = double_root_value(c, mech, _vec(mech, big))
        assert v2 == pytest.approx(v1, rel=1e-6, abs=1e-12)


def _design(mech, rng):
    d = {p.name: float(p.value) for p in mech.parameters}
    return {n: v * (1 + 0.15 * rng.uniform(-1, 1)) for n, v in d.items()}


def _p_coefficients(mech, c, design, values):
    """P's coefficients (the reported polynomial) at a design and one sign choice."""
    part = double_root_of(c)
    subs = {p.symbol: design[p.name] for p in mech.parameters}
    subs.update({x.symbol: v for x, v in zip(c.compact_form.let, values)})
    return np.array([float(sympy.sympify(a).xreplace(subs)) for a in part.coefficients])


def _phis(P):
    return np.sort(np.angle(np.exp(1j * assemblies(P))))


def _same(a, b, tol=1e-6):
    if len(a) != len(b):
        return False
    if len(a) == 0:
        return True
    d = np.abs(np.angle(np.exp(1j * (np.sort(a)[:, None] - np.sort(b)[None, :]))))
    return all(np.min(d, axis=1) < tol) and all(np.min(d, axis=0) < tol)


def _choices(mech, c, design):
    subs = {p.symbol: design[p.name] for p in mech.parameters}
    fams = [[float(sympy.sympify(v).xreplace(subs)) for v in sign_family(list(x.value.terms))]
            for x in c.compact_form.let]
    from itertools import product
    return [tuple(v) for v in product(*fams)]


def test_stephenson2_roots_are_the_platform_assemblies():
    """tern2 on three bars to tern1 (J1–J2 = l1, J3–J4 = l2, the virtual bar J0–J5 = g ± l3):
    P's real roots = the relative angles of fk.py's forward kinematics, at seeded designs."""
    mech, c = _all("stephenson2")
    rng = np.random.default_rng(11)
    seen = 0
    for _ in range(6):
        d = _design(mech, rng)
        B = [(d["b"], 0.0), (d["p"] * math.cos(d["kappa"]), d["p"] * math.sin(d["kappa"])),
             (0.0, 0.0)]  # on tern1: J1, J3, J0
        pts = [(0.0, 0.0), (d["h"], 0.0),
               (d["e"] * math.cos(d["omega"]), d["e"] * math.sin(d["omega"]))]  # J2, J4, J5
        for s in (d["g"] + d["l3"], d["g"] - d["l3"]):
            ref = fk.assemblies(fk.distance_fk_polynomial(B, pts, [d["l1"], d["l2"], abs(s)]))
            got = _phis(_p_coefficients(mech, c, d, (d["l1"], d["l2"], s)))
            assert _same(got, ref), (got, ref)
            seen += len(ref)
    assert seen > 0


def _stephenson1_solutions(d, s2, rng, starts=60):
    """θ_input of every assembly of input + coupler (l2) + output + the bar |P Q| = s2,
    by least squares from many seeded starts (plain geometry, not kcm's)."""
    from scipy.optimize import least_squares

    g, l1, l2, c, p, q = (d[k] for k in ("g", "l1", "l2", "c", "p", "q"))
    ka, om = d["kappa"], d["omega"]

    def res(x):
        t1, t2 = x
        B = np.array([l1 * math.cos(t1), l1 * math.sin(t1)])
        P = p * np.array([math.cos(t1 + ka), math.sin(t1 + ka)])
        C = np.array([g + c * math.cos(t2), c * math.sin(t2)])
        Q = np.array([g + q * math.cos(t2 + om), q * math.sin(t2 + om)])
        return [(np.sum((C - B) ** 2) - l2 ** 2) / l2 ** 2,
                (np.sum((Q - P) ** 2) - s2 ** 2) / s2 ** 2]

    found = []
    for _ in range(starts):
        r = least_squares(res, rng.uniform(-math.pi, math.pi, 2), xtol=1e-15, ftol=1e-15,
                          gtol=1e-15)
        if np.max(np.abs(r.fun)) < 1e-12:
            t = math.atan2(math.sin(r.x[0]), math.cos(r.x[0]))
            if all(abs(np.angle(np.exp(1j * (t - u)))) > 1e-6 for u in found):
                found.append(t)
    return np.sort(np.array(found))


def test_stephenson1_roots_are_the_assemblies():
    """P's real roots = the input angles of the assemblies with the dyad straight or folded
    (|J4 J6| = l3 ± l4), found by an independent numeric solve, at seeded designs; each
    found assembly is a root of P."""
    mech, c = _all("stephenson1")
    rng = np.random.default_rng(5)
    seen = 0
    for _ in range(2):
        d = _design(mech, rng)
        # a dyad short enough that it reaches straight (|P Q| spans [0.77, 5.17] at the
        # file's values, l3 + l4 = 6.24 does not): real roots to compare
        d["l3"], d["l4"] = rng.uniform(1.2, 2.2), rng.uniform(0.4, 1.4)
        for vals in _choices(mech, c, d):
            got = _phis(_p_coefficients(mech, c, d, vals))
            ref = _stephenson1_solutions(d, abs(vals[1]), rng)
            assert _same(got, ref, 1e-5), (vals, got, ref)
            seen += len(ref)
    assert seen > 0


def test_stephenson1_degree_eight_form_at_check():
    """`kcm check`'s evaluation (the pair elimination in numbers, platform_check.py) has the
    reported P's real roots as its zeros, at seeded designs."""
    mech, c = _all("stephenson1")
    by_name = {p.name: p.symbol for p in mech.parameters}
    rng = np.random.default_rng(2)
    seen = 0
    for _ in range(3):
        d = _design(mech, rng)
        d["l3"], d["l4"] = rng.uniform(1.2, 2.2), rng.uniform(0.4, 1.4)
        space = Space(mech, _vec(mech, d))
        fns = critical_fns(c, space, by_name)
        assert fns
        geo, trig = fns[0].geo, fns[0].trig
        assert trig.n == 8
        a = geo.coefficients(space.x0)
        vals = fns[0].choice
        subs = {p.symbol: d[p.name] for p in mech.parameters}
        vals = tuple(float(sympy.sympify(v).xreplace(subs)) for v in vals)
        phis = _phis(_p_coefficients(mech, c, d, vals))
        if len(phis):
            f = trig.derivs(a, phis / 2, (0,))[0]
            assert np.max(np.abs(f)) < 1e-9 * np.sum(np.abs(a))
            seen += len(phis)
    assert seen > 0


def test_two_assemblies_at_one_angle_are_not_the_condition():
    """Nearest to the Stephenson II file design, P has a double root where Cramer's
    determinant vanishes with its numerators: tern2 then assembles at that angle in two
    different positions (found here by a plain least-squares solve of the three bars) —
    not a double assembly; `kcm check`'s value leaves it out."""
    from scipy.optimize import least_squares

    from kcm_cli.numeric.distance import nearest_on
    from kcm_cli.numeric.platform_check import DEGENERATE

    mech, c = _all("stephenson2")
    by_name = {p.name: p.symbol for p in mech.parameters}
    d0 = {p.name: float(p.value) for p in mech.parameters}
    space = Space(mech, _vec(mech, d0))
    fns = critical_fns(c, space, by_name)

    class Work:
        def stop(self):
            return False

    found = False
    near = [(f, nearest_on([f], space, Work()))
            for f in sorted(fns, key=lambda f: first_order(f, space.x0, space))[:3]]
    near = sorted(((f.geo.cramer(x, f.phi(x)), n, f, x) for n, (f, x) in enumerate(near)
                   if x is not None), key=lambda t: t[:2])  # the most degenerate first
    for ratio, _, f, x in near[:1]:
        if ratio >= DEGENERATE:
            continue
        found = True
        d = dict(zip([p.name for p in mech.parameters], x))
        phi = f.phi(x)
        B = [(d["b"], 0.0), (d["p"] * math.cos(d["kappa"]), d["p"] * math.sin(d["kappa"])),
             (0.0, 0.0)]
        pts = [(0.0, 0.0), (d["h"], 0.0),
               (d["e"] * math.cos(d["omega"]), d["e"] * math.sin(d["omega"]))]
        subs = {p.symbol: d[p.name] for p in mech.parameters}
        e = [float(sympy.sympify(v).xreplace(subs)) for v in f.choice]

        def res(X):
            cs, sn = math.cos(phi), math.sin(phi)
            return [((X[0] + cs * q[0] - sn * q[1] - b[0]) ** 2
                     + (X[1] + sn * q[0] + cs * q[1] - b[1]) ** 2 - s * s) / (s * s)
                    for b, q, s in zip(B, pts, e)]

        rng = np.random.default_rng(0)
        sols = []
        for _ in range(16):
            r = least_squares(res, rng.uniform(-6, 6, 2), xtol=1e-15, ftol=1e-15, gtol=1e-15)
            if np.max(np.abs(r.fun)) < 1e-6 and all(np.linalg.norm(r.x - q) > 1e-2 for q in sols):
                sols.append(r.x)
        assert len(sols) == 2, sols  # two positions at one angle
        assert abs(f(x)) < 1e-9  # P's critical value vanishes there ...
        assert double_root_value(c, mech, x) > 1e-7  # ... but it is not the condition
        break
    assert found
