"""`kcm check` is unit-free where the regions decide (issue 9, item 4): every length × k
keeps every verdict, every nearest condition and factor, and multiplies every margin and
distance by k — for designs ON a loop factor of the Watt I whose dyad reaches or not (the
region decides), and for designs near one (the nearest design inside the region).

The catalogue files' property (×1000) is tests/numeric/test_check_verified.py
(`test_catalogue_verdicts_do_not_depend_on_units`, the multi-loop ones slow); this file
draws the designs, hypothesis-style, around the region's boundary.
"""
from __future__ import annotations

import sys

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from kcm_cli.io.loader import load_mechanism_text
from kcm_cli.numeric.check import check_design
from kcm_cli.singular.analyse import analyse
from kcm_cli.singular.conditions import Analysis

from paths import LITERATURE

if str(LITERATURE) not in sys.path:
    sys.path.insert(0, str(LITERATURE))
import facts  # noqa: E402
import generate  # noqa: E402

_CACHE = {}


def watt1_loops():
    """The Watt I and its analysis restricted to its two loop conditions (both have
    regions: the other loop's dyad or chain must close)."""
    if not _CACHE:
        mech = load_mechanism_text(generate.watt1_rest_cannot_close(), "watt1_rcc.yaml")
        an = analyse(mech)
        conds = tuple(c for c in an.conditions if c.id.startswith("loop-"))
        assert len(conds) == 2 and all(c.regions for c in conds)
        _CACHE["m"] = (mech, Analysis(an.mechanism, an.parameters, conds, (), True, an.links))
    return _CACHE["m"]


def scaled(mech, design, k):
    return {p.name: design[p.name] * (1.0 if p.angle else k) for p in mech.parameters}


@st.composite
def designs(draw):
    """A Watt I design on the loop-1 factor g = l1 + b − c (the rcc file's branch), its
    dyad reaching or not (l4 around the reach |P Q| − l3), or moved off the factor."""
    d = dict(generate.WATT1_REST_CANNOT_CLOSE)
    for name in ("l1", "b", "c", "p", "q", "l3"):
        d[name] *= draw(st.floats(0.8, 1.25))
    d["kappa"] = draw(st.floats(0.5, 1.3))
    d["omega"] = draw(st.floats(0.2, 0.8))
    d["g"] = d["l1"] + d["b"] - d["c"]
    pq = [e for e in facts.watt1_loop1(d) if e["signs"] == (-1, 1, -1)][0]["pq"]
    d["l4"] = max(pq - d["l3"], 0.05) * draw(st.sampled_from([0.8, 0.99, 1.01, 1.2]))
    d["g"] += draw(st.sampled_from([0.0, 0.0, 0.03]))  # on the factor, or near it
    return d


@settings(max_examples=6, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(d=designs(), k=st.sampled_from([1e-3, 0.37, 1e3]))
def test_region_verdicts_and_margins_scale(d, k):
    mech, an = watt1_loops()
    a = check_design(mech, an, d)
    b = check_design(mech, an, scaled(mech, d, k))
    assert a.regular == b.regular
    assert (a.nearest and (a.nearest.id, a.nearest.factor)) == \
        (b.nearest and (b.nearest.id, b.nearest.factor))
    if a.margin is None:
        assert b.margin is None
    else:
        assert b.margin == pytest.approx(k * a.margin, rel=1e-6, abs=1e-9 * k)
    for ca, cb in zip(a.conditions, b.conditions):
        assert ca.on == cb.on
        assert (ca.unrealised and ca.unrealised.factor) == (cb.unrealised and cb.unrealised.factor)
        if ca.nearest is not None:
            assert cb.nearest is not None and cb.nearest.factor == ca.nearest.factor
            assert cb.nearest.distance == pytest.approx(k * ca.nearest.distance,
                                                        rel=1e-6, abs=1e-9 * k)
