"""`kcm atlas`, `kcm check`'s cell and `kcm check --designs`, run in-process through the
real entry point (exit statuses, one-line errors), JSON checked against the documented
schema (kcm_cli/report/atlas.schema.json)."""
from __future__ import annotations

import json
import math
import subprocess
import sys

import jsonschema
import pytest

from kcm_cli import cli
from paths import CATALOGUE, ROOT

SCHEMA = json.loads((ROOT / "kcm_cli" / "report" / "atlas.schema.json").read_text())
FOURBAR = str(CATALOGUE / "fourbar.yaml")
SLIDER = str(CATALOGUE / "slider_crank.yaml")


from clirun import kcm  # noqa: E402  (the in-process runner, shared)


def valid(obj, what):
    jsonschema.validate(obj, {**SCHEMA, "$ref": f"#/$defs/{what}"})


def contract(cell):
    """The `cell` contract: per R joint turns, or a range lo ≤ hi, hi − lo < 2π."""
    for comp in cell["components"]:
        for j in comp["joints"].values():
            if not j["turns"]:
                lo, hi = j["range"]
                assert lo <= hi and hi - lo < 2 * math.pi


def test_check_says_the_cell(capsys):
    code, out, _ = kcm(capsys, "check", FOURBAR)
    assert code == 0
    assert "cell: crank-rocker (2 components)" in out
    assert "J0 turns fully" in out and "J3 rocks in [" in out


def test_check_json_cell_contract(capsys):
    code, out, _ = kcm(capsys, "check", FOURBAR, "--format", "json")
    cell = json.loads(out)["cell"]
    valid(cell, "cell")
    contract(cell)
    assert cell["assembles"] and len(cell["components"]) == 2
    for comp in cell["components"]:
        assert comp["joints"]["J0"] == {"turns": True}
        assert comp["joints"]["J3"]["turns"] is False


def test_check_json_cell_slider(capsys):
    """The slider-crank's crank turns (r + e = 1.5 < l = 3); its slide has a range."""
    code, out, _ = kcm(capsys, "check", SLIDER, "--format", "json")
    cell = json.loads(out)["cell"]
    valid(cell, "cell")
    assert all(c["joints"]["J0"] == {"turns": True} for c in cell["components"])
    assert all(len(c["slides"]["J3"]) == 2 for c in cell["components"])


def test_check_no_cell(capsys):
    code, out, _ = kcm(capsys, "check", FOURBAR, "--no-cell", "--format", "json")
    assert "cell" not in json.loads(out)


def test_check_unassembled_cell(capsys):
    code, out, _ = kcm(capsys, "check", FOURBAR, "--set", "l1=9", "--format", "json")
    cell = json.loads(out)["cell"]
    assert cell["assembles"] is False and cell["components"] == []


def test_atlas_strip_and_json(capsys, tmp_path):
    png = tmp_path / "strip.png"
    code, out, _ = kcm(capsys, "atlas", FOURBAR, "--over", "l1", "--samples", "80",
                       "--no-confirm", "--workers", "1", "-o", str(png), "--format", "json")
    assert code == 0 and png.stat().st_size > 1000
    a = json.loads(out)
    valid(a, "atlas")
    classes = [c["class"] for c in a["cells"]]
    assert classes == ["crank-rocker", "π-0 double rocker", "rocker-crank",
                       "0-0 double rocker"]
    assert a["design_cell"] == 1 and a["output"] == str(png)
    for c in a["cells"]:
        contract(c["cell"])


def test_atlas_map_svg(capsys, tmp_path):
    svg = tmp_path / "map.svg"
    code, out, _ = kcm(capsys, "atlas", SLIDER, "--over", "l,e", "--range", "l=0.2:4,e=0:3",
                       "--samples", "40", "--no-confirm", "--workers", "1", "-o", str(svg))
    assert code == 0, out
    assert svg.read_text().lstrip().startswith(("<?xml", "<svg"))
    assert "<- the file's design" in out and f"wrote {svg}" in out


def test_atlas_usage_errors(capsys):
    code, _, err = kcm(capsys, "atlas", FOURBAR, "--over", "nope")
    assert code == 2 and err.count("\n") == 1 and "unknown parameter" in err
    code, _, err = kcm(capsys, "atlas", FOURBAR, "-o", "x.png")
    assert code == 2 and "--over" in err
    code, _, err = kcm(capsys, "atlas", FOURBAR, "--over", "l1", "--range", "l1=3:1")
    assert code == 2 and "A < B" in err


def test_check_designs_csv_and_json(capsys, tmp_path):
    csv = tmp_path / "d.csv"
    csv.write_text("l1,l2,l3,l4\n1,3.5,2.5,3\n1,3.5,1.5,3\n3,3.5,2.5,1\n")
    code, out, _ = kcm(capsys, "check", FOURBAR, "--designs", str(csv), "--workers", "1")
    rows = out.strip().splitlines()
    assert code == 1  # the second design is on a condition
    assert rows[0] == "row,l1,l2,l3,l4,verdict,margin,nearest,factor"
    assert [r.split(",")[5] for r in rows[1:4]] == ["regular", "singular", "regular"]
    code, out, _ = kcm(capsys, "check", FOURBAR, "--designs", str(csv), "--cell",
                       "--workers", "1", "--format", "json")
    d = json.loads(out)
    valid(d, "designs")
    assert [r["cell"] for r in d["designs"]] == [1, None, 2]
    assert [c["class"] for c in d["cells"]] == ["crank-rocker", "crank-crank"]


def test_check_designs_bad_csv_is_one_located_line(capsys, tmp_path):
    csv = tmp_path / "d.csv"
    csv.write_text("l1,l2\n1,2\n1,abc\n")
    code, _, err = kcm(capsys, "check", FOURBAR, "--designs", str(csv))
    assert code == 2 and err.strip() == f"{csv}:3: l2: 'abc' is not a number"


def test_startup_imports_no_dask_or_scipy():
    """`import kcm_cli` and `kcm grashof` never import distributed, dask or scipy."""
    code = ("import sys, kcm_cli\n"
            "from kcm_cli.cli import main\n"
            "try:\n    main(['grashof', %r])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('distributed', 'dask', 'scipy') if m in sys.modules),"
            " file=sys.stderr)\n" % FOURBAR)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert run.stderr.strip().splitlines()[-1] == "[]", run.stderr


def test_atlas_timeout_is_status_3_with_partial_json(capsys):
    code, out, _ = kcm(capsys, "atlas", FOURBAR, "--over", "l1", "--samples", "50",
                       "--workers", "1", "--timeout", "0.1", "--format", "json")
    assert code == 3
    a = json.loads(out)
    valid(a, "atlas")
    assert a["complete"] is False and a["notes"]


def test_scheduler_option_on_a_local_cluster(capsys, tmp_path):
    """`--scheduler tcp://HOST:PORT` (a LocalCluster of 2 workers, over TCP) gives
    byte-identical JSON to `--workers 1` for a design batch (cells on a cluster:
    tests/numeric/test_atlas_batch.py)."""
    distributed = pytest.importorskip("distributed")
    csv = tmp_path / "d.csv"
    csv.write_text("l1,l2,l3,l4\n1,3.5,2.5,3\n3,3.5,2.5,1\n1.2,3.4,2.4,3\n")
    args = ["check", FOURBAR, "--designs", str(csv), "--format", "json"]
    _, one, _ = kcm(capsys, *args, "--workers", "1")
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  protocol="tcp", dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://")
        _, two, _ = kcm(capsys, *args, "--scheduler", cluster.scheduler_address)
    assert one == two and len(json.loads(one)["designs"]) == 3


def test_check_json_sampled_cell_fivebar(capsys):
    """A 2-dof cell (the five-bar) is sampled: the JSON says how (`sampling`) and keeps the
    contract; the words say it was sampled."""
    fivebar = str(CATALOGUE / "fivebar.yaml")
    code, out, _ = kcm(capsys, "check", fivebar, "--format", "json")
    cell = json.loads(out)["cell"]
    valid(cell, "cell")
    contract(cell)
    assert cell["traced"] and cell["sampling"]["seed"] == 0
    assert cell["sampling"]["samples"] > 0 and len(cell["components"]) == 1
    code, out, _ = kcm(capsys, "check", fivebar)
    assert "sampled: " in out and "J2 rocks in [" in out


def test_check_3rpr_cell_is_assembly_only(capsys):
    code, out, _ = kcm(capsys, "check", str(CATALOGUE / "3rpr.yaml"), "--format", "json")
    cell = json.loads(out)["cell"]
    valid(cell, "cell")
    assert cell["assembles"] and not cell["traced"] and "sampling" not in cell
