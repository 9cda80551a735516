"""`kcm check --designs`: throughput of the design batch on the four-bar, single-process
and with --workers 2, and whether the outputs are byte-identical (issue 10).

    python bench/designs.py                  # 100 000 designs, 3 rounds (about 1 min)
    python bench/designs.py --n 20000 --rounds 1

Two numbers per setting: the batch itself (`numeric.batch.check_designs`, in-process,
the conditions compiled once: what "designs per second" means) and the whole command
(`kcm check FILE --designs CSV`: start-up, analysis, CSV in and out included). The designs
are drawn uniformly in [0.5, 5]^4 with a fixed seed. Timings go here and in the notes,
never into tests.
"""
from __future__ import annotations

import argparse
import hashlib
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
FOURBAR = ROOT / "mechanisms" / "fourbar.yaml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100000)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)

    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.numeric.batch import check_designs
    from kcm_cli.report import render
    from kcm_cli.singular.analyse import analyse

    rng = np.random.default_rng(0)
    X = rng.uniform(0.5, 5.0, (args.n, 4))
    mech = load_mechanism(FOURBAR)
    an = analyse(mech)
    check_designs(mech, an, X[:10])  # compile the walls once, as the command does
    print(f"machine: {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; "
          f"{args.n} four-bar designs")
    for workers in (1, 2):
        times = []
        for _ in range(args.rounds):
            t = time.perf_counter()
            b = check_designs(mech, an, X, workers=workers)
            times.append(time.perf_counter() - t)
        t = time.perf_counter()
        render("designs", "text", b)
        t_csv = time.perf_counter() - t
        med = statistics.median(times)
        print(f"batch, --workers {workers}: median {med:.3f} s of {args.rounds} = "
              f"{args.n / med:,.0f} designs/s (CSV text {t_csv:.2f} s)")
    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp) / "designs.csv"
        np.savetxt(csv, X, delimiter=",", header="l1,l2,l3,l4", comments="", fmt="%.6f")
        digests = {}
        for workers in (1, 2):
            cmd = [sys.executable, "-m", "kcm_cli.cli", "check", str(FOURBAR), "--designs",
                   str(csv), "--workers", str(workers)]
            t = time.perf_counter()
            run = subprocess.run(cmd, capture_output=True, cwd=ROOT)
            wall = time.perf_counter() - t
            digests[workers] = hashlib.sha256(run.stdout).hexdigest()
            print(f"kcm check --designs ({args.n} rows) --workers {workers}: {wall:.2f} s "
                  f"wall = {args.n / wall:,.0f} designs/s, exit {run.returncode}, "
                  f"sha256 {digests[workers][:16]}")
        same = digests[1] == digests[2]
        print("outputs identical for 1 and 2 workers:", same)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
