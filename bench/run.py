#!/usr/bin/env python
"""Benchmark: `kcm grashof` against what a user would try by hand, on the same systems.

    python bench/run.py [--quick] [--timeout S] [--only NAME] [--runs N] [--out DIR]

For each mechanism of the catalogue (`mechanisms/*.yaml`, read by kcm's own loader):
  * kcm: `kcm grashof FILE --format json` as a subprocess, each run paired with a
    `python -c "import sympy"` run (kcmcli.py, timing.py);
  * sympy `groebner` (lex) on the raw singularity system and on the presolved one, and
    Singular's `eliminate` on both where Singular is installed (polysystems.py,
    alternatives.py); for the 3-RPR also on one 2-RPR loop with one P-branch;
then growth: closed nR chains, n = 4 … 10, written on the fly (chainfiles.py); then the
start-up commands of startup.py. Finally one worker compares every factor set with kcm's.
Writes results.md (report.py) and results.json; see README.md for what each column means.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import alternatives
import chainfiles
import kcmcli
import machine
import mdtable
import report
import startup
import timing

BENCH = Path(__file__).resolve().parent
MECHANISMS = ("rrrp", "fourbar", "slider_crank", "fivebar", "3rpr", "3rrr")
LOOP_VARIANTS = {"3rpr": ("loop_raw", "loop_presolved")}  # Eq. 18: one loop, one branch
GROWTH = range(4, 11)
GROWTH_GROEBNER = (4, 5)  # sympy times out beyond


@dataclass(frozen=True)
class Settings:
    timeout: float
    runs: int
    growth_timeout: float
    growth_n: tuple
    names: tuple
    growth: bool
    startup: bool
    charts: str
    mode: str  # quick or full
    out: Optional[Path] = None  # where results.md / results.json go; None: nowhere


def settings(argv=None) -> Settings:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="small time-outs (10 s; 5 s in the growth table), 1 kcm run, n ≤ 7")
    ap.add_argument("--timeout", type=float, metavar="S",
                    help="time-out of each alternative and of kcm (default 120; quick 10)")
    ap.add_argument("--only", action="append", metavar="NAME",
                    help="only these (repeatable): " + ", ".join(MECHANISMS)
                         + ", growth, startup")
    ap.add_argument("--runs", type=int, help="kcm runs per median (default 3; quick 1)")
    ap.add_argument("--charts", choices=("all", "first"), default="all",
                    help="cokernel charts for the alternatives: all (complete, default) or "
                         "only λ1 = 1 (incomplete)")
    ap.add_argument("--no-growth", action="store_true", help="skip the nR-chain table")
    ap.add_argument("--out", metavar="DIR", type=Path,
                    help="write results.md and results.json into DIR (default: bench/ for a "
                         "complete full run; other runs write only when this is given)")
    ap.add_argument("--no-write", action="store_true", help="write no results files")
    a = ap.parse_args(argv)
    only = set(a.only or [])
    unknown = only - set(MECHANISMS) - {"growth", "startup"}
    if unknown:
        ap.error(f"--only: unknown {', '.join(sorted(unknown))}")
    complete = not (a.quick or only or a.no_growth or a.timeout or a.runs
                    or a.charts != "all")
    T = a.timeout or (10.0 if a.quick else 120.0)
    return Settings(
        timeout=T, runs=a.runs or (1 if a.quick else 3),
        growth_timeout=min(T, 5.0 if a.quick else 30.0),
        growth_n=tuple(n for n in GROWTH if n <= (7 if a.quick else 10)),
        names=tuple(m for m in MECHANISMS if not only or m in only),
        growth=not a.no_growth and (not only or "growth" in only),
        startup=not only or "startup" in only, charts=a.charts,
        mode="quick" if a.quick else "full",
        out=None if a.no_write else a.out or (BENCH if complete else None))


def alternatives_on(path, variants, s: Settings, tmp, label) -> dict:
    """sympy groebner and Singular on each variant of the file's system."""
    out = {}
    for v in variants:
        print(f"{label}: sympy groebner, Singular ({v}) ...", flush=True)
        out[f"groebner_{v}"] = alternatives.groebner(path, v, s.timeout, s.charts)
        out[f"singular_{v}"] = alternatives.singular(path, v, s.timeout, tmp, s.charts)
    return out


def progress(label, entry, timeout) -> None:
    print(f"   {label}: " + "; ".join(f"{key} {report.cell(r, timeout)}{report.factor_count(r)}"
                                      for key, r in entry.items() if isinstance(r, dict)),
          flush=True)


def bench_mechanism(name, kcm, s: Settings, tmp) -> dict:
    path = kcmcli.MECHANISMS / f"{name}.yaml"
    if not path.exists():
        print(f"{name}: missing (mechanisms/{name}.yaml)", flush=True)
        return {"source": f"mechanisms/{name}.yaml", "missing": "file not found"}
    print(f"{name}: kcm grashof ...", flush=True)
    entry = {"source": f"mechanisms/{name}.yaml",
             "kcm": kcmcli.grashof(kcm, path, s.runs, s.timeout)}
    variants = ("raw", "presolved") + LOOP_VARIANTS.get(name, ())
    entry.update(alternatives_on(path, variants, s, tmp, name))
    progress(name, entry, s.timeout)
    return entry


def bench_chain(n, kcm, s: Settings, tmp) -> dict:
    path = chainfiles.nr_chain(n, tmp)
    print(f"{n}R chain: kcm grashof ...", flush=True)
    g = {"expected_factors": 2 ** (n - 1), "file": path.name,
         "kcm": kcmcli.grashof(kcm, path, s.runs, s.timeout)}
    if n in GROWTH_GROEBNER:
        for v in ("raw", "presolved"):
            g[f"groebner_{v}"] = alternatives.groebner(path, v, s.growth_timeout, s.charts)
    g["singular_presolved"] = alternatives.singular(path, "presolved", s.growth_timeout, tmp,
                                                    s.charts)
    progress(f"{n}R", g, s.growth_timeout)
    return g


def compare_factors(results, tmp) -> None:
    """One worker unites every alternative's charts and compares with kcm's factors (after
    all timings, so that no comparison runs while something is timed)."""
    entries = [(e, timing.ROOT / e["source"]) for e in results["mechanisms"].values()
               if "kcm" in e]
    entries += [(g, Path(tmp) / g["file"]) for g in results["growth"].values()]
    jobs, targets = [], []
    for e, path in entries:
        k = e["kcm"]
        kcm_factors = None if k.get("implicit") else k.get("factor_list")
        for key, r in e.items():
            if key.startswith(("groebner_", "singular_")) and r.get("status") == "ok":
                loop = "loop" in key  # one loop is only part of the answer: not compared
                jobs.append({"file": str(path), "kcm": None if loop else kcm_factors,
                             "charts": r["chart_factors"]})
                targets.append(r)
    if not jobs:
        return
    print(f"comparing {len(jobs)} factor sets with kcm's ...", flush=True)
    for r, answer in zip(targets, alternatives.compare(jobs)):
        r["factors"] = answer["factors"]
        if answer["same"] is not None:
            r["same_factors_as_kcm"] = answer["same"]
        if answer.get("error"):
            r["compare_error"] = answer["error"]


def main(argv=None) -> int:
    s = settings(argv)
    tmp = tempfile.mkdtemp(prefix="kcm-bench-")
    try:
        return _run(s, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _run(s: Settings, tmp) -> int:
    kcm, how = kcmcli.command()
    facts = machine.facts(kcmcli.interpreter(kcm))
    print(f"machine: {facts['nproc']} × {facts['cpu']}; Python {facts['python']}, "
          f"sympy {facts['sympy']}, Singular: {facts['singular'] or 'not installed'}")
    print(f"time-out {s.timeout:g} s; {kcmcli.which(kcm, how)}", flush=True)
    if not kcmcli.has(kcm, "grashof"):
        print("warning: `kcm grashof --help` fails; the kcm column will show the error")
    runs = [timing.run(kcmcli.import_sympy(kcm), 120) for _ in range(3)]
    imp = timing.median([r.wall for r in runs if r.ok])
    print(f'python -c "import sympy": {mdtable.seconds(imp) or runs[-1].error_line()} '
          "(median of 3)", flush=True)
    results = {"machine": facts, "mode": s.mode,
               "timeout": s.timeout, "growth_timeout": s.growth_timeout, "charts": s.charts,
               "kcm_command": how, "runs": s.runs, "import_sympy": imp,
               "mechanisms": {name: bench_mechanism(name, kcm, s, tmp) for name in s.names},
               "growth": {}, "startup": {}}
    if s.growth:
        results["growth"] = {n: bench_chain(n, kcm, s, tmp) for n in s.growth_n}
    if s.startup:
        print("start-up (startup.py) ...", flush=True)
        results["startup"] = startup.measure(kcm, 3)
    results["machine"] = machine.finish(facts)
    compare_factors(results, tmp)
    md = report.render(results)
    print("\n" + md)
    if s.out is not None:
        s.out.mkdir(parents=True, exist_ok=True)
        (s.out / "results.md").write_text(md)
        (s.out / "results.json").write_text(json.dumps(results, indent=2, default=str) + "\n")
        print(f"\nwrote {s.out / 'results.md'} and {s.out / 'results.json'}")
    else:
        print("\n(results files not written: --out DIR to write them)")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        sys.exit(130)
