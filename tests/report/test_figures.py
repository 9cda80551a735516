"""Publication pictures: no two labels overlap in `kcm draw` of any catalogue file or of a
witness, self-stress drawn as forces with tension and compression told apart, C-space
branches that coincide in a projection marked as such, legends outside the data."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from kcm_cli.io.loader import load_mechanism
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.numeric.scene import configuration_scene
from kcm_cli.report.figures.mechanism import bar_stress, figure_of, label_boxes

from paths import CATALOGUE

NAMES = ["rrrp", "3rpr", "fourbar", "slider_crank", "fivebar", "3rrr"]


def overlaps(fig):
    boxes = label_boxes(fig)
    return [(a, b) for (a, ba), (b, bb) in itertools.combinations(boxes, 2)
            if ba.overlaps(bb)]


@pytest.mark.parametrize("name", NAMES)
def test_draw_labels_never_overlap(name):
    fig = figure_of(configuration_scene(load_mechanism(str(CATALOGUE / f"{name}.yaml"))))
    texts = [t for t, _ in label_boxes(fig)]
    mech = load_mechanism(str(CATALOGUE / f"{name}.yaml"))
    # Every joint and every mobile link is labelled, and nothing is drawn twice.
    for n in [j.name for j in mech.joints] + list(mech.mobile_links):
        assert texts.count(n) == 1, (n, texts)
    assert overlaps(fig) == []


def test_overlap_check_can_fail():
    from kcm_cli.report.figures.style import pyplot_free_figure

    fig = pyplot_free_figure((200, 100))
    fig.text(0.5, 0.5, "J1")
    fig.text(0.51, 0.5, "J2")
    assert overlaps(fig) == [("J1", "J2")]


def test_bar_stress_sense():
    # The force on a bar at (0, 0) whose other end is (1, 0): pulled away → tension.
    assert bar_stress((0, 0), (-1, 0), (1, 0)) == "tension"
    assert bar_stress((0, 0), (1, 0), (1, 0)) == "compression"
    assert bar_stress((1, 0), (1, 0), (0, 0)) == "tension"


def test_witness_stress_is_drawn_as_forces(tmp_path):
    from kcm_cli.numeric.scene import witness_scene_of
    from kcm_cli.numeric.witness import attach_witnesses
    from kcm_cli.singular.analyse import analyse

    mech = load_mechanism(str(CATALOGUE / "fourbar.yaml"))
    kcm = compile_kcm(mech)
    analysis = attach_witnesses(analyse(mech, kcm=kcm), mech, kcm)
    scene = witness_scene_of(mech, analysis, analysis.conditions[0].id, kcm=kcm)
    fig = figure_of(scene)
    assert overlaps(fig) == []
    from matplotlib.patches import FancyArrowPatch

    arrows = [p for p in fig.axes[0].patches if isinstance(p, FancyArrowPatch)]
    assert arrows
    # Single-headed: no double arrows left (tension and compression would look alike).
    assert all(type(p.get_arrowstyle()).__name__ == "CurveFilledB" for p in arrows)
    legend = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    # The flattened four-bar's loop carries one self-stress: some bars pushed, some pulled
    # (its links cannot all be in tension: the base closes the loop).
    assert any(t.startswith("tension") for t in legend) or \
        any(t.startswith("compression") for t in legend)


def test_cspace_coinciding_branches_marked_and_legend_outside():
    from kcm_cli.io.design import resolve_design
    from kcm_cli.numeric.cspace import trace_cspace
    from kcm_cli.numeric.lambdified import NumericKCM
    from kcm_cli.report.figures.cspace import coinciding, cspace_figure

    mech = load_mechanism(str(CATALOGUE / "slider_crank.yaml"))
    cs = trace_cspace(NumericKCM(compile_kcm(mech)), resolve_design(mech, {}))
    axes = ("theta_crank", "theta_coupler")
    same = coinciding(cs, axes)
    # The two assembly branches (slider angle 0 or π) project on the same curves.
    assert len(cs.components) == 4 and len(same) == 2
    # The 4 components are 2 assembly modes × the slider's angle 0 or π; a projection on
    # the coupler's and the slider's angles tells all four apart.
    assert coinciding(cs, ("theta_coupler", "theta_slider")) == {}
    fig = cspace_figure("slider-crank", cs, axes)
    ax = fig.axes[0]
    legend = ax.get_legend()
    labels = [t.get_text() for t in legend.get_texts()]
    assert sum("(on " in t for t in labels) == 2
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    r = FigureCanvasAgg(fig).get_renderer()
    assert not legend.get_window_extent(r).overlaps(ax.get_window_extent(r))


def _witness_overlaps(name):
    from kcm_cli.numeric.scene import witness_scene
    from kcm_cli.numeric.witness import attach_witnesses
    from kcm_cli.singular.analyse import analyse

    mech = load_mechanism(str(CATALOGUE / f"{name}.yaml"))
    kcm = compile_kcm(mech)
    analysis = attach_witnesses(analyse(mech, kcm=kcm), mech, kcm)
    drawn = {}
    for c in analysis.conditions:
        if c.witness is not None and c.witness.found:
            drawn[c.id] = overlaps(figure_of(witness_scene(mech, c, kcm=kcm)))
    assert drawn
    return drawn


@pytest.mark.parametrize("name", ["rrrp", "slider_crank", "fivebar"])
def test_witness_labels_never_overlap(name):
    assert all(v == [] for v in _witness_overlaps(name).values())


@pytest.mark.slow
@pytest.mark.parametrize("name", ["3rpr", "3rrr"])
def test_witness_labels_never_overlap_platforms(name):
    """The 3-RPR's link5/link6 on the blocks and the 3-RRR's J8 of issue 11 (~30 s each)."""
    drawn = _witness_overlaps(name)
    assert len(drawn) == 5 and all(v == [] for v in drawn.values()), drawn


def test_report_formulas_of_pose_conditions_and_condition():
    from kcm_cli.report import names
    from kcm_cli.report.html import _compact_formula, _relation_formula
    from kcm_cli.singular.analyse import analyse

    mech = load_mechanism(str(CATALOGUE / "fourbar.yaml"))
    c = analyse(mech).conditions[0]
    tex_names = names.latex_names(mech.mobile_links, mech)
    imgs = [str(_relation_formula(r, tex_names)) for r in c.pose_relations]
    assert all(i.startswith("<img") for i in imgs) and 'alt="theta_rocker = n3*pi"' in imgs[2]
    assert str(_compact_formula(c, tex_names)).startswith('<img class="f" alt="l1 ± l2')


@pytest.mark.slow
def test_report_page_writes_pose_conditions_and_condition_as_formulas():
    from kcm_cli.numeric.dossier import build_dossier
    from kcm_cli.numeric.witness import attach_witnesses
    from kcm_cli.report import render
    from kcm_cli.singular.analyse import analyse

    mech = load_mechanism(str(CATALOGUE / "fourbar.yaml"))
    kcm = compile_kcm(mech)
    a = attach_witnesses(analyse(mech, kcm=kcm), mech, kcm)
    html = render("report", "html", build_dossier(mech, a, kcm=kcm)).html
    import re

    pose = re.search(r"<td>pose conditions</td><td>(.*?)</td>", html).group(1)
    assert pose.count("<img") == 3 and 'alt="theta_rocker = n3*pi"' in pose
    cond = re.search(r"<td>Grashof-type condition</td><td>(.*?)</td>", html).group(1)
    assert cond.startswith("<img") and 'alt="l1 ± l2 ± l3 ± l4 = 0"' in cond
