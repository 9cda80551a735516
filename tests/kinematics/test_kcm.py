"""The KCM, its Jacobians and the reductions against the paper (Eqs. 11, 12, 16, 17).

The paper's equations and matrices are typed in below as reference data, in the paper's
notation mapped to ours (c_i = cos theta_link_i, x_{1,4} = x_link1 - x_link4, ...). Ranks
are compared at configurations ON the C-space: random ones (F = 0 solved numerically from
random starts for the file's design) and singular ones constructed by hand.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy
from hypothesis import given, settings, strategies as st

from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.kinematics.reduction import reduce_kcm
from kcm_cli.io.loader import load_mechanism
from kcm_cli.numeric.lambdified import NumericKCM

from paths import ROOT
RTOL = 1e-8


def load(name):
    return load_mechanism(ROOT / "mechanisms" / name)


@pytest.fixture(scope="module")
def rrrp():
    kcm = compile_kcm(load("rrrp.yaml"))
    return kcm, reduce_kcm(kcm)


@pytest.fixture(scope="module")
def rpr():
    kcm = compile_kcm(load("3rpr.yaml"))
    return kcm, reduce_kcm(kcm)


def names_of(kcm):
    """name → the KCM's own symbol (with its assumptions), for typing reference data."""
    out = {s.name: s for s in kcm.pose.symbols}
    out.update({p.name: p.symbol for p in kcm.mechanism.parameters})
    return out


def equal_up_to_sign(a, b) -> bool:
    def zero(e):
        return sympy.expand(sympy.expand_trig(e)) == 0
    return zero(a - b) or zero(a + b)


# ------------------------------------------------------------------ Eq. 11 and Eq. 16


def paper_eq11(S):
    c = lambda i: sympy.cos(S[f"theta_link{i}"])  # noqa: E731
    s = lambda i: sympy.sin(S[f"theta_link{i}"])  # noqa: E731
    x = lambda i: S[f"x_link{i}"]  # noqa: E731
    y = lambda i: S[f"y_link{i}"]  # noqa: E731
    d0, l1, l2, d3 = (S[n] for n in ("d0", "l1", "l2", "d3"))
    return [-x(1), d0 - y(1), l1 * c(1) + x(1) - x(2), l1 * s(1) + y(1) - y(2),
            l2 * c(2) + x(2) - x(3), l2 * s(2) + y(2) - y(3), -s(3),
            d3 + s(3) * x(3) - c(3) * y(3)]


def paper_eq16(S):
    """Eq. 16 in the paper's order, and the KCM row (file order) each entry is."""
    th = lambda i: S[f"theta_link{i}"]  # noqa: E731
    c = lambda i: sympy.cos(th(i))  # noqa: E731
    s = lambda i: sympy.sin(th(i))  # noqa: E731
    x = lambda i: S[f"x_link{i}"]  # noqa: E731
    y = lambda i: S[f"y_link{i}"]  # noqa: E731
    d = {i: S[f"d{i}"] for i in range(1, 7)}
    a1, a2, b1, b2, al, be = (S[n] for n in ("a1", "a2", "b1", "b2", "alpha", "beta"))
    s_ = lambda i, j: sympy.sin(th(i) - th(j))  # noqa: E731
    xd = lambda i, j: x(i) - x(j)  # noqa: E731
    yd = lambda i, j: y(i) - y(j)  # noqa: E731
    eqs = [
        -x(1), -y(1), b1 - x(2), -y(2), -x(3) + b2 * sympy.cos(be), -y(3) + b2 * sympy.sin(be),
        x(4) - x(7) - d[4] * s(4), y(4) - y(7) + d[4] * c(4),
        x(5) - x(7) - a1 * c(7) - d[5] * s(5), y(5) - y(7) + d[5] * c(5) - a1 * s(7),
        x(6) - x(7) - a2 * sympy.cos(al + th(7)) - d[6] * s(6),
        y(6) - y(7) + d[6] * c(6) - a2 * sympy.sin(al + th(7)),
        s_(1, 4), s_(2, 5), s_(3, 6),
        d[1] + yd(1, 4) * c(1) - xd(1, 4) * s(1),
        d[2] + yd(2, 5) * c(2) - xd(2, 5) * s(2),
        d[3] + yd(3, 6) * c(3) - xd(3, 6) * s(3),
    ]
    # Our rows: J1 x,y  J2  J3  J4 dir,line  J5  J6  J7 x,y  J8  J9 (file order).
    rows = [0, 1, 2, 3, 4, 5, 12, 13, 14, 15, 16, 17, 6, 8, 10, 7, 9, 11]
    return eqs, rows


def test_eq11_reproduced(rrrp):
    kcm, _ = rrrp
    ref = paper_eq11(names_of(kcm))
    assert kcm.c == 8 and kcm.p == 9
    for i, (ours, theirs) in enumerate(zip(kcm.equations, ref)):
        assert equal_up_to_sign(ours, theirs), (i, ours, theirs)


def test_eq16_reproduced(rpr):
    kcm, _ = rpr
    ref, rows = paper_eq16(names_of(kcm))
    assert kcm.c == 18 and kcm.p == 21
    assert sorted(rows) == list(range(18))
    for theirs, i in zip(ref, rows):
        assert equal_up_to_sign(kcm.equations[i], theirs), (i, kcm.equations[i], theirs)


@pytest.mark.parametrize("which", ["rrrp", "rpr"])
def test_full_jacobians(which, request):
    kcm, _ = request.getfixturevalue(which)
    S = names_of(kcm)
    if which == "rrrp":
        ref, rows = paper_eq11(S), list(range(8))
        shape = (8, 9)
    else:
        ref, rows = paper_eq16(S)
        shape = (18, 21)
    J = kcm.jacobian()
    assert J.shape == shape
    Jref = sympy.Matrix(ref).jacobian(kcm.pose.symbols)
    for k, i in enumerate(rows):
        # Row i of JF is ± row k of the paper's Jacobian, one sign for the whole row.
        signs = set()
        for j in range(shape[1]):
            a, b = J[i, j], Jref[k, j]
            if sympy.expand(sympy.expand_trig(a - b)) == 0 and a != 0:
                signs.add(1)
            elif sympy.expand(sympy.expand_trig(a + b)) == 0 and a != 0:
                signs.add(-1)
            else:
                assert sympy.expand(sympy.expand_trig(a)) == 0 == sympy.expand(
                    sympy.expand_trig(b)), (i, j, a, b)
        assert len(signs) <= 1, (i, signs)


# --------------------------------------------------------- the reduced forms (12, 17)


def corank(M) -> int:
    M = np.atleast_2d(np.asarray(M, dtype=float))
    if M.size == 0:
        return M.shape[0]
    s = np.linalg.svd(M, compute_uv=False)
    return M.shape[0] - int(np.sum(s > RTOL * max(s[0], 1.0)))


class Reduced:
    """The reduced Jacobian as a numeric function of a full configuration."""

    def __init__(self, red):
        self.red = red
        kcm = red.kcm
        self.params = kcm.mechanism.design_symbols
        args = list(red.variables) + list(red.signs) + list(self.params)
        self.f = sympy.lambdify(args, red.jacobian(), modules="numpy")

    def signs_at(self, u, delta):
        """ε of each branch: the sign for which the branch's cos, sin give the pose angle."""
        kcm = self.red.kcm
        sub = dict(zip(kcm.pose.symbols, map(float, u)))
        sub.update(dict(zip(self.params, map(float, delta))))
        out = []
        for b in self.red.branches:
            th = sub[kcm.pose.theta(b.link)]
            best = None
            for e in (1, -1):
                cv = float(b.cos_value.xreplace({**sub, b.sign: e}))
                sv = float(b.sin_value.xreplace({**sub, b.sign: e}))
                if abs(cv - math.cos(th)) < 1e-7 and abs(sv - math.sin(th)) < 1e-7:
                    best = e
            assert best is not None, "configuration not on a branch"
            sub[b.sign] = best
            out.append(best)
        return out

    def __call__(self, u, delta):
        kcm = self.red.kcm
        val = dict(zip(kcm.pose.names, u))
        args = [val[v.name] for v in self.red.variables] + self.signs_at(u, delta) + list(delta)
        return np.atleast_2d(np.array(self.f(*args), dtype=float))


def eq12(u, names):
    """The paper's 4 × 5 reduced matrix (Eq. 12), columns (x3, y3, θ1, θ2, θ3)."""
    v = dict(zip(names, u))
    s1, c1 = math.sin(v["theta_link1"]), math.cos(v["theta_link1"])
    s2, c2 = math.sin(v["theta_link2"]), math.cos(v["theta_link2"])
    s3, c3 = math.sin(v["theta_link3"]), math.cos(v["theta_link3"])
    x3, y3 = v["x_link3"], v["y_link3"]
    return lambda l1, l2: np.array([
        [-1, 0, -l1 * s1, -l2 * s2, 0],
        [0, -1, l1 * c1, l2 * c2, 0],
        [0, 0, 0, 0, -c3],
        [s3, -c3, 0, 0, c3 * x3 + s3 * y3]], dtype=float)


def eq17(u, names, a1, a2, alpha):
    """The paper's 3 × 6 reduced matrix (Eq. 17), columns (θ1, θ2, θ3, x7, y7, θ7), with
    x_{i,j} = x_link_i - x_link_j etc. evaluated at the configuration."""
    v = dict(zip(names, u))
    th = lambda i: v[f"theta_link{i}"]  # noqa: E731
    X = lambda i, j: v[f"x_link{i}"] - v[f"x_link{j}"]  # noqa: E731
    Y = lambda i, j: v[f"y_link{i}"] - v[f"y_link{j}"]  # noqa: E731
    c, s = (lambda i: math.cos(th(i))), (lambda i: math.sin(th(i)))
    c27 = math.cos(th(2) - th(7))
    c37a = math.cos(th(3) - th(7) - alpha)
    return np.array([
        [X(1, 4) * c(1) + Y(1, 4) * s(1), 0, 0, -s(1), c(1), 0],
        [0, X(2, 5) * c(2) + Y(2, 5) * s(2), 0, -s(2), c(2), a1 * c27],
        [0, 0, X(3, 6) * c(3) + Y(3, 6) * s(3), -s(3), c(3), a2 * c37a]], dtype=float)


def on_cspace(nk: NumericKCM, delta, rng, tries=20):
    """A configuration with F = 0: minimum-norm Gauss–Newton from a random start."""
    for _ in range(tries):
        u = np.empty(nk.p)
        u[0::3] = rng.uniform(-math.pi, math.pi, nk.p // 3)
        u[1::3] = rng.normal(0, 2, nk.p // 3)
        u[2::3] = rng.normal(0, 2, nk.p // 3)
        for _ in range(100):
            F = nk.F(u, delta)
            if np.max(np.abs(F)) < 1e-12:
                return u
            step = np.linalg.lstsq(nk.J(u, delta), F, rcond=None)[0]
            u = u - step
            if not np.all(np.isfinite(u)) or np.max(np.abs(u)) > 1e6:
                break
    raise AssertionError("no configuration found")


def check_coranks(kcm, red_fn, paper, u, delta, expected=None):
    nk = NumericKCM(kcm)
    assert np.max(np.abs(nk.F(u, delta))) < 1e-9, "not on the C-space"
    full = corank(nk.J(u, delta))
    reduced = corank(red_fn(u, delta))
    theirs = corank(paper)
    assert full == reduced == theirs, (full, reduced, theirs)
    if expected is not None:
        assert full == expected
    return full


def test_eq12_shape_and_corank_random(rrrp):
    kcm, red = rrrp
    nk = NumericKCM(kcm)
    fn = Reduced(red)
    delta = nk.design_vector()
    rng = np.random.default_rng(12)
    d = dict(zip([p.name for p in kcm.mechanism.parameters], delta))
    for _ in range(6):
        u = on_cspace(nk, delta, rng)
        check_coranks(kcm, fn, eq12(u, kcm.pose.names)(d["l1"], d["l2"]), u, delta, expected=0)


def rrrp_singular(s1, s2, flip, d0, l1, l2):
    """θ1 = s1·π/2, θ2 = s2·π/2, θ3 = 0 or π: the three R joints on the y axis, normal to the
    slide; the P joint closes when d3 = ±(d0 + s1 l1 + s2 l2) (a factor of Eq. 14)."""
    h = d0 + s1 * l1 + s2 * l2
    th3 = math.pi if flip else 0.0
    d3 = -h if flip else h
    u = [s1 * math.pi / 2, 0.0, d0, s2 * math.pi / 2, 0.0, d0 + s1 * l1, th3, 0.0, h]
    return np.array(u), np.array([d0, l1, l2, d3])


@pytest.mark.parametrize("s1,s2,flip,d0,l1,l2", [
    (1, 1, False, 1.0, 2.0, 1.5),  # θ1 = θ2 = π/2, d3 = d0 + l1 + l2
    (1, -1, False, 1.0, 2.0, 1.5),  # d3 = d0 + l1 - l2
    (-1, -1, True, 1.0, 1.5, 2.0),  # d3 = -(d0 - l1 - l2)
])
def test_eq12_corank_singular(rrrp, s1, s2, flip, d0, l1, l2):
    kcm, red = rrrp
    u, delta = rrrp_singular(s1, s2, flip, d0, l1, l2)
    assert delta[3] > 0
    check_coranks(kcm, Reduced(red), eq12(u, kcm.pose.names)(l1, l2), u, delta, expected=1)


@settings(max_examples=15, deadline=None)
@given(st.sampled_from([1, -1]), st.sampled_from([1, -1]), st.booleans(),
       st.floats(0.2, 3), st.floats(0.2, 3), st.floats(0.2, 3))
def test_eq12_corank_singular_random_designs(rrrp, s1, s2, flip, d0, l1, l2):
    kcm, red = rrrp
    u, delta = rrrp_singular(s1, s2, flip, d0, l1, l2)
    check_coranks(kcm, Reduced(red), eq12(u, kcm.pose.names)(l1, l2), u, delta, expected=1)


def test_eq17_shape(rpr):
    kcm, red = rpr
    assert red.jacobian().shape == (3, 6)
    assert [v.name for v in red.variables] == [
        "theta_link1", "theta_link2", "theta_link3", "theta_link7", "x_link7", "y_link7"]


def test_eq17_corank_random(rpr):
    kcm, red = rpr
    nk = NumericKCM(kcm)
    fn = Reduced(red)
    delta = nk.design_vector()
    d = dict(zip([p.name for p in kcm.mechanism.parameters], delta))
    rng = np.random.default_rng(17)
    signs = set()
    for _ in range(6):
        u = on_cspace(nk, delta, rng)
        signs.add(tuple(fn.signs_at(u, delta)))
        paper = eq17(u, kcm.pose.names, d["a1"], d["a2"], d["alpha"])
        check_coranks(kcm, fn, paper, u, delta, expected=0)
    assert len(signs) > 1  # both branches of some P joint were visited


def rpr_singular(kcm, red, d, a1_sign=1):
    """Eq. 18: legs 1 and 2 normal to the base line through J1, J2 (θ1 = θ2 = π/2), the
    platform anchors J7, J8 on that line (θ7 = 0), and a1 from Eq. 19:
    a1 = b1 - d2 - d5 + d1 + d4. Leg 3 is closed by solving its line equation for θ3."""
    d = dict(d)
    d["a1"] = d["b1"] - d["d2"] - d["d5"] + d["d1"] + d["d4"]
    assert d["a1"] > 0
    x7, y7, th7 = -d["d1"] - d["d4"], 0.0, 0.0
    p3 = np.array([x7 + d["a2"] * math.cos(d["alpha"] + th7), y7 + d["a2"] * math.sin(d["alpha"] + th7)])
    b3 = d["b2"] * np.array([math.cos(d["beta"]), math.sin(d["beta"])])
    v = p3 - b3
    phi, r = math.atan2(v[1], v[0]), float(np.hypot(*v))
    th3 = phi - math.asin((d["d3"] + d["d6"]) / r)  # |v| sin(θ3 − φ) = −(d3 + d6)
    values = {"theta_link1": math.pi / 2, "theta_link2": math.pi / 2, "theta_link3": th3,
              "theta_link7": th7, "x_link7": x7, "y_link7": y7}
    sub = {v: sympy.Float(values[v.name]) for v in red.variables}
    sub.update({s: sympy.Integer(1) for s in red.signs})
    sub.update({p.symbol: sympy.Float(d[p.name]) for p in kcm.mechanism.parameters})
    full = red.full_point(sub)
    u = np.array([float(sympy.N(full[s])) for s in kcm.pose.symbols])
    delta = np.array([d[p.name] for p in kcm.mechanism.parameters])
    return u, delta, d


def test_eq17_corank_singular(rpr):
    kcm, red = rpr
    d = {p.name: p.value for p in kcm.mechanism.parameters}
    u, delta, d = rpr_singular(kcm, red, d)
    paper = eq17(u, kcm.pose.names, d["a1"], d["a2"], d["alpha"])
    check_coranks(kcm, Reduced(red), paper, u, delta, expected=1)


def test_reduction_keeps_corank_when_not_singular_nearby(rpr):
    """Move a1 off Eq. 19 (and re-close the legs): the same configuration type is regular."""
    kcm, red = rpr
    nk = NumericKCM(kcm)
    d = {p.name: p.value for p in kcm.mechanism.parameters}
    u, delta, d = rpr_singular(kcm, red, d)
    i = [p.name for p in kcm.mechanism.parameters].index("a1")
    delta = delta.copy()
    delta[i] += 0.05
    # Newton back onto the C-space of the perturbed design, from the old configuration.
    for _ in range(50):
        F = nk.F(u, delta)
        if np.max(np.abs(F)) < 1e-12:
            break
        u = u - np.linalg.lstsq(nk.J(u, delta), F, rcond=None)[0]
    paper = eq17(u, kcm.pose.names, delta[i], d["a2"], d["alpha"])
    check_coranks(kcm, Reduced(red), paper, u, delta, expected=0)


def test_every_joint_kind_fills_in_what_each_stage_asks():
    """kinematics/joints.py: each kind of model.JointType has its two row labels, its
    equations and statics element, and, when it fixes an angle, that angle's branch."""
    from kcm_cli.io.model import JointType
    from kcm_cli.kinematics.joints import KINDS, JointKind

    assert set(KINDS) == set(JointType)
    for kind in KINDS.values():
        assert len(kind.rows) == 2 and kind.type in KINDS
        for method in ("equations", "element"):
            assert getattr(type(kind), method) is not getattr(JointKind, method), (kind, method)
        if kind.fixes_angle:
            assert type(kind).angle_branch is not JointKind.angle_branch


def test_row_labels_and_angle_columns_come_from_the_kinds_and_the_pose():
    """Row labels are the joint kinds' (R: x, y; P: dir, line); angle columns the pose's."""
    mech = load("rrrp.yaml")
    kcm = compile_kcm(mech)
    assert [kcm.row_label(i) for i in range(kcm.c)] == ["x", "y"] * 3 + ["dir", "line"]
    assert kcm.pose.angle_mask == (True, False, False) * 3
    assert [kcm.pose.is_angle(s) for s in kcm.pose.symbols] == list(kcm.pose.angle_mask)
    assert kcm.pose.link_of("y_link2") == "link2"
