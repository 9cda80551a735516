"""`kcm check` reads the conditions' regions (issue 9, item 1): a design on a factor with
regions is singular only where one of them holds, and the nearest singular design of such a
condition is the nearest design on its factor INSIDE its region.

The designs and the expected verdicts come from hand-derived facts, never from kcm's own
symbolic results: `facts.watt1_loop1` (Watt I loop 1: the dyad distance |P Q| at the
four-bar's flattened configuration and whether the dyad reaches), and for a four-bar with a
slider dyad (whose rest has a P joint: an implicit region, decided numerically) the height
of the rod's joint above the slide line at the flattened configuration.
"""
from __future__ import annotations

import math
import sys
from itertools import product

import numpy as np
import pytest

from kcm_cli.io.loader import load_mechanism_text
from kcm_cli.numeric import check as check_module
from kcm_cli.numeric.check import check_design
from kcm_cli.singular.analyse import analyse
from kcm_cli.singular.conditions import Analysis, System

from paths import LITERATURE

if str(LITERATURE) not in sys.path:
    sys.path.insert(0, str(LITERATURE))
import facts  # noqa: E402
import generate  # noqa: E402

LOOP1 = "loop-J0-J1-J2-J3"
_ANALYSES = {}


def only(mech, cid):
    """The analysis of `mech` restricted to one condition."""
    if mech.name not in _ANALYSES:
        _ANALYSES[mech.name] = analyse(mech)
    an = _ANALYSES[mech.name]
    conds = tuple(c for c in an.conditions if c.id == cid)
    assert conds, cid
    return Analysis(an.mechanism, an.parameters, conds, (), True, an.links)


def scaled(mech, design, k):
    return {p.name: design[p.name] * (1.0 if p.angle else k) for p in mech.parameters}


@pytest.fixture(scope="module")
def watt1():
    return load_mechanism_text(generate.watt1_rest_cannot_close(), "watt1_rcc.yaml")


RCC = dict(generate.WATT1_REST_CANNOT_CLOSE)


def loop1_entry(d):
    """The facts' entry of the loop-1 factor the design is on (value 0), or None."""
    on = [e for e in facts.watt1_loop1(d) if e["value"] <= 1e-9]
    return on[0] if on else None


def watt1_on_factor(rng, signs, closes: bool):
    """A random Watt I design on the loop-1 factor of `signs` (solved for g), the dyad
    lengths chosen so that it reaches (or not) at the flattened configuration."""
    s1, s2, s3 = signs
    while True:
        d = {"l1": rng.uniform(0.5, 1.5), "b": rng.uniform(1.5, 3.5), "c": rng.uniform(1.0, 3.0),
             "p": rng.uniform(0.5, 1.5), "kappa": rng.uniform(0.2, 2.8),
             "q": rng.uniform(0.5, 1.5), "omega": rng.uniform(0.2, 2.8)}
        d["g"] = s1 * d["l1"] + s2 * d["b"] - s3 * d["c"]
        if d["g"] < 0.5:
            continue
        d["l3"], d["l4"] = 1.0, 1.0
        pq = [e for e in facts.watt1_loop1(d) if e["signs"] == signs][0]["pq"]
        if pq < 0.3:
            continue
        d["l3"] = rng.uniform(0.2, 0.8) * pq
        d["l4"] = (pq - d["l3"]) * (rng.uniform(1.05, 1.4) if closes else rng.uniform(0.6, 0.95))
        return d


# ------------------------------------------------------------------- the verdict


def test_a_factor_outside_its_region_is_regular_and_says_why(watt1, monkeypatch):
    searched = []
    real = check_module.Verifier.realise

    def spy(self, cond, cand, hints=()):
        searched.append(cand.distance)
        return real(self, cond, cand, hints)

    monkeypatch.setattr(check_module.Verifier, "realise", spy)
    r = check_design(watt1, only(watt1, LOOP1), RCC)
    entry = loop1_entry(RCC)
    assert entry is not None and not entry["closes"]  # the fact: on the factor, no reach
    assert r.regular
    c = r.conditions[0]
    assert c.unrealised is not None and c.unrealised.distance <= r.tolerance
    assert c.unrealised.realised is False
    # the region's numbers, as the facts give them
    assert f"{entry['pq']:.6g}" in c.note and f"{entry['reach'][1]:.6g}" in c.note
    assert "cannot close" in c.note
    # decided by the region: no configuration search at the design itself
    assert all(d > r.tolerance for d in searched)


@pytest.mark.parametrize("closes", [False, True])
def test_verdict_follows_the_facts_on_random_designs(watt1, closes):
    rng = np.random.default_rng(3 + closes)
    an = only(watt1, LOOP1)
    for signs in [(1, 1, 1), (-1, 1, 1), (1, 1, -1), (-1, 1, -1)]:
        d = watt1_on_factor(rng, signs, closes)
        entry = [e for e in facts.watt1_loop1(d) if e["signs"] == signs][0]
        assert entry["value"] <= 1e-12 and entry["closes"] == closes
        r = check_design(watt1, an, d)
        assert r.regular == (not closes), (signs, d, r.conditions[0].note)


# ------------------------------------------------------- the nearest design inside


@pytest.mark.parametrize("k", [1.0, 1000.0])
def test_nearest_design_is_on_the_factor_inside_its_region(watt1, k):
    r = check_design(watt1, only(watt1, LOOP1), scaled(watt1, RCC, k))
    n = r.conditions[0].nearest
    assert n is not None and n.realised is True and r.margin == n.distance
    d = {name: v / (1.0 if watt1.parameter(name).angle else k) for name, v in n.design.items()}
    entry = loop1_entry(d)
    assert entry is not None  # on a loop-1 factor ...
    lo, hi = entry["reach"]
    assert lo * (1 - 1e-9) <= entry["pq"] <= hi * (1 + 1e-9)  # ... where the dyad reaches
    # not farther than a hand-made design inside: l4 lengthened until the dyad just reaches
    pq = loop1_entry(RCC)["pq"]
    assert 0 < n.distance <= k * (pq - RCC["l3"] - RCC["l4"]) * (1 + 1e-9)
    # the search ended on the region's boundary (the dyad straight): nearer would be outside
    assert entry["pq"] == pytest.approx(hi, rel=1e-7)


def test_regions_scale_with_the_design(watt1):
    an = only(watt1, LOOP1)
    a, b = check_design(watt1, an, RCC), check_design(watt1, an, scaled(watt1, RCC, 1000.0))
    assert a.regular and b.regular
    assert b.margin == pytest.approx(1000 * a.margin, rel=1e-7)
    assert a.conditions[0].unrealised.factor == b.conditions[0].unrealised.factor


@pytest.mark.parametrize("k", [1e-4, 1.0, 1e4])
@pytest.mark.parametrize("inside", [False, True])
def test_region_tolerance_is_relative(watt1, k, inside):
    """A dyad 1e-6 (relatively) too short is regular, 1e-6 long enough singular, in every
    unit: an absolute tolerance would decide one of them wrongly at ×1e-4 or ×1e4."""
    pq = loop1_entry(RCC)["pq"]
    d = dict(RCC, l4=pq * (1 + (1e-6 if inside else -1e-6)) - RCC["l3"])
    r = check_design(watt1, only(watt1, LOOP1), scaled(watt1, d, k))
    assert r.regular == (not inside)


# ----------------------------------------------------- an implicit region (P joint)


SLIDER6 = """name: four-bar with a slider dyad
parameters:
  g: {positive: true, value: 3.0}
  l1: {positive: true, value: 1.0}
  b: {positive: true, value: 2.5}
  c: {positive: true, value: 1.5}
  q: {positive: true, value: 0.9}
  omega: {angle: true, value: 0.5}
  l4: {positive: true, value: 1.0}
  e: {positive: true, value: 1.0}
links: [ground, input, coupler, output, rod, slider]
base: ground
joints:
  - {name: J0, type: R, links: [input, ground], points: [[0, 0], [0, 0]]}
  - {name: J1, type: R, links: [coupler, input], points: [[0, 0], [l1, 0]]}
  - {name: J2, type: R, links: [coupler, output], points: [[b, 0], [c, 0]]}
  - {name: J3, type: R, links: [output, ground], points: [[0, 0], [g, 0]]}
  - {name: J4, type: R, links: [rod, output],
     points: [[0, 0], ["c - q*cos(omega)", "q*sin(omega)"]]}
  - {name: J5, type: R, links: [slider, rod], points: [[0, 0], [l4, 0]]}
  - {name: J6, type: P, links: [slider, ground], points: [[0, 0], [0, e]],
     directions: [[1, 0], [1, 0]]}
"""


def slider6_reaches(d) -> bool:
    """The fact: at the flattened four-bar (B = (s1 l1, 0), E = (g + s2 c, 0), |B E| = b) the
    output is at angle 0 (s2 = 1) or π, its joint J4 at height s2 q sin ω; the rod of length
    l4 reaches the slide line y = e iff |s2 q sin ω − e| ≤ l4."""
    for s1, s2 in product((1, -1), repeat=2):
        if abs(abs(d["g"] + s2 * d["c"] - s1 * d["l1"]) - d["b"]) <= 1e-12 * d["b"]:
            return abs(s2 * d["q"] * math.sin(d["omega"]) - d["e"]) <= d["l4"]
    raise AssertionError("not on a loop factor")


@pytest.fixture(scope="module")
def slider6():
    return load_mechanism_text(SLIDER6, "slider6.yaml")


def test_the_slider_rest_is_an_implicit_region(slider6):
    cond = only(slider6, LOOP1).conditions[0]
    assert cond.regions and all(isinstance(p, System) for r in cond.regions for p in r.parts)


@pytest.mark.parametrize("l4, k", [(1.2, 1.0), (1.6, 1.0), (1.2, 1000.0), (1.6, 1000.0)])
def test_implicit_region_decides_the_verdict(slider6, l4, k):
    d = {p.name: float(p.value) for p in slider6.parameters}
    d["l4"] = l4
    reaches = slider6_reaches(d)  # 1.431 from the line: 1.2 does not reach, 1.6 does
    r = check_design(slider6, only(slider6, LOOP1), scaled(slider6, d, k))
    assert r.regular == (not reaches)
    c = r.conditions[0]
    if reaches:
        assert c.on and c.nearest.realised
    else:
        # the implicit part has no solution: undecided by itself, the search finds none
        assert "undecided" in c.note and c.unrealised is not None
        n = c.nearest
        assert n is not None and n.distance > r.tolerance
        dd = {name: v / (1.0 if slider6.parameter(name).angle else k)
              for name, v in n.design.items()}
        assert slider6_reaches(dict(dd, l4=dd["l4"] * (1 + 1e-7)))  # inside (its boundary)
        assert n.distance <= k * (1.431 - l4)  # nearer than l4 lengthened alone
