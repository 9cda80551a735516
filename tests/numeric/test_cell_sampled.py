"""`numeric.sampling` + `numeric.cell.sampled_cell`: cells of 2-dof C-spaces, by sampling.

The five-bar (mechanisms/fivebar.yaml, a closed 5R loop, μ = 2) is checked against two
rules typed from the literature, not from kcm:

- components (Kapovich & Millson, "On the moduli space of polygons in the Euclidean
  plane", J. Diff. Geom. 42 (1995), Thm. 1): the planar polygon space of side lengths l
  (modulo orientation-preserving motions: the ground link fixed) is connected unless l has
  three *long* sides, i.e. sides i, j, k with l_a + l_b > Σ(the others) for every pair
  a, b of them; then it has two components (mirror images);
- turning (the reach of an open chain, as in Grashof's proof): the joint between adjacent
  sides a and b turns fully iff for every angle the rest (an open chain of the other
  sides R) spans the distance |a + b e^{iφ}| ∈ [|a − b|, a + b], i.e. iff a + b ≤ ΣR and
  |a − b| ≥ max(0, 2 max R − ΣR); otherwise its angle φ sweeps exactly where
  max(0, 2 max R − ΣR) ≤ |a + b e^{iφ}| ≤ ΣR.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from kcm_cli.io.loader import load_mechanism
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.numeric.cell import cell_of
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.sampling import sample_cspace
from kcm_cli.report.atlas import cell_json
from paths import CATALOGUE

# fivebar.yaml: the loop ground(l5) – J0 – link1(l1) – J1 – link2(l2) – J2 – link3(l3) –
# J3 – link4(l4) – J4 – ground; joint Jk sits between the sides below.
SIDES = {"J0": ("l5", "l1"), "J1": ("l1", "l2"), "J2": ("l2", "l3"), "J3": ("l3", "l4"),
         "J4": ("l4", "l5")}
NAMES = ("l1", "l2", "l3", "l4", "l5")


def km_components(l):
    """2 when three sides are pairwise long (Kapovich–Millson), else 1."""
    total = sum(l.values())
    for trio in [(a, b, c) for a in NAMES for b in NAMES for c in NAMES if a < b < c]:
        if all(l[x] + l[y] > total - l[x] - l[y] for x, y in
               [(trio[0], trio[1]), (trio[0], trio[2]), (trio[1], trio[2])]):
            return 2
    return 1


def reach(l, joint):
    """(lowest, highest) distance the rest spans, for the joint's two sides."""
    rest = [l[n] for n in NAMES if n not in SIDES[joint]]
    return max(0.0, 2 * max(rest) - sum(rest)), sum(rest)


def turns(l, joint):
    a, b = (l[n] for n in SIDES[joint])
    lo, hi = reach(l, joint)
    return a + b <= hi and abs(a - b) >= lo


def draw_fivebar(rng, margin=0.08):
    """A design (lengths in [0.3, 3]) that assembles and is at least `margin` away from
    every rule's boundary (so the sampled answer has room)."""
    while True:
        l = dict(zip(NAMES, rng.uniform(0.3, 3.0, 5)))
        total = sum(l.values())
        if 2 * max(l.values()) > total - 2 * margin:  # does not assemble (or nearly)
            continue
        near = False
        for j in SIDES:
            a, b = (l[n] for n in SIDES[j])
            lo, hi = reach(l, j)
            if min(abs(a + b - hi), abs(abs(a - b) - lo) if lo > 0 else 1.0) < margin:
                near = True
        for x in NAMES:
            for y in NAMES:
                if x < y and abs(2 * (l[x] + l[y]) - total) < margin:
                    near = True
        if not near:
            return l


@pytest.fixture(scope="module")
def fivebar_num():
    return NumericKCM(compile_kcm(load_mechanism(CATALOGUE / "fivebar.yaml")))


def _check_against_rules(num, l):
    cell = cell_of(num, l)
    assert cell.traced and cell.sampling is not None and cell.assembles
    assert cell.n_components == km_components(l), l
    for comp in cell.components:
        for j in SIDES:
            m = comp.motion(j)
            assert m.turns == turns(l, j), (l, j, m)
    return cell


@pytest.mark.parametrize("design", [
    {"l1": 1.0, "l2": 2.0, "l3": 2.0, "l4": 1.0, "l5": 1.5},  # the file: 1 component
    {"l1": 3.0, "l2": 3.0, "l3": 3.0, "l4": 0.5, "l5": 0.5},  # three long sides: 2
    {"l1": 1.0, "l2": 1.0, "l3": 1.0, "l4": 1.0, "l5": 3.5},  # nothing turns
])
def test_fivebar_components_and_turning(fivebar_num, design):
    _check_against_rules(fivebar_num, design)


def test_fivebar_random_designs(fivebar_num):
    rng = np.random.default_rng(7)
    for _ in range(3):
        _check_against_rules(fivebar_num, draw_fivebar(rng))


@pytest.mark.slow
def test_fivebar_many_random_designs(fivebar_num):
    rng = np.random.default_rng(11)
    for _ in range(15):
        _check_against_rules(fivebar_num, draw_fivebar(rng))


def test_fivebar_rocking_range_is_the_reach_rule(fivebar_num):
    # J2 between l2 = l3 = 2 rocks where |2 + 2 e^{iφ}| = 4|cos(φ/2)| ≤ ΣR = 3.5; J0 of the
    # design (1, 1, 1, 1, 3.5) where |1 − 3.5 e^{iφ}| ≤ 3, i.e. cos φ ≥ 4.25/7.
    cell = cell_of(fivebar_num, {"l1": 1.0, "l2": 2.0, "l3": 2.0, "l4": 1.0, "l5": 1.5})
    lo, hi = cell.components[0].motion("J2").range
    phi = 2 * math.acos(3.5 / 4)
    assert lo == pytest.approx(phi, abs=0.02) and hi == pytest.approx(2 * math.pi - phi, abs=0.02)
    cell = cell_of(fivebar_num, {"l1": 1.0, "l2": 1.0, "l3": 1.0, "l4": 1.0, "l5": 3.5})
    lo, hi = cell.components[0].motion("J0").range
    assert lo == pytest.approx(-math.acos(4.25 / 7), abs=0.02)
    assert hi == pytest.approx(math.acos(4.25 / 7), abs=0.02)


def test_sampling_is_deterministic_and_says_its_method(fivebar_num):
    d = {"l1": 3.0, "l2": 3.0, "l3": 3.0, "l4": 0.5, "l5": 0.5}
    a, b = cell_json(cell_of(fivebar_num, d)), cell_json(cell_of(fivebar_num, d))
    assert a == b
    assert a["sampling"]["samples"] > 100 and "Gauss-Newton" in a["sampling"]["method"]
    for comp in a["components"]:
        for m in comp["joints"].values():
            if not m["turns"]:
                lo, hi = m["range"]
                assert lo <= hi and hi - lo < 2 * math.pi


def test_a_design_that_does_not_assemble(fivebar_num):
    cell = cell_of(fivebar_num, {"l1": 0.5, "l2": 0.5, "l3": 0.5, "l4": 0.5, "l5": 3.0})
    assert not cell.assembles and cell.n_components == 0


def test_components_never_mix_the_mirror_images(fivebar_num):
    # With three long sides the two components are mirror images: the sign of the
    # rocking joint J1's relative angle (sin) is constant on each, opposite between them.
    num = fivebar_num
    delta = num.design_vector({"l1": 3.0, "l2": 3.0, "l3": 3.0, "l4": 0.5, "l5": 0.5})
    cs = sample_cspace(num, delta, starts=300)
    names = [s.name for s in num.pose]
    i1, i2 = names.index("theta_link1"), names.index("theta_link2")
    signs = [set(np.sign(np.sin(c.points[:, i2] - c.points[:, i1])).tolist())
             for c in cs.components]
    assert len(cs.components) == 2 and all(len(s) == 1 for s in signs)
    assert signs[0] != signs[1]


def test_3rpr_is_not_sampled_and_says_why():
    num = NumericKCM(compile_kcm(load_mechanism(CATALOGUE / "3rpr.yaml")))
    cell = cell_of(num)
    assert cell.assembles and not cell.traced and cell.sampling is None
    assert "dimension ≤ 2 are sampled" in cell.notes[0]


@pytest.mark.slow
def test_fivebar_atlas_cells_follow_the_rules():
    """Every cell of a five-bar map (over l1, l5) has, at its representative, the
    component count and turning joints of the literature's rules, and is confirmed at its
    second design when it has one."""
    from kcm_cli.numeric.atlas import build_atlas
    from kcm_cli.singular.analyse import analyse

    mech = load_mechanism(CATALOGUE / "fivebar.yaml")
    atlas = build_atlas(mech, analyse(mech), over=["l1", "l5"], samples=16, confirm=True)
    assert len(atlas.cells) >= 6
    for c in atlas.cells:
        l = c.cell.design
        if not c.cell.assembles:
            assert 2 * max(l.values()) >= sum(l.values())
            continue
        assert c.cell.n_components == km_components(l), l
        for comp in c.cell.components:
            for j in SIDES:
                assert comp.motion(j).turns == turns(l, j), (l, j)
        assert c.confirmed in (True, None)
