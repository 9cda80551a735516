#!/usr/bin/env python
"""Issue 9 (symbolic half): `kcm grashof` on multi-loop mechanisms, paired with
`python -c "import sympy"`.

    python bench/issue9.py [--runs N] [--only six-bars|chains|bent|seven] [--chains 1-10]
                           [--json FILE]

Families: the literature six-bars (tests/literature/*.yaml), chains of m four-bar loops
(tests/strategies.py chained_fourbars(m), m = 1…10: the growth table, with the supports
found and the partial supports the search visited), the 6R loop with r
bent arms (tests/literature/generate.py bent_6r(r), r = 0…6) and the 7R loop with links off
the x axis under `--timeout 2` (issue 12 item 1: exit 3, on time). Each kcm run comes right
after an `import sympy` run; the table gives medians and the median per-pair ratio, and for
the chains the number of corank-1 conditions (the expected m + m(m−1)/2) and of implicit
ones. Generated files go to a temporary directory. A full run takes several minutes on a
loaded machine: never part of the tests.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import kcmcli
import timing

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "tests" / "literature"))

SIX_BARS = ("watt1", "watt2", "stephenson1", "stephenson2", "stephenson3")


def files(which, tmp: Path, ms=range(1, 9)):
    """(label, path, extra kcm arguments) of one family."""
    from strategies import chained_fourbars  # noqa: E402
    import generate  # noqa: E402

    if which == "six-bars":
        return [(n, ROOT / "tests" / "literature" / f"{n}.yaml", []) for n in SIX_BARS]
    if which == "chains":
        out = []
        for m in ms:
            p = tmp / f"chain{m}.yaml"
            p.write_text(chained_fourbars(m))
            out.append((f"chain m={m}", p, []))
        return out
    if which == "bent":
        out = []
        for r in range(7):
            p = tmp / f"bent{r}.yaml"
            p.write_text(generate.bent_6r(r))
            out.append((f"6R r={r}", p, []))
        return out
    p = tmp / "seven.yaml"
    joints = "\n".join(f"  - {{name: J{i}, type: R, links: [b{i % 7}, b{i - 1}], "
                       f"points: [[0, 0], [{i}, 1]]}}" for i in range(1, 8))
    p.write_text("name: 7R off axis\nlinks: [b0, b1, b2, b3, b4, b5, b6]\nbase: b0\n"
                 "joints:\n" + joints + "\n")
    return [("7R off axis --timeout 2", p, ["--timeout", "2"])]


def counts(kcm, path: Path, extra):
    out = subprocess.run(list(kcm) + ["grashof", str(path), "--format", "json"] + extra,
                         capture_output=True, text=True, timeout=600)
    try:
        d = json.loads(out.stdout)
    except ValueError:
        return None
    c1 = [c for c in d["conditions"] if c["corank"] == 1]
    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.singular.supports import search_supports

    s = search_supports(load_mechanism(path))
    return {"corank1": len(c1), "implicit": sum(1 for c in c1 if c["system"]),
            "supports": len(s.supports), "visited": s.visited, "complete": d["complete"],
            "corank2": len(d["conditions"]) - len(c1),
            "longest factor": max((len(f) for c in c1 for f in c["factors"]), default=0)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--only", action="append",
                    choices=["six-bars", "chains", "bent", "seven"])
    ap.add_argument("--chains", default="1-10", help="m range of the chains, e.g. 1-4")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    kcm, _ = kcmcli.command()
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for which in args.only or ["six-bars", "chains", "bent", "seven"]:
            lo, hi = (int(x) for x in args.chains.split("-"))
            for label, path, extra in files(which, Path(tmp), range(lo, hi + 1)):
                cmd = list(kcm) + ["grashof", str(path), "--format", "json"] + extra
                p = timing.paired(cmd, args.runs, 600, baseline=kcmcli.import_sympy(kcm),
                                  accept=(0, 3) if extra else (0,))
                r = p.as_dict()
                r.update(counts(kcm, path, extra) or {})
                results[label] = r
                secs = f"{r['seconds']:.2f} s" if r.get("seconds") else r.get("status")
                ratio = f"{r['ratio']:.2f}" if r.get("ratio") else "-"
                print(f"{label:28s} {secs:>9}  × import sympy {ratio:>5}  "
                      + ", ".join(f"{k} {r[k]}" for k in ("corank1", "implicit", "corank2",
                                                            "longest factor", "supports",
                                                            "visited", "complete") if k in r),
                      flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
