"""The kcm command line as benchmarks call it: which command, which interpreter, and what
`kcm grashof --format json` said (counts, not the conditions themselves).

Parent side: runs kcm only as a subprocess, never imports it.
"""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path
from typing import List, Sequence, Tuple

import timing

ROOT = timing.ROOT
MECHANISMS = ROOT / "mechanisms"


def command() -> Tuple[List[str], str]:
    """(argv prefix, how to print it): `kcm` on PATH, else `python -m kcm_cli.cli`."""
    exe = shutil.which("kcm")
    if exe:
        return [exe], "kcm"
    return [sys.executable, "-m", "kcm_cli.cli"], "python -m kcm_cli.cli"


def interpreter(kcm: Sequence[str]) -> str:
    """The Python that runs `kcm` (its script's #! line), for a like-for-like baseline."""
    if kcm[0] == sys.executable:
        return sys.executable
    try:
        first = Path(kcm[0]).read_bytes()[:256].split(b"\n", 1)[0].decode()
    except (OSError, UnicodeDecodeError):
        return sys.executable
    return first[2:].strip().split()[0] if first.startswith("#!") else sys.executable


def import_sympy(kcm: Sequence[str]) -> Tuple[str, ...]:
    """`python -c "import sympy"` with kcm's own interpreter: the paired baseline."""
    return (interpreter(kcm), "-c", "import sympy")


def where_kcm_cli(kcm: Sequence[str]) -> str:
    """The directory kcm_cli is imported from by kcm's interpreter (should be this checkout)."""
    res = timing.run([interpreter(kcm), "-c",
                      "import kcm_cli, os; print(os.path.dirname(os.path.dirname("
                      "os.path.abspath(kcm_cli.__file__))))"], 60)
    return res.stdout.strip() if res.ok else "?"


def which(kcm: Sequence[str], how: str) -> str:
    """"kcm via `kcm`, kcm_cli from DIR", with a warning when DIR is not this checkout."""
    where = where_kcm_cli(kcm)
    warn = "" if where == str(ROOT) else f" — warning: not this checkout ({ROOT})"
    return f"kcm via `{how}`, kcm_cli from {where}{warn}"


def has(kcm: Sequence[str], subcommand: str) -> bool:
    return timing.run(list(kcm) + [subcommand, "--help"], 60).ok


def grashof_summary(stdout: str) -> dict:
    """Counts from `kcm grashof --format json`; `factor_list` holds the corank-1 factors
    listed and those dropped by the assumptions (an elimination finds both)."""
    try:
        data = json.loads(stdout)
        conds = data.get("conditions", [])
        c1 = [c for c in conds if c.get("corank") == 1]
        dropped = [d["factor"] if isinstance(d, dict) else d
                   for c in c1 for d in (c.get("dropped") or [])]
        listed = [f for c in c1 for f in (c.get("factors") or [])]
        return {"conditions": len(conds), "corank1": len(c1), "factors": len(listed),
                "dropped": len(dropped), "factor_list": listed + dropped,
                "implicit": sum(1 for c in conds if c.get("system")),
                "corank2": sum(1 for c in conds if (c.get("corank") or 0) >= 2),
                "complete": data.get("complete")}
    except (ValueError, AttributeError, TypeError, KeyError) as e:
        return {"parse_error": str(e)}


def grashof(kcm: Sequence[str], path, runs: int, timeout: float) -> dict:
    """`kcm grashof FILE --format json --timeout T`, `runs` times, each paired with an
    `import sympy` run; the median, the ratio and the summary of the last run."""
    cmd = list(kcm) + ["grashof", str(path), "--format", "json", "--timeout", str(timeout)]
    p = timing.paired(cmd, runs, timeout + 30, baseline=import_sympy(kcm))
    out = {"command": " ".join(["kcm"] + cmd[len(kcm):]), **p.as_dict()}
    last = p.last
    if last.timed_out:
        return dict(out, status="timeout", seconds=timeout + 30)
    if not last.ok:  # exit 3: kcm's own budget ran out
        out.update(status="timeout" if last.exit == 3 else "error", exit=last.exit)
        return dict(out, seconds=last.wall) if last.exit == 3 else out
    return dict(out, **grashof_summary(last.stdout))
