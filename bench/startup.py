#!/usr/bin/env python
"""Start-up: short kcm commands against `python -c "import sympy"`, in one paired run.

    python bench/startup.py [--runs N] [--json FILE]      # 30-50 s with the default 7

Each round runs, for every command, an `import sympy` and right after it the command (the
same interpreter as `kcm`), so each ratio is taken under the load of that moment; the table
gives the medians and the median of the per-pair ratios. Target: `kcm grashof
mechanisms/rrrp.yaml` within 1.5× `import sympy`.
"""
from __future__ import annotations

import argparse
import json
import sys

import kcmcli
import machine
import mdtable
import timing

COMMANDS = ("grashof mechanisms/rrrp.yaml", "equations mechanisms/3rpr.yaml",
            "jacobian mechanisms/3rpr.yaml", "--help")
TARGET = ("grashof mechanisms/rrrp.yaml", 1.5)  # within 1.5× `import sympy`


def measure(kcm, runs: int, timeout: float = 120.0) -> dict:
    """{"kcm ARGS": Paired.as_dict()} for every command of COMMANDS, in alternating runs."""
    cmds = {f"kcm {c}": list(kcm) + c.split() for c in COMMANDS}
    paired = timing.paired_rounds(cmds, runs, timeout, baseline=kcmcli.import_sympy(kcm))
    return {label: p.as_dict() for label, p in paired.items()}


def render(results: dict) -> str:
    """The start-up table (Markdown) and the verdict on the target."""
    rows = []
    for label, r in results.items():
        spread = (f"{min(r['ratios']):.2f}–{max(r['ratios']):.2f}" if r["ratios"] else "")
        rows.append([label, mdtable.seconds(r["seconds"]) or r["status"],
                     mdtable.seconds(r["baseline"]), mdtable.ratio(r["ratio"]), spread,
                     len(r["runs"])])
    out = [mdtable.table(["command", "wall (median)", 'import sympy (median, paired)',
                          "× import sympy (median of pairs)", "range of pairs", "pairs"],
                         rows)]
    label, limit = f"kcm {TARGET[0]}", TARGET[1]
    r = results.get(label, {}).get("ratio")
    if r is not None:
        out.append(f"\n`{label}`: {r:.2f}× `import sympy` — target ≤ {limit}× "
                   f"{'met' if r <= limit else 'NOT met'}.")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=7, help="pairs per command (default 7)")
    ap.add_argument("--json", metavar="FILE", help="also write every number to FILE")
    args = ap.parse_args(argv)
    kcm, how = kcmcli.command()
    facts = machine.facts(kcmcli.interpreter(kcm))
    print(f"{kcmcli.which(kcm, how)}; {args.runs} rounds", flush=True)
    results = measure(kcm, args.runs)
    facts = machine.finish(facts)
    print(machine.header(facts) + "\n")
    print(render(results))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"machine": facts, "startup": results}, f, indent=2)
            f.write("\n")
    return 0 if all(r["status"] == "ok" for r in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
