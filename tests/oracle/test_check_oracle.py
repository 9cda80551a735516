"""`kcm check` judged by the independent oracle (tests/literature/FINDINGS.md, "kcm check
against the oracle" and the to-do list, items 1 and 5).

The designs come from the oracle (`oracle.construct_singular_design` on a component's
support, seed 0) or from hand-derived facts (`facts.py`), never from kcm's symbolic
results; the verdicts expected are the oracle's (`oracle.is_singular`, asserted here too
where it is cheap). The default tier checks one condition at a time (the analysis
restricted to the condition of the component's support); the slow tier runs the whole
check, at ×1 and with every length ×1000.
"""
from __future__ import annotations

import math
from functools import lru_cache

import pytest

import cases
import facts
import generate
import oracle as O

from kcm_cli.io.loader import load_mechanism, load_mechanism_text
from kcm_cli.numeric.check import check_design
from kcm_cli.singular.analyse import analyse
from kcm_cli.singular.conditions import Analysis


@lru_cache(maxsize=None)
def mech_of(name: str):
    if name == "gen:watt1_rcc":
        return load_mechanism_text(generate.watt1_rest_cannot_close(), "watt1_rcc.yaml")
    return load_mechanism(cases.LIT / name)


@lru_cache(maxsize=None)
def analysis_of(name: str):
    return analyse(mech_of(name))


def condition_for(name: str, support) -> str:
    """The id of kcm's corank-1 condition whose support is the component's."""
    want = set(support)
    ids = [c.id for c in analysis_of(name).conditions
           if c.corank == 1 and set(c.support) == want]
    assert ids, (name, support)
    return ids[0]


def restricted(name: str, cid: str) -> Analysis:
    an = analysis_of(name)
    conds = tuple(c for c in an.conditions if c.id == cid)
    return Analysis(an.mechanism, an.parameters, conds, (), True, an.links)


def scaled(name: str, design, factor: float):
    mech = mech_of(name)
    return {p.name: design[p.name] * (1.0 if p.angle else factor) for p in mech.parameters}


# ------------------------------------------- missed singular designs (FINDINGS, check)


MISSED = [("3rrr_general.yaml", "all_legs"), ("3rrr_general.yaml", "legs12"),
          ("3rpr_general.yaml", "all_legs"), ("3prr.yaml", "all_legs")]


@pytest.mark.parametrize("factor", [1.0, 1000.0])
@pytest.mark.parametrize("name, cid", MISSED)
def test_constructed_singular_design_is_on_its_condition(name, cid, factor):
    """The oracle's constructed design on a component: the condition of that support is ON
    (verified: a configuration with a self-stress on the support), at both scales."""
    con = cases.construction(name, cid)
    assert con is not None and con.residual < 1e-10
    comp = cases.component(name, cid)
    kid = condition_for(name, comp.support)
    r = check_design(mech_of(name), restricted(name, kid), scaled(name, con.design, factor))
    c = r.conditions[0]
    assert c.on and not r.regular and r.margin == 0.0, c.note
    assert c.nearest.realised is True and c.nearest.sigma_min < 1e-7


def test_watt1_rest_cannot_close_oracle_and_check_agree():
    """FINDINGS' wrong verdict: watt1_rcc was called SINGULAR. The oracle says regular, and
    so does the check of its loop-1 condition (the factor vanishes there)."""
    m = cases.model("gen:watt1_rcc")
    sing, ev = O.is_singular(m, samples=400)
    assert not sing, ev.reason
    name = "gen:watt1_rcc"
    mech = mech_of(name)
    r = check_design(mech, restricted(name, "loop-J0-J1-J2-J3"))
    assert r.regular and r.conditions[0].unrealised.distance <= r.tolerance


# ----------------------------------------------------------- the slow, whole checks


@pytest.mark.slow
@pytest.mark.parametrize("name", cases.LITERATURE)
def test_file_design_regular_and_unit_free(name):
    """Every literature file's design: regular (oracle: test_file_design_regular); every
    length ×1000: the same verdicts and nearest condition, margins ×1000."""
    mech, an = mech_of(name), analysis_of(name)
    d = {p.name: float(p.value) for p in mech.parameters}
    a = check_design(mech, an, d)
    b = check_design(mech, an, scaled(name, d, 1000.0))
    assert a.regular and b.regular
    assert (a.nearest and a.nearest.id) == (b.nearest and b.nearest.id)
    if a.margin is None:
        assert b.margin is None
    else:
        assert b.margin == pytest.approx(1000.0 * a.margin, rel=1e-6)
    assert [c.on for c in a.conditions] == [c.on for c in b.conditions]


@pytest.mark.slow
@pytest.mark.parametrize("name, cid", [(f, c.id) for f in cases.LITERATURE
                                       for c in facts.codim1(f)])
def test_every_constructed_component_is_singular(name, cid):
    """FINDINGS: five constructed singular designs were called regular at ×1000 and one at
    ×1; the whole check now calls each SINGULAR at both scales."""
    con = cases.construction(name, cid)
    assert con is not None
    for factor in (1.0, 1000.0):
        r = check_design(mech_of(name), analysis_of(name), scaled(name, con.design, factor))
        assert not r.regular and r.margin == 0.0, (factor, [c.note for c in r.conditions])


def test_rrr_loop_factor_verdict_follows_the_region_one_each_way():
    """Issue 9's "11 of 47 factors have no singular configuration": a design on a two-leg
    loop factor is singular iff the third leg closes (facts.rrr_two_legs_region) — one
    design each way, the check of that loop's condition."""
    name = "3rrr_general.yaml"
    kid = condition_for(name, ("J1", "J2", "J4", "J5", "J7", "J8"))
    designs = cases.rrr_legs12_designs()
    for signs, dd, closes in ([x for x in designs if x[2]][:1]
                              + [x for x in designs if not x[2]][:1]):
        r = check_design(mech_of(name), restricted(name, kid), dd)
        assert r.regular != closes, (signs, r.conditions[0].note)


@pytest.mark.slow
def test_rrr_loop_factor_verdict_follows_the_region_every_sign():
    name = "3rrr_general.yaml"
    kid = condition_for(name, ("J1", "J2", "J4", "J5", "J7", "J8"))
    m = cases.model(name)
    for signs, dd, closes in cases.rrr_legs12_designs():
        r = check_design(mech_of(name), restricted(name, kid), dd)
        assert r.regular != closes, (signs, r.conditions[0].note)
        sing, ev = O.is_singular(m, dd)
        assert sing == closes, (signs, ev.reason)


# FINDINGS' NO REGION designs, typed from FINDINGS.md (the oracle called each REGULAR).
NO_REGION = [
    ("watt2.yaml", ("J3", "J4", "J5", "J6"),
     dict(g1=2.704271, g2=3.171531, eta=2.015531, l1=1.136122, l2=2.452961, a=2.528706,
          c=1.150072, zeta=2.524152, l3=2.250454, l4=2.071149), "g2 + c - l3 - l4"),
    ("watt2.yaml", ("J3", "J4", "J5", "J6"),
     dict(g1=2.973867, g2=2.318627, eta=1.817127, l1=1.22909, l2=3.331061, a=2.959656,
          c=1.538682, zeta=2.180535, l3=3.040452, l4=2.260506), "g2 - c - l3 + l4"),
]


@pytest.mark.slow
@pytest.mark.parametrize("name, support, design, factor", NO_REGION)
def test_no_region_factor_designs_are_regular(name, support, design, factor):
    """The factor (solved to full precision for g2 at FINDINGS' 6-decimal values) vanishes;
    the oracle and the check both call the design regular: the other loop cannot close."""
    import sympy

    g = sympy.sympify(factor)
    g2 = sympy.Symbol("g2")
    root = sympy.solve(g.subs({k: v for k, v in design.items() if k != "g2"}), g2)[0]
    d = dict(design, g2=float(root))
    sing, ev = O.is_singular(cases.model(name), d)
    assert not sing, ev.reason
    kid = condition_for(name, support)
    r = check_design(mech_of(name), restricted(name, kid), d)
    assert r.regular, r.conditions[0].note
    assert r.conditions[0].unrealised is not None
    assert r.conditions[0].unrealised.distance <= r.tolerance
