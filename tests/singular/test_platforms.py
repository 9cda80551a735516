"""The all-legs component of the three-legged platforms (singular/platforms.py), checked
against independent facts: the forward kinematics of tests/literature/fk.py (plain plane
geometry on numbers), and designs constructed by the oracle (tests/oracle: F and its
derivatives only, no symbolic result of kcm)."""
from __future__ import annotations

import math
import sys
from functools import lru_cache
from itertools import product

import numpy as np
import pytest
import sympy

from tests.paths import CATALOGUE, LITERATURE

sys.path.insert(0, str(LITERATURE))
sys.path.insert(0, str(LITERATURE.parent / "oracle"))

import fk  # noqa: E402

from kcm_cli.io.loader import load_mechanism  # noqa: E402
from kcm_cli.singular.analyse import analyse  # noqa: E402
from kcm_cli.singular.conditions import DoubleRoot, LegAtExtreme, Vanishes  # noqa: E402
from kcm_cli.singular.factors import sign_family  # noqa: E402

ALL = "support-J1-J2-J3-J4-J5-J6-J7-J8-J9"


@lru_cache(maxsize=None)
def _analysis(path: str):
    mech = load_mechanism(path)
    return mech, analyse(mech)


def _all_legs(path):
    mech, a = _analysis(str(path))
    (cond,) = [c for c in a.conditions if c.id == ALL]
    return mech, cond


def _p_of(mech, cond, design, choice):
    """P's coefficients (constant first) at a design and one sign choice of the lets."""
    part = cond.compact_form.parts[0]
    subs = {sympy.Symbol(p.name, real=True): design[p.name] for p in mech.parameters}
    subs.update({p.symbol: design[p.name] for p in mech.parameters})
    lets = {x.symbol: float(sympy.N(v.xreplace(subs))) for x, v in
            zip(cond.compact_form.let, choice)}
    f = sympy.lambdify(list(lets), [c.xreplace(subs) for c in part.coefficients])
    return np.array(f(*lets.values()), float)


def _phis_of(P):
    """Platform angles of P's real roots (t = tan(φ/2); φ = π when the degree drops)."""
    P = np.asarray(P, float)
    scale = np.max(np.abs(P))
    n = len(P) - 1
    while n > 0 and abs(P[n]) < 1e-12 * scale:
        n -= 1
    r = np.roots(P[:n + 1][::-1])
    out = list(2 * np.arctan(r[np.abs(r.imag) < 1e-7 * (1 + np.abs(r))].real))
    if n < len(P) - 1:
        out.append(math.pi)
    return np.sort(np.angle(np.exp(1j * np.array(out))))


def _same_angles(a, b, tol=1e-6):
    if len(a) != len(b):
        return False
    if len(a) == 0:
        return True
    d = np.abs(np.angle(np.exp(1j * (np.sort(a)[:, None] - np.sort(b)[None, :]))))
    return bool(np.all(d.min(axis=1) < tol)) and bool(np.all(d.min(axis=0) < tol))


def _anchors_3rrr_general(d):
    B = [(0.0, 0.0), (d["b2x"], 0.0), (d["b3x"], d["b3y"])]
    P = [(0.0, 0.0), (d["a2x"], 0.0), (d["a3x"], d["a3y"])]
    return B, P


def _anchors_catalogue(d):
    B = [(0.0, 0.0), (d["b1"], 0.0), (d["b2"] * math.cos(d["beta"]), d["b2"] * math.sin(d["beta"]))]
    P = [(0.0, 0.0), (d["a1"], 0.0), (d["a2"] * math.cos(d["alpha"]), d["a2"] * math.sin(d["alpha"]))]
    return B, P


def _file_design(mech):
    return {p.name: float(p.value) for p in mech.parameters}


def _perturbed(mech, rng, scale=0.15):
    d = _file_design(mech)
    for p in mech.parameters:
        d[p.name] *= 1 + scale * rng.uniform(-1, 1)
    return d


RRR_LEGS = (("l1", "l4"), ("l2", "l5"), ("l3", "l6"))
RPR_LEGS = (("d1", "d4"), ("d2", "d5"), ("d3", "d6"))
CASES = [  # file, its anchors, its legs' two arms (extreme lengths |a ± b|)
    (LITERATURE / "3rrr_general.yaml", _anchors_3rrr_general, RRR_LEGS),
    (LITERATURE / "3rpr_general.yaml", _anchors_3rrr_general, RPR_LEGS),
    (CATALOGUE / "3rrr.yaml", _anchors_catalogue, RRR_LEGS),
    (CATALOGUE / "3rpr.yaml", _anchors_catalogue, RPR_LEGS),
]


def _assembling(mech, anchors, legs, rng):
    """A seeded random design near the file's whose platform, at a random pose, has every
    leg at its longest extreme (a + b = |B_i P_i|): so that sign choice assembles."""
    d = _perturbed(mech, rng, 0.1)
    B, Pp = anchors(d)
    x, y, phi = rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0), rng.uniform(-math.pi, math.pi)
    c, s = math.cos(phi), math.sin(phi)
    for (a, b), bi, p in zip(legs, B, Pp):
        D = math.hypot(x + c * p[0] - s * p[1] - bi[0], y + s * p[0] + c * p[1] - bi[1])
        d[a] = rng.uniform(0.35, 0.65) * D
        d[b] = D - d[a]
    return d


@pytest.mark.parametrize("path,anchors,legs", CASES, ids=lambda c: getattr(c, "name", ""))
def test_distance_legs_give_a_sextic_double_root(path, anchors, legs):
    mech, cond = _all_legs(path)
    (part,) = cond.compact_form.parts
    assert isinstance(part, DoubleRoot)
    assert part.degree == 6
    assert [r.kind for r in cond.pose_relations if isinstance(r, LegAtExtreme)] == ["distance"] * 3
    assert len(cond.compact_form.let) == 3
    assert "double assembly" in cond.reading


@pytest.mark.parametrize("path,anchors,legs", CASES, ids=lambda c: getattr(c, "name", ""))
def test_roots_of_p_are_the_platform_poses(path, anchors, legs):
    """At seeded random designs, for every sign choice, P's real roots are exactly the
    platform angles of fk.py's independent forward kinematics (|B_i P_i| = e_i)."""
    mech, cond = _all_legs(path)
    rng = np.random.default_rng(7)
    fams = [sign_family(list(x.value.terms)) for x in cond.compact_form.let]
    checked = 0
    for _ in range(3):
        d = _assembling(mech, anchors, legs, rng)
        B, Pp = anchors(d)
        for choice in product(*fams):
            P = _p_of(mech, cond, d, choice)
            subs = {p.symbol: d[p.name] for p in mech.parameters}
            e = [abs(float(sympy.N(v.xreplace(subs)))) for v in choice]
            ref = fk.assemblies(fk.distance_fk_polynomial(B, Pp, e))
            assert _same_angles(_phis_of(P), ref), (d, choice)
            checked += len(ref)
    assert checked > 0  # some sign choices assemble


def _direct_fk(B, Pp, e, rng, starts=200):
    """The platform's poses by a direct numerical solve of |X + R(φ)p_i − B_i|² = e_i²
    (scipy least squares from random starts): the angles found."""
    from scipy.optimize import least_squares

    def r(z):
        x, y, phi = z
        c, s = math.cos(phi), math.sin(phi)
        return [(x + c * p[0] - s * p[1] - b[0]) ** 2 + (y + s * p[0] + c * p[1] - b[1]) ** 2
                - ei ** 2 for b, p, ei in zip(B, Pp, e)]

    found = []
    for _ in range(starts):
        z0 = [rng.uniform(-4, 6), rng.uniform(-4, 6), rng.uniform(-math.pi, math.pi)]
        sol = least_squares(r, z0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if max(abs(v) for v in sol.fun) < 1e-10:
            phi = float(np.angle(np.exp(1j * sol.x[2])))
            if all(abs(np.angle(np.exp(1j * (phi - f)))) > 1e-5 for f in found):
                found.append(phi)
    return np.sort(found)


def test_roots_match_a_direct_numerical_solve():
    """P's real roots against a plain least-squares solve of the three leg equations (no
    polynomial at all), at a seeded general 3-RRR design and every sign choice."""
    mech, cond = _all_legs(LITERATURE / "3rrr_general.yaml")
    rng = np.random.default_rng(3)
    d = _assembling(mech, _anchors_3rrr_general, RRR_LEGS, rng)
    B, Pp = _anchors_3rrr_general(d)
    fams = [sign_family(list(x.value.terms)) for x in cond.compact_form.let]
    some = 0
    for choice in product(*fams):
        subs = {p.symbol: d[p.name] for p in mech.parameters}
        e = [abs(float(sympy.N(v.xreplace(subs)))) for v in choice]
        mine = _phis_of(_p_of(mech, cond, d, choice))
        direct = _direct_fk(B, Pp, e, rng, starts=40)
        # every pose the direct solve finds is a root of P (it may miss some of P's)
        for phi in direct:
            assert np.min(np.abs(np.angle(np.exp(1j * (mine - phi))))) < 1e-6
        some += len(direct)
    assert some > 0


def test_three_line_legs_give_a_squares_condition():
    """3-PRR: the rods perpendicular to their guides; the condition A² + B² − C² = 0, one
    factor per sign choice (8), equal to fk.py's closed form up to a constant factor."""
    mech, cond = _all_legs(LITERATURE / "3prr.yaml")
    (part,) = cond.compact_form.parts
    assert isinstance(part, Vanishes)
    assert [r.kind for r in cond.pose_relations if isinstance(r, LegAtExtreme)] == ["line"] * 3
    assert all(x.either_sign for x in cond.compact_form.let)
    assert len(cond.factors) == 8
    assert "perpendicular" in cond.reading and "guide" in cond.reading
    rng = np.random.default_rng(11)
    for _ in range(3):
        d = _perturbed(mech, rng)
        subs = {p.symbol: d[p.name] for p in mech.parameters}
        mine = sorted(float(sympy.N(f.xreplace(subs))) for f in cond.factors)
        G = [(0.0, 0.0), (d["g2x"], 0.0), (d["g3x"], d["g3y"])]
        nus = [d["nu1"], d["nu2"], d["nu3"]]
        n = [(-math.sin(v), math.cos(v)) for v in nus]
        Pp = [(0.0, 0.0), (d["a2x"], 0.0), (d["a3x"], d["a3y"])]
        l = [d["l1"], d["l2"], d["l3"]]
        ref = []
        for sg in product((1, -1), repeat=3):
            h = [n[i][0] * G[i][0] + n[i][1] * G[i][1] + sg[i] * l[i] for i in range(3)]
            ref.append(fk.line_fk_closed_form(n, Pp, h))
        ref = sorted(ref)
        # the same 8 values up to one common factor (the guides' normals are unit vectors)
        ratio = [a / b for a, b in zip(mine, ref) if abs(b) > 1e-9]
        assert len(ratio) >= 6 and np.allclose(ratio, ratio[0], rtol=1e-8)


def test_the_3prr_condition_vanishes_on_a_constructed_design():
    """On the oracle's constructed all-legs design of the 3-PRR, one factor vanishes; at
    the file design none does."""
    import cases

    mech, cond = _all_legs(LITERATURE / "3prr.yaml")
    c = cases.construction("3prr.yaml", "all_legs")
    assert c is not None

    def values(d):
        subs = {p.symbol: d[p.name] for p in mech.parameters}
        scale = max(1.0, max(abs(v) for v in d.values())) ** 2
        return [abs(float(sympy.N(f.xreplace(subs)))) / scale for f in cond.factors]

    assert min(values(c.design)) < 1e-9
    assert min(values(_file_design(mech))) > 1e-3


def test_3prp_is_left_to_the_implicit_system():
    """P-R-P legs (a slide at the platform end) are not a distance or line leg: the
    component stays what it was (no DoubleRoot)."""
    mech, a = _analysis(str(LITERATURE / "3prp.yaml"))
    assert not any(isinstance(p, DoubleRoot) for c in a.conditions for p in c.compact_form.parts)


MIXED = """
name: 2-RRR 1-PRR
description: two R-R-R legs and one P-R-R leg (a test platform).
parameters:
  l1: {positive: true, value: 1.6}
  l2: {positive: true, value: 1.5}
  l3: {positive: true, value: 1.1}
  l4: {positive: true, value: 1.4}
  l5: {positive: true, value: 1.3}
  b1: {positive: true, value: 3.5}
  g3x: {value: 1.5}
  g3y: {positive: true, value: 3.2}
  nu3: {angle: true, value: 0.4}
  a1: {positive: true, value: 1.2}
  a3x: {value: 0.5}
  a3y: {positive: true, value: 0.9}
links: [ground, link1, link2, link3, link4, link5, link6, link7]
base: ground
joints:
  - {name: J1, type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {name: J2, type: R, links: [link2, ground], points: [[0, 0], [b1, 0]]}
  - {name: J3, type: P, links: [link3, ground], points: [[0, 0], [g3x, g3y]],
     directions: [[1, 0], ["cos(nu3)", "sin(nu3)"]]}
  - {name: J4, type: R, links: [link4, link1], points: [[0, 0], [l1, 0]]}
  - {name: J5, type: R, links: [link5, link2], points: [[0, 0], [l2, 0]]}
  - {name: J6, type: R, links: [link6, link3], points: [[0, 0], [0, 0]]}
  - {name: J7, type: R, links: [link4, link7], points: [[l4, 0], [0, 0]]}
  - {name: J8, type: R, links: [link5, link7], points: [[l5, 0], [a1, 0]]}
  - {name: J9, type: R, links: [link6, link7], points: [[l3, 0], [a3x, a3y]]}
"""


def test_mixed_legs_roots_are_the_platform_poses():
    """Two distance legs and one line leg: P's real roots are the poses a direct
    least-squares solve of the three leg equations finds (seeded designs built to
    assemble), for every sign choice."""
    from scipy.optimize import least_squares

    from kcm_cli.io.loader import load_mechanism_text

    mech = load_mechanism_text(MIXED)
    (cond,) = [c for c in analyse(mech).conditions if c.id == ALL]
    (part,) = cond.compact_form.parts
    assert isinstance(part, DoubleRoot)
    assert [r.kind for r in cond.pose_relations if isinstance(r, LegAtExtreme)] == \
        ["distance", "distance", "line"]
    rng = np.random.default_rng(4)
    found = 0
    for _ in range(2):
        d = _perturbed(mech, rng, 0.1)
        # put the platform at a random pose with legs 1, 2 straight and leg 3 at distance l3
        x, y, phi = rng.uniform(0.8, 1.8), rng.uniform(0.8, 1.8), rng.uniform(-1, 1)
        c, s = math.cos(phi), math.sin(phi)
        Pp = [(0.0, 0.0), (d["a1"], 0.0), (d["a3x"], d["a3y"])]
        q = [(x + c * p[0] - s * p[1], y + s * p[0] + c * p[1]) for p in Pp]
        for (a, b), B, qi in ((("l1", "l4"), (0.0, 0.0), q[0]), (("l2", "l5"), (d["b1"], 0.0), q[1])):
            D = math.hypot(qi[0] - B[0], qi[1] - B[1])
            d[a] = 0.5 * D
            d[b] = D - d[a]
        n3 = (-math.sin(d["nu3"]), math.cos(d["nu3"]))
        d["l3"] = abs(n3[0] * (q[2][0] - d["g3x"]) + n3[1] * (q[2][1] - d["g3y"]))
        fams = [sign_family(list(x_.value.terms)) for x_ in cond.compact_form.let]
        fams[2] = fams[2] + [sympy.expand(-v) for v in fams[2]]
        for choice in product(*fams):
            subs = {p.symbol: d[p.name] for p in mech.parameters}
            e = [float(sympy.N(v.xreplace(subs))) for v in choice]

            def r(z):
                X, Y, ph = z
                cc, ss = math.cos(ph), math.sin(ph)
                qq = [(X + cc * p[0] - ss * p[1], Y + ss * p[0] + cc * p[1]) for p in Pp]
                return [qq[0][0] ** 2 + qq[0][1] ** 2 - e[0] ** 2,
                        (qq[1][0] - d["b1"]) ** 2 + qq[1][1] ** 2 - e[1] ** 2,
                        n3[0] * (qq[2][0] - d["g3x"]) + n3[1] * (qq[2][1] - d["g3y"]) - e[2]]

            mine = _phis_of(_p_of(mech, cond, d, choice))
            for _ in range(30):
                z0 = [rng.uniform(-3, 5), rng.uniform(-3, 5), rng.uniform(-math.pi, math.pi)]
                sol = least_squares(r, z0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
                if max(abs(v) for v in sol.fun) < 1e-10:
                    assert np.min(np.abs(np.angle(np.exp(1j * (mine - sol.x[2]))))) < 1e-6
                    found += 1
    assert found > 0
