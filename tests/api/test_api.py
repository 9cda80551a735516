"""The public Python API (`kcm_cli.__all__`) and the one design resolver behind every
numeric command: one policy for unknown names, missing values, assumptions and coordinates,
the same words in the library and on the command line."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import kcm_cli
from kcm_cli import cli
from kcm_cli.io.design import Design, DesignError, resolve_design
from kcm_cli.io.loader import load_mechanism, load_mechanism_text

from paths import ROOT
RRRP = str(ROOT / "mechanisms" / "rrrp.yaml")
FOURBAR = str(ROOT / "mechanisms" / "fourbar.yaml")

# 1/(l1 - l2) is finite at the file's values, not at l1 = l2.
POLE = """parameters:
  l1: {value: 2, positive: true}
  l2: {value: 1, positive: true}
  e: {value: 1, nonzero: true}
  free:
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [ground, bar], points: [["1/(l1 - l2)", e], [0, 0]]}
"""


def kcm(capsys, *argv):
    with pytest.raises(SystemExit) as e:
        cli.main(list(argv))
    out, err = capsys.readouterr()
    return e.value.code, out, err


def test_every_public_name_resolves_to_its_stage():
    for name in kcm_cli.__all__:
        obj = getattr(kcm_cli, name)
        assert obj.__module__.startswith("kcm_cli."), name
        assert getattr(kcm_cli, name) is obj
    assert set(kcm_cli.__all__) <= set(dir(kcm_cli))
    with pytest.raises(AttributeError):
        kcm_cli.no_such_name


def test_importing_the_api_imports_no_numerics():
    """`import kcm_cli` (and `kcm --help`) stay light: names load on first use."""
    code = ("import sys, kcm_cli; from kcm_cli import Deadline, resolve_design; "
            "print(sorted(m for m in ('numpy', 'scipy', 'matplotlib', 'sympy', 'click') "
            "if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_design_is_the_file_values_with_overrides_in_file_order():
    mech = load_mechanism(RRRP)
    d = resolve_design(mech, {"l1": 3})
    assert list(d) == ["d0", "l1", "l2", "d3"]
    assert dict(d) == {"d0": 1.0, "l1": 3.0, "l2": 1.5, "d3": 0.25}
    assert d.vector.tolist() == [1.0, 3.0, 1.5, 0.25]
    assert resolve_design(mech, d) is d
    by_symbol = resolve_design(mech, {mech.parameter("l1").symbol: 3})
    assert by_symbol == d
    with pytest.raises(AttributeError):
        d.mechanism = None


@pytest.mark.parametrize("overrides, kind, message", [
    ({"zz": 1, "yy": 2}, "unknown",
     "unknown design parameter(s) zz, yy; the file has l1, l2, e, free"),
    ({}, "missing", "no value for design parameter(s) free: give them in the file or "
                    "with --set NAME=VALUE"),
    ({"free": 0, "l2": -0.5}, "assumption", "l2 is declared positive, got -0.5"),
    ({"free": 0, "e": 0}, "assumption", "e is declared nonzero, got 0"),
])
def test_one_policy_for_a_design_that_is_not_one(overrides, kind, message):
    mech = load_mechanism_text(POLE, "pole.yaml")
    with pytest.raises(DesignError) as e:
        resolve_design(mech, overrides)
    assert e.value.kind == kind and str(e.value) == message
    assert isinstance(e.value, ValueError)


def test_coordinates_must_be_finite_at_the_design():
    mech = load_mechanism_text(POLE, "pole.yaml")
    assert isinstance(resolve_design(mech, {"free": 0}), Design)
    with pytest.raises(DesignError) as e:
        resolve_design(mech, {"free": 0, "l1": 1})
    assert e.value.kind == "coordinates"
    assert e.value.problems[0].startswith("joints[0].points[0][0] = 1/(l1 - l2) is not "
                                          "finite at l1 = 1, l2 = 1 (joint J0, pole.yaml:")


def test_library_and_cli_refuse_the_same_designs_in_the_same_words(capsys):
    from kcm_cli import NumericKCM, check_design, compile_kcm, evaluate_jacobian
    from kcm_cli.singular.conditions import Analysis

    mech = load_mechanism(RRRP)
    kcm_ = compile_kcm(mech)
    message = "unknown design parameter(s) zz; the file has d0, l1, l2, d3"
    for call in (lambda: check_design(mech, Analysis(mech.name, (), ()), {"zz": 1}),
                 lambda: NumericKCM(kcm_).design_vector({"zz": 1}),
                 lambda: evaluate_jacobian(kcm_, {}, {"zz": 1})):
        with pytest.raises(DesignError, match=message.replace("(", r"\(").replace(")", r"\)")):
            call()
    for argv in (["check", RRRP, "--set", "zz=1"],
                 ["jacobian", RRRP, "--at", "theta_link1=0", "--set", "zz=1"],
                 ["assemble", RRRP, "--set", "zz=1"]):
        code, out, err = kcm(capsys, *argv)
        assert (code, out, err) == (2, "", f"kcm: Invalid value for --set: {message}\n")


def test_a_sweep_is_refused_before_any_work_when_an_end_breaks_an_assumption(capsys):
    code, out, err = kcm(capsys, "cspace", FOURBAR, "-o", "/tmp/kcm-test-api.png",
                         "--sweep", "l1=-1:1:3")
    assert code == 2 and out == ""
    assert err == "kcm: Invalid value for --sweep: l1 is declared positive, got -1\n"
