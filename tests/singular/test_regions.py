"""Issue 9, item 1: a loop factor is realised only where the unloaded rest closes in the loop's
singular configuration (`Condition.regions`), and supports that cannot carry a self-stress
are pruned.

The regions are checked against the literature facts (tests/literature/facts.py, derived by
hand and verified by the independent oracle, never from kcm's results): at seeded random
designs on each branch, kcm's span is the facts' distance and kcm's inequalities hold
exactly when the facts say the rest closes. Numerically: a design on a branch whose region
holds is singular (the oracle reaches σ_min/σ_max ≈ 0), one whose region fails is regular.
"""
from __future__ import annotations

import math
import random
import sys
from pathlib import Path

import pytest
import sympy

from kcm_cli.io.loader import load_mechanism, load_mechanism_text
from kcm_cli.singular.analyse import analyse
from kcm_cli.singular.conditions import Closes
from kcm_cli.singular.supports import supports

from paths import LITERATURE

sys.path.insert(0, str(LITERATURE))
sys.path.insert(0, str(LITERATURE.parent / "oracle"))
sys.path.insert(0, str(LITERATURE.parent))

import facts  # noqa: E402
from strategies import chained_fourbars  # noqa: E402


@pytest.fixture(scope="module")
def watt1():
    mech = load_mechanism(LITERATURE / "watt1.yaml")
    return mech, analyse(mech)


@pytest.fixture(scope="module")
def stephenson2():
    mech = load_mechanism(LITERATURE / "stephenson2.yaml")
    return mech, analyse(mech)


@pytest.fixture(scope="module")
def watt2():
    mech = load_mechanism(LITERATURE / "watt2.yaml")
    return mech, analyse(mech)


def by_support(analysis, joints):
    (c,) = [c for c in analysis.conditions if set(c.support) == set(joints)]
    return c


def values(mech, design):
    return {mech.parameter(k).symbol: v for k, v in design.items()}


def on_branch(mech, branch, design, solve_for):
    """`design` moved onto branch = 0 by solving for one length that enters linearly."""
    s = mech.parameter(solve_for).symbol
    sol = sympy.solve(branch, s)
    assert len(sol) == 1
    d = dict(design)
    d[solve_for] = float(sol[0].subs(values(mech, {k: v for k, v in d.items()
                                                   if k != solve_for})))
    return d


def region_holds(region, mech, design, tol=1e-9):
    subs = values(mech, design)
    for p in region.parts:
        assert isinstance(p, Closes)
        if p.equation is not None:
            if abs(float(p.equation.subs(subs))) > tol:
                return False
        elif any(float(e.subs(subs)) < -tol for e in p.inequalities()):
            return False
    return True


def random_design(mech, rng):
    d = {}
    for p in mech.parameters:
        d[p.name] = rng.uniform(-math.pi, math.pi) if p.angle else rng.uniform(0.5, 3.0)
    return d


CASES = [
    ("watt1", ("J0", "J1", "J2", "J3"), "g", facts.watt1_loop1, "pq"),
    ("watt1", ("J2", "J4", "J5", "J6"), "p", facts.watt1_loop2, "bo"),
    ("watt2", ("J0", "J1", "J2", "J3"), "g1", facts.watt2_loop1, "cc0"),
    ("watt2", ("J3", "J4", "J5", "J6"), "g2", facts.watt2_loop2, "aa0"),
    # a floating loop with a square-root arm |B P|
    ("stephenson2", ("J1", "J2", "J3", "J4"), "h", facts.stephenson2_float4, "a0d"),
]


@pytest.mark.parametrize("name, loop, solve_for, fact, distance", CASES)
def test_loop_region_is_the_rest_closing(name, loop, solve_for, fact, distance, request):
    """For every branch of the loop, at seeded random designs on it, kcm's region agrees
    with the hand-derived one: the span is the distance the facts compute (the dyad's or
    the four-bar's), and the region holds exactly when the facts say the rest closes."""
    mech, analysis = request.getfixturevalue(name)
    c = by_support(analysis, loop)
    # one region per branch; a factor with a square-root arm holds two branches (±root)
    assert c.regions and {r.factor for r in c.regions} == set(c.factors)
    assert "can close" in c.compact
    rng = random.Random(9)
    agreed = {True: 0, False: 0}
    for r in c.regions:
        (part,) = r.parts
        assert len(part.arms) == 2  # a dyad: |l - l'| <= span <= l + l'
        for _ in range(6):
            d = on_branch(mech, r.branch, random_design(mech, rng), solve_for)
            if d[solve_for] <= 0:
                continue
            entries = [e for e in fact(d) if e["value"] < 1e-9]
            assert entries, (r.branch, d)
            # The facts' distance is a side of kcm's polygon: the span (a dyad between two
            # points of the flattened loop) or, for a floating loop, the loop's own arm
            # between the rest's joints (the span is then the frame's g).
            sides = [float(x.subs(values(mech, d))) for x in (part.span,) + part.arms]
            match = [e for e in entries if min(abs(e[distance] - x) for x in sides) < 1e-9]
            assert match, (r.branch, sides, [e[distance] for e in entries])
            holds = region_holds(r, mech, d)
            assert holds == match[0]["closes"]
            agreed[holds] += 1
    assert agreed[True] and agreed[False]  # both outcomes were exercised


@pytest.mark.slow
def test_watt1_rest_cannot_close_region_fails_and_oracle_regular(watt1):
    """The issue's example: a Watt I design on a loop-1 factor whose dyad cannot reach
    (|J4 J6| > l3 + l4 at the only flattened configuration): the region fails, and the
    independent oracle finds the design regular; with l4 lengthened so that the dyad
    reaches, the region holds and the oracle finds it singular."""
    import oracle as O
    import cases

    mech, analysis = watt1
    c = by_support(analysis, ("J0", "J1", "J2", "J3"))
    d = cases.file_design("watt1.yaml")
    rng = random.Random(1)
    for r in c.regions:
        on = on_branch(mech, r.branch, d, "g")
        if on["g"] > 0.3 and sum(abs(float(f.subs(values(mech, on)))) < 1e-9
                                 for f in c.factors) == 1:
            break
    span = float(r.parts[0].span.subs(values(mech, on)))
    short = dict(on, l3=0.3 * span, l4=0.3 * span)  # l3 + l4 < span: cannot close
    assert not region_holds(r, mech, short)
    model = O.load(LITERATURE / "watt1.yaml")
    sing, ev = O.is_singular(model, short, samples=400, seed=0)
    assert not sing, ev.reason
    reach = dict(on, l3=0.6 * span, l4=0.6 * span)  # |l3 - l4| = 0 <= span <= 1.2 span
    assert region_holds(r, mech, reach)
    sing, ev = O.is_singular(model, reach, samples=400, seed=0)
    assert sing, ev.reason
    del rng


def test_base_with_one_loaded_joint_is_pruned():
    """The whole support is in equilibrium, so the base cannot carry a single loaded
    joint: no candidate support has one (Watt I's J2-J3-J4-J5-J6 was one: loop 2 plus the
    output's pivot, a duplicate)."""
    for name in ("watt1", "watt2", "stephenson1", "stephenson2", "stephenson3"):
        mech = load_mechanism(LITERATURE / f"{name}.yaml")
        sups, _ = supports(mech)
        for s in sups:
            assert s.ends_at(mech.base) != 1, (name, s.joints)
    mech = load_mechanism(LITERATURE / "watt1.yaml")
    ids = {frozenset(c.support) for c in analyse(mech).conditions if c.corank == 1}
    assert frozenset({"J2", "J3", "J4", "J5", "J6"}) not in ids


def test_overconstrained_loop_region_is_an_equation():
    """Two chained four-bars: the loop through both couplers leaves the middle rocker's
    pivot unloaded; the rocker turns about the couplers' common joint, and its pivot must
    reach it: an equation |P O1| = a1 (codimension one more), checked on the flattened
    configuration computed by hand."""
    mech = load_mechanism_text(chained_fourbars(2))
    assert not [c for c in analyse(mech).conditions if len(c.support) == 6]  # by default
    a = analyse(mech, overconstrained=True)
    c = by_support(a, ("J0", "J2", "J3", "J4", "J5", "J6"))
    assert c.regions
    a0, a1, b1 = (mech.parameter(n).symbol for n in ("a0", "a1", "b1"))
    for r in c.regions:
        (part,) = r.parts
        assert part.equation is not None and len(part.arms) == 1
        # The loop lies on the x axis from J0 = (0, 0): P = (±a0 ± b1, 0), O1 = (3, 0).
        signs = {s: (1 if sympy.expand(r.branch).coeff(s) > 0 else -1) for s in (a0, b1)}
        P = -(signs[a0] * a0 + signs[b1] * b1)  # u points from J4 (6, 0) to J0: -x
        rng = random.Random(3)
        for _ in range(3):
            d = {p.symbol: rng.uniform(0.5, 3) for p in mech.parameters}
            assert abs(float(part.span.subs(d)) - abs(float((P - 3).subs(d)))) < 1e-12
            assert abs(float(part.arms[0].subs(d)) - d[a1]) < 1e-12


def test_region_empty_drops_the_factor():
    """A four-bar with a dyad of fixed short arms between two ground points too far apart
    for it... and a dyad whose span is a fixed length larger than its arms: every branch's
    region is empty by the assumptions, so the loop is dropped with the reason."""
    text = """
name: four-bar with a hopeless dyad
parameters: {a: {positive: true}, b: {positive: true}, c: {positive: true}, g: {positive: true}}
links: [ground, crank, coupler, rocker, d1, d2]
base: ground
joints:
  - {name: J0, type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {name: J1, type: R, links: [coupler, crank], points: [[0, 0], [a, 0]]}
  - {name: J2, type: R, links: [rocker, coupler], points: [[c, 0], [b, 0]]}
  - {name: J3, type: R, links: [rocker, ground], points: [[0, 0], [g, 0]]}
  - {name: J4, type: R, links: [d1, ground], points: [[0, 0], [0, 10]]}
  - {name: J5, type: R, links: [d2, d1], points: [[0, 0], [1, 0]]}
  - {name: J6, type: R, links: [d2, ground], points: [[1, 0], [0, -10]]}
"""
    mech = load_mechanism_text(text)
    a = analyse(mech)
    assert not [c for c in a.conditions if set(c.support) == {"J0", "J1", "J2", "J3"}]
    assert any("cannot close" in n for n in a.notes)
