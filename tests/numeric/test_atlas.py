"""`numeric.cell`, `numeric.atlas`: the motion read off traced C-spaces agrees with the
classical classifications typed from the literature (tests/barker.py), and every atlas
cell's label is confirmed at a second design of the same cell."""
from __future__ import annotations

import math

import numpy as np
import pytest

from barker import BARKER, barker_class, draw
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.numeric.atlas import build_atlas, default_ranges
from kcm_cli.numeric.cell import angle_motion, cell_of, fourbar_roles
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.singular.analyse import analyse
from paths import LITERATURE


@pytest.fixture(scope="module")
def fourbar_num(fourbar):
    return NumericKCM(compile_kcm(fourbar))


def _fourbar_design(a, b, c, d):
    # fourbar.yaml: l1 crank (input a), l2 coupler (b), l3 rocker (output c), l4 frame (d).
    return {"l1": a, "l2": b, "l3": c, "l4": d}


# ------------------------------------------------------------------ reading a motion


def test_angle_motion_turns_and_ranges():
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    assert angle_motion([t], [True]) == (True, None)
    # An arc around π: the range wraps, lo ≤ hi, lo in [−π, π).
    turns, (lo, hi) = angle_motion([math.pi + 0.4 * np.sin(t)], [True])
    assert not turns and -math.pi <= lo < hi and hi - lo < 2 * math.pi
    assert lo == pytest.approx(math.pi - 0.4, abs=1e-3) and hi == pytest.approx(math.pi + 0.4, abs=1e-3)
    # An open arc of almost the whole circle does not turn.
    turns, (lo, hi) = angle_motion([np.linspace(-3.0, 3.0, 400)], [False])
    assert not turns and hi - lo == pytest.approx(6.0)


def test_fourbar_roles(fourbar, rrrp):
    assert fourbar_roles(fourbar) == ("J0", "J3", "J1", "J2")
    assert fourbar_roles(rrrp) is None


# ------------------------------------------------------------ the Barker test


@pytest.mark.parametrize("sign", sorted(BARKER))
def test_barker_classes(fourbar_num, sign):
    """In each of Barker's eight sign classes, a random design (drawn here) gets Barker's
    name from its traced motion."""
    rng = np.random.default_rng(10 + sorted(BARKER).index(sign))
    a, b, c, d = draw(sign, rng)
    cell = cell_of(fourbar_num, _fourbar_design(a, b, c, d))
    assert cell.label == barker_class(a, b, c, d) == BARKER[sign]
    grashof = sign.count(-1) % 2 == 0
    assert cell.n_components == (2 if grashof else 1)
    turns = {m.joint: m.turns for m in cell.components[0].motions}
    assert turns["J0"] == cell.label.startswith("crank")  # the input turns fully
    assert turns["J3"] == cell.label.endswith("crank")  # the output turns fully


@pytest.mark.parametrize("wall", [0, 1, 2])
def test_barker_walls(fourbar_num, wall):
    """On each wall T_i = 0 (the other two signs drawn too): a change-point linkage,
    named after the Grashof type it bounds; its C-space has a singular point."""
    rng = np.random.default_rng(100 + wall)
    signs = [(1, 1), (-1, -1)] if wall != 1 else [(1, 1), (-1, 1)]
    for s in signs:
        sign = list(s)
        sign.insert(wall, 0)
        a, b, c, d = draw(tuple(sign), rng, wall=wall)
        cell = cell_of(fourbar_num, _fourbar_design(a, b, c, d))
        assert cell.label == barker_class(a, b, c, d)
        assert cell.label.startswith("change-point") and cell.singular


@pytest.mark.slow
def test_barker_many(fourbar_num):
    """Five random designs in every sign class and on every wall (all 12 sign pairs)."""
    rng = np.random.default_rng(7)
    wrong = []
    for sign in sorted(BARKER):
        for _ in range(5):
            a, b, c, d = draw(sign, rng)
            got = cell_of(fourbar_num, _fourbar_design(a, b, c, d)).label
            if got != barker_class(a, b, c, d):
                wrong.append((sign, (a, b, c, d), got))
    for wall in range(3):
        for s in [(1, 1), (1, -1), (-1, 1), (-1, -1)]:
            sign = list(s)
            sign.insert(wall, 0)
            a, b, c, d = draw(tuple(sign), rng, wall=wall)
            got = cell_of(fourbar_num, _fourbar_design(a, b, c, d)).label
            if got != barker_class(a, b, c, d):
                wrong.append((tuple(sign), (a, b, c, d), got))
    assert not wrong


def test_fourbar_does_not_assemble(fourbar_num):
    cell = cell_of(fourbar_num, _fourbar_design(6.0, 1.0, 1.0, 1.0))
    assert not cell.assembles and cell.components == () and cell.label == "does not assemble"


# ---------------------------------------------------------------- slider-crank, RRRP


def test_slider_crank_classical(load_catalogue):
    """The offset slider-crank's crank turns fully iff r + |e| ≤ l (Norton, ch. 4); the
    slide range of a turning crank is [√((l − r)² − e²), √((l + r)² − e²)]."""
    mech = load_catalogue("slider_crank")
    num = NumericKCM(compile_kcm(mech))
    rng = np.random.default_rng(3)
    seen = set()
    while len(seen) < 2:
        r, l, e = rng.uniform(0.5, 3.0, 3)
        if abs(l - r - e) < 0.2 or e >= l + r - 0.2:
            continue
        turns = r + e < l
        if turns in seen:
            continue
        seen.add(turns)
        cell = cell_of(num, {"r": r, "l": l, "e": e})
        assert cell.assembles
        j0 = [c.motion("J0").turns for c in cell.components]
        assert all(t == turns for t in j0), (r, l, e)
        if turns:
            # The two assembly modes never meet; each comes twice in the KCM's C-space,
            # with the slider block at θ = 0 and at θ = π (both keep the slide parallel).
            assert cell.n_components in (2, 4)
            lo, hi = cell.components[0].motion("J3").range
            assert sorted(map(abs, (lo, hi))) == pytest.approx(
                [math.sqrt((l - r) ** 2 - e ** 2), math.sqrt((l + r) ** 2 - e ** 2)], abs=0.02)


@pytest.mark.slow
def test_rrrp_atlas_confirmed(rrrp):
    """The RRRP's slice over d0: every cell's label holds at a second design of it."""
    a = build_atlas(rrrp, analyse(rrrp), over=["d0"], samples=80)
    assert len(a.cells) >= 3 and a.complete
    assert all(c.confirmed for c in a.cells)
    assert a.design_cell is not None


# ------------------------------------------------------------------------ the atlas


def test_fourbar_strip_cells(fourbar):
    """Along l1 (l2 = 3.5, l3 = 2.5, l4 = 3) Barker's classes change where T1, T2, T3
    change sign: at l1 = 2, 3, 4 (and the linkage closes up to l1 = 9)."""
    a = build_atlas(fourbar, analyse(fourbar), over=["l1"], samples=120)
    labels = [c.cell.label for c in a.cells]
    x = a.axes[0]
    expect = [barker_class(v, 3.5, 2.5, 3.0) for v in x]
    got = [labels[k] if k >= 0 else None for k in a.grid]
    agree = [g == e for g, e in zip(got, expect) if g is not None]
    assert all(agree) and len(agree) > 100
    assert all(c.confirmed for c in a.cells)
    assert labels[a.design_cell] == "crank-rocker"


def test_fourbar_whole_space(fourbar):
    """Sampling the whole box meets all eight Barker classes and the designs that do not
    assemble; each cell's label is Barker's class of its representative."""
    a = build_atlas(fourbar, analyse(fourbar), samples=3000, confirm=False)
    labels = {c.cell.label for c in a.cells}
    assert set(BARKER.values()) <= labels and "does not assemble" in labels
    for c in a.cells:
        d = c.cell.design
        assert c.cell.label == barker_class(d["l1"], d["l2"], d["l3"], d["l4"])


def test_default_ranges(fourbar):
    box = default_ranges(fourbar, {"l1": 1.0, "l2": 3.5, "l3": 2.5, "l4": 3.0})
    assert box["l1"] == (3.5 / 20, 7.0)


def test_atlas_refuses_unknown(fourbar):
    with pytest.raises(ValueError, match="unknown parameter"):
        build_atlas(fourbar, analyse(fourbar), over=["nope"])


@pytest.mark.slow
def test_watt_atlas_confirmed_or_cut():
    """The Watt I six-bar's slice over p: every cell is confirmed at a second design by
    tracing, or — its implicit conditions are not walls yet — the wall that cuts it is
    located by bisection, with different classes traced on its two sides, close together."""
    from kcm_cli.io.loader import load_mechanism

    mech = load_mechanism(LITERATURE / "watt1.yaml")
    a = build_atlas(mech, analyse(mech), over=["p"], samples=60)
    assert a.complete and len(a.cells) >= 4
    for c in a.cells:
        if c.second is None:
            continue
        if not c.confirmed:
            lo, hi = c.hidden
            assert lo.signature() == c.cell.signature() != hi.signature()
            assert abs(lo.design["p"] - hi.design["p"]) < 0.02
            # On a strip the part beyond the located wall is a cell of its own.
            i = a.cells.index(c)
            parts = [d for d in a.cells if d.part_of == i]
            assert len(parts) == 1 and parts[0].cell.signature() == hi.signature()
    # The dyad's walls p ± q ± l3 ± l4 = 0 alone would give confirmed cells everywhere:
    # the implicit conditions are what cut (they are listed as not walls).
    assert a.skipped


def test_rrrp_classical(rrrp):
    """The RRRP is an offset slider-crank (crank l1 about (0, d0), coupler l2, the slider's
    pin on a line at height d3 or −d3: the KCM's block at θ = 0 or π). By the
    slider-crank rule (Norton, ch. 4) the crank J0 turns fully iff l1 + e < l2 for the
    offset e = |d0 − d3|, resp. d0 + d3, each turning case giving two components (the
    two assembly modes): the count of components on which J0 turns is predicted."""
    num = NumericKCM(compile_kcm(rrrp))
    rng = np.random.default_rng(11)
    wanted = {0: 1, 2: 1, 4: 1}
    seen = {0: 0, 2: 0, 4: 0}
    while any(seen[k] < wanted[k] for k in wanted):
        d0, l1, l2, d3 = rng.uniform(0.2, 3.0, 4)
        near, far = l1 + abs(d0 - d3), l1 + d0 + d3
        if min(abs(l2 - near), abs(l2 - far)) < 0.2:
            continue
        expect = 2 * (l2 > near) + 2 * (l2 > far)
        if seen[expect] >= wanted[expect]:
            continue
        seen[expect] += 1
        cell = cell_of(num, {"d0": d0, "l1": l1, "l2": l2, "d3": d3})
        got = sum(c.motion("J0").turns for c in cell.components)
        assert got == expect, (d0, l1, l2, d3, cell)


def test_region_boundaries_are_atlas_walls_not_batch_walls():
    """Watt I's loop conditions carry explicit regions (the other dyad closes: polygon
    inequalities): with `regions` each inequality Σ others − 2·side is a wall (once, up to
    sign), tagged "region"; the batch's walls are the factors only."""
    import sympy

    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.numeric.walls import Walls
    from kcm_cli.singular.conditions import Closes
    from paths import CATALOGUE

    mech = load_mechanism(CATALOGUE / "watt1.yaml")
    an = analyse(mech)
    plain, with_regions = Walls(mech, an), Walls(mech, an, regions=True)
    assert all(w.kind == "factor" for w in plain.walls)
    extra = [w for w in with_regions.walls if w.kind == "region"]
    assert len(with_regions) == len(plain) + len(extra) and extra
    expected = set()
    for c in an.conditions:
        for r in c.regions:
            for p in r.parts:
                if isinstance(p, Closes):
                    for h in ((p.equation,) if p.equation is not None else p.inequalities()):
                        expected.add(frozenset({sympy.expand(h), sympy.expand(-h)}))
    got = {frozenset({sympy.expand(w.expr), sympy.expand(-w.expr)}) for w in extra}
    assert got == expected - {frozenset({sympy.expand(w.expr), sympy.expand(-w.expr)})
                              for w in plain.walls}


def test_one_sample_cells_get_a_second_design_nearby(fourbar):
    """On a coarse strip (7 grid points) two four-bar cells hold one sample each: their
    second design is drawn near the representative, in the same sign cell, and confirms
    Barker's class there."""
    an = analyse(fourbar)
    a = build_atlas(fourbar, an, over=["l1"], samples=7)
    single = [c for c in a.cells if c.samples == 1]
    assert single
    from kcm_cli.numeric.walls import Walls

    w = Walls(fourbar, an, regions=True)
    for c in single:
        assert c.second is not None and c.confirmed is True
        x2 = np.array([[c.second.design[n] for n in ("l1", "l2", "l3", "l4")]])
        assert tuple(int(v) for v in w.signs(x2)[0]) == c.signs
        assert c.second.design != c.cell.design
        l = c.second.design
        assert c.second.label == barker_class(l["l1"], l["l2"], l["l3"], l["l4"])
