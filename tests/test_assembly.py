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
from kcm_cli.assembly import (AssemblyError, NotOneDof, angle_mask, assemble, pose_difference,
                              singular_point, trace_cspace)
from kcm_cli.kcm import compile_kcm
from kcm_cli.loader import load_mechanism
from kcm_cli.numeric import NumericKCM

ROOT = Path(__file__).resolve().parents[1]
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
