"""`kcm check` and `kcm_cli.numeric.check`: the verdict, the margin and the nearest singular design,
by meaning (the nearest design lies on its factor, respects the assumptions, and is a real
singular design: its C-space has a configuration where JF drops rank).

Hand-made conditions that are not the mechanism's own (no support) test the distance
machinery alone: `verify=False` (no numerical verification of the candidates)."""
from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
import sympy
from hypothesis import given, settings, strategies as st

from kcm_cli.deadline import Deadline
from kcm_cli.numeric.check import check_design
from kcm_cli.numeric.cspace import trace_cspace
from kcm_cli.report.jsonout import check as result_json
from kcm_cli.singular.conditions import Analysis, Compact, Condition, System, Witness
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.io.loader import load_mechanism
from kcm_cli.numeric.lambdified import NumericKCM

from paths import ROOT
RRRP = str(ROOT / "mechanisms" / "rrrp.yaml")
FOURBAR = str(ROOT / "mechanisms" / "fourbar.yaml")


from clirun import kcm  # noqa: E402  (the in-process runner, shared)


def sign_family(mech, names):
    """Hand-made loop condition Σ ± lengths = 0 (what part 2 derives), first term +."""
    s = [mech.parameter(n).symbol for n in names]
    return tuple(s[0] + sum(e * x for e, x in zip(signs, s[1:]))
                 for signs in itertools.product((1, -1), repeat=len(s) - 1))


def loop_analysis(mech, names, cid="loop"):
    cond = Condition(id=cid, corank=1, factors=sign_family(mech, names),
                     compact_form=Compact(()), codimension=1)
    return Analysis(mech.name, tuple(p.name for p in mech.parameters), (cond,))


# ------------------------------------------------------------------------ the issue


def test_rrrp_on_its_condition_exits_1_and_names_it(capsys):
    code, out, err = kcm(capsys, "check", RRRP, "--set", "d0=0.5,l1=2,l2=1.5,d3=1")
    assert code == 1, err
    assert "SINGULAR" in out and "loop-J0-J1-J2-J3" in out
    code, out, _ = kcm(capsys, "check", RRRP, "--set", "d0=0.5,l1=2,l2=1.5,d3=1",
                       "--format", "json")
    obj = json.loads(out)
    assert code == 1
    assert obj["regular"] is False and obj["margin"] == 0
    assert obj["nearest"]["id"] == "loop-J0-J1-J2-J3"
    g = sympy.sympify(obj["nearest"]["factor"])
    d0, l1, l2, d3 = sympy.symbols("d0 l1 l2 d3")
    assert sympy.expand(g - (d0 + l1 - l2 - d3)) == 0 or sympy.expand(g + (d0 + l1 - l2 - d3)) == 0


def test_file_values_exit_0_with_margin_printed(capsys):
    code, out, err = kcm(capsys, "check", RRRP)
    assert code == 0, err
    assert "regular: margin" in out
    code, out, _ = kcm(capsys, "check", RRRP, "--format", "json")
    obj = json.loads(out)
    design = obj["design"]
    d0, l1, l2, d3 = (design[k] for k in ("d0", "l1", "l2", "d3"))
    smallest = min(abs(d0 + a * l1 + b * l2 + c * d3) for a, b, c in
                   itertools.product((1, -1), repeat=3)) / 2
    assert obj["regular"] is True and obj["margin"] == pytest.approx(smallest, abs=1e-9)


def test_regular_design_exits_0_with_margin(capsys):
    # d0 ± l1 ± l2 ± d3 at (1, 2, 1.5, 0.3): the smallest |g| is 0.2 (1 − 2 + 1.5 − 0.3),
    # |∇g| = 2, so the margin is 0.1 (linear factor: first order is exact).
    code, out, err = kcm(capsys, "check", RRRP, "--set", "d3=0.3")
    assert code == 0, err
    assert "regular: margin 0.1 " in out
    code, out, _ = kcm(capsys, "check", RRRP, "--set", "d3=0.3", "--min-margin", "0.2")
    assert code == 1 and "TOO CLOSE" in out


def test_fourbar_file_values_regular_json_shape(capsys):
    code, out, err = kcm(capsys, "check", FOURBAR, "--format", "json")
    assert code == 0, err
    obj = json.loads(out)
    for key in ("design", "regular", "margin", "nearest"):
        assert key in obj
    for key in ("id", "factor", "distance", "design"):
        assert key in obj["nearest"]
    assert obj["regular"] is True
    # l1=1, l2=3.5, l3=2.5, l4=3: nearest factor ±(l1 + l2 − l3 − l4), |g| = 1, |∇g| = 2.
    assert obj["margin"] == pytest.approx(0.5, abs=1e-9)
    assert obj["nearest"]["design"] == pytest.approx(
        {"l1": 1.25, "l2": 3.75, "l3": 2.25, "l4": 2.75}, abs=1e-9)


def test_nearest_design_is_really_singular(fourbar):
    """The nearest design found by the check has a singular configuration (numerically)."""
    an = loop_analysis(fourbar, ["l1", "l2", "l3", "l4"])
    r = check_design(fourbar, an, verify=False)
    num = NumericKCM(compile_kcm(fourbar))
    cs = trace_cspace(num, r.nearest.design)
    assert cs.singular_points
    for s in cs.singular_points:
        u = np.array([s[n] for n in num.kcm.pose.names])
        delta = num.design_vector(r.nearest.design)
        assert num.relative_sigma_min(u, delta) < 1e-9
        assert np.max(np.abs(num.F(u, delta))) < 1e-9


# ------------------------------------------------------------------------ by meaning


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(0.2, 5.0), min_size=4, max_size=4))
def test_margin_is_distance_to_nearest_factor(vals):
    """For linear factors of ±1 coefficients the exact distance is |g|/2 (when the
    projection stays in the positive orthant); the nearest design is on g = 0."""
    mech = load_mechanism(FOURBAR)
    an = loop_analysis(mech, ["l1", "l2", "l3", "l4"])
    design = dict(zip(["l1", "l2", "l3", "l4"], vals))
    r = check_design(mech, an, design, verify=False)
    x = np.array(vals)
    best = min(abs(float(g.subs(dict(zip(mech.design_symbols, x))))) / 2
               for g in an.conditions[0].factors)
    assert r.margin <= best + 1e-9
    near = np.array([r.nearest.design[n] for n in ["l1", "l2", "l3", "l4"]])
    assert np.all(near >= 0)
    assert abs(np.linalg.norm(near - x) - r.margin) < 1e-9
    g = sympy.sympify(r.nearest.factor)
    assert abs(float(g.subs(r.nearest.design))) < 1e-9
    projection_positive = all(v > best + 1e-6 for v in vals)
    if projection_positive:
        assert r.margin == pytest.approx(best, abs=1e-9)
    assert r.regular == (best > 1e-9)


def test_positive_assumption_is_respected(fourbar):
    """g = l1 − l2 − 3 from (0.5, 0.5): the plain projection (2, −1) has l2 < 0; with
    l2 ≥ 0 (declared positive) the nearest point is (3, 0), at distance √6.5."""
    l1, l2, l3, l4 = fourbar.design_symbols
    cond = Condition(id="c", corank=1, factors=(l1 - l2 - 3,), compact_form=Compact(()),
                     codimension=1)
    an = Analysis(fourbar.name, (), (cond,))
    r = check_design(fourbar, an, {"l1": 0.5, "l2": 0.5}, verify=False)
    near = r.nearest.design
    assert min(near.values()) >= 0
    assert near["l1"] == pytest.approx(3.0, abs=1e-7)
    assert near["l2"] == pytest.approx(0.0, abs=1e-7)
    assert r.margin == pytest.approx(np.sqrt(6.5), rel=1e-7)
    assert r.nearest.first_order == pytest.approx(3 / np.sqrt(2))


def test_all_of_distance(fourbar):
    l1, l2, l3, l4 = fourbar.design_symbols
    # Both at once: l1 = l2 and l3 = l4 (a parallelogram); from (1, 2, 3, 5): distance
    # sqrt((1/2)² · 2 + 1² · 2) = sqrt(2.5).
    cond = Condition(id="both", corank=2, all_of=(l1 - l2, (l3 - l4) * (l3 + l4 + 10)),
                     compact_form=Compact(()), codimension=2)
    r = check_design(fourbar, Analysis("4R", (), (cond,)),
                     {"l1": 1, "l2": 2, "l3": 3, "l4": 5}, verify=False)
    assert r.margin == pytest.approx(np.sqrt(2.5), rel=1e-7)
    assert r.conditions[0].kind == "all_of"


def test_system_distance_and_membership(fourbar):
    l1, l2, l3, l4 = fourbar.design_symbols
    t = sympy.Symbol("t", real=True)
    # Some t with l1 = cos t + 2 and l2 = sin t + 3: the design set is the circle of radius 1
    # around (l1, l2) = (2, 3), for any l3, l4.
    sysm = System((l1 - sympy.cos(t) - 2, l2 - sympy.sin(t) - 3), (t,), "test")
    w = Witness({"l1": 3.0, "l2": 3.0, "l3": 1.0, "l4": 1.0}, {"t": 0.0}, 0.0, 0.0, 1)
    cond = Condition(id="sys", corank=1, system=sysm, compact_form=Compact(()),
                     codimension=1, witness=w)
    an = Analysis("4R", (), (cond,))
    r = check_design(fourbar, an, {"l1": 2.0, "l2": 3.0}, verify=False)
    assert r.margin == pytest.approx(1.0, abs=1e-6)
    r = check_design(fourbar, an, {"l1": 2.0 + np.cos(0.7), "l2": 3.0 + np.sin(0.7)},
                     verify=False)
    assert not r.regular and r.margin == 0.0
    obj = result_json(r)
    assert obj["nearest"]["id"] == "sys"


# ------------------------------------------------------------------------ bad input


@pytest.mark.parametrize("args, words", [
    (["--set", "l9=1"], "unknown design parameter"),
    (["--set", "l1=abc"], "l1=abc"),
    (["--set", "l1"], "NAME=VALUE"),
    (["--set", "l1=-2"], "positive"),
    (["--min-margin", "-1"], "min-margin"),
    (["--format", "latex"], "format"),
])
def test_bad_options_exit_2_one_line(capsys, args, words):
    code, out, err = kcm(capsys, "check", FOURBAR, *args)
    assert code == 2
    assert words in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_missing_file_exits_2(capsys, tmp_path):
    code, out, err = kcm(capsys, "check", str(tmp_path / "none.yaml"))
    assert code == 2


# ------------------------------------------------- degenerate input and budgets (part 4)


def test_check_stops_at_the_deadline(rrrp):
    import time

    an = loop_analysis(rrrp, ["d0", "l1", "l2", "d3"])
    r = check_design(rrrp, an, deadline=Deadline(-1))
    assert not r.complete and r.nearest is None
    assert r.conditions[0].note == "not checked: the time budget ran out"
    assert result_json(r)["complete"] is False
    assert result_json(r)["conditions"][0]["complete"] is False
    full = check_design(rrrp, an)
    assert full.complete and "complete" not in result_json(full)["conditions"][0]


def test_check_out_of_time_exits_3(capsys):
    code, out, err = kcm(capsys, "check", RRRP, "--timeout", "0.1", "--format", "json")
    assert code in (0, 3) and "Traceback" not in err
    if code == 3:  # the check, or the design's cell traced after it, was cut short
        doc = json.loads(out)
        assert doc["complete"] is False or doc["cell"]["complete"] is False


def test_check_base_only_is_regular(capsys, tmp_path):
    path = tmp_path / "b.yaml"
    path.write_text("name: base only\nlinks: [ground]\nbase: ground\njoints: []\n")
    code, out, err = kcm(capsys, "check", str(path))
    assert code == 0, err
    assert "design (no parameters)" in out and "never singular" in out


def test_set_values_that_make_a_coordinate_infinite(capsys, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("name: s\nparameters:\n  l1: {value: 1}\n  l2: {value: 2}\n"
                    "links: [g, a]\nbase: g\njoints:\n"
                    "  - {type: R, links: [a, g], points: [[0, 0], ['1/(l1 - l2)', 0]]}\n")
    code, out, err = kcm(capsys, "check", str(path), "--set", "l2=1")
    assert code == 2 and out == ""
    assert err.startswith("kcm: --set: joints[0].points[1][0] = 1/(l1 - l2) is not finite")
