"""`kcm graph | equations | jacobian | schema | analyze` and the reporters, by meaning.

Commands run in-process through `kcm_cli.cli.main` (the real entry point: its exit statuses
and one-line errors), except one subprocess run that checks there is no traceback.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
import sympy

from kcm_cli.singular.conditions import (Analysis, AngleRelation, Compact, Condition,
                                         SignedSum, System, Vanishes, Witness)
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.kinematics.reduction import reduce_kcm
from kcm_cli.io.loader import load_mechanism

from paths import ROOT
RRRP = str(ROOT / "mechanisms" / "rrrp.yaml")
RPR = str(ROOT / "mechanisms" / "3rpr.yaml")


from clirun import kcm  # noqa: E402  (the in-process runner, shared)


def kcm_json(capsys, *args):
    code, out, err = kcm(capsys, *args, "--format", "json")
    assert code == 0, err
    return json.loads(out)


def locals_of(kcm_, signs=()):
    """The names a JSON consumer passes to sympify: parameters, pose names, signs."""
    names = {s.name: s for s in kcm_.pose.symbols}
    names.update({p.name: p.symbol for p in kcm_.mechanism.parameters})
    names.update({s.name: s for s in signs})
    return names


def same(a, b) -> bool:
    return sympy.simplify(a - b) == 0


@pytest.fixture(scope="module")
def compiled():
    return {p: compile_kcm(load_mechanism(p)) for p in (RRRP, RPR)}


# ----------------------------------------------------------------------------- graph


@pytest.mark.parametrize("path,counts", [
    (RRRP, dict(k=3, t=4, p=9, c=8, d=4, mobility=1, gruebler=1)),
    (RPR, dict(k=7, t=9, p=21, c=18, d=12, mobility=3, gruebler=3)),
])
def test_graph_counts(capsys, path, counts):
    g = kcm_json(capsys, "graph", path)
    for key in ("links", "joints", "loops", "k", "t", "p", "c", "d", "mobility", "gruebler"):
        assert key in g
    assert {k: g[k] for k in counts} == counts
    assert len(g["loops"]) == g["t"] - g["k"]
    assert all({"name", "type", "plus", "minus"} <= set(j) for j in g["joints"])


def test_graph_rrrp_loop(capsys):
    g = kcm_json(capsys, "graph", RRRP)
    assert [l["joints"] for l in g["loops"]] == [["J0", "J1", "J2", "J3"]]
    assert [j["type"] for j in g["joints"]] == ["R", "R", "R", "P"]


def test_graph_text_and_latex(capsys):
    code, out, _ = kcm(capsys, "graph", RPR)
    assert code == 0 and "μ = p − c" in out and "J2 – J5 – J8" in out
    code, out, _ = kcm(capsys, "graph", RPR, "--format", "latex")
    assert code == 0 and "\\begin{tabular}" in out


# ------------------------------------------------------------------------- equations


@pytest.mark.parametrize("path", [RRRP, RPR])
def test_equations_json_round_trip(capsys, compiled, path):
    k = compiled[path]
    doc = kcm_json(capsys, "equations", path)
    assert doc["pose"] == list(k.pose.names)
    assert doc["parameters"] == [p.name for p in k.mechanism.parameters]
    assert len(doc["equations"]) == k.c
    names = locals_of(k)
    for text, e in zip(doc["equations"], k.equations):
        assert same(sympy.sympify(text, locals=names), e), text


def test_equations_simplified_json_is_equal(capsys, compiled):
    k = compiled[RPR]
    doc = kcm_json(capsys, "equations", RPR, "--simplify")
    names = locals_of(k)
    assert "sin(theta_link1 - theta_link4)" in doc["equations"]
    for text, e in zip(doc["equations"], k.equations):
        assert sympy.expand(sympy.expand_trig(sympy.sympify(text, locals=names) - e)) == 0


def test_equations_text(capsys):
    code, out, _ = kcm(capsys, "equations", RRRP)
    assert code == 0
    assert "l1*cos(theta_link1) + x_link1 - x_link2 = 0" in out
    assert "J3 dir" in out and "J3 line" in out


def test_equations_latex(capsys):
    code, out, _ = kcm(capsys, "equations", RRRP, "--format", "latex")
    assert code == 0
    assert "\\begin{bmatrix}" in out and "\\end{bmatrix}" in out
    assert "l_{1} \\cos\\theta_{1} + x_{1} - x_{2}" in out
    assert "\\mapsto" in out


def test_output_is_deterministic(capsys):
    runs = [kcm(capsys, "analyze", RRRP, "--format", f)[1] for f in ("text", "text", "json", "json")]
    assert runs[0] == runs[1] and runs[2] == runs[3]


# -------------------------------------------------------------------------- jacobian


@pytest.mark.parametrize("path,shape", [(RRRP, (8, 9)), (RPR, (18, 21))])
def test_jacobian_json_round_trip(capsys, compiled, path, shape):
    k = compiled[path]
    doc = kcm_json(capsys, "jacobian", path)
    assert (doc["rows"], doc["cols"]) == shape
    assert doc["variables"] == list(k.pose.names)
    names = locals_of(k)
    J = k.jacobian()
    M = sympy.Matrix([[sympy.sympify(x, locals=names) for x in row] for row in doc["matrix"]])
    assert M.shape == shape
    assert (M - J).applyfunc(sympy.expand) == sympy.zeros(*shape)


def test_reduced_json(capsys, compiled):
    k = compiled[RPR]
    red = reduce_kcm(k)
    doc = kcm_json(capsys, "jacobian", RPR, "--reduced")
    assert (doc["rows"], doc["cols"]) == (3, 6)
    assert doc["variables"] == [v.name for v in red.variables]
    assert doc["signs"] == ["eps_J4", "eps_J5", "eps_J6"]
    assert {e["variable"] for e in doc["eliminated"]} == {
        f"{c}_link{i}" for c in "xy" for i in range(1, 7)}
    assert all({"variable", "value", "joint"} <= set(e) for e in doc["eliminated"])
    assert [b["relation"] for b in doc["branches"]] == [
        "theta_link4 = theta_link1 + n*pi", "theta_link5 = theta_link2 + n*pi",
        "theta_link6 = theta_link3 + n*pi"]
    assert [b["sign"] for b in doc["branches"]] == doc["signs"]
    names = locals_of(k, red.signs)
    M = sympy.Matrix([[sympy.sympify(x, locals=names) for x in row] for row in doc["matrix"]])
    assert (M - red.jacobian()).applyfunc(sympy.expand) == sympy.zeros(3, 6)
    for e in doc["eliminated"]:
        pv = next(p for p in red.pivots if p.variable.name == e["variable"])
        assert same(sympy.sympify(e["value"], locals=names), pv.value)


def test_reduced_text_says_what_was_eliminated(capsys):
    code, out, _ = kcm(capsys, "jacobian", RRRP, "--reduced")
    assert code == 0
    assert "unit pivot" in out and "theta_link3 = n*pi" in out
    assert "Corank is preserved" in out
    for v in ("x_link1", "y_link1", "x_link2", "y_link2", "x_link3", "y_link3"):
        assert v in out


def test_reduced_at_singular_and_regular(capsys):
    # θ1 = θ2 = π/2 with d3 = d0 + l1 + l2: the RRRP singularity of Eq. 14 (Fig. 2).
    doc = kcm_json(capsys, "jacobian", RRRP, "--reduced",
                   "--at", "theta_link1=pi/2,theta_link2=pi/2", "--set", "d3=4.5")
    assert doc["rank"] == 0 and doc["corank"] == 1
    assert doc["residual"] < 1e-12
    assert doc["at"] == {"theta_link1": math.pi / 2, "theta_link2": math.pi / 2, "eps_J3": 1.0}
    assert doc["design"]["d3"] == 4.5
    doc = kcm_json(capsys, "jacobian", RRRP, "--reduced", "--at", "theta_link1=0.3,eps_J3=-1")
    assert doc["rank"] == 1 and doc["corank"] == 0
    assert doc["at"]["theta_link2"] == 0.0 and doc["at"]["eps_J3"] == -1.0


def test_full_at_on_the_cspace(capsys):
    at = ("theta_link1=pi/2,x_link1=0,y_link1=1,theta_link2=pi/2,x_link2=0,y_link2=3,"
          "theta_link3=0,x_link3=0,y_link3=4.5")
    doc = kcm_json(capsys, "jacobian", RRRP, "--at", at, "--set", "d3=4.5")
    assert doc["corank"] == 1 and doc["rank"] == 7 and doc["residual"] < 1e-12
    assert len(doc["singular_values"]) == 8 and doc["singular_values"][-1] < 1e-12
    code, out, _ = kcm(capsys, "jacobian", RRRP, "--at", at, "--set", "d3=4.5")
    assert code == 0 and "corank" in out and "on the C-space" in out


def test_at_defaults_to_zero_and_flags_off_cspace(capsys):
    doc = kcm_json(capsys, "jacobian", RPR, "--at", "theta_link7=0.1")
    assert doc["at"]["x_link3"] == 0.0 and doc["at"]["theta_link7"] == 0.1
    assert doc["residual"] > 0.1  # the origin is not on the C-space
    assert doc["rank"] + doc["corank"] == 18


@pytest.mark.parametrize("at", ["theta_link1", "nope=1", "theta_link1=abc", "x_link1=1/0",
                                "theta_link1=1,theta_link1=2", "theta_link1=__import__('os')",
                                "theta_link1=1,,x_link1=2"])
def test_bad_at_is_one_line_exit_2(capsys, at):
    code, out, err = kcm(capsys, "jacobian", RRRP, "--at", at)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "--at" in err


@pytest.mark.parametrize("args", [
    ("--reduced", "--at", "x_link1=1"),  # eliminated by the reduction
    ("--reduced", "--at", "eps_J3=0.5"),  # a sign is ±1
    ("--at", "theta_link1=0", "--set", "zz=1"),
    ("--set", "d0=1"),  # --set without --at
])
def test_bad_reduced_at_exit_2(capsys, args):
    code, out, err = kcm(capsys, "jacobian", RRRP, *args)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("cmd", [("equations",), ("jacobian",), ("jacobian", "--reduced")])
def test_latex_has_bmatrix(capsys, cmd):
    code, out, _ = kcm(capsys, *cmd, RPR, "--format", "latex")
    assert code == 0 and "\\begin{bmatrix}" in out
    if cmd == ("jacobian",):
        assert "MaxMatrixCols}{21}" in out  # amsmath's 10-column default


# ----------------------------------------------------------------------- bad input


def test_bad_file_exit_2_one_line(capsys, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("links: [ground\n")
    for cmd in ("graph", "equations", "jacobian", "analyze"):
        code, out, err = kcm(capsys, cmd, str(bad))
        assert code == 2 and out == ""
        assert len(err.strip().splitlines()) == 1 and err.startswith(str(bad) + ":")
    code, _, err = kcm(capsys, "equations", str(tmp_path / "missing.yaml"))
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_bad_file_no_traceback_subprocess(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nlinks: [ground, a]\nbase: ground\njoints: 3\n")
    r = subprocess.run([sys.executable, "-m", "kcm_cli.cli", "equations", str(bad)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stdout == ""
    assert "Traceback" not in r.stderr and r.stderr.strip()
    r = subprocess.run([sys.executable, "-m", "kcm_cli.cli", "jacobian", RRRP, "--at", "q"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr


def test_schema(capsys):
    code, out, _ = kcm(capsys, "schema")
    assert code == 0
    doc = json.loads(out)
    assert "$schema" in doc and "properties" in doc


# --------------------------------------------------------------------------- analyze


def test_analyze_json(capsys):
    doc = kcm_json(capsys, "analyze", RRRP)
    for key in ("mechanism", "graph", "equations", "reduced_jacobian", "conditions"):
        assert key in doc
    assert doc["graph"]["mobility"] == 1
    assert doc["reduced_jacobian"]["rows"] == 1
    assert doc["mechanism"]["name"] == "RRRP linkage"
    if doc["conditions"] is not None:  # once kcm_cli.singular.analyse exists
        assert doc["complete"] is True
        for c in doc["conditions"]:
            for key in ("id", "corank", "support", "factors", "compact", "system",
                        "pose_conditions", "witness", "dropped", "codimension", "reading",
                        "loops", "notes"):
                assert key in c


def test_analyze_text_and_latex(capsys):
    code, out, _ = kcm(capsys, "analyze", RRRP)
    assert code == 0
    for part in ("Mechanism", "Counts", "KCM of", "Reduced Jacobian"):
        assert part in out
    code, out, _ = kcm(capsys, "analyze", RRRP, "--format", "latex")
    assert code == 0 and "\\begin{bmatrix}" in out


def test_analyze_timeout_exit_3(capsys, monkeypatch):
    import kcm_cli.singular.analyse as singular

    def slow(mech, **kw):
        raise TimeoutError("budget spent on loop J0-J1-J2-J3")

    monkeypatch.setattr(singular, "analyse", slow)
    code, out, _ = kcm(capsys, "analyze", RRRP, "--timeout", "1")
    assert code == 3 and "KCM of" in out and "Stopped" in out
    code, out, _ = kcm(capsys, "analyze", RRRP, "--timeout", "1", "--format", "json")
    doc = json.loads(out)
    assert code == 3 and doc["complete"] is False and doc["equations"] is not None
    assert "J0-J1-J2-J3" in doc["timed_out"]


# ------------------------------------------------ the conditions reporter (Analysis)


def synthetic_analysis():
    d0, l1, l2, d3, u = sympy.symbols("d0 l1 l2 d3 u")
    w = Witness({"l1": 2.0, "d0": 1.0, "l2": 1.5, "d3": 4.5},
                {"y_link1": 1.0, "theta_link1": 1.5707963267948966, "x_link1": 0.0},
                residual=1e-16, sigma_min=2e-17, corank=1, factor="d0 + l1 + l2 - d3")
    c1 = Condition(id="loop-J0-J1-J2-J3", corank=1, support=("J0", "J1", "J2", "J3"),
                   loops=(("J0", "J1", "J2", "J3"),),
                   factors=(d0 + l1 + l2 - d3, d0 - l1 + l2 - d3),
                   dropped=((d0 + l1 + l2 + d3, "positive"),),
                   compact_form=Compact((SignedSum((d0, l1, l2, d3)),)),
                   pose_relations=(AngleRelation("link1", "link2", sympy.Integer(0), 1),),
                   codimension=2, reading="the R joints are collinear", witness=w)
    c2 = Condition(id="corank2", corank=2, support=("J0",),
                   compact_form=Compact((Vanishes(l1), Vanishes(l2))), all_of=(l1, l2 - l1),
                   codimension=3, reading="both at once", notes=("a note",))
    c3 = Condition(id="implicit", corank=1, support=("J1",), compact_form=Compact(()),
                   system=System((u**2 + l1 - 1, u - d0), (u,), "elimination too slow"),
                   codimension=1)
    return Analysis("RRRP linkage", ("d0", "l1", "l2", "d3"), (c1, c2, c3), ("top note",),
                    links=("link1", "link2", "link3"))


def test_conditions_json_shape():
    from kcm_cli.report import render

    doc = render("conditions", "json", synthetic_analysis(),
                 pose_names=("theta_link1", "x_link1", "y_link1"))
    assert doc["mechanism"] == "RRRP linkage" and doc["parameters"] == ["d0", "l1", "l2", "d3"]
    c1, c2, c3 = doc["conditions"]
    assert c1["factors"] == ["d0 + l1 + l2 - d3", "d0 - l1 + l2 - d3"]
    assert "all_of" not in c1 and c1["system"] is None
    assert c1["dropped"] == [{"factor": "d0 + l1 + l2 + d3", "reason": "positive"}]
    assert list(c1["witness"]["design"]) == ["d0", "l1", "l2", "d3"]  # parameter order
    assert list(c1["witness"]["pose"]) == ["theta_link1", "x_link1", "y_link1"]
    assert c1["witness"]["corank"] == 1 and c1["witness"]["sigma_min"] == 2e-17
    assert c1["compact"] == "d0 ± l1 ± l2 ± d3 = 0"
    assert c1["pose_conditions"] == ["theta_link1 = theta_link2 + n1*pi"]
    assert c2["compact"] == "l1 = 0 and l2 = 0" and c3["compact"] == ""
    assert c2["factors"] == [] and c2["all_of"] == ["l1", "-l1 + l2"]
    assert c2["witness"] is None and c2["notes"] == ["a note"]
    assert c3["system"]["unknowns"] == ["u"] and c3["factors"] == []
    S = {n: sympy.Symbol(n) for n in ("d0", "l1", "u")}
    assert sympy.sympify(c3["system"]["equations"][0], locals=S) == S["u"]**2 + S["l1"] - 1
    json.dumps(doc, allow_nan=False)


def test_conditions_text_and_latex():
    import io

    from kcm_cli.report import emit, render

    a = synthetic_analysis()
    f = io.StringIO()
    emit("conditions", "text", a, file=f)
    out = f.getvalue()
    for part in ("loop-J0-J1-J2-J3", "corank 1", "d0 ± l1 ± l2 ± d3 = 0", "any one of",
                 "all of", "dropped", "positive", "a system of 2 equations in u",
                 "codimension", "σ_min",
                 "top note"):
        assert part in out, part
    tex = render("conditions", "latex", a)
    assert "d_{0} \\pm l_{1} \\pm l_{2} \\pm d_{3} = 0" in tex
    assert "\\begin{cases}" in tex and "\\text{or}" in tex and "\\text{for some } u" in tex
    # One numbered equation per condition; the pose conditions unnumbered after it.
    assert tex.count("\\begin{equation}") == len(a.conditions) and "\\begin{align}" not in tex
    # Pose conditions are LaTeX (not comments), with the links' subscripts.
    assert "\\theta_{1} &= \\theta_{2} + n_{1} \\pi" in tex and "% pose" not in tex
    # Several parts: one per line of a `gathered`, "and" leading the later ones.
    assert "l_{1} = 0 \\\\\n\\text{and }l_{2} = 0" in tex
    # The singular view leads with the pose side: pose conditions before the design.
    sing = render("conditions", "latex", a, view="singular")
    assert sing.index("\\theta_{1} &=") < sing.index("d_{0} \\pm l_{1}")
    assert "Singular set of the KCM" in sing and "\\text{or}" not in sing
    tex = render("conditions", "latex", a)
    assert tex.index("d_{0} \\pm l_{1}") < tex.index("\\theta_{1} &=")


def test_branch_relation_tilted_slide(capsys, tmp_path):
    f = tmp_path / "tilted.yaml"
    f.write_text("name: tilted\nparameters: {l1: {value: 1, positive: true}, e: 0.2}\n"
                 "links: [ground, crank, slider]\nbase: ground\njoints:\n"
                 "  - {type: R, links: [ground, crank], points: [[0, 0], [0, 0]]}\n"
                 "  - {type: R, links: [crank, slider], points: [[l1, 0], [0, 0]]}\n"
                 "  - {type: P, links: [slider, ground], points: [[0, 0], [0, e]],\n"
                 "     directions: [[1, 1], [1, 0]]}\n")
    doc = kcm_json(capsys, "jacobian", str(f), "--reduced")
    # A(θ)(1, 1) ∥ (1, 0): θ = -π/4 + nπ (cos = ε/√2, sin = -ε/√2).
    assert doc["branches"][0]["relation"] == "theta_slider = -pi/4 + n*pi"


@pytest.mark.parametrize("args", [("equations", RPR), ("jacobian", RPR),
                                  ("jacobian", RPR, "--reduced", "--format", "json")])
def test_start_up_imports_no_numpy(args):
    """`kcm equations` / `kcm jacobian` stay at Python + sympy start-up (numpy only for --at)."""
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "kcm_cli.cli", *args],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    heavy = [line.rsplit("|", 1)[-1].strip() for line in r.stderr.splitlines()
             if line.startswith("import time:")]
    assert not {"numpy", "scipy", "matplotlib"} & set(heavy)
