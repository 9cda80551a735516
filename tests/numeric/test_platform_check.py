"""`kcm check` on the all-legs condition of three-legged platforms (numeric/platform_check.py):
singular on designs constructed by the oracle (tests/oracle: no symbolic result of kcm),
regular at the file designs, scale-free (lengths ×1000: the same verdicts, margins ×1000)."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest

from tests.paths import CATALOGUE, LITERATURE

sys.path.insert(0, str(LITERATURE))
sys.path.insert(0, str(LITERATURE.parent / "oracle"))

import cases  # noqa: E402
import oracle as O  # noqa: E402

from kcm_cli.io.loader import load_mechanism  # noqa: E402
from kcm_cli.numeric.check import check_design  # noqa: E402
from kcm_cli.numeric.platform_check import (Trig, assemblies, critical_fns,  # noqa: E402
                                            double_root_of)
from kcm_cli.numeric.distance import Space  # noqa: E402
from kcm_cli.singular.analyse import analyse  # noqa: E402

ALL = "support-J1-J2-J3-J4-J5-J6-J7-J8-J9"
FILES = ["3rrr_general.yaml", "3rpr_general.yaml"]


@lru_cache(maxsize=None)
def _setup(name: str):
    """The mechanism and an analysis holding only its all-legs condition."""
    path = LITERATURE / name if not name.startswith("mechanisms/") else CATALOGUE / name[11:]
    mech = load_mechanism(path)
    a = analyse(mech)
    (cond,) = [c for c in a.conditions if c.id == ALL]
    return mech, replace(a, conditions=(cond,)), cond


def _scaled(mech, design, k):
    return {p.name: (v if p.angle else k * v) for p, v in
            ((p, design[p.name]) for p in mech.parameters)}


def test_trig_form_is_p_on_the_circle():
    """f(u) = Σ a_k sin^k u cos^(n−k) u (the evaluation's form) vanishes at P's real roots
    (u = φ/2), and its critical points are where P' (1 + t²) − n t P vanishes."""
    rng = np.random.default_rng(0)
    a = rng.normal(size=7)
    trig = Trig(6)
    phis = assemblies(a)
    if len(phis):
        vals = trig.derivs(a, phis / 2, (0,))[0]
        assert np.max(np.abs(vals)) < 1e-9 * np.sum(np.abs(a))
    for u in trig.critical(a):
        t = math.tan(u)
        P, dP = np.polyval(a[::-1], t), np.polyval(np.polyder(a[::-1]), t)
        assert abs(dP * (1 + t * t) - 6 * t * P) < 1e-8 * (1 + abs(t)) ** 8 * np.sum(np.abs(a))


def test_pi_is_a_root_when_the_degree_drops():
    # P(t) = 1 − t² (degree 2) with the t² coefficient moved: a_2 = 0 means φ = π is a root
    assert math.pi in list(assemblies(np.array([1.0, -1.0, 0.0])))
    assert len(assemblies(np.array([1.0, 0.0, 1.0]))) == 0  # 1 + t²: no real root


@pytest.mark.parametrize("name", FILES)
def test_condition_vanishes_on_a_constructed_design(name):
    """On the oracle's constructed all-legs design (its own Jacobian singular there), a
    critical value of f vanishes; at the file design none does."""
    mech, a, cond = _setup(name)
    c = cases.construction(name, "all_legs")
    assert c is not None
    m = cases.model(name)
    delta = O.design_vector(m, c.design)
    sc = O.Scaled(m, delta)
    u = np.array([c.pose[s.name] for s in m.pose_symbols])
    assert sc.sigma_ratio(sc.ut_of(u), delta) < 1e-7  # independent of kcm
    by_name = {p.name: p.symbol for p in mech.parameters}
    space = Space(mech, np.array([c.design[p.name] for p in mech.parameters]))
    fns = critical_fns(cond, space, by_name)
    k = int(np.argmin([abs(f(space.x0)) for f in fns]))
    assert abs(fns[k](space.x0)) < 1e-9
    # ... at the platform angle of the oracle's singular configuration
    phi = fns[k].phi(space.x0)
    assert abs(np.angle(np.exp(1j * (phi - c.pose[double_root_of(cond).angle])))) < 1e-5
    space0 = Space(mech, np.array([float(p.value) for p in mech.parameters]))
    assert min(abs(f(space0.x0)) for f in critical_fns(cond, space0, by_name)) > 1e-4


@pytest.mark.slow
@pytest.mark.parametrize("name", FILES)
def test_constructed_design_is_singular_and_file_design_regular(name):
    mech, a, cond = _setup(name)
    c = cases.construction(name, "all_legs")
    on = check_design(mech, a, c.design)
    assert not on.regular and on.conditions[0].on and on.nearest.realised
    assert on.nearest.sigma_min is not None and on.nearest.sigma_min < 1e-7
    off = check_design(mech, a)
    assert off.regular and off.margin is not None and off.margin > 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("name", FILES)
def test_verdicts_and_margins_are_scale_free(name):
    mech, a, cond = _setup(name)
    design = {p.name: float(p.value) for p in mech.parameters}
    r1 = check_design(mech, a, design)
    r2 = check_design(mech, a, _scaled(mech, design, 1000.0))
    assert r1.regular == r2.regular
    assert r2.margin == pytest.approx(1000.0 * r1.margin, rel=1e-6)
    c = cases.construction(name, "all_legs")
    s1 = check_design(mech, a, c.design)
    s2 = check_design(mech, a, _scaled(mech, c.design, 1000.0))
    assert not s1.regular and not s2.regular


def test_generic_designs_are_off_the_condition():
    """At seeded random designs near the file's, the condition's value is not 0 (the
    nearest critical value of f is far from a double root)."""
    mech, a, cond = _setup("3rrr_general.yaml")
    by_name = {p.name: p.symbol for p in mech.parameters}
    rng = np.random.default_rng(5)
    x0 = np.array([float(p.value) for p in mech.parameters])
    for _ in range(3):
        space = Space(mech, x0 * (1 + 0.1 * rng.uniform(-1, 1, len(x0))))
        assert min(abs(f(space.x0)) for f in critical_fns(cond, space, by_name)) > 1e-6


@pytest.mark.slow
@pytest.mark.parametrize("name", ["3rrr_general.yaml", "3rpr_general.yaml", "3prr.yaml"])
def test_kcm_check_cli_on_a_constructed_design(name):
    """The whole `kcm check` (every condition): singular on the oracle's constructed
    all-legs design, named on the all-legs component; the same with every length ×1000."""
    mech = load_mechanism(LITERATURE / name)
    c = cases.construction(name, "all_legs")
    for k in (1.0, 1000.0):
        d = _scaled(mech, c.design, k)
        sets = [a for n, v in d.items() for a in ("--set", f"{n}={v!r}")]
        out = subprocess.run([sys.executable, "-m", "kcm_cli", "check", "--format", "json",
                              str(LITERATURE / name)] + sets, capture_output=True, text=True,
                             timeout=300)
        assert out.returncode == 1, out.stderr
        obj = json.loads(out.stdout)
        on = [x for x in obj["conditions"] if x["id"] == ALL]
        assert on and on[0]["on"]


@pytest.mark.parametrize("name", FILES + ["mechanisms/3rrr.yaml"])
def test_geometry_evaluation_is_the_reported_polynomial(name):
    """`kcm check` evaluates f from the legs' geometry; it is the same function of φ as the
    reported P(t) on the circle (cos^6(φ/2) P(tan(φ/2))), at seeded random designs and every
    sign choice."""
    import sympy

    from kcm_cli.numeric.platform_check import LegGeometry, _choices

    mech, a, cond = _setup(name)
    part = double_root_of(cond)
    by_name = {p.name: p.symbol for p in mech.parameters}
    lets = [x.symbol for x in cond.compact_form.let]
    coeff = sympy.lambdify([list(mech.design_symbols)] + lets, [
        c.xreplace({s: by_name.get(s.name, s) for s in c.free_symbols})
        for c in part.coefficients])
    rng = np.random.default_rng(2)
    x0 = np.array([float(p.value) for p in mech.parameters])
    u = np.linspace(0.05, 3.1, 9)
    for _ in range(2):
        x = x0 * (1 + 0.2 * rng.uniform(-1, 1, len(x0)))
        for sub, vals in _choices(part, cond, by_name):
            by_let = dict(zip(lets, vals))
            geo = LegGeometry(part, tuple(mech.design_symbols),
                              [by_let[leg.length] for leg in part.legs])
            A = geo.coefficients(x)
            n = len(A) - 1
            k = np.arange(n + 1)
            f_geo = (np.sin(u)[:, None] ** k * np.cos(u)[:, None] ** (n - k)) @ A
            svals = [float(sympy.N(v.xreplace({p.symbol: xv for p, xv in
                                                zip(mech.parameters, x)}))) for v in vals]
            P = np.array(coeff(x, *svals), float)
            m = len(P) - 1
            j = np.arange(m + 1)
            f_sym = (np.sin(u)[:, None] ** j * np.cos(u)[:, None] ** (m - j)) @ P
            assert np.allclose(f_geo, f_sym, rtol=1e-8, atol=1e-9 * np.max(np.abs(P)))


@pytest.mark.parametrize("name", ["3rpr_general.yaml", "mechanisms/3rrr.yaml"])
def test_batched_gradients_and_tracking_equal_the_single_ones(name):
    """The batched evaluations the closest-point Newton uses (`CriticalValue.grads`,
    `Trig.track_many`, `distance.Scaled.jac_many`) give, row by row, what the one-design
    functions give (to rounding), at seeded designs around the file's — including rows
    far enough away that the tracked critical point has gone (Newton does not settle)."""
    from kcm_cli.numeric.distance import Scaled

    mech, a, cond = _setup(name)
    by_name = {p.name: p.symbol for p in mech.parameters}
    x0 = np.array([float(p.value) for p in mech.parameters])
    space = Space(mech, x0)
    fns = critical_fns(cond, space, by_name)
    rng = np.random.default_rng(11)
    P = x0 * (1 + np.concatenate([0.05 * rng.uniform(-1, 1, (5, len(x0))),
                                  0.6 * rng.uniform(-1, 1, (5, len(x0)))]))
    for f in fns[:6]:
        G = f.grads(P)
        A = np.asarray(f.geo.coefficients(P.T)).reshape(len(P), -1)
        U = f.trig.track_many(A, f.u0)
        for k, x in enumerate(P):
            g = f.grad(x)
            a_k = f.geo.coefficients(x)
            u = f.trig.track(a_k, f.u0)
            settled = abs(f.trig.derivs(a_k, u, (1,))[0][0]) <= 1e-9 * np.sum(np.abs(a_k))
            # settled: the same critical point to rounding; not settled (50 damped steps
            # without converging): the same steps, rounding grows a little along them
            tol = 1e-12 if settled else 1e-7
            assert abs(U[k] - u) <= tol * (1 + abs(u))
            assert np.max(np.abs(G[k] - g)) <= 100 * tol * np.max(np.abs(g))
    sc = Scaled(fns[:3], space)
    xis = space.xi_of(P[:4])
    J = sc.jac_many(xis)
    for k, xi in enumerate(xis):
        assert np.allclose(J[k], sc.jac(xi), rtol=1e-8, atol=1e-12)
