"""`kcm cspace`: the traced curve of a 1-dof mechanism, its singular point on a Grashof-type
condition, and the sweep that shows the four-bar's C-space changing topology."""
from __future__ import annotations

import json
import struct
from pathlib import Path

import click
import pytest

from kcm_cli import cli
from kcm_cli.cli.options import parse_sweep
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.numeric.cspace import default_axes, sweep_cspace, trace_cspace
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.io.loader import load_mechanism

from paths import ROOT
MECH = ROOT / "mechanisms"
FOURBAR = str(MECH / "fourbar.yaml")


def png_size(path):
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def kcm(capsys, *args):
    with pytest.raises(SystemExit) as e:
        cli.main(list(args))
    out, err = capsys.readouterr()
    return e.value.code, out, err


def test_sweep_across_grashof_condition(capsys, tmp_path):
    """l2 = 3.5, l3 = 2.5, l4 = 3: l1 + l2 − l3 − l4 = 0 at l1 = 2. Grashof below (two
    circuits), one component on the condition (they touch) and above (non-Grashof)."""
    out_png = tmp_path / "sweep.png"
    code, out, err = kcm(capsys, "cspace", FOURBAR, "-o", str(out_png), "--sweep",
                         "l1=1:2.5:4", "--format", "json", "--size", "900x600")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["values"] == [1.0, 1.5, 2.0, 2.5]
    assert obj["components"] == [2, 2, 1, 1]
    assert obj["singular_points"] == [0, 0, 1, 0]
    assert obj["max_residual"] <= 1e-9
    assert png_size(out_png) == (900, 600)


def test_sweep_text_names_the_change(capsys, tmp_path):
    code, out, err = kcm(capsys, "cspace", FOURBAR, "-o", str(tmp_path / "s.svg"),
                         "--sweep", "l1=1.5:2.5:2")
    assert code == 0, err
    assert "l1 = 1.5" in out and "2 component(s)" in out and "1 component(s)" in out
    assert "topology changes between l1 = 1.5 and 2.5" in out


def test_singular_point_marked_on_the_condition(capsys, tmp_path):
    code, out, err = kcm(capsys, "cspace", FOURBAR, "-o", str(tmp_path / "c.png"), "--set",
                         "l1=2", "--axes", "theta_crank,theta_rocker", "--format", "json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["components"] == 1 and len(obj["singular_points"]) == 1
    assert obj["axes"] == ["theta_crank", "theta_rocker"]
    assert obj["max_residual"] <= 1e-9


def test_slider_crank_components():
    """The offset slider-crank with l > r + e: the crank turns fully, two circuits; the
    slider's θ is 0 or π (the P joint's two branches ε = ±1), so four curves in pose space."""
    mech = load_mechanism(str(MECH / "slider_crank.yaml"))
    sw = sweep_cspace(mech, "l", 3.0, 3.0, 1)
    assert sw.components == (4,)


def test_default_axes_move(tmp_path):
    mech = load_mechanism(str(MECH / "rrrp.yaml"))
    cs = trace_cspace(NumericKCM(compile_kcm(mech)), design={"d3": 0.3})
    axes = default_axes(cs)
    assert axes == ("theta_link1", "theta_link2")  # theta_link3 is constant (0 or π)
    assert cs.residual <= 1e-9


def test_parse_sweep():
    assert parse_sweep("l1=1:3:5") == ("l1", 1.0, 3.0, 5)
    for bad in ("l1", "l1=1:3", "=1:2:3", "l1=a:b:c", "l1=1:2:0"):
        with pytest.raises(click.BadParameter):
            parse_sweep(bad)


@pytest.mark.parametrize("file, args, words", [
    (FOURBAR, ["--axes", "theta_crank"], "two different pose parameters"),
    (FOURBAR, ["--axes", "theta_crank,theta_nope"], "unknown: theta_nope"),
    (FOURBAR, ["--sweep", "l1=1:2"], "PARAM=A:B:N"),
    (FOURBAR, ["--sweep", "zz=1:2:3"], "unknown design parameter"),
    (FOURBAR, ["--set", "zz=1"], "unknown design parameter"),
    (str(MECH / "3rpr.yaml"), [], "1-dof"),
])
def test_bad_options(capsys, tmp_path, file, args, words):
    code, out, err = kcm(capsys, "cspace", file, "-o", str(tmp_path / "x.png"), *args)
    assert code == 2
    assert words in err and len(err.strip().splitlines()) == 1


# ------------------------------------------------- degenerate input and budgets (part 4)

TRIANGLE = """name: triangle
parameters:
  a: {positive: true, value: 1}
links: [ground, b1, b2]
base: ground
joints:
  - {type: R, links: [b1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [b2, ground], points: [[0, 0], [2, 0]]}
  - {type: R, links: [b1, b2], points: [[1.5, 0], [a, 0]]}
"""


@pytest.mark.parametrize("text, words", [
    ("name: base only\nlinks: [ground]\nbase: ground\njoints: []\n",
     "kcm: no pose parameters (the base is the only link): nothing to trace"),
    (TRIANGLE, "kcm: μ = p − c = 0 (p = 6, c = 6): a structure, the C-space is a set of "
               "points, nothing to trace"),
])
def test_no_curve_to_trace_refused_at_once(capsys, tmp_path, monkeypatch, text, words):
    import kcm_cli.kinematics.kcm as core

    def no_compiling(*a, **k):
        raise AssertionError("compiled a mechanism that has nothing to trace")

    monkeypatch.setattr(core, "compile_kcm", no_compiling)
    path = tmp_path / "m.yaml"
    path.write_text(text)
    code, out, err = kcm(capsys, "cspace", str(path), "-o", str(tmp_path / "x.png"))
    assert code == 2 and err.strip() == words
    assert not (tmp_path / "x.png").exists()


def test_empty_cspace_is_said_plainly(capsys, tmp_path):
    """1 + 1 + 1 < 10: the four-bar does not assemble; the picture is empty, no warning."""
    png = tmp_path / "e.png"
    code, out, err = kcm(capsys, "cspace", FOURBAR, "-o", str(png), "--set",
                         "l1=1,l2=1,l3=1,l4=10")
    assert code == 0 and err == ""
    assert "C-space: empty: the design does not assemble" in out
    assert png_size(png) == (800, 600)


def test_out_of_time_draws_what_it_has_and_exits_3(capsys, tmp_path):
    png = tmp_path / "t.png"
    code, out, err = kcm(capsys, "cspace", FOURBAR, "-o", str(png), "--timeout", "0.1",
                         "--format", "json")
    assert code == 3, err
    obj = json.loads(out)
    assert obj["complete"] is False and "time budget" in obj["notes"][0]
    assert png_size(png) == (800, 600)


def test_sweep_stops_at_the_deadline():
    from kcm_cli.deadline import Deadline

    mech = load_mechanism(FOURBAR)
    sw = sweep_cspace(mech, "l1", 1.0, 2.5, 4, deadline=Deadline(-1))
    assert len(sw.values) == 1 and sw.requested == 4 and not sw.complete
    from kcm_cli.report.lines import sweep

    assert "time budget ran out after 1 of 4 designs" in sweep(sw, None)
