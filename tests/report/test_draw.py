"""`kcm draw`: valid PNG of the requested size and SVG that parses, without a display; the
self-stress drawn on a witness is a real one (joint reactions in equilibrium on every link)."""
from __future__ import annotations

import math
import os
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import sympy

from kcm_cli import cli
from kcm_cli.singular.conditions import Compact, Condition, SignedSum, Witness
from kcm_cli.numeric.geometry import Geometry
from kcm_cli.numeric.scene import configuration_scene, singular_scene, witness_scene
from kcm_cli.numeric.stress import reactions
from kcm_cli.report.figures.mechanism import save_scene
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.io.loader import load_mechanism
from kcm_cli.numeric.lambdified import NumericKCM

from paths import ROOT
MECH = ROOT / "mechanisms"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def png_size(path):
    data = Path(path).read_bytes()
    assert data[:8] == PNG_MAGIC
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def kcm(capsys, *args):
    with pytest.raises(SystemExit) as e:
        cli.main(list(args))
    out, err = capsys.readouterr()
    return e.value.code, out, err


@pytest.mark.parametrize("name", ["rrrp", "3rpr", "fourbar", "slider_crank", "fivebar", "3rrr"])
def test_png_of_every_catalogue_mechanism(tmp_path, name):
    path = tmp_path / f"{name}.png"
    save_scene(configuration_scene(load_mechanism(str(MECH / f"{name}.yaml"))), str(path),
               size=(640, 480))
    assert png_size(path) == (640, 480)


def test_svg_parses_and_says_its_size(tmp_path, capsys):
    path = tmp_path / "fourbar.svg"
    code, out, err = kcm(capsys, "draw", str(MECH / "fourbar.yaml"), "-o", str(path),
                         "--pose", "theta_crank=0.5", "--mode", "2")
    assert code == 0, err
    root = ET.parse(path).getroot()
    assert root.tag.endswith("svg")
    assert root.get("width") == "800px" and root.get("height") == "600px"


def test_same_drawing_same_bytes(tmp_path):
    mech = load_mechanism(str(MECH / "rrrp.yaml"))
    for suffix in ("png", "svg"):
        a, b = tmp_path / f"a.{suffix}", tmp_path / f"b.{suffix}"
        save_scene(configuration_scene(mech), str(a))
        save_scene(configuration_scene(mech), str(b))
        assert a.read_bytes() == b.read_bytes()


def test_no_display_needed(tmp_path):
    """A fresh interpreter without DISPLAY (and with a GUI backend asked for) still draws."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MPLBACKEND"] = "TkAgg"
    out = tmp_path / "x.png"
    r = subprocess.run([sys.executable, "-m", "kcm_cli.cli", "draw", str(MECH / "3rpr.yaml"),
                        "-o", str(out), "--size", "320x200"], env=env, cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert png_size(out) == (320, 200)


def rrrp_witness():
    """The paper's Fig. 2: θ1 = θ2 = π/2, slider below, d3 = d0 + l1 + l2."""
    d0, l1, l2 = 1.0, 2.0, 1.5
    d3 = d0 + l1 + l2
    pose = {"theta_link1": math.pi / 2, "x_link1": 0.0, "y_link1": d0,
            "theta_link2": math.pi / 2, "x_link2": 0.0, "y_link2": d0 + l1,
            "theta_link3": 0.0, "x_link3": 0.0, "y_link3": d0 + l1 + l2}
    w = Witness({"d0": d0, "l1": l1, "l2": l2, "d3": d3}, pose, 0.0, 0.0, 1)
    d0_, l1_, l2_, d3_ = sympy.symbols("d0 l1 l2 d3", positive=True)
    return Condition(id="loop-J0-J1-J2-J3", corank=1, support=("J0", "J1", "J2", "J3"),
                     compact_form=Compact((SignedSum((d0_, l1_, l2_, d3_)),)),
                     codimension=1, witness=w)


def test_witness_self_stress_is_in_equilibrium(tmp_path):
    mech = load_mechanism(str(MECH / "rrrp.yaml"))
    kcm_ = compile_kcm(mech)
    num = NumericKCM(kcm_)
    cond = rrrp_witness()
    d = witness_scene(mech, cond)
    save_scene(d, str(tmp_path / "w.png"), size=(500, 400))
    assert png_size(tmp_path / "w.png") == (500, 400)
    assert d.sigma_min < 1e-12
    lam = np.array(d.stress[0])
    u = np.array([cond.witness.pose[n] for n in kcm_.pose.names])
    delta = num.design_vector(cond.witness.design)
    assert np.max(np.abs(lam @ num.J(u, delta))) < 1e-12
    # Reactions: every joint carries a force, all along the line of the joints (x = 0) and
    # perpendicular to the slide (vertical), equal in size (a single chain in tension).
    rs = reactions(num, u, delta, lam, Geometry(kcm_))
    assert {r.joint for r in rs} == {"J0", "J1", "J2", "J3"}
    for r in rs:
        assert abs(r.force[0]) < 1e-12 and abs(abs(r.force[1]) - abs(rs[0].force[1])) < 1e-12
        assert abs(r.point[0]) < 1e-9
    # Equilibrium of each mobile link: the forces of its joints sum to zero.
    for link in mech.mobile_links:
        total = np.zeros(2)
        for j in mech.joints:
            if link not in j.links:
                continue
            r = next(x for x in rs if x.joint == j.name)
            total += r.force if r.link == link else -r.force
        assert np.linalg.norm(total) < 1e-12


def test_3rpr_loop_witness_picture(tmp_path):
    """A 2-RPR loop singularity (Eq. 18): legs 1, 2 perpendicular to their slides, anchors
    collinear: drawn with a self-stress on legs 1 and 2 only."""
    mech = load_mechanism(str(MECH / "3rpr.yaml"))
    kcm_ = compile_kcm(mech)
    num = NumericKCM(kcm_)
    from kcm_cli.numeric.assembly import solve_all
    from kcm_cli.numeric.poses import angle_mask
    from kcm_cli.numeric.refine import singular_point

    # Design on d1 + d4 − b1 + d2 + d5 + a1 = 0 (one of Eq. 19's factors), then a singular
    # configuration by refinement from the collinear guess.
    # Anchors on the x axis, leg 1 pointing down and leg 2 up, so that the offsets add up:
    # J7 = (d1 + d4, 0), J8 = (b1 − d2 − d5, 0) = J7 + (a1, 0).
    delta = num.design_vector({"b1": 0.3 + 0.35 + 0.2 + 0.15 + 1.5})
    names = kcm_.pose.names
    vals = {"theta_link1": -math.pi / 2, "theta_link4": -math.pi / 2, "theta_link2": math.pi / 2,
            "theta_link5": math.pi / 2, "theta_link7": 0.0, "y_link7": 0.0}
    sols = solve_all(num, delta, {names.index(k): v for k, v in vals.items()}, starts=16)
    assert sols
    u = singular_point(num, sols[0], delta)
    assert u is not None
    d = singular_scene(kcm_, u, delta, num=num)
    save_scene(d, str(tmp_path / "rpr.png"))
    lam = np.array(d.stress[0])
    rows3 = [r for j in ("J3", "J6", "J9") for r in kcm_.joint_rows(j)]
    assert np.max(np.abs(lam[rows3])) < 1e-9  # leg 3 carries nothing
    assert png_size(tmp_path / "rpr.png") == (800, 600)


@pytest.mark.parametrize("args, words", [
    (["-o", "x.jpg"], "png or .svg"),
    (["-o", "x.png", "--size", "12"], "WIDTHxHEIGHT"),
    (["-o", "x.png", "--size", "9x9"], "50"),
    (["-o", "x.png", "--pose", "theta_nope=1"], "unknown pose parameter"),
    (["-o", "x.png", "--set", "zz=1"], "unknown design parameter"),
    (["-o", "x.png", "--mode", "7"], "mode 7 does not exist"),
    (["-o", "/nonexistent-dir/x.png"], "cannot write"),
    (["-o", "x.png", "--witness", "nope"], "no condition"),
])
def test_bad_options(capsys, tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    code, out, err = kcm(capsys, "draw", str(MECH / "fourbar.yaml"), *args)
    assert code == 2
    assert words in err and len(err.strip().splitlines()) == 1


# ------------------------------------------------- degenerate input and budgets


def test_base_only_nothing_to_draw(capsys, tmp_path):
    path = tmp_path / "b.yaml"
    path.write_text("name: base only\nlinks: [ground]\nbase: ground\njoints: []\n")
    code, out, err = kcm(capsys, "draw", str(path), "-o", str(tmp_path / "b.png"))
    assert code == 2
    assert err == "kcm: no pose parameters (the base is the only link): nothing to draw\n"
    assert not (tmp_path / "b.png").exists()


def test_draw_out_of_time_exits_3(capsys, tmp_path):
    import time

    from kcm_cli.deadline import Deadline, OutOfTime

    mech = load_mechanism(str(MECH / "fourbar.yaml"))
    with pytest.raises(OutOfTime):
        configuration_scene(mech, deadline=Deadline(-1))
    code, out, err = kcm(capsys, "draw", str(MECH / "3rpr.yaml"), "-o",
                         str(tmp_path / "y.png"), "--timeout", "0.1")
    assert code in (0, 3) and "Traceback" not in err
    if code == 3:
        assert err.startswith("kcm: the time budget ran out")
