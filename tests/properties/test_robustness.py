"""Issue 12: no input, however small, makes kcm run unbounded, crash or lie.

Every input of the issue is a file of tests/corpus/ (its first comment line says which
property it breaks). Here:

- refused files are refused where written (status 2, located), by every reading command;
- files that are valid but expensive end on their `--timeout` with status 3 and what
  finished, in a fresh interpreter under the CLI's supervisor (the kill timeouts below
  detect hangs; wall time is measured in bench/, never asserted), with bounded memory;
- options are validated (`--seed -1`, `--timeout nan`, `--min-margin nan`);
- output hygiene: a closed or full stdout is one line and status 2; `-o` onto the input is
  refused; a FIFO as FILE does not block; Ctrl-C at any moment is `kcm: interrupted`, 130.
"""
from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import time

import pytest

from clirun import CATALOGUE, CORPUS, LOCATED, ROOT, problems, run_forked, run_inprocess, run_subprocess

# stem: what its refusal says (status 2, located, from every reading command)
REFUSED = {
    "hostile_expansion_bomb_degree64": "too large once multiplied out",
    "hostile_expansion_six_sum": "too large once multiplied out",
    "hostile_trig_power_display": "too large once multiplied out",
    "hostile_alias_expression_reuse": "aliases counted each time used",
    "hostile_direction_power": "direction too large once its length is multiplied out",
    "hostile_direction_power_sixteen": "too large once multiplied out",
    "hostile_direction_zero_unprovable": "zero slide direction (numerically",
    "hostile_overflow_power": "too large at the file's values",
    "hostile_tag_map_on_scalar": "tag '!!map' on a scalar",
    "hostile_tag_seq_on_scalar": "tag '!!seq' on a scalar",
    "hostile_tag_int_abc": "'abc' is not a valid '!!int' value",
    "hostile_tag_int_empty": "'' is not a valid '!!int' value",
    "hostile_tag_int_0x": "'0x' is not a valid '!!int' value",
    "hostile_tag_int_minus": "'-' is not a valid '!!int' value",
    "hostile_tag_float_empty": "'' is not a valid '!!float' value",
    "hostile_tag_float_dot": "'.' is not a valid '!!float' value",
    "hostile_tag_bool_maybe": "'maybe' is not a valid '!!bool' value",
    "hostile_name_lone_surrogate": "unprintable character \\ud800",
    "hostile_name_escape_sequences": "unprintable character \\x1b",
    "hostile_description_control_chars": "unprintable character \\x01",
    "hostile_param_named_array": "reserved name 'array'",
    "hostile_param_named_Integer": "reserved name 'Integer'",
    "hostile_param_named_Abs": "reserved name 'Abs'",
    "hostile_param_named_mu_1": "reserved name 'mu_1'",
}
# valid files whose analysis is expensive: bounded by the budget
# Small files whose sign families once multiplied out without end: now answered fast or
# ended on the budget, never past it.
EXPENSIVE = ["hostile_loop7r_off_axis", "hostile_loop6r_offsets"]


@pytest.fixture(scope="module")
def long_file(tmp_path_factory):
    """Thirty chained four-bar loops: their analysis (465 corank-1 conditions; twelve loops
    take about 2 s since the support search grows with the answer) takes far longer than
    any budget used here, so every command must end on --timeout."""
    import strategies as S

    path = tmp_path_factory.mktemp("long") / "chained30.yaml"
    path.write_text(S.chained_fourbars(30))
    return str(path)


def corpus(stem: str) -> str:
    return str(CORPUS / f"{stem}.yaml")


def test_every_issue_input_is_in_the_corpus_with_its_property():
    for stem in [*REFUSED, *EXPENSIVE, "hostile_direction_nested_sin", "hostile_chain16r"]:
        head = (CORPUS / f"{stem}.yaml").read_text(encoding="utf-8").splitlines()[0]
        assert head.startswith("# Issue 12:"), stem


@pytest.mark.parametrize("stem", sorted(REFUSED))
@pytest.mark.parametrize("cmd", [["graph"], ["equations", "--format", "json"],
                                 ["jacobian", "--reduced"],
                                 ["grashof", "--format", "json", "--timeout", "5"],
                                 ["check", "--timeout", "5"], ["draw", "-o", "OUT.svg"]])
def test_refused_where_written(stem, cmd, tmp_path):
    argv = [cmd[0], corpus(stem)] + [a.replace("OUT", str(tmp_path / "x")) for a in cmd[1:]]
    run = run_inprocess(argv)
    assert run.status == 2 and not problems(run), run
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and REFUSED[stem] in lines[0], run
    assert lines[0].isprintable() and "\x1b" not in run.stderr
    assert not list(tmp_path.iterdir())


def test_nested_functions_in_a_direction_reduce_without_blowing_up():
    run = run_forked(["jacobian", "--reduced", corpus("hostile_direction_nested_sin"),
                      "--format", "json"], timeout=120)
    assert run.status == 0 and not problems(run), run
    assert json.loads(run.stdout)["branches"]


def _subprocess(argv, timeout=120, **kw):
    """A real `kcm` (fresh interpreter, the CLI's supervisor) and its peak RSS in MiB."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    run = run_subprocess(argv, timeout=timeout, **kw)
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return run, max(peak, before) / 1024


@pytest.mark.parametrize("stem", EXPENSIVE)
@pytest.mark.parametrize("cmd", ["grashof", "analyze", "check"])
def test_expensive_files_end_on_their_budget(stem, cmd, tmp_path):
    run, mib = _subprocess([cmd, corpus(stem), "--timeout", "1", "--format", "json"],
                           cwd=str(tmp_path))
    assert not problems(run, located=False), run
    assert run.status in (0, 3) and "Traceback" not in run.stderr, run
    doc = json.loads(run.stdout) if run.stdout.strip() else {}
    complete = doc.get("complete", doc.get("analysis", {}).get("complete", True))
    if cmd == "check" and "cell" in doc:  # the design's cell is traced after the check
        complete = complete and doc["cell"].get("complete", True)
    if run.status == 3:
        assert "time budget" in run.stderr + run.stdout
        assert not complete, run
    elif cmd != "check":
        assert complete is True, run
    assert mib < 1024, mib


@pytest.mark.parametrize("cmd", ["grashof", "analyze", "check"])
def test_a_long_analysis_ends_on_its_budget(cmd, long_file, tmp_path):
    run, mib = _subprocess([cmd, long_file, "--timeout", "1", "--format", "json"],
                           cwd=str(tmp_path))
    assert not problems(run, located=False), run
    assert run.status == 3, run
    assert "time budget" in run.stderr + run.stdout and "Traceback" not in run.stderr
    assert mib < 1024, mib


@pytest.mark.parametrize("cmd", ["grashof", "analyze", "check"])
def test_a_long_open_chain_ends_within_its_budget_and_says_so(cmd, tmp_path):
    """16 R joints in a chain (no loop): the answer (never singular) or, out of time,
    status 3 — never status 0 after the budget with an incomplete result."""
    run, mib = _subprocess([cmd, corpus("hostile_chain16r"), "--timeout", "1", "--format",
                            "json"], cwd=str(tmp_path))
    assert not problems(run, located=False) and run.status in (0, 3), run
    if run.status == 0 and cmd != "check":
        doc = json.loads(run.stdout)
        assert doc.get("complete", doc.get("analysis", {}).get("complete", True)) is True
    assert mib < 1024, mib


def test_the_supervisor_stops_what_cannot_be_interrupted(tmp_path, long_file):
    """A command stuck where Python cannot raise (simulated by a sitecustomize: SIGALRM
    blocked, the cooperative checks made no-ops) is killed at its budget plus 1.8 s by
    the supervisor: status 3, one line."""
    (tmp_path / "sitecustomize.py").write_text(
        "import signal\nsignal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})\n"
        "import kcm_cli.deadline as d\nd.Deadline.check = lambda self, label: None\n"
        "d.Deadline.expired = lambda self: False\n")
    env = {"PYTHONPATH": f"{tmp_path}{os.pathsep}{ROOT}"}
    run, _ = _subprocess(["grashof", long_file, "--timeout", "1"],
                         env=env, cwd=str(tmp_path))
    assert run.status == 3, run
    assert run.stderr.strip().splitlines()[-1] == (
        "kcm: time budget of 1 s exhausted: the command was stopped (--timeout)"), run


@pytest.mark.parametrize("argv, message", [
    (["grashof", "@", "--seed", "-1"], "-1 is not a seed"),
    (["assemble", "@", "--seed", "-1"], "-1 is not a seed"),
    (["check", "@", "--timeout", "nan"], "'nan' is not a finite number"),
    (["grashof", "@", "--timeout", "inf"], "'inf' is not a finite number"),
    (["check", "@", "--min-margin", "nan"], "'nan' is not a finite number"),
    (["cspace", "@", "-o", "x.svg", "--step", "nan"], "'nan' is not a finite number"),
])
def test_option_values_are_validated(argv, message):
    run = run_inprocess([a.replace("@", str(CATALOGUE / "rrrp.yaml")) for a in argv])
    assert run.status == 2 and not problems(run, located=False), run
    assert message in run.stderr and len(run.stderr.strip().splitlines()) == 1, run


def test_output_onto_the_input_is_refused(tmp_path):
    path = tmp_path / "m.svg"
    path.write_bytes((CATALOGUE / "rrrp.yaml").read_bytes())
    for argv in (["draw", str(path), "-o", str(path)],
                 ["cspace", str(path), "-o", str(path)]):
        run = run_inprocess(argv)
        assert run.status == 2 and "is the input file" in run.stderr, run
    assert path.read_bytes() == (CATALOGUE / "rrrp.yaml").read_bytes()


def test_a_fifo_as_file_does_not_block(tmp_path):
    fifo = tmp_path / "m.yaml"
    os.mkfifo(fifo)
    run = run_forked(["graph", str(fifo)], timeout=60)
    assert run.status == 2 and not problems(run), run
    assert run.stderr.strip().endswith("$: empty file")


def _kcm(argv, **kw):
    return subprocess.run([sys.executable, "-m", "kcm_cli.cli", *argv], text=True,
                          capture_output="stdout" not in kw, timeout=120, **kw)


def test_a_closed_stdout_is_one_line_and_status_2():
    r = subprocess.run([sys.executable, "-m", "kcm_cli.cli", "graph",
                        str(CATALOGUE / "rrrp.yaml")], stderr=subprocess.PIPE, text=True,
                       timeout=120, preexec_fn=lambda: os.close(1))
    assert r.returncode == 2 and r.stderr == "kcm: cannot write the output: stdout is closed\n"


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_a_full_stdout_is_one_line_and_status_2():
    with open("/dev/full", "w") as full:
        r = _kcm(["graph", str(CATALOGUE / "rrrp.yaml")], stdout=full,
                 stderr=subprocess.PIPE)
    assert r.returncode == 2, r.stderr
    assert r.stderr == "kcm: cannot write the output: no space left (stdout is full)\n"


@pytest.mark.parametrize("delay", [0.0, 0.02, 0.05, 0.1, 0.3, 1.5, 3.0])
def test_ctrl_c_at_any_moment_is_one_line_and_130(delay, long_file):
    """From kcm's first import on, SIGINT is `kcm: interrupted` and 130, never a traceback.
    Before that, during CPython's own start-up (tens of ms; longer on a loaded machine),
    the interpreter itself ends: by the signal, or with its "init_import_site" message."""
    p = subprocess.Popen([sys.executable, "-m", "kcm_cli.cli", "grashof", long_file],
                         stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    if delay < 1.5 and (p.returncode == -signal.SIGINT or "init_import_site" in err):
        return  # CPython's own start-up, before any of kcm runs: not kcm's to handle
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert p.returncode == 130 and err == "kcm: interrupted\n", (p.returncode, err)


@pytest.mark.slow
@pytest.mark.parametrize("path", sorted(CATALOGUE.glob("*.yaml")), ids=lambda p: p.name)
def test_witnesses_are_byte_identical_run_to_run(path):
    """`grashof --witness --format json`, three fresh interpreters each: one hash."""
    outs = set()
    for _ in range(3):
        r = _kcm(["grashof", str(path), "--witness", "--format", "json"],
                 env=dict(os.environ, PYTHONHASHSEED="0"))
        assert r.returncode in (0, 3), r.stderr
        outs.add(r.stdout)
    assert len(outs) == 1
