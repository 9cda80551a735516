"""Compare what `kcm grashof` and `kcm check` report with the independent oracle.

The data behind FINDINGS.md (the to-do list of issue 9). Not a test: it runs kcm's CLI as a
user would (its JSON output is the contract of FORMAT.md) and judges every reported
condition with the oracle and facts.py:

- each corank-1 condition's support: a listed component (facts.COMPONENTS, with its
  codimension), or not even a candidate (some link, or the ground, would hold a single
  loaded joint: no self-stress can live there);
- its factors (or implicit system) at the oracle's constructed designs of that component
  (they should vanish / be solvable), and designs found ON a factor near the file's design
  (root of the factor along a random direction), judged by `oracle.is_singular`;
- oracle line-search hits (singular designs on random lines) on no reported condition;
- `kcm check` at the file design, at constructed singular designs, and with every length
  ×1000.

    python tests/literature/compare_kcm.py [FILE ...] [--out results.json] [--kcm-json DIR]
                                           [--check] [--audit]

`--kcm-json DIR` reads `g_<stem>.json` from DIR instead of running `kcm grashof` (it can take
minutes on some files).
"""
from __future__ import annotations

import argparse
import json
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
import sympy
from scipy.optimize import brentq, least_squares

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "oracle"))
sys.path.insert(0, str(HERE))

import facts  # noqa: E402
import oracle as O  # noqa: E402


def kcm_cmd():
    exe = shutil.which("kcm")
    return [exe] if exe else [sys.executable, "-c", "from kcm_cli.cli import main; main()"]


def run_kcm(args, timeout=400):
    t = time.time()
    try:
        r = subprocess.run(kcm_cmd() + args, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, time.time() - t, None
    data = None
    try:
        data = json.loads(r.stdout) if r.stdout.strip() else None
    except json.JSONDecodeError:
        pass
    return r.returncode, time.time() - t, data


# ----------------------------------------------------------- evaluating expressions


def _locals(model):
    names = {p.name: sympy.Symbol(p.name, real=True) for p in model.params}
    names.update({s.name: sympy.Symbol(s.name, real=True) for s in model.pose_symbols})
    return names


def factor_function(model, text: str):
    """(f(design) -> value, scale(design) -> Σ|terms|) of a factor string."""
    loc = _locals(model)
    e = sympy.expand(sympy.sympify(text, locals=loc))
    syms = [loc[p.name] for p in model.params]
    f = sympy.lambdify(syms, e, "numpy")
    terms = sympy.Add.make_args(e)
    g = sympy.lambdify(syms, sum(abs(t) for t in terms), "numpy")

    def val(d):
        return float(f(*[d[p.name] for p in model.params]))

    def scale(d):
        return float(g(*[d[p.name] for p in model.params]))

    return val, scale


def relative(fs, d) -> float:
    f, s = fs
    return abs(f(d)) / max(s(d), 1e-300)


def designs_on_factor(model, fs, rng, tries: int = 4, span: float = 0.8):
    """Designs where the factor vanishes, on random lines through the file's design (each
    the root nearest to it, by sign change and Brent's method)."""
    d0 = O.design_vector(model)
    out = []
    for _ in range(tries):
        v = O.random_direction(model, rng)
        nv = O.weighted_norm(model, v, d0)
        lo, hi = -span / nv, span / nv
        for i, prm in enumerate(model.params):
            if prm.positive and v[i] != 0:
                b = -0.95 * d0[i] / v[i]
                lo, hi = (max(lo, b), hi) if v[i] > 0 else (lo, min(hi, b))
        ts = np.linspace(lo, hi, 161)
        vals = [fs[0](O.design_dict(model, d0 + t * v)) for t in ts]
        roots = []
        for a, b, fa, fb in zip(ts[:-1], ts[1:], vals[:-1], vals[1:]):
            if np.isfinite(fa) and np.isfinite(fb) and fa * fb < 0:
                t = brentq(lambda t: fs[0](O.design_dict(model, d0 + t * v)), a, b, xtol=1e-14)
                roots.append(t)
        if roots:
            t = min(roots, key=abs)
            out.append(O.design_dict(model, d0 + t * v))
    return out


def system_residual(model, system, design, guesses, rng, tries: int = 6) -> float:
    """The least relative residual of kcm's implicit system at a design over LM solves for
    its unknowns (first from the guesses: oracle configurations and self-stresses)."""
    loc = _locals(model)
    unknowns = [sympy.Symbol(u, real=True) for u in system["unknowns"]]
    loc.update({u.name: u for u in unknowns})
    subs = {loc[p.name]: design[p.name] for p in model.params}
    eqs = [sympy.expand(sympy.sympify(e, locals=loc).xreplace(subs)) for e in system["equations"]]
    f = sympy.lambdify([unknowns], eqs, "numpy")
    sc = sympy.lambdify([unknowns], [sum(abs(t) for t in sympy.Add.make_args(e)) for e in eqs],
                        "numpy")

    floor = 1e-3 * O.length_scale(model, O.design_vector(model, design))

    def rel(x):  # each equation relative to its terms (floored: single-term equations)
        v = np.abs(np.asarray(f(x), float))
        s = np.maximum(np.asarray(sc(x), float), floor)
        return float(np.max(v / s)) if len(v) else 0.0

    starts = [np.array([g.get(u.name, 0.0) for u in unknowns]) for g in guesses]
    starts += [rng.normal(size=len(unknowns)) for _ in range(tries)]
    best = np.inf
    for x0 in starts:
        try:
            sol = least_squares(lambda x: np.asarray(f(x), float), x0, method="trf",
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=400)
        except (ValueError, np.linalg.LinAlgError, TypeError):
            continue
        best = min(best, rel(sol.x))
        if best < 1e-10:
            break
    return best


def guess_of(model, pose: Dict[str, float], lam_rows, design) -> Dict[str, float]:
    """A guess for kcm's unknowns: the pose and λ (in file units, rows named lambda_J_k)."""
    sc = O.Scaled(model, O.design_vector(model, design))
    lam = sc.D * np.asarray(lam_rows, float)
    lam /= np.linalg.norm(lam) or 1.0
    g = dict(pose)
    for j in model.joints:
        for k, r in enumerate(j.rows):
            g[f"lambda_{j.name}_{k}"] = float(lam[r])
    return g


# ------------------------------------------------------------------ the comparison


def single_loaded(model, support) -> List[str]:
    """Links (the ground included) with exactly one joint of `support`."""
    deg: Dict[str, int] = {}
    for j in model.joints:
        if j.name in support:
            for l in (j.plus, j.minus):
                deg[l] = deg.get(l, 0) + 1
    return sorted(l for l, v in deg.items() if v == 1)


def compare(path: Path, kcm_json: Optional[Path], rng_seed: int = 0) -> Dict:
    model = O.load(path)
    name = path.name
    rng = np.random.default_rng(rng_seed)
    rec: Dict = {"file": name, "parameters": [p.name for p in model.params]}
    if kcm_json is not None and kcm_json.exists():
        data, status, secs = json.loads(kcm_json.read_text() or "null"), 0, None
    else:
        status, secs, data = run_kcm(["grashof", str(path), "--format", "json",
                                      "--timeout", "300"])
    rec["grashof"] = {"status": status, "seconds": secs}
    if not data:
        rec["grashof"]["error"] = "no JSON (timed out or failed)"
        return rec
    rec["grashof"]["complete"] = data.get("complete")
    comps = {tuple(sorted(c.support)): c for c in facts.COMPONENTS.get(name, [])}
    constructions = {}
    for c in facts.COMPONENTS.get(name, []):
        start = dict(O.design_dict(model, O.design_vector(model)))
        start.update(facts.CONSTRUCTION_STARTS.get((name, c.id), {}))
        con = O.construct_singular_design(model, c.support, design=start, attempts=32,
                                          max_distance=3.0, first=True)
        if con is not None:
            constructions[c.id] = con
    conds = []
    for cond in data["conditions"]:
        if cond["corank"] != 1:
            conds.append({"id": cond["id"], "corank": cond["corank"]})
            continue
        sup = tuple(sorted(cond["support"]))
        r: Dict = {"id": cond["id"], "support": list(sup), "compact": cond["compact"][:160],
                   "factors": len(cond["factors"]),
                   "system": (None if cond["system"] is None else
                              [len(cond["system"]["equations"]), len(cond["system"]["unknowns"])]),
                   "notes": cond.get("notes", [])}
        comp = comps.get(sup)
        single = single_loaded(model, sup)
        if comp is not None:
            r["component"] = {"id": comp.id, "codim": comp.codim}
        elif single:
            r["component"] = {"id": None, "impossible": single}
        else:
            r["component"] = {"id": None}
        fss = [factor_function(model, f) for f in cond["factors"]]
        # which components' constructed designs lie on this condition (0: on it)
        covers = {}
        for cid, con in constructions.items():
            if fss:
                covers[cid] = min(relative(fs, con.design) for fs in fss)
            elif cond.get("all_of"):
                covers[cid] = max(relative(factor_function(model, e), con.design)
                                  for e in cond["all_of"])
            elif cond["system"] is not None:
                g = guess_of(model, con.pose, con.lam, con.design)
                covers[cid] = system_residual(model, cond["system"], con.design, [g], rng,
                                              tries=0)
        r["covers"] = covers
        if fss:
            judged = []
            for fs, text in list(zip(fss, cond["factors"]))[:6]:
                for d in designs_on_factor(model, fs, rng, tries=2)[:1]:
                    sing, ev = O.is_singular(model, d)
                    judged.append({"factor": text[:120], "singular": bool(sing),
                                   "assembles": bool(ev.search.assembles),
                                   "residual": float(ev.search.residual),
                                   "design": {k: round(v, 6) for k, v in d.items()}})
            r["designs_on_factors"] = judged
        conds.append(r)
    rec["conditions"] = conds
    # oracle line-search hits on no reported condition
    hits = []
    for k in range(3):
        v = O.random_direction(model, rng)
        hits += O.singular_designs_on_line(model, v, span=0.6, grid=6, starts=4, seed=50 + k)
    misses, on = [], 0
    for h in hits:
        okk = False
        hs = tuple(sorted(h.support()))
        for cond in data["conditions"]:
            if cond["corank"] != 1:
                continue
            if cond["factors"]:
                if min(relative(factor_function(model, f), h.design)
                       for f in cond["factors"]) < 1e-6:
                    okk = True
            elif cond["system"] is not None and tuple(sorted(cond["support"])) == hs:
                g = guess_of(model, h.pose, h.lam, h.design)
                if system_residual(model, cond["system"], h.design, [g], rng, tries=0) < 1e-8:
                    okk = True
            if okk:
                break
        if okk:
            on += 1
        else:
            comp = comps.get(hs)
            misses.append({"support": list(hs), "component": comp.id if comp else None,
                           "design": {k: round(v, 6) for k, v in h.design.items()}})
    rec["line_hits"] = {"found": len(hits), "on_reported": on, "missed": misses}
    return rec


def check_verdicts(path: Path, designs: Dict[str, Dict[str, float]], timeout=120) -> Dict:
    """`kcm check --format json` at named designs, and at each with every length ×1000."""
    model = O.load(path)
    out = {}
    for label, d in designs.items():
        for factor in (1.0, 1000.0):
            dd = O.scaled_design(model, d, factor)
            sets = ",".join(f"{k}={v!r}" for k, v in dd.items())
            if factor == 1000.0:
                import tempfile

                tmp = Path(tempfile.mkdtemp()) / f"x1000_{path.name}"
                tmp.write_text(_scaled_text(path.read_text(), model, 1000.0))
                p = tmp
            else:
                p = path
            status, secs, data = run_kcm(["check", str(p), "--set", sets, "--format", "json",
                                          "--timeout", str(timeout)], timeout=timeout + 30)
            if factor == 1000.0:
                tmp.unlink()
                tmp.parent.rmdir()
            out[f"{label} x{int(factor)}"] = {
                "status": status, "seconds": round(secs, 1),
                "regular": None if not data else data.get("regular"),
                "margin": None if not data else data.get("margin"),
                "nearest": None if not data or not data.get("nearest") else
                data["nearest"].get("id")}
    return out


def _scaled_text(text: str, model, factor: float) -> str:
    """The file with every length parameter's value multiplied by `factor`."""
    import re

    for prm in model.params:
        if prm.angle:
            continue
        text = re.sub(r"(\n  %s: \{[^}]*value: )([-0-9.e]+)" % prm.name,
                      lambda mm: mm.group(1) + repr(float(mm.group(2)) * factor), text)
    return text


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("files", nargs="*")
    ap.add_argument("--out", default=None)
    ap.add_argument("--kcm-json", default=None)
    ap.add_argument("--check", action="store_true", help="also run kcm check")
    ap.add_argument("--audit", action="store_true",
                    help="only the factor audit (needs --kcm-json)")
    a = ap.parse_args(argv)
    files = [Path(f) for f in a.files] or [HERE / f for f in sorted(facts.COMPONENTS)]
    if a.audit:
        out = {}
        for f in files:
            out[f.name] = factor_audit(f, Path(a.kcm_json) / f"g_{f.stem}.json")
            print(f.name, json.dumps(out[f.name], default=float), flush=True)
        if a.out:
            Path(a.out).write_text(json.dumps(out, indent=1, default=float))
        return
    results = []
    for f in files:
        kj = Path(a.kcm_json) / f"g_{f.stem}.json" if a.kcm_json else None
        t = time.time()
        rec = compare(f, kj)
        if a.check and f.name in facts.COMPONENTS:
            m = O.load(f)
            designs = {"file": O.design_dict(m, O.design_vector(m))}
            for c in facts.codim1(f.name):
                start = dict(designs["file"])
                start.update(facts.CONSTRUCTION_STARTS.get((f.name, c.id), {}))
                con = O.construct_singular_design(m, c.support, design=start, attempts=32,
                                                  max_distance=3.0, first=True)
                if con is not None:
                    designs[f"constructed {c.id}"] = con.design
            rec["check"] = check_verdicts(f, designs)
        rec["oracle_seconds"] = round(time.time() - t, 1)
        results.append(rec)
        print(json.dumps(rec, indent=1, default=float), flush=True)
    if a.out:
        Path(a.out).write_text(json.dumps(results, indent=1, default=float))


if __name__ == "__main__":
    main()


def factor_audit(path: Path, kcm_json: Path, samples: int = 1000) -> List[Dict]:
    """Every factor of every loop condition, solved for one parameter with the others at the
    file's values (the one with the largest derivative there; roots within [0.05, 3] × its
    value for a positive parameter, ± 3 L for a signed one, the nearest root taken), judged
    by the oracle: does that design have a singular configuration?"""
    model = O.load(path)
    data = json.loads(kcm_json.read_text())
    d0 = O.design_dict(model, O.design_vector(model))
    L = O.length_scale(model, O.design_vector(model))
    loc = _locals(model)
    out = []
    for cond in data["conditions"]:
        if cond["corank"] != 1 or not cond["factors"]:
            continue
        for text in cond["factors"]:
            e = sympy.sympify(text, locals=loc)
            syms = [loc[p.name] for p in model.params]
            f = sympy.lambdify(syms, e, "numpy")
            grads = {}
            for prm in model.params:
                if prm.angle or loc[prm.name] not in e.free_symbols:
                    continue
                g = sympy.lambdify(syms, sympy.diff(e, loc[prm.name]), "numpy")
                grads[prm.name] = abs(float(g(*[d0[p.name] for p in model.params])))
            rec = {"condition": cond["id"], "factor": text[:100]}
            if not grads:
                rec["result"] = "no length parameter"
                out.append(rec)
                continue
            name = max(grads, key=grads.get)
            prm = model.param(name)
            v0 = d0[name]
            lo, hi = (0.05 * v0, 3 * v0) if prm.positive else (v0 - 3 * L, v0 + 3 * L)
            xs = np.linspace(lo, hi, 400)

            def fx(x):
                dd = dict(d0)
                dd[name] = x
                return float(f(*[dd[p.name] for p in model.params]))

            vals = [fx(x) for x in xs]
            roots = [brentq(fx, a, b, xtol=1e-15) for a, b, fa, fb in
                     zip(xs[:-1], xs[1:], vals[:-1], vals[1:]) if fa * fb < 0]
            rec["parameter"] = name
            if not roots:
                rec["result"] = "no root in range"
                out.append(rec)
                continue
            x = min(roots, key=lambda r: abs(r - v0))
            d = dict(d0)
            d[name] = x
            sing, ev = O.is_singular(model, d, samples=samples)
            rec.update({"value": x, "singular": bool(sing), "assembles": bool(ev.search.assembles),
                        "residual": float(ev.search.residual),
                        "result": "singular" if sing else ("regular" if ev.search.assembles
                                                           else "does not assemble")})
            out.append(rec)
    return out
