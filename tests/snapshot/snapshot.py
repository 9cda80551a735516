"""Every command's output on every catalogue and corpus file, for the reorganisation check.

`python tests/snapshot/snapshot.py --write` records, for each file of `mechanisms/`,
`tests/corpus/` and `tests/bad/`, the exit status, stdout and stderr of every reporting
command in every format into `tests/snapshot/golden/<dir>__<stem>.txt`;
`test_snapshot.py` reruns them and compares byte for byte. Runs are forked children of one
warm interpreter (`clirun.run_forked_many`), two at a time, each killed past `TIMEOUT`.

What is left out, and why: commands whose output holds times (`--crosscheck`), pictures
(only the `wrote ...` line of `draw`/`cspace` is kept, not the image), the HTML report, and
`--witness` on the mechanisms whose witness search is not yet run-to-run deterministic,
and `check` where it runs into its time budget (`SLOW_CHECK`).
"""
from __future__ import annotations

import argparse
import difflib
import sys
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from clirun import run_forked_many  # noqa: E402

GOLDEN = HERE / "golden"
TIMEOUT = 900.0
OUT = "/tmp/kcm-snapshot-out"
FORMATS3 = ("text", "json", "latex")
WITNESS = ("rrrp", "fourbar", "slider_crank", "fivebar")  # deterministic witness searches
# `check` runs into its time budget here, so its output depends on the machine's speed.
SLOW_CHECK = ("big_chained_fourbars_6",)
JACOBIAN_AT = {
    "rrrp": ["--reduced", "--at", "theta_link1=pi/2,theta_link2=pi/2", "--set", "d3=4.5"],
    "fourbar": ["--at", "theta_crank=0.3"],
}


def files() -> List[Path]:
    out = []
    for d in ("mechanisms", "tests/corpus", "tests/bad"):
        out += sorted((ROOT / d).glob("*.yaml"))
    return out


def commands(path: Path) -> List[List[str]]:
    """The argv lists run on one file (paths relative to the repository)."""
    f = str(path.relative_to(ROOT))
    if path.parent.name == "bad":
        return [["equations", f], ["graph", f, "--format", "json"]]
    out: List[List[str]] = [["graph", f], ["graph", f, "--format", "json"]]
    for cmd in (["equations"], ["jacobian"], ["jacobian", "--reduced"], ["grashof"],
                ["singular"], ["analyze"]):
        for fmt in FORMATS3:
            out.append(cmd[:1] + [f] + cmd[1:] + ["--format", fmt, "--timeout", "600"]
                       if cmd[0] in ("grashof", "singular", "analyze")
                       else cmd[:1] + [f] + cmd[1:] + ["--format", fmt])
    out.append(["equations", f, "--simplify"])
    for fmt in ("text", "json"):
        if path.stem not in SLOW_CHECK:
            out.append(["check", f, "--format", fmt, "--timeout", "600"])
        out.append(["assemble", f, "--format", fmt, "--timeout", "600"])
        out.append(["cspace", f, "-o", f"{OUT}.png", "--format", fmt, "--timeout", "600"])
    out.append(["draw", f, "-o", f"{OUT}.png", "--timeout", "600"])
    if path.stem in WITNESS and path.parent.name == "mechanisms":
        out.append(["grashof", f, "--witness", "--format", "json", "--timeout", "600"])
        out.append(["singular", f, "--witness", "--timeout", "600"])
    if path.stem in JACOBIAN_AT and path.parent.name == "mechanisms":
        for fmt in ("text", "json"):
            out.append(["jacobian", f, *JACOBIAN_AT[path.stem], "--format", fmt])
    return out


def parse(text: str) -> Dict[str, Tuple[str, str, str]]:
    """A recorded file back into {argv: (status, stdout, stderr)}."""
    out = {}
    for part in text.split("=== kcm ")[1:]:
        argv, rest = part.split("\n--- status ", 1)
        status, rest = rest.split("\n--- stdout\n", 1)
        stdout, stderr = rest.rsplit("--- stderr\n", 1)
        out[argv] = (status, stdout, stderr)
    return out


def json_layout_only(old: str, new: str) -> List[str]:
    """The commands of two recordings that differ only in JSON layout (same parsed JSON,
    same status and stderr); [] when some other difference exists (None)."""
    import json

    a, b = parse(old), parse(new)
    if a.keys() != b.keys():
        return None
    layout = []
    for argv in a:
        if a[argv] == b[argv]:
            continue
        (sa, oa, ea), (sb, ob, eb) = a[argv], b[argv]
        try:
            same = sa == sb and ea == eb and json.loads(oa) == json.loads(ob)
        except ValueError:
            same = False
        if not same:
            return None
        layout.append(argv)
    return layout


def golden_name(path: Path) -> str:
    return f"{path.parent.name}__{path.stem}.txt"


def record(runs) -> str:
    parts = []
    for r in runs:
        status = "KILLED" if r.timed_out else r.status
        parts.append(f"=== kcm {' '.join(r.argv)}\n--- status {status}\n--- stdout\n"
                     f"{r.stdout}--- stderr\n{r.stderr}")
    return "".join(parts)


def run_file(path: Path, parallel: int = 2, times: bool = False) -> str:
    jobs = [(argv, str(ROOT)) for argv in commands(path)]
    runs = run_forked_many(jobs, TIMEOUT, parallel=parallel)
    if times:
        for r in runs:
            print(f"{r.seconds:7.2f} s  kcm {' '.join(r.argv)}", file=sys.stderr)
    return record(runs)


def main(argv: Sequence[str] = ()) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="(re)write the golden files")
    ap.add_argument("--only", action="append", default=[], help="file stem(s)")
    ap.add_argument("--times", action="store_true", help="print each run's wall time")
    ap.add_argument("--json-layout", action="store_true",
                    help="accept JSON outputs whose parsed value is unchanged (and say which);"
                         " with --write, rewrite only files whose changes are all of that kind")
    args = ap.parse_args(argv)
    GOLDEN.mkdir(exist_ok=True)
    bad = 0
    for path in files():
        if args.only and path.stem not in args.only:
            continue
        text = run_file(path, times=args.times)
        target = GOLDEN / golden_name(path)
        if args.write and args.json_layout:  # accept layout-only changes, nothing else
            old = target.read_text() if target.exists() else ""
            layout = json_layout_only(old, text) if old != text else []
            if layout is None:
                bad += 1
                print(f"not written (more than JSON layout changed): {target.name}")
            elif layout:
                target.write_text(text)
                print(f"wrote {target.relative_to(ROOT)} (JSON layout: {len(layout)} runs)")
        elif args.write:
            target.write_text(text)
            print(f"wrote {target.relative_to(ROOT)}")
        else:
            old = target.read_text() if target.exists() else ""
            if old != text and args.json_layout:
                layout = json_layout_only(old, text)
                if layout is not None:
                    for argv in layout:
                        print(f"JSON layout only: kcm {argv}")
                    continue
            if old != text:
                bad += 1
                sys.stdout.writelines(difflib.unified_diff(
                    old.splitlines(True), text.splitlines(True), str(target), "now", n=1))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
