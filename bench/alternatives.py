"""What a user would try by hand on kcm's systems: sympy's `groebner` and Singular's
`eliminate`, each in a subprocess with a time-out and an address-space limit.

Parent side: never imports sympy or kcm. Results are plain dicts (they go to
results.json): "status" is ok, timeout, "setup timeout", oom, error or missing; "seconds"
the elimination alone (the set-up — loading, compiling, building the polynomials, writing
the Singular script — is not timed); the system's size; "chart_factors" per chart.
"""
from __future__ import annotations

import json
import os
import re
import selectors
import shutil
import sys
import tempfile
import time
from pathlib import Path

import timing

WORKER = Path(__file__).resolve().parent / "worker.py"
SETUP_TIMEOUT = 300.0  # building a system (untimed) may take this long
FACTOR_GRACE = 120.0  # factoring the eliminated ideals (untimed) after the last chart


class _Lines:
    """A child's stdout, line by line, each read with a deadline."""

    def __init__(self, proc):
        self.fd = proc.stdout.fileno()
        self.buf = b""
        self.sel = selectors.DefaultSelector()
        self.sel.register(proc.stdout, selectors.EVENT_READ)

    def next(self, deadline):
        """The next line; None when the deadline passed first, "" when the child closed stdout."""
        while b"\n" not in self.buf:
            left = deadline - time.perf_counter()
            if left <= 0 or not self.sel.select(timeout=left):
                return None
            chunk = os.read(self.fd, 65536)
            if not chunk:
                return ""
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return line.decode(errors="replace")


def _failure(proc, errors) -> dict:
    proc.wait(timeout=30)
    errors.seek(0)
    lines = errors.read().decode(errors="replace").strip().splitlines()
    last = lines[-1] if lines else f"exit {proc.returncode}"
    return {"status": "oom" if "MemoryError" in last else "error", "error": last}


def _follow(proc, lines, errors, timeout) -> dict:
    """Read the worker protocol (worker.py) with one deadline per phase."""
    info = {}
    phase, deadline = "setup", time.perf_counter() + SETUP_TIMEOUT
    while True:
        line = lines.next(deadline)
        if line is None:
            info.update(status="timeout" if phase == "run" else f"{phase} timeout",
                        seconds=timeout if phase == "run" else None)
            return info
        if line == "":
            return dict(info, **_failure(proc, errors))
        msg = json.loads(line)
        if "ready" in msg:
            info.update(msg["ready"])
            phase, deadline = "run", time.perf_counter() + timeout
        elif "chart" in msg:
            info.setdefault("chart_seconds", []).append(round(msg["seconds"], 3))
        elif "done" in msg:
            info["seconds"] = msg["done"]
            phase, deadline = "factor", time.perf_counter() + FACTOR_GRACE
        elif "result" in msg:
            return dict(info, status="ok", **msg["result"])


def worker(spec: dict, timeout: float) -> dict:
    """Run one worker task (worker.py) under timing's limits; `timeout` after "ready"."""
    with tempfile.TemporaryFile() as errors:  # a file, so that stderr can never fill a pipe
        proc = timing.spawn([sys.executable, str(WORKER), json.dumps(spec)],
                            memory=timing.MEMORY_LIMIT, stderr=errors)
        try:
            return _follow(proc, _Lines(proc), errors, timeout)
        finally:
            timing.kill(proc)


def groebner(path, variant: str, timeout: float, charts: str = "all") -> dict:
    """sympy's lex groebner on one variant of the file's system (polysystems.py)."""
    return worker({"task": "groebner", "file": str(path), "variant": variant,
                   "charts": charts}, timeout)


def _parse_singular(text: str, names: dict, charts: int) -> dict:
    back = lambda s: re.sub(r"\bp(\d+)\b", lambda k: names[f"p{k.group(1)}"], s)
    per_chart = []
    for k in range(1, charts + 1):
        if re.search(rf"^ZERO {k}$", text, re.M):
            per_chart.append(None)
        else:
            per_chart.append([back(f) for f in re.findall(rf"^FACTOR {k} (.*)$", text, re.M)])
    return {"seconds": int(re.search(r"ELIMINATE_MS (\d+)", text).group(1)) / 1000.0,
            "chart_factors": per_chart, "all_designs": any(f is None for f in per_chart),
            "chart_ms": [int(x) for x in re.findall(r"^CHART \d+ MS (\d+)$", text, re.M)]}


def singular(path, variant: str, timeout: float, tmp, charts: str = "all") -> dict:
    """`Singular -q --no-rc` on a script generated (untimed) by a worker; "seconds" is
    Singular's own time of `eliminate`, "wall" the whole process."""
    exe = shutil.which("Singular")
    if exe is None:
        return {"status": "missing", "error": "Singular not on PATH"}
    script = Path(tmp) / f"{Path(path).stem}-{variant}.sing"
    gen = worker({"task": "singular-script", "file": str(path), "variant": variant,
                  "charts": charts, "script": str(script)}, SETUP_TIMEOUT)
    if gen.get("status") != "ok":
        return gen
    names = gen.pop("names")
    res = timing.run([exe, "-q", "--no-rc", str(script)], timeout, memory=timing.MEMORY_LIMIT)
    out = dict(gen, wall=res.wall)
    if res.timed_out:
        return dict(out, status="timeout", seconds=timeout)
    if not res.ok or "ELIMINATE_MS" not in res.stdout or "END" not in res.stdout:
        return dict(out, status="error", error=res.error_line())
    n = gen.get("charts", 1) if charts == "all" else 1
    return dict(out, status="ok", **_parse_singular(res.stdout, names, n))


def compare(jobs: list, timeout: float = 600.0) -> list:
    """worker.py's compare task: per job {"factors": union, "same": bool or None}."""
    res = worker({"task": "compare", "jobs": jobs}, timeout)
    if res.get("status") != "ok":
        return [{"factors": None, "same": None, "error": res.get("error", res["status"])}
                for _ in jobs]
    return res["answers"]
