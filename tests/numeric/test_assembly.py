"""Numeric assembly and C-space tracing: solutions satisfy F = 0, modes are distinct modulo
2π, traced curves lie on F = 0 to 1e-9, and the four-bar's C-space changes topology as a
length crosses a Grashof-type condition l1 ± l2 ± l3 ± l4 = 0."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from kcm_cli import cli
from kcm_cli.deadline import Deadline
from kcm_cli.numeric.assembly import AssemblyError, assemble
from kcm_cli.numeric.poses import angle_mask, pose_difference
from kcm_cli.numeric.refine import singular_point
from kcm_cli.numeric.cspace import NotOneDof, trace_cspace
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.io.loader import load_mechanism
from kcm_cli.numeric.lambdified import NumericKCM

from paths import ROOT
MECH = ROOT / "mechanisms"


def numeric(name):
    return NumericKCM(compile_kcm(load_mechanism(str(MECH / f"{name}.yaml"))))


@pytest.fixture(scope="module")
def fourbar():
    return numeric("fourbar")


@pytest.fixture(scope="module")
def rrrp():
    return numeric("rrrp")


def vec(num, pose):
    return np.array([pose[n] for n in num.kcm.pose.names])


def test_fourbar_two_modes_regular(fourbar):
    a = assemble(fourbar, inputs={"theta_crank": 0.3})
    assert len(a.modes) == 2  # the two circuits (coupler above / below)
    delta = fourbar.design_vector()
    for m in a.modes:
        u = vec(fourbar, m.pose)
        assert np.max(np.abs(fourbar.F(u, delta))) < 1e-9
        assert m.rank == fourbar.c and m.pose["theta_crank"] == 0.3
    mask = angle_mask(fourbar)
    d = pose_difference(vec(fourbar, a.modes[0].pose), vec(fourbar, a.modes[1].pose), mask)
    assert np.max(np.abs(d)) > 1e-3


def test_modes_deduplicated_modulo_two_pi(rrrp):
    a = assemble(rrrp, inputs={"theta_link1": -1.2})
    b = assemble(rrrp, inputs={"theta_link1": -1.2 + 2 * math.pi})
    assert len(a.modes) == len(b.modes) >= 2
    mask = angle_mask(rrrp)
    for m, n in zip(a.modes, b.modes):
        d = pose_difference(vec(rrrp, m.pose), vec(rrrp, n.pose), mask)
        assert np.max(np.abs(d)) < 1e-8
    for m in a.modes:
        assert all(-math.pi < m.pose[k] <= math.pi for k in m.pose if k.startswith("theta_"))


def test_singular_mode_has_lower_rank(rrrp):
    # d0 − l1 + l2 − d3 = 0 at the paper's values (1, 2, 1.5, 0.5): with θ1 = −π/2 the
    # three R joints are collinear, perpendicular to the slide — rank drops to 7.
    a = assemble(rrrp, {"d0": 1, "l1": 2, "l2": 1.5, "d3": 0.5},
                 inputs={"theta_link1": -math.pi / 2})
    ranks = sorted(m.rank for m in a.modes)
    assert ranks[0] == rrrp.c - 1


def test_default_inputs_one_per_dof():
    num = numeric("3rpr")
    a = assemble(num, starts=32)
    assert a.dof == 3 and len(a.inputs) == 3
    assert a.modes and all(m.rank == num.c for m in a.modes)


def test_inverse_kinematics_of_3rpr_many_modes():
    num = numeric("3rpr")
    a = assemble(num, inputs={"theta_link7": 0.1, "x_link7": 1.5, "y_link7": 1.0}, starts=96)
    # Each leg has up to 4 solutions (2 tangent lines × the P-joint sign): up to 64.
    assert 16 <= len(a.modes) <= 64
    delta = num.design_vector()
    for m in a.modes:
        assert np.max(np.abs(num.F(vec(num, m.pose), delta))) < 1e-9


def test_unknown_input_is_an_error(fourbar):
    with pytest.raises(AssemblyError, match="unknown pose parameter"):
        assemble(fourbar, inputs={"theta_link9": 0.0})


# ------------------------------------------------------------------------ C-space


@pytest.mark.parametrize("l1, components", [(1.0, 2), (1.5, 2), (2.5, 1), (2.8, 1)])
def test_fourbar_topology_across_grashof_condition(fourbar, l1, components):
    """l2 = 3.5, l3 = 2.5, l4 = 3: l1 + l2 − l3 − l4 = 0 at l1 = 2. Below, Grashof
    (s + l < p + q): two circuits; above, non-Grashof: one."""
    cs = trace_cspace(fourbar, {"l1": l1})
    assert cs.n_components == components
    assert cs.residual <= 1e-9
    assert all(c.closed for c in cs.curves)
    assert not cs.singular_points


def test_fourbar_on_condition_curves_cross_at_singular_point(fourbar):
    cs = trace_cspace(fourbar, {"l1": 2.0})
    assert cs.n_components == 1  # the two circuits meet
    assert len(cs.singular_points) == 1
    delta = fourbar.design_vector({"l1": 2.0})
    u = vec(fourbar, cs.singular_points[0])
    assert np.max(np.abs(fourbar.F(u, delta))) < 1e-9
    assert fourbar.relative_sigma_min(u, delta) < 1e-9
    # The flat configuration: every angle 0 or π.
    for k in ("theta_crank", "theta_coupler", "theta_rocker"):
        assert min(abs(u[fourbar.kcm.pose.names.index(k)]) % math.pi,
                   math.pi - abs(u[fourbar.kcm.pose.names.index(k)]) % math.pi) < 1e-7


def test_traced_points_satisfy_F(fourbar):
    cs = trace_cspace(fourbar)
    delta = fourbar.design_vector()
    for c in cs.curves:
        r = np.array([np.max(np.abs(fourbar.F(u, delta))) for u in c.points])
        assert r.max() <= 1e-9
        assert len(c.points) > 50


def test_singular_point_refinement_from_a_nearby_guess(rrrp):
    delta = rrrp.design_vector({"d0": 1, "l1": 2, "l2": 1.5, "d3": 0.5})  # d0 − l1 + l2 − d3 = 0
    guess = np.array([-math.pi / 2 + 0.05, 0, 1, math.pi / 2 - 0.03, 0, -1, 0, 0, 0.5])
    u = singular_point(rrrp, guess, delta)
    assert u is not None
    assert rrrp.relative_sigma_min(u, delta) < 1e-9


def test_trace_needs_one_dof():
    with pytest.raises(NotOneDof):
        trace_cspace(numeric("fivebar"))


# ------------------------------------------------------------------------ the command


def kcm(capsys, *args):
    with pytest.raises(SystemExit) as e:
        cli.main(list(args))
    out, err = capsys.readouterr()
    return e.value.code, out, err


def test_assemble_command_json(capsys):
    code, out, err = kcm(capsys, "assemble", str(MECH / "fourbar.yaml"), "--input",
                         "theta_crank=pi/4", "--format", "json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["inputs"] == {"theta_crank": pytest.approx(math.pi / 4)}
    assert len(obj["modes"]) == 2
    assert all(m["rank"] == obj["rows"] and m["residual"] < 1e-9 for m in obj["modes"])


def test_assemble_command_text_and_errors(capsys):
    code, out, err = kcm(capsys, "assemble", str(MECH / "rrrp.yaml"))
    assert code == 0 and "assembly mode(s)" in out and "mode 1: rank" in out
    code, out, err = kcm(capsys, "assemble", str(MECH / "rrrp.yaml"), "--input", "x=1")
    assert code == 2 and "unknown pose parameter" in err and len(err.splitlines()) == 1


# ------------------------------------------------- degenerate input and budgets (part 4)

BASE_ONLY = "name: base only\nlinks: [ground]\nbase: ground\njoints: []\n"

# 1/(l1 - l2) and sqrt(l3 - 2) are fine at the file's values, not at l2 = 1, l3 = 1.
SINGULAR_AT_SET = """name: bad at --set
parameters:
  l1: {value: 1.0}
  l2: {value: 2.0}
  l3: {value: 3.0}
links: [ground, crank, coupler, rocker]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], ["1/(l1 - l2)", 0]]}
  - {type: R, links: [rocker, coupler], points: [["sqrt(l3 - 2)", 0], [2, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [3, 0]]}
"""


def chained_fourbars(n):
    """n four-bars in a row, each rocker the next one's crank: μ = 1, p = 6n + 3."""
    lines = ["name: chained", "parameters:", "  a0: {positive: true, value: 1}"]
    for i in range(1, n + 1):
        lines += [f"  a{i}: {{positive: true, value: {1 + i / 10}}}",
                  f"  b{i}: {{positive: true, value: 3.2}}"]
    links = ["ground", "r0"] + [x for i in range(1, n + 1) for x in (f"r{i}", f"c{i}")]
    lines += [f"links: [{', '.join(links)}]", "base: ground", "joints:",
              "  - {type: R, links: [r0, ground], points: [[0, 0], [0, 0]]}"]
    for i in range(1, n + 1):
        lines += [f"  - {{type: R, links: [r{i}, ground], points: [[0, 0], [{3 * i}, 0]]}}",
                  f"  - {{type: R, links: [c{i}, r{i - 1}], points: [[0, 0], [a{i - 1}, 0]]}}",
                  f"  - {{type: R, links: [c{i}, r{i}], points: [[b{i}, 0], [a{i}, 0]]}}"]
    return "\n".join(lines) + "\n"


def write(tmp_path, text, name="m.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_base_only_nothing_to_assemble(tmp_path, capsys):
    path = write(tmp_path, BASE_ONLY)
    with pytest.raises(AssemblyError, match="no pose parameters"):
        assemble(NumericKCM(compile_kcm(load_mechanism(path))))
    code, out, err = kcm(capsys, "assemble", path, "--format", "json")
    assert code == 2 and out == ""
    assert err == "kcm: no pose parameters (the base is the only link): nothing to assemble\n"


def test_design_not_finite_at_set_values(tmp_path, capsys):
    from kcm_cli.io.design import DesignError, design_problems

    path = write(tmp_path, SINGULAR_AT_SET)
    mech = load_mechanism(path)
    assert design_problems(mech, [1.0, 2.0, 3.0]) == []
    bad = design_problems(mech, [1.0, 1.0, 1.0])
    assert len(bad) == 2
    assert bad[0].startswith("joints[1].points[1][0] = 1/(l1 - l2) is not finite at l1 = 1")
    assert bad[1].startswith("joints[2].points[0][0] = sqrt(l3 - 2) is not a real number")
    with pytest.raises(DesignError, match="not finite"):  # resolve_design refuses it
        assemble(NumericKCM(compile_kcm(mech)), {"l2": 1.0})
    code, out, err = kcm(capsys, "assemble", path, "--set", "l2=1,l3=1")
    assert code == 2 and "Traceback" not in err
    assert all(l.startswith("kcm: --set: joints[") for l in err.splitlines())


def test_over_constrained_unassembled_says_so(capsys, tmp_path):
    # Two pins between the same two links, 1 apart on one and 2 apart on the other.
    path = write(tmp_path, "name: two pins\nlinks: [g, a]\nbase: g\njoints:\n"
                           "  - {type: R, links: [a, g], points: [[0, 0], [0, 0]]}\n"
                           "  - {type: R, links: [a, g], points: [[1, 0], [2, 0]]}\n")
    code, out, err = kcm(capsys, "assemble", path)
    assert code == 2 and "does not assemble" in err and "over-constrained" in err


def test_many_links_assemble_from_the_configuration_found(tmp_path):
    """Random starts rarely assemble a long chain with its input held: the configuration
    that chose the inputs is a start too (before: 0 modes, `draw` failed)."""
    num = NumericKCM(compile_kcm(load_mechanism(write(tmp_path, chained_fourbars(4)))))
    a = assemble(num, starts=8)
    assert a.complete and a.modes and len(a.inputs) == 1
    delta = num.design_vector()
    assert all(np.max(np.abs(num.F(vec(num, m.pose), delta))) < 1e-9 for m in a.modes)


def test_assemble_stops_at_the_deadline(fourbar, capsys):
    import time

    from kcm_cli.deadline import OutOfTime

    with pytest.raises(OutOfTime, match="time budget"):
        assemble(fourbar, deadline=Deadline(-1))
    a = assemble(fourbar, inputs={"theta_crank": 0.3}, deadline=Deadline(-1))
    assert not a.complete and not a.modes and "time budget" in a.notes[-1]
    code, out, err = kcm(capsys, "assemble", str(MECH / "fourbar.yaml"), "--timeout", "0.1",
                         "--input", "theta_crank=0.3", "--format", "json")
    assert code in (0, 3) and json.loads(out)["complete"] is (code == 0)


def test_trace_stops_at_its_work_budget(fourbar):
    cs = trace_cspace(fourbar, max_work=300)
    assert not cs.complete and cs.notes and "work budget" in cs.notes[0]
    delta = fourbar.design_vector()
    for c in cs.curves:  # what was traced is still on F = 0
        assert max(np.max(np.abs(fourbar.F(u, delta))) for u in c.points) <= 1e-9
    full = trace_cspace(fourbar)
    assert full.complete and not full.notes


def test_trace_budget_shrinks_with_size(tmp_path):
    import time

    from kcm_cli.numeric.cspace import trace_work

    num = NumericKCM(compile_kcm(load_mechanism(write(tmp_path, chained_fourbars(6)))))
    assert trace_work(num) < trace_work(numeric("fourbar")) / 10
    t = time.monotonic()
    cs = trace_cspace(num)
    assert time.monotonic() - t < 20
    assert not cs.complete and "work budget" in cs.notes[0]


def test_trace_stops_at_the_deadline(fourbar):
    import time

    cs = trace_cspace(fourbar, deadline=Deadline(-1))
    assert not cs.complete and not cs.curves and "time budget" in cs.notes[0]


def test_curves_meet_as_brute_force(fourbar):
    from kcm_cli.numeric.poses import pose_scale
    from kcm_cli.numeric.cspace import _meeting_pairs

    cs = trace_cspace(fourbar, {"l1": 1.9})  # two circuits, 0.93 apart (scaled)
    delta = fourbar.design_vector({"l1": 1.9})
    mask, scale = angle_mask(fourbar), pose_scale(fourbar, delta)
    pts = [c.points for c in cs.curves]
    assert len(pts) == 2

    def brute(a, b, tol):
        return any(np.min(np.linalg.norm(pose_difference(a, q[None, :], mask) / scale,
                                         axis=1)) < tol for q in b)

    for tol, meet in ((0.06, False), (0.9, False), (0.95, True), (2.0, True)):
        assert brute(pts[0], pts[1], tol) is meet
        assert _meeting_pairs(pts, mask, scale, tol) == ({(0, 1)} if meet else set())
