"""Tests of the independent numerical oracle itself (tests/oracle/oracle.py).

On the paper's RRRP (a design on d0 + l1 − l2 − d3 = 0 is singular, the file's is not), the
four-bar, and the literature files: file designs regular, constructed designs singular,
the Watt I design on a loop factor whose rest cannot close regular; verdicts unchanged when
every length is multiplied by 1000; results deterministic. What is compared with is typed
here from the paper (Eq. 14) or comes from the oracle's own constructions, never from
kcm's symbolic analysis.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import cases
import kcmapi
import oracle as O
import facts

RRRP = "mechanisms/rrrp.yaml"
FOURBAR = "mechanisms/fourbar.yaml"


def eq14(d):
    """The paper's Eq. 14 for the RRRP: min |d0 ± l1 ± l2 ± d3| relative."""
    return facts.min_pm_sum(d["d0"], [d["l1"], d["l2"], d["d3"]])


# ------------------------------------------------------------------------ RRRP


def test_rrrp_file_regular_factor_singular():
    m = cases.model(RRRP)
    reg, ev = O.is_singular(m)
    assert not reg and ev.search.residual > 1e-3, ev.reason
    d = cases.file_design(RRRP)
    on = dict(d, d3=d["d0"] + d["l1"] - d["l2"])  # d0 + l1 - l2 - d3 = 0
    sing, ev2 = O.is_singular(m, on)
    assert sing, ev2.reason
    assert ev2.search.support() == ["J0", "J1", "J2", "J3"]
    # the configuration: R joints collinear, perpendicular to the slide (Eq. 13)
    pose = ev2.search.pose
    t1, t2, t3 = (pose[f"theta_link{i}"] for i in (1, 2, 3))
    assert abs(math.sin(t1 - t2)) < 1e-7 and abs(math.cos(t2 - t3)) < 1e-7
    # a little off the factor (1e-3 L): regular, the residual about the distance
    L = O.length_scale(m, O.design_vector(m, on))
    off = dict(on, d3=on["d3"] + 1e-3 * L)
    reg3, ev3 = O.is_singular(m, off)
    assert not reg3 and 1e-5 < ev3.search.residual < 1e-2


def test_rrrp_scaled_by_1000():
    m = cases.model(RRRP)
    d = cases.file_design(RRRP)
    on = dict(d, d3=d["d0"] + d["l1"] - d["l2"])
    for design in (d, on):
        a, ea = O.is_singular(m, design)
        b, eb = O.is_singular(m, O.scaled_design(m, design, 1000.0))
        assert a == b
        if not a:
            assert eb.search.residual == pytest.approx(ea.search.residual, rel=1e-6)


def test_rrrp_line_finds_every_root_of_eq14():
    """Along d3 (span covering d3 in [0.0125, 4.7]) the singular designs are exactly the
    positive roots of d0 ± l1 ± l2 ± d3 = 0: d3 = 0.5, 1.5, 2.5, 4.5."""
    m = cases.model(RRRP)
    v = np.array([0.0, 0.0, 0.0, 1.0])
    hits = O.singular_designs_on_line(m, v, span=3.5, grid=12, starts=4, samples=120, seed=3)
    found = sorted(round(h.design["d3"], 9) for h in hits)
    assert found == [0.5, 1.5, 2.5, 4.5]
    assert all(eq14(h.design) < 1e-12 for h in hits)
    # scale-free: the same t when δ0 and v are multiplied by 1000
    hits_k = O.singular_designs_on_line(m, v * 1000, design=O.scaled_design(m, None, 1000),
                                        span=3.5, grid=12, starts=4, samples=120, seed=3)
    assert [round(h.t, 9) for h in hits_k] == [round(h.t, 9) for h in hits]


def test_rrrp_construction_lies_on_eq14():
    m = cases.model(RRRP)
    c = O.construct_singular_design(m, ["J0", "J1", "J2", "J3"], seed=1, first=True)
    assert c is not None and c.residual < 1e-12
    assert eq14(c.design) < 1e-10
    assert O.component_codimension(m, c) == 1


def test_candidate_supports_of_single_loops():
    assert O.candidate_supports(cases.model(RRRP)) == [("J0", "J1", "J2", "J3")]
    assert O.candidate_supports(cases.model(FOURBAR)) == [("J0", "J1", "J2", "J3")]


# -------------------------------------------------------------------- four-bar


def test_fourbar_regular_and_change_point():
    m = cases.model(FOURBAR)
    assert not O.is_singular(m)[0]
    d = cases.file_design(FOURBAR)
    on = dict(d, l1=d["l3"] + d["l4"] - d["l2"])  # l1 + l2 - l3 - l4 = 0 (Grashof change point)
    sing, ev = O.is_singular(m, on)
    assert sing and ev.search.support() == ["J0", "J1", "J2", "J3"]
    assert O.is_singular(m, O.scaled_design(m, on, 1000.0))[0]


def test_fourbar_trace_crank_rocker():
    curves = O.trace_cspace(cases.model(FOURBAR))
    assert len(curves) == 2 and all(c.closed for c in curves)
    for c in curves:  # the crank (J0, J1) turns fully, the rocker oscillates
        assert {j for j, v in c.joints.items() if v["turns"]} == {"J0", "J1"}


def test_own_lambdification_matches_kcm_numeric():
    """The oracle differentiates kcm's equations itself; check F and JF against kcm's
    NumericKCM at random points (the only use of NumericKCM, and only here)."""
    rng = np.random.default_rng(0)
    for name in (RRRP, "3rpr_general.yaml", "3prp.yaml", "watt1.yaml"):
        m = cases.model(name)
        nk = kcmapi.numeric_kcm(m)
        num = O.numeric(m)
        delta = O.design_vector(m)
        for _ in range(3):
            u = rng.normal(size=m.p)
            F, J = num.FJ(u, delta)
            assert np.allclose(F, nk.F(u, delta), atol=1e-12)
            assert np.allclose(J, nk.J(u, delta), atol=1e-12)


# --------------------------------------------------------- literature files

FILE_DESIGNS = cases.LITERATURE + ["gen:chain:2", "gen:bent:4", "gen:fourbar"]


@pytest.mark.parametrize("name", FILE_DESIGNS)
def test_file_design_regular(name):
    m = cases.model(name)
    reg, ev = O.is_singular(m)
    assert ev.search.assembles, name
    assert not reg and ev.search.residual > 1e-3, (name, ev.reason)


@pytest.mark.parametrize("name", ["watt1.yaml", "3rrr_general.yaml", "gen:watt1_rcc"])
def test_file_design_scaled_by_1000(name):
    m = cases.model(name)
    a, ea = O.is_singular(m)
    b, eb = O.is_singular(m, O.scaled_design(m, None, 1000.0))
    assert a == b is False
    assert eb.search.residual == pytest.approx(ea.search.residual, rel=1e-6)


# one multi-loop component per file (the others: test_literature and the slow tests)
CONSTRUCTED = [("watt1.yaml", "all"), ("watt2.yaml", "all"), ("stephenson1.yaml", "all"),
               ("stephenson2.yaml", "all"), ("stephenson3.yaml", "all"),
               ("3rrr_general.yaml", "all_legs"), ("3rpr_general.yaml", "legs12"),
               ("3prr.yaml", "all_legs"), ("3prp.yaml", "all_legs")]


def _check_constructed(name, cid, samples=1000):
    m = cases.model(name)
    comp = cases.component(name, cid)
    c = cases.construction(name, cid)
    assert c is not None, f"no construction for {name} {cid}"
    assert c.residual < 1e-12 and c.max_off_load() < 1e-10 and c.min_load() > 1e-3
    sing, ev = O.is_singular(m, c.design, samples=samples)
    assert sing, (name, cid, ev.reason)
    assert sorted(ev.search.support(1e-6)) == sorted(comp.support), ev.search.loads
    return m, c


@pytest.mark.parametrize("name,cid", CONSTRUCTED, ids=[f"{n}-{c}" for n, c in CONSTRUCTED])
def test_constructed_design_singular(name, cid):
    _check_constructed(name, cid)


@pytest.mark.parametrize("name,cid", [("watt1.yaml", "all"), ("3rrr_general.yaml", "all_legs")])
def test_constructed_design_scaled_by_1000(name, cid):
    m = cases.model(name)
    c = cases.construction(name, cid)
    assert O.is_singular(m, O.scaled_design(m, c.design, 1000.0))[0]


def test_constructed_pose_certified_by_kcm_numeric():
    """The construction's configuration, checked with kcm's own NumericKCM: on the
    C-space and JF rank-deficient there."""
    for name, cid in [("watt1.yaml", "all"), ("3rrr_general.yaml", "all_legs"),
                      ("3rpr_general.yaml", "all_legs")]:
        m = cases.model(name)
        c = cases.construction(name, cid)
        nk = kcmapi.numeric_kcm(m)
        u = [c.pose[s.name] for s in m.pose_symbols]
        delta = O.design_vector(m, c.design)
        L = O.length_scale(m, delta)
        assert np.max(np.abs(nk.F(u, delta))) < 1e-10 * L
        s = nk.singular_values(u, delta)
        assert s[-1] / s[0] < 1e-10


def test_rest_cannot_close_regular():
    """Issue 9, item 1: Watt I on the loop-1 factor g + l1 − b − c = 0 whose dyad cannot
    close at the only flattened configuration is REGULAR."""
    name = "gen:watt1_rcc"
    m = cases.model(name)
    d = cases.file_design(name)
    loop = facts.watt1_loop1(d)
    on = [e for e in loop if e["value"] < 1e-12]
    assert len(on) == 1 and not on[0]["closes"], loop  # on the factor, the dyad too short
    assert on[0]["pq"] > d["l3"] + d["l4"] + 0.2
    reg, ev = O.is_singular(m)
    assert not reg and ev.search.residual > 1e-2, ev.reason
    prof = O.sigma_profile(m, samples=600, seed=4)
    assert prof.assembles and prof.min_ratio > 5e-3
    # and the same four-bar with a dyad long enough to close there IS singular
    assert O.is_singular(m, dict(d, l3=1.3, l4=0.9))[0]


def test_deterministic():
    m = cases.model("3rrr_general.yaml")
    a = O.singular_configuration(m, samples=300, seed=5)
    b = O.singular_configuration(m, samples=300, seed=5)
    assert a.residual == b.residual and a.pose == b.pose
    c1 = O.construct_singular_design(m, cases.component("3rrr_general.yaml", "legs12").support,
                                     seed=2, attempts=8, first=True)
    c2 = O.construct_singular_design(m, cases.component("3rrr_general.yaml", "legs12").support,
                                     seed=2, attempts=8, first=True)
    assert c1.design == c2.design


def test_sigma_profile_scale_free():
    m = cases.model("watt2.yaml")
    a = O.sigma_profile(m, samples=200, seed=1)
    b = O.sigma_profile(m, O.scaled_design(m, None, 1000.0), samples=200, seed=1)
    assert a.assembles and b.assembles and len(a.ratios) == len(b.ratios)
    assert np.allclose(a.ratios, b.ratios, rtol=1e-6)


# ------------------------------------------------------------------ slow ones

ALL_CODIM1 = [(n, c.id) for n in cases.LITERATURE for c in facts.codim1(n)]


@pytest.mark.slow
@pytest.mark.parametrize("name,cid", ALL_CODIM1, ids=[f"{n}-{c}" for n, c in ALL_CODIM1])
def test_every_constructed_component_singular(name, cid):
    _check_constructed(name, cid, samples=3000)


@pytest.mark.slow
@pytest.mark.parametrize("name", cases.LITERATURE + ["gen:watt1_rcc", "gen:chain:3"])
def test_every_file_scaled_by_1000(name):
    m = cases.model(name)
    a, ea = O.is_singular(m)
    b, eb = O.is_singular(m, O.scaled_design(m, None, 1000.0))
    assert a == b is False
    assert eb.search.residual == pytest.approx(ea.search.residual, rel=1e-6)
