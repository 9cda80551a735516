"""results.md of run.py: the catalogue table, the system sizes, the growth table, start-up.

Only formats what run.py measured (the dict that also goes to results.json).
"""
from __future__ import annotations

import machine
import mdtable
import startup

ALTERNATIVES = ("groebner_raw", "groebner_presolved", "singular_raw", "singular_presolved")
LOOP = ("groebner_loop_raw", "groebner_loop_presolved", "singular_loop_raw",
        "singular_loop_presolved")


def cell(r, timeout=None) -> str:
    """The time cell of one result: `0.012 s`, `> 10 s (timeout, 3/8 charts done)`, ..."""
    if r is None:
        return "—"
    status = r.get("status")
    if status == "ok":
        t = mdtable.seconds(r["seconds"])
        return t + (f" ({r['wall']:.2f} s wall)" if "wall" in r else "")
    if status == "timeout":
        done, charts = r.get("chart_seconds"), r.get("charts")
        part = f", {len(done)}/{charts} charts done" if done and charts else ""
        return f"> {r.get('seconds') or timeout:.0f} s (timeout{part})"
    if status == "oom":
        return "out of memory (8 GB)"
    if status == "missing":
        return f"n/a ({r.get('error', 'missing')})"
    return f"{status}: {str(r.get('error', ''))[:60]}"


def factor_count(r) -> str:
    """` [8 f]`: distinct factors found (kcm's entry: a count of those it lists)."""
    if not r or r.get("status") != "ok" or r.get("factors") is None:
        return ""
    n = r["factors"] if isinstance(r["factors"], int) else len(r["factors"])
    return f" [{n} f" + (", all designs" if r.get("all_designs") else "") + "]"


def alternative(r, timeout) -> str:
    if r is None:
        return "—"
    mark = {True: " ✓", False: " ≠"}.get(r.get("same_factors_as_kcm"), "")
    return cell(r, timeout) + factor_count(r) + mark


def kcm_factors(k) -> str:
    if k.get("status") != "ok" or "factors" not in k:
        return ""
    return (f"{k['factors']}" + (f" (+{k['dropped']} dropped)" if k.get("dropped") else "")
            + f" in {k['corank1']} cond."
            + (f", {k['implicit']} implicit" if k.get("implicit") else "")
            + (f"; {k['corank2']} corank-2" if k.get("corank2") else ""))


def _catalogue(res, T):
    rows, sizes = [], []
    for name, e in res["mechanisms"].items():
        if "missing" in e:
            rows.append([name, "file missing"] + [""] * 6)
            continue
        k = e["kcm"]
        ratio = mdtable.ratio(k.get("ratio"), k.get("baseline")) if k["status"] == "ok" else ""
        rows.append([name, cell(k, T), ratio, kcm_factors(k)]
                    + [alternative(e.get(a), T) for a in ALTERNATIVES])
        if "groebner_loop_raw" in e:
            rows.append([f"{name}: one loop, one P-branch", "", "", ""]
                        + [alternative(e.get(a), T) for a in LOOP])
        for key in ("groebner_raw", "groebner_presolved") + LOOP[:2]:
            r = e.get(key)
            if r and "equations" in r:
                sizes.append(f"{name} {key.split('_', 1)[1]}: {r['equations']} equations, "
                             f"{r['eliminate']} variables to eliminate, {r['design']} design "
                             f"variables, max degree {r['max_degree']}")
    headers = ["mechanism", "kcm grashof", "× import sympy (paired)", "kcm factors",
               "sympy groebner raw", "sympy groebner presolved", "Singular raw",
               "Singular presolved"]
    return mdtable.table(headers, rows), sizes


def _legend(res) -> str:
    charts = ("every cokernel chart (λ1 = … = λ(i−1) = 0, λi = 1 for i = 1 … c, run one after "
              "the other; times are totals), which together are complete"
              if res.get("charts", "all") == "all" else
              "only the chart λ1 = 1, which misses every component where λ1 = 0")
    return ("`[k f]`: distinct irreducible factors of the elimination ideal (of the gcd of its "
            "generators), united over the charts; ✓ / ≠: the same set as kcm's corank-1 "
            "factors, up to constants and factors that positivity rules out. Singular: the "
            "time of `eliminate` itself, then the whole `Singular -q` process. The "
            f"alternatives use {charts}. × import sympy: the median of the ratios of each kcm "
            "run to the `import sympy` run right before it (that run's median in brackets).")


def _growth(res, T, growth_T) -> str:
    rows = []
    for n, g in res["growth"].items():
        k = g["kcm"]
        nf = k.get("factors") if k["status"] == "ok" else None
        nd = k.get("dropped") or 0
        rows.append([f"{n}R", cell(k, T), "" if nf is None else
                     f"{nf}" + (f" + {nd} dropped" if nd else ""), str(g["expected_factors"]),
                     f"{1000 * k['seconds'] / (nf + nd):.1f} ms" if nf else "",
                     *(alternative(g.get(a), growth_T) for a in
                       ("groebner_raw", "groebner_presolved", "singular_presolved"))])
    return mdtable.table(["chain", "kcm grashof", "factors", "expected", "time per factor",
                          f"sympy groebner raw ({growth_T:g} s)",
                          f"sympy groebner presolved ({growth_T:g} s)",
                          f"Singular presolved ({growth_T:g} s)"], rows)


def render(res: dict) -> str:
    T, growth_T = res["timeout"], res["growth_timeout"]
    imp = res["import_sympy"]
    out = ["# kcm benchmark", "", machine.header(res["machine"]),
           f"Mode: {res['mode']}; time-out per alternative {T:g} s; kcm via "
           f"`{res['kcm_command']}`, median of {res['runs']} run(s); "
           f'`python -c "import sympy"` = **{mdtable.seconds(imp) or "?"}** (median of 3, '
           "same run).", ""]
    if res["mechanisms"]:
        catalogue, sizes = _catalogue(res, T)
        out += [catalogue, "", _legend(res), ""]
        if sizes:
            out += ["System sizes:", ""] + [f"- {s}" for s in sizes] + [""]
    if res["growth"]:
        out += ["## Growth: single-loop nR chains (condition Σ ± lᵢ = 0, 2ⁿ⁻¹ factors)", "",
                _growth(res, T, growth_T), ""]
    if res["startup"]:
        out += ["## Start-up (bench/startup.py)", "", startup.render(res["startup"]), ""]
    return "\n".join(out)
