"""Facts about the machine and the checkout, for the header of every results file.

Timings are only comparable with these next to them: the cores, the load average at the
start and the end (the machine is shared), the versions, the commit measured.
"""
from __future__ import annotations

import os
import platform
import shutil
import sys
import time
from pathlib import Path

import timing


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _first_line(cmd) -> str:
    res = timing.run(cmd, 60)
    lines = (res.stdout or res.stderr).strip().splitlines() if res.ok else []
    return lines[0] if lines else ""


def _git() -> str:
    head = _first_line(["git", "-C", str(timing.ROOT), "rev-parse", "--short", "HEAD"])
    dirty = timing.run(["git", "-C", str(timing.ROOT), "status", "--porcelain", "--",
                        "kcm_cli"], 30).stdout.strip()
    return (head or "?") + (" + uncommitted kcm_cli changes" if dirty else "")


def facts(python: str = sys.executable) -> dict:
    """Cores, CPU, versions (Python, sympy, Singular), git commit, date, load average."""
    singular = shutil.which("Singular")
    return {"nproc": os.cpu_count(), "cpu": _cpu(), "python": platform.python_version(),
            "sympy": _first_line([python, "-c", "import sympy; print(sympy.__version__)"]),
            "singular": _first_line([singular, "--version"]) or None if singular else None,
            "platform": platform.platform(), "git": _git(),
            "load_start": os.getloadavg(), "date": time.strftime("%Y-%m-%d %H:%M:%S %Z")}


def finish(facts_: dict) -> dict:
    """The same facts with the load average at the end."""
    return dict(facts_, load_end=os.getloadavg())


def header(m: dict) -> str:
    """One line: machine, versions, date, commit, load at the start and the end."""
    return (f"Machine: {m['nproc']} × {m['cpu']}; Python {m['python']}, sympy {m['sympy']}, "
            f"{m['singular'] or 'Singular not installed'}. {m['date']}; kcm at git {m['git']}; "
            f"load average {m['load_start'][0]:.2f} at the start, "
            f"{m.get('load_end', (float('nan'),))[0]:.2f} at the end.")
