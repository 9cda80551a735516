"""Timing external commands: the shared helper of every script in bench/.

Every command runs as a subprocess in a session (process group) of its own, so that a
time-out kills it with everything it started; it can get an address-space limit
(RLIMIT_AS), and its peak resident memory is read from the kernel when it is reaped. Timings
are wall-clock seconds from start to exit, Python start-up included.

    run(cmd, timeout, memory=None)       one run → Run (wall, exit, stdout, stderr, peak_mb)
    paired(cmd, runs, timeout)           each run right after a baseline run → Paired
    paired_rounds({label: cmd}, ...)     the same for several commands, interleaved by round
                                         (accept=(0, 1): exit statuses that are answers)
    median(values)                       None for no values
    spawn(cmd, ...) / kill(proc)         a child to talk to (see alternatives.py), killed by group

Paired runs exist because the machine is shared: the ratio to a baseline measured right
before (by default `python -c "import sympy"`) is comparable across runs and loads, the
absolute seconds are not. `Paired.ratio` is the median of the per-pair ratios.
"""
from __future__ import annotations

import atexit
import os
import resource
import select
import selectors
import signal
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Collection, Dict, List, Mapping, Optional, Sequence

ROOT = Path(__file__).resolve().parent.parent
MEMORY_LIMIT = 8 << 30  # bytes of address space for the alternatives (sympy, Singular)
IMPORT_SYMPY = (sys.executable, "-c", "import sympy")
_LIVE: set = set()  # children still running, killed on the way out


def median(values: Sequence[float]) -> Optional[float]:
    """The median, or None when there is nothing to take it of."""
    return statistics.median(values) if values else None


def _limit(memory: Optional[int]):
    if memory is None:
        return None

    def limit():  # runs in the child between fork and exec
        try:
            resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
        except (ValueError, OSError):
            pass
    return limit


def spawn(cmd: Sequence[str], memory: Optional[int] = None, cwd=None, env=None,
          stderr=subprocess.PIPE) -> subprocess.Popen:
    """Start `cmd` in a session of its own, stdin closed, stdout piped."""
    proc = subprocess.Popen(list(cmd), cwd=cwd or ROOT, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=stderr, start_new_session=True,
                            preexec_fn=_limit(memory))
    _LIVE.add(proc)
    return proc


def kill(proc: subprocess.Popen) -> None:
    """SIGKILL the child's whole process group, then reap it."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    if proc.returncode is None:
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
    _LIVE.discard(proc)


atexit.register(lambda: [kill(p) for p in list(_LIVE)])


@dataclass(frozen=True)
class Run:
    """One finished (or killed) run. `exit` is None when the time-out killed it."""

    cmd: tuple
    wall: float
    exit: Optional[int]
    stdout: str
    stderr: str
    peak_mb: Optional[float]  # peak resident set size of the child (and its waited children)

    @property
    def ok(self) -> bool:
        return self.exit == 0

    @property
    def timed_out(self) -> bool:
        return self.exit is None

    def error_line(self) -> str:
        """The last line of stderr (else stdout), or a description of how it ended."""
        lines = (self.stderr.strip() or self.stdout.strip()).splitlines()
        if lines:
            return lines[-1]
        return "killed at the time-out" if self.timed_out else f"exit {self.exit}"


def _read_until(proc, deadline) -> Dict[int, bytearray]:
    """Both pipes until end of file or the deadline (so neither pipe can fill and block)."""
    sel = selectors.DefaultSelector()
    out = {}
    for f in (proc.stdout, proc.stderr):
        if f is not None:
            sel.register(f, selectors.EVENT_READ)
            out[f.fileno()] = bytearray()
    while sel.get_map():
        left = deadline - time.perf_counter()
        if left <= 0:
            break
        for key, _ in sel.select(timeout=left):
            chunk = os.read(key.fd, 65536)
            if chunk:
                out[key.fd] += chunk
            else:
                sel.unregister(key.fileobj)
    sel.close()
    return out


def _reap(proc, deadline) -> Optional[resource.struct_rusage]:
    """Wait for the child until the deadline; its rusage, or None if it is still running.

    A pidfd (Linux ≥ 5.3) wakes us the moment it exits; elsewhere we poll every millisecond.
    """
    try:
        pidfd = os.pidfd_open(proc.pid)
    except (AttributeError, OSError):
        pidfd = None
    try:
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                proc.returncode = os.waitstatus_to_exitcode(status)
                return usage
            left = deadline - time.perf_counter()
            if left <= 0:
                return None
            if pidfd is None:
                time.sleep(min(left, 0.001))
            else:
                select.select([pidfd], [], [], left)
    finally:
        if pidfd is not None:
            os.close(pidfd)


def run(cmd: Sequence[str], timeout: float, memory: Optional[int] = None, cwd=None,
        env=None) -> Run:
    """Run `cmd` to its end or until `timeout` seconds have passed (then kill its group)."""
    t0 = time.perf_counter()
    proc = spawn(cmd, memory=memory, cwd=cwd, env=env)
    deadline = t0 + timeout
    pipes = _read_until(proc, deadline)
    usage = _reap(proc, deadline)
    wall = time.perf_counter() - t0
    killed = usage is None
    if killed:  # out of time: kill the group, then reap for the memory figure
        os.killpg(proc.pid, signal.SIGKILL)
        _, _, usage = os.wait4(proc.pid, 0)
        proc.returncode = -signal.SIGKILL
    _LIVE.discard(proc)
    stdout, stderr = (bytes(pipes[f.fileno()]).decode(errors="replace")
                      for f in (proc.stdout, proc.stderr))
    proc.stdout.close()
    proc.stderr.close()
    return Run(tuple(cmd), wall, None if killed else proc.returncode, stdout, stderr,
               usage.ru_maxrss / 1024.0)


@dataclass
class Paired:
    """Runs of a command, each right after a run of the baseline; stops at the first failure
    (an exit status not in `accept`, or the time-out)."""

    walls: List[float] = field(default_factory=list)
    baselines: List[float] = field(default_factory=list)  # the run before each of `walls`
    last: Optional[Run] = None  # the command's last run (the failed one, if any)
    accept: Collection[int] = (0,)  # exit statuses that count as an answer

    @property
    def ok(self) -> bool:
        return self.last is not None and self.last.exit in self.accept

    @property
    def seconds(self) -> Optional[float]:
        return median(self.walls)

    @property
    def baseline(self) -> Optional[float]:
        return median(self.baselines)

    @property
    def ratios(self) -> List[float]:
        return [w / b for w, b in zip(self.walls, self.baselines)]

    @property
    def ratio(self) -> Optional[float]:
        """Median of the per-pair ratios command / baseline."""
        return median(self.ratios)

    def as_dict(self) -> dict:
        return {"seconds": self.seconds, "baseline": self.baseline, "ratio": self.ratio,
                "runs": [round(w, 3) for w in self.walls],
                "baseline_runs": [round(b, 3) for b in self.baselines],
                "ratios": [round(r, 3) for r in self.ratios],
                "status": "ok" if self.ok else "timeout" if self.last and self.last.timed_out
                else "error",
                "error": None if self.ok or self.last is None else self.last.error_line()}


def paired_rounds(commands: Mapping[str, Sequence[str]], runs: int, timeout: float,
                  baseline: Sequence[str] = IMPORT_SYMPY,
                  accept: Collection[int] = (0,)) -> Dict[str, Paired]:
    """`runs` rounds; in each, every command (in order) right after a baseline run.

    Interleaving the commands spreads a change of machine load over all of them. A command
    that fails (exit status not in `accept`, or time-out) is not run again; its Paired says
    why.
    """
    out = {label: Paired(accept=tuple(accept)) for label in commands}
    for _ in range(runs):
        for label, cmd in commands.items():
            p = out[label]
            if p.last is not None and not p.ok:
                continue
            base = run(baseline, timeout)
            p.last = run(cmd, timeout)
            if p.ok and base.ok:
                p.walls.append(p.last.wall)
                p.baselines.append(base.wall)
    return out


def paired(cmd: Sequence[str], runs: int, timeout: float,
           baseline: Sequence[str] = IMPORT_SYMPY, accept: Collection[int] = (0,)) -> Paired:
    """`runs` runs of `cmd`, each right after a run of `baseline`."""
    return paired_rounds({"cmd": cmd}, runs, timeout, baseline, accept)["cmd"]
