"""Issue 12: the hostile corpus with hard kills — every file ends within its --timeout
plus 2 s with status 0, 2 or 3, a located message for 2, no internal error, peak memory
under 1 GiB. Timings are measured here, never asserted in tests.

    python bench/robustness.py                  # tests/corpus/hostile_*.yaml, --timeout 2
    python bench/robustness.py --timeout 5 --only loop7r chain16r
    python bench/robustness.py --default        # no --timeout: the 300 s default budget

Runs the real `kcm` (its supervisor on) as subprocesses, one at a time; prints a markdown
table (file, command, status, wall s, peak RSS MiB, verdict) and exits 1 if any breaks a
promise. Wall time includes interpreter start-up; note the machine's load next to it.
"""
from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT / "tests" / "corpus"
LOCATED = re.compile(r"^.+?:\d+:\d+: \S+: \S.*$")
COMMANDS = (["graph"], ["analyze", "--format", "json"], ["grashof", "--format", "json"],
            ["check"], ["jacobian", "--reduced"])
BUDGETED = ("analyze", "grashof", "check")


def kcm():
    exe = shutil.which("kcm")
    return [exe] if exe else [sys.executable, "-m", "kcm_cli.cli"]


def run(argv, kill):
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    start = time.monotonic()
    try:
        r = subprocess.run(kcm() + argv, capture_output=True, text=True, timeout=kill)
        status, err = r.returncode, r.stderr
    except subprocess.TimeoutExpired:
        status, err = None, "KILLED"
    seconds = time.monotonic() - start
    peak = max(before, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss) / 1024
    return status, err, seconds, peak


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--timeout", type=float, default=2.0)
    ap.add_argument("--default", action="store_true", help="no --timeout (300 s budget)")
    ap.add_argument("--only", nargs="*", default=None, help="substrings of file names")
    args = ap.parse_args()
    files = sorted(CORPUS.glob("hostile_*.yaml"))
    if args.only:
        files = [f for f in files if any(s in f.name for s in args.only)]
    limit = 300.0 if args.default else args.timeout
    print(f"load average {os.getloadavg()[0]:.1f}; budget {limit:g} s; kcm = {' '.join(kcm())}")
    print("| file | command | status | wall s | peak MiB | verdict |\n|---|---|---|---|---|---|")
    bad = 0
    for f in files:
        for cmd in COMMANDS:
            argv = [cmd[0], str(f), *cmd[1:]]
            budgeted = cmd[0] in BUDGETED
            if budgeted and not args.default:
                argv += ["--timeout", f"{args.timeout:g}"]
            status, err, seconds, peak = run(argv, kill=(limit if budgeted else 300) + 60)
            lines = [l for l in err.splitlines() if l.strip()]
            problems = []
            if status not in (0, 1, 2, 3):
                problems.append(f"status {status}")
            if "Traceback" in err or "internal error" in err:
                problems.append("crash")
            if status == 2 and cmd[0] != "check" and not all(LOCATED.match(l) for l in lines):
                problems.append("not located")
            if budgeted and seconds > limit + 2:
                problems.append(f"over budget + 2 s")
            if peak > 1024:
                problems.append("over 1 GiB")
            bad += bool(problems)
            print(f"| {f.stem} | {cmd[0]} | {status} | {seconds:.2f} | {peak:.0f} | "
                  f"{'; '.join(problems) or 'ok'} |", flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
