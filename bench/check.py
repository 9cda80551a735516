#!/usr/bin/env python
"""`kcm check` timings against `python -c "import sympy"`, in one paired run.

    python bench/check.py [--runs N] [--json FILE] [FILE ...]   # default: mechanisms/3rpr.yaml

Each round runs an `import sympy` and right after it `kcm check FILE` (the same interpreter
as `kcm`), so each ratio is taken under the load of that moment; the table gives the median
wall time, the median of the per-pair ratios, and the CPU time (user + system) of one more
run of each, which a loaded machine disturbs less than the wall clock. Target (issue 9):
`kcm check mechanisms/3rpr.yaml` within about 3 s.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys

import kcmcli
import machine
import mdtable
import timing

DEFAULT = ("mechanisms/3rpr.yaml",)
TARGET = ("mechanisms/3rpr.yaml", 3.0)  # issue 9: about 3 s


def cpu_seconds(cmd) -> float:
    """User + system CPU time of one run of `cmd` (and its children)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(list(cmd), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def measure(kcm, files, runs: int, timeout: float = 600.0) -> dict:
    cmds = {f"kcm check {f}": list(kcm) + ["check", f] for f in files}
    paired = timing.paired_rounds(cmds, runs, timeout, baseline=kcmcli.import_sympy(kcm),
                                  accept=(0, 1))
    out = {}
    for label, p in paired.items():
        r = p.as_dict()
        r["cpu"] = round(cpu_seconds(cmds[label]), 3)
        r["cpu_import_sympy"] = round(cpu_seconds(kcmcli.import_sympy(kcm)), 3)
        out[label] = r
    return out


def render(results: dict) -> str:
    rows = []
    for label, r in results.items():
        rows.append([label, mdtable.seconds(r["seconds"]) or r["status"],
                     mdtable.seconds(r["baseline"]), mdtable.ratio(r["ratio"]),
                     f"{r['cpu']:.2f} s", f"{r['cpu_import_sympy']:.2f} s", len(r["runs"])])
    out = [mdtable.table(["command", "wall (median)", "import sympy (median, paired)",
                          "× import sympy (median of pairs)", "CPU (one run)",
                          "CPU of import sympy", "pairs"], rows)]
    label, limit = f"kcm check {TARGET[0]}", TARGET[1]
    r = results.get(label)
    if r is not None and r["seconds"] is not None:
        out.append(f"\n`{label}`: {r['seconds']:.2f} s wall (median), {r['cpu']:.2f} s CPU — "
                   f"target about {limit:g} s {'met' if r['seconds'] <= limit else 'NOT met'} "
                   "on this machine at this load.")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=3, help="pairs per file (default 3)")
    ap.add_argument("--json", metavar="FILE", help="also write every number to FILE")
    ap.add_argument("files", nargs="*", default=list(DEFAULT))
    args = ap.parse_args(argv)
    kcm, how = kcmcli.command()
    facts = machine.facts(kcmcli.interpreter(kcm))
    print(f"{kcmcli.which(kcm, how)}; {args.runs} rounds", flush=True)
    results = measure(kcm, args.files, args.runs)
    facts = machine.finish(facts)
    print(machine.header(facts) + "\n")
    print(render(results))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"machine": facts, "check": results}, f, indent=2)
            f.write("\n")
    return 0 if all(r["status"] == "ok" for r in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
