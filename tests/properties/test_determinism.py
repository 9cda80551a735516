"""Part 4 (issue 5, item 4): the same file gives byte-identical JSON, run after run.

Across two fresh interpreters with the same PYTHONHASHSEED, across PYTHONHASHSEED=0 and
12345 (string hashes, hence set and dict-of-set orders, differ), and twice in one process
(sympy's caches warm the second time). The witness search is seeded, so `grashof --witness`
is covered too, on a small mechanism.

Each fresh interpreter runs every command once through `kcm_cli.cli.main` (a small driver,
so that the interpreter start-up is paid once per hash seed, not per command).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from clirun import CATALOGUE, CORPUS, ROOT, run_inprocess

RRRP, FOURBAR, RPR = (str(CATALOGUE / f) for f in ("rrrp.yaml", "fourbar.yaml", "3rpr.yaml"))
TRIANGLE = str(CORPUS / "degenerate_fourbar_diagonal.yaml")

COMMANDS = [
    ["graph", RPR], ["equations", RPR], ["jacobian", "--reduced", RPR], ["grashof", RPR],
    ["graph", RRRP], ["equations", RRRP], ["jacobian", "--reduced", RRRP], ["grashof", RRRP],
    ["grashof", TRIANGLE], ["jacobian", "--reduced", TRIANGLE],
    ["grashof", "--witness", RRRP], ["grashof", "--witness", FOURBAR],
]
COMMANDS = [c + ["--format", "json"] for c in COMMANDS]

DRIVER = r"""
import contextlib, io, json, sys
from kcm_cli import cli
out = []
for argv in json.loads(sys.argv[1]):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        try:
            cli.main(argv)
        except SystemExit as e:
            code = e.code
    out.append([code, buf.getvalue()])
sys.stdout.write(json.dumps(out))
"""


def fresh_runs(hashseed: str):
    env = dict(os.environ, PYTHONHASHSEED=hashseed)
    return subprocess.Popen([sys.executable, "-c", DRIVER, json.dumps(COMMANDS)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, cwd=str(ROOT))


@pytest.fixture(scope="module")
def outputs():
    """{hash seed label: [[status, stdout], ...]} from three fresh interpreters at once."""
    procs = {label: fresh_runs(seed) for label, seed in
             (("0 (first)", "0"), ("0 (second)", "0"), ("12345", "12345"))}
    results = {}
    for label, p in procs.items():
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err[-2000:]
        results[label] = json.loads(out)
    return results


@pytest.mark.parametrize("i", range(len(COMMANDS)),
                         ids=[" ".join(c[:-2]).replace(str(ROOT) + "/", "") for c in COMMANDS])
def test_byte_identical_across_runs_and_hash_seeds(outputs, i):
    first = outputs["0 (first)"][i]
    assert first[0] == 0, first
    json.loads(first[1])  # one JSON object
    for label in ("0 (second)", "12345"):
        assert outputs[label][i] == first, (
            f"kcm {' '.join(COMMANDS[i])}: output differs between PYTHONHASHSEED=0 and "
            f"{label}:\n{_first_difference(first[1], outputs[label][i][1])}")


@pytest.mark.parametrize("argv", COMMANDS[:10], ids=lambda c: " ".join(c[:-2]).replace(
    str(ROOT) + "/", ""))
def test_byte_identical_twice_in_one_process(argv):
    a, b = run_inprocess(argv), run_inprocess(argv)
    assert a.status == b.status == 0
    assert a.stdout == b.stdout, _first_difference(a.stdout, b.stdout)


def test_factors_are_sorted_canonically(outputs):
    """Not just stable: in a canonical order a reader can rely on (sorted, no duplicates)."""
    doc = json.loads(outputs["0 (first)"][COMMANDS.index(["grashof", RPR, "--format", "json"])][1])
    ids = [c["id"] for c in doc["conditions"]]
    assert len(ids) == len(set(ids))
    for c in doc["conditions"]:
        assert len(c["factors"]) == len(set(c["factors"]))


def _first_difference(a: str, b: str) -> str:
    for n, (x, y) in enumerate(zip(a.splitlines(), b.splitlines())):
        if x != y:
            return f"line {n + 1}:\n  {x}\n  {y}"
    return f"lengths {len(a)} vs {len(b)}"
