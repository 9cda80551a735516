"""Running `kcm` the way a user does: `kcm(capsys, ...)` for the command tests; for the
robustness tests (test_fuzz, test_degenerate, test_determinism) in-process for speed, in a
forked child for hard limits, or as a real subprocess for what only a fresh interpreter
shows (tracebacks, PYTHONHASHSEED).

Every runner returns a `Run` (status, stdout, stderr, seconds, timed_out); `problems(run)`
lists what breaks kcm's promises on bad input (FORMAT.md statuses, one-line located errors,
no traceback), so that every test states the same promises the same way.
"""
from __future__ import annotations

import contextlib
import io
import os
import re
import resource
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from paths import CATALOGUE, CORPUS, ROOT  # noqa: F401  (re-exported)

STATUSES = (0, 1, 2, 3)
# `FILE:LINE:COL: path: reason` (loader.py); the path never holds whitespace.
LOCATED = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<path>\S+): (?P<reason>\S.*)$")
GiB = 1 << 30


@dataclass
class Run:
    argv: List[str]
    status: Optional[int]  # None when killed for running over time
    stdout: str
    stderr: str
    seconds: float
    timed_out: bool = False

    def __str__(self):
        return (f"kcm {' '.join(self.argv)} → status {self.status} in {self.seconds:.2f} s"
                f"{' (KILLED: over time)' if self.timed_out else ''}\n"
                f"--- stderr ---\n{self.stderr[-3000:]}\n--- stdout ---\n{self.stdout[:1500]}")


def _register():
    from kcm_cli import cli

    if not cli.main_group.commands:
        cli._register()
    return cli


def kcm(capsys, *args) -> Tuple[int, str, str]:
    """(exit status, stdout, stderr) of `kcm ARGS` run in this process, its output captured
    by pytest's `capsys` (the runner of the tests/cli and tests/numeric command tests)."""
    import pytest

    from kcm_cli import cli

    with pytest.raises(SystemExit) as e:
        cli.main(list(args))
    out, err = capsys.readouterr()
    return e.value.code, out, err


def run_inprocess(argv: Sequence[str]) -> Run:
    """`kcm ARGV` through `kcm_cli.cli.main`, the console script's entry point.

    Any exception other than SystemExit would be a traceback for a user: it is caught and
    put in stderr as one, so `problems` reports it like the subprocess runners do.
    """
    cli = _register()
    out, err = io.StringIO(), io.StringIO()
    start = time.monotonic()
    status: Optional[int] = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            cli.main(list(argv))
            status = 0
        except SystemExit as e:
            status = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        except BaseException:  # noqa: BLE001 - what a user would see as a traceback
            err.write(traceback.format_exc())
            status = 1
    return Run(list(argv), status, out.getvalue(), err.getvalue(), time.monotonic() - start)


def _vm_size() -> int:
    """Virtual memory of this process in bytes (Linux), 0 when unknown."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def _start_child(argv, cwd, memory, tmp):
    """Fork a child running `kcm ARGV` with stdout/stderr to files in `tmp`; its pid."""
    cli = _register()
    out_path, err_path = os.path.join(tmp, "out"), os.path.join(tmp, "err")
    limit = _vm_size() + memory
    pid = os.fork()
    if pid == 0:  # the child: never returns
        code = 1
        try:
            if cwd:
                os.chdir(cwd)
            fd_out = os.open(out_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            fd_err = os.open(err_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(fd_out, 1)
            os.dup2(fd_err, 2)
            sys.stdout = io.TextIOWrapper(os.fdopen(1, "wb", closefd=False), "utf-8")
            sys.stderr = io.TextIOWrapper(os.fdopen(2, "wb", closefd=False), "utf-8")
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
            try:
                cli.main(list(argv))
                code = 0
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
            except BaseException:  # noqa: BLE001
                sys.stderr.write(traceback.format_exc())
                code = 1
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)
    return pid


def _read(path: str) -> str:
    return Path(path).read_text(errors="replace") if os.path.exists(path) else ""


def run_forked_many(jobs: Sequence[Tuple[Sequence[str], Optional[str]]], timeout: float,
                    parallel: int = 2, memory: int = 2 * GiB) -> List[Run]:
    """`kcm ARGV` for each (argv, cwd) of `jobs` in forked children of this (already warm)
    interpreter, `parallel` at a time; the runs in the order of `jobs`.

    Each child gets a hard wall-clock limit (killed after `timeout` s: a hang shows as
    `timed_out`) and an address-space limit of `memory` bytes above what the parent already
    maps (RLIMIT_AS), so a runaway allocation fails in the child, not the machine. A child
    costs milliseconds where a fresh `kcm` process costs a second of imports.
    """
    results: List[Optional[Run]] = [None] * len(jobs)
    with tempfile.TemporaryDirectory(prefix="kcm-run-") as tmp:
        pending = list(enumerate(jobs))
        running: Dict[int, Tuple[int, float, str]] = {}  # pid: (index, start, dir)
        while pending or running:
            while pending and len(running) < parallel:
                i, (argv, cwd) = pending.pop(0)
                d = os.path.join(tmp, str(i))
                os.mkdir(d)
                running[_start_child(argv, cwd, memory, d)] = (i, time.monotonic(), d)
            for pid, (i, start, d) in list(running.items()):
                done, raw = os.waitpid(pid, os.WNOHANG)
                over = not done and time.monotonic() - start > timeout
                if over:
                    os.kill(pid, signal.SIGKILL)
                    os.waitpid(pid, 0)
                if done or over:
                    argv = list(jobs[i][0])
                    status = None if over else os.waitstatus_to_exitcode(raw)
                    results[i] = Run(argv, status, _read(os.path.join(d, "out")),
                                     _read(os.path.join(d, "err")),
                                     time.monotonic() - start, over)
                    del running[pid]
            time.sleep(0.002)
    return results  # type: ignore[return-value]


def run_forked(argv: Sequence[str], timeout: float, cwd: Optional[str] = None,
               memory: int = 2 * GiB) -> Run:
    """One `kcm ARGV` in a forked child (see `run_forked_many`)."""
    return run_forked_many([(argv, cwd)], timeout, parallel=1, memory=memory)[0]


def run_subprocess(argv: Sequence[str], timeout: float, cwd: Optional[str] = None,
                   env: Optional[dict] = None, memory: Optional[int] = 2 * GiB) -> Run:
    """`python -m kcm_cli.cli ARGV` in a fresh interpreter, with RLIMIT_AS = `memory`."""
    def limit():
        if memory:
            resource.setrlimit(resource.RLIMIT_AS, (memory, memory))

    full_env = dict(os.environ)
    full_env.update(env or {})
    start = time.monotonic()
    try:
        r = subprocess.run([sys.executable, "-m", "kcm_cli.cli", *argv], capture_output=True,
                           text=True, timeout=timeout, cwd=cwd, env=full_env,
                           preexec_fn=limit)
    except subprocess.TimeoutExpired as e:
        text = lambda b: b.decode(errors="replace") if isinstance(b, bytes) else (b or "")
        return Run(list(argv), None, text(e.stdout), text(e.stderr),
                   time.monotonic() - start, True)
    return Run(list(argv), r.returncode, r.stdout, r.stderr, time.monotonic() - start)


def problems(run: Run, located: bool = True) -> List[str]:
    """What in `run` breaks kcm's promises; [] when it keeps them all.

    - it finished (no hang) with a status in {0, 1, 2, 3};
    - no traceback on stderr, and no "internal error" (a crash behind cli.py's guard);
    - status 2 has a reason on stderr, and with `located` (bad *files*), every stderr
      line is `FILE:LINE:COL: path: reason`;
    - `--format json` with status 0 or 3 prints one JSON object on stdout.
    """
    found = []
    if run.timed_out:
        found.append(f"did not finish in time ({run.seconds:.1f} s)")
        return found
    if run.status not in STATUSES:
        found.append(f"exit status {run.status} not in {STATUSES}")
    if "Traceback" in run.stderr:
        found.append("a traceback on stderr")
    if "internal error" in run.stderr:  # cli.py's last-resort guard: a crash all the same
        found.append("an internal error (a crash caught by the last-resort guard)")
    if run.status == 2:
        lines = [l for l in run.stderr.splitlines() if l.strip()]
        if not lines:
            found.append("status 2 without a message")
        if located:
            bad = [l for l in lines if not LOCATED.match(l)]
            if bad:
                found.append(f"status 2 line not FILE:LINE:COL: path: reason: {bad[0]!r}")
    if "--format" in run.argv and run.argv[run.argv.index("--format") + 1] == "json" \
            and run.status in (0, 3) and run.stdout.strip():
        import json

        try:
            json.loads(run.stdout)
        except ValueError as err:
            found.append(f"--format json output is not one JSON object: {err}")
    return found
