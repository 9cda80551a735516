#!/usr/bin/env python
"""The worker subprocess: everything that imports sympy or kcm runs here, so that the parent
(run.py) can kill any computation at its time-out and measures nothing of its own.

    python bench/worker.py SPEC        SPEC: a JSON object, {"task": ..., ...}

Tasks:
  groebner         {"file", "variant", "charts"}: build the system, eliminate with sympy's
                   lex `groebner` chart by chart, factor.
  singular-script  {"file", "variant", "charts", "script"}: build the system, write the
                   Singular script to "script".
  compare          {"jobs": [{"file", "kcm", "charts"}, ...]}: per job, the union of the
                   charts' factor lists and whether it equals kcm's factors.

Protocol, one JSON object per line on stdout: {"ready": {system size}} once the set-up is
done (not timed); for groebner {"chart": k, "seconds": s} after each chart and
{"done": seconds} after the last (then factoring); {"result": {...}} at the end.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path


def say(obj) -> None:
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


def groebner(spec) -> dict:
    import sympy

    import factorsets
    import polysystems

    _, system = polysystems.build_system(spec["file"], spec["variant"])
    charts = system.charts(spec.get("charts", "all"))
    say({"ready": system.size()})
    t0 = time.perf_counter()
    bases = []
    for k, (eqs, elim) in enumerate(charts, 1):
        t = time.perf_counter()
        bases.append((sympy.groebner(eqs, *elim, *system.design, order="lex"), elim))
        say({"chart": k, "seconds": time.perf_counter() - t})
    say({"done": time.perf_counter() - t0})
    per_chart = [factorsets.ideal_factors([g for g in G.exprs if not g.free_symbols & set(elim)],
                                          system.design, system.relations)
                 for G, elim in bases]
    return {"chart_factors": per_chart, "all_designs": any(f is None for f in per_chart),
            "factors": factorsets.union(per_chart)}


def singular_script(spec) -> dict:
    import polysystems
    import singular_script as sing

    _, system = polysystems.build_system(spec["file"], spec["variant"])
    text, names = sing.script(system.charts(spec.get("charts", "all")), system.design,
                              system.relations)
    Path(spec["script"]).write_text(text)
    say({"ready": system.size()})
    return {"names": names}


def compare(spec) -> dict:
    import factorsets

    say({"ready": {}})
    answers = []
    for job in spec["jobs"]:
        try:
            found = factorsets.union(job["charts"])
            same = factorsets.same_as_kcm(job["file"], job.get("kcm"), found)
            answers.append({"factors": found, "same": same})
        except Exception as e:  # noqa: BLE001 - a comparison is a courtesy, never fatal
            answers.append({"factors": None, "same": None, "error": f"{type(e).__name__}: {e}"})
    return {"answers": answers}


TASKS = {"groebner": groebner, "singular-script": singular_script, "compare": compare}


def main(argv) -> int:
    spec = json.loads(argv[1])
    say({"result": TASKS[spec["task"]](spec)})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
