#!/usr/bin/env python
"""Benchmark: `kcm grashof` against what a user would try by hand, on the same systems.

    python bench/run.py [--quick] [--timeout S] [--only NAME] [--no-growth] [--no-write]

For each mechanism of `mechanisms/` it measures
  * kcm: the real CLI, `kcm grashof FILE --format json`, as a subprocess (median of 3), next
    to `python -c "import sympy"` measured in the same run (median of 3) and their ratio;
  * (a) sympy `groebner`, lex, on the raw singularity system: the KCM with θ through c = cos θ,
    s = sin θ (c² + s² − 1 = 0 added), λᵀ JF = 0 with λ normalised chart by chart (chart i:
    λ1 = … = λ(i−1) = 0, λi = 1; all charts together are complete, chart 1 alone is not),
    pose variables first, then λ, design parameters last; the basis elements free of pose
    variables and λ are the elimination ideal;
  * (b) the same after the unit-pivot presolve of `reduce_kcm` (branch signs ε with
    ε² − 1 = 0 are eliminated with the pose variables);
  * (c) Singular's `eliminate` (dp ordering) on the raw and the presolved systems, and for the
    3-RPR also on one 2-RPR loop with one P-branch (rows 1-2 of the reduced system, ε = +1);
  * (d) growth: single-loop nR chains, n = 4 … 10, generated as YAML files on the fly.
Also the start-up of `kcm equations` / `kcm jacobian` on the 3-RPR.

Every external run has a time-out and runs in its own process group, killed when the time-out
expires; a missing Singular, mechanism file or `kcm grashof` command is reported, not fatal.
Results: a table on stdout, `bench/results.md` and `bench/results.json` (see README.md).

The same file is also the worker that builds the systems and runs sympy (`--worker SPEC`), so
that the parent process never imports sympy and every computation can be killed.
"""
from __future__ import annotations

import argparse
import atexit
import json
import os
import platform
import re
import resource
import selectors
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "bench"
MECHANISMS = ("rrrp", "fourbar", "slider_crank", "fivebar", "3rpr", "3rrr")
GROWTH = range(4, 11)
GROWTH_GROEBNER = (4, 5)
MEMORY_LIMIT = 8 << 30  # bytes of address space for each alternative (sympy / Singular)
LIVE: set = set()  # running child processes, killed on the way out


# ---------------------------------------------------------------------------------------
# Running things with a time-out


def _limit_memory():
    try:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    except (ValueError, OSError):
        pass


def _kill(proc):
    """SIGKILL the child's whole process group (it was started in a session of its own)."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        pass
    LIVE.discard(proc)


def _spawn(cmd, cwd=None, limit=False, env=None):
    proc = subprocess.Popen(cmd, cwd=cwd or ROOT, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, env=env,
                            preexec_fn=_limit_memory if limit else None)
    LIVE.add(proc)
    return proc


def run_timed(cmd, timeout, cwd=None, limit=False):
    """Run `cmd`; wall time, exit status, stdout, stderr; status None when killed at timeout."""
    t0 = time.perf_counter()
    proc = _spawn(cmd, cwd=cwd, limit=limit)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        _kill(proc)
        return {"wall": time.perf_counter() - t0, "status": None, "stdout": "", "stderr": ""}
    LIVE.discard(proc)
    return {"wall": time.perf_counter() - t0, "status": proc.returncode,
            "stdout": out.decode(errors="replace"), "stderr": err.decode(errors="replace")}


class LineReader:
    """Read a child's stdout line by line with deadlines (the worker protocol below)."""

    def __init__(self, proc):
        self.proc = proc
        self.buf = b""
        self.sel = selectors.DefaultSelector()
        self.sel.register(proc.stdout, selectors.EVENT_READ)

    def line(self, deadline):
        while b"\n" not in self.buf:
            left = deadline - time.perf_counter()
            if left <= 0 or not self.sel.select(timeout=left):
                return None  # out of time
            chunk = os.read(self.proc.stdout.fileno(), 65536)
            if not chunk:
                return ""  # the child closed stdout (exited)
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return line.decode(errors="replace")


def run_worker(spec, timeout, setup_timeout=300.0, grace=120.0):
    """Run a sympy worker: set-up untimed, then `timeout` seconds for the elimination itself.

    Protocol (one JSON object per line): {"ready": ...} after the system is built,
    {"chart": k, "seconds": s} after each cokernel chart, {"done": seconds} when all are (then factoring gets `grace` more seconds),
    {"result": ...} at the end. Killed when any deadline passes.
    """
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", json.dumps(spec)]
    proc = _spawn(cmd, limit=True)
    reader = LineReader(proc)
    info = {}
    try:
        phase, deadline = "setup", time.perf_counter() + setup_timeout
        while True:
            line = reader.line(deadline)
            if line is None:
                info.update(status="timeout" if phase == "run" else f"{phase} timeout",
                            seconds=timeout if phase == "run" else None)
                return info
            if line == "":
                proc.wait(timeout=30)
                err = proc.stderr.read().decode(errors="replace").strip().splitlines()
                last = err[-1] if err else f"exit {proc.returncode}"
                info.update(status="oom" if "MemoryError" in last else "error", error=last)
                return info
            msg = json.loads(line)
            if "ready" in msg:
                info.update(msg["ready"])
                phase, deadline = "run", time.perf_counter() + timeout
            elif "chart" in msg:
                info.setdefault("chart_seconds", []).append(round(msg["seconds"], 3))
            elif "done" in msg:
                info["seconds"] = msg["done"]
                phase, deadline = "factor", time.perf_counter() + grace
            elif "result" in msg:
                info.update(msg["result"])
                info["status"] = "ok"
                return info
    finally:
        _kill(proc)


def paired_runs(cmd, runs, timeout):
    """Like median_runs, each run right after a `python -c "import sympy"` run."""
    walls, imports, last = [], [], None
    for _ in range(runs):
        imp = run_timed([sys.executable, "-c", "import sympy"], 120)
        if imp["status"] == 0:
            imports.append(imp["wall"])
        last = run_timed(cmd, timeout)
        if last["status"] != 0:
            break
        walls.append(last["wall"])
    return walls, imports, last


def median_runs(cmd, runs, timeout):
    """Median wall time of `runs` runs; stops at the first failure or time-out."""
    walls, last = [], None
    for _ in range(runs):
        last = run_timed(cmd, timeout)
        if last["status"] != 0:
            break
        walls.append(last["wall"])
    return walls, last


# ---------------------------------------------------------------------------------------
# Mechanisms: the catalogue files, or (only while they do not exist yet) built-in copies


def chain_yaml(n: int) -> str:
    """A closed chain of n R joints: ground plus n − 1 mobile links, lengths l1..ln > 0."""
    vals = [round(1.0 + 0.37 * i, 2) for i in range(1, n)]
    vals.append(round(0.55 * sum(vals) + 0.013, 3))  # ground link: assemblable, not singular
    lines = [f"name: {n}R chain", f"description: Single loop of {n} revolute joints "
             f"(benchmark; expected condition sum of ± l_i = 0, {2 ** (n - 1)} factors).",
             "parameters:"]
    lines += [f"  l{i + 1}: {{positive: true, value: {v}}}" for i, v in enumerate(vals)]
    links = ["ground"] + [f"link{i}" for i in range(1, n)]
    lines += [f"links: [{', '.join(links)}]", "base: ground", "joints:",
              "  - {type: R, links: [ground, link1], points: [[0, 0], [0, 0]]}"]
    for i in range(1, n - 1):
        lines.append(f"  - {{type: R, links: [link{i}, link{i + 1}], "
                     f"points: [[l{i}, 0], [0, 0]]}}")
    lines.append(f"  - {{type: R, links: [link{n - 1}, ground], "
                 f"points: [[l{n - 1}, 0], [l{n}, 0]]}}")
    return "\n".join(lines) + "\n"


def _builtin(name):
    """In-memory copies of catalogue mechanisms, used only when the file or loader is absent."""
    import sympy
    from kcm_cli.io.model import Joint, JointType, Link, Mechanism, Parameter

    Z, O = sympy.Integer(0), sympy.Integer(1)

    def par(n, positive=False, value=None, angle=False):
        sym = sympy.Symbol(n, positive=True) if positive else sympy.Symbol(n, real=True)
        return Parameter(n, sym, value, positive, False, angle)

    def mech(title, ps, links, js):
        return Mechanism(title, "", tuple(ps), tuple(Link(n) for n in links), "ground",
                         tuple(js), f"<builtin {name}>")

    m = re.fullmatch(r"chain(\d+)", name)
    if name in ("fourbar", "fivebar") or m:
        n = int(m.group(1)) if m else {"fourbar": 4, "fivebar": 5}[name]
        ps = [par(f"l{i}", True, 1.0 + 0.37 * i) for i in range(1, n + 1)]
        ls = [p.symbol for p in ps]
        links = ["ground"] + [f"link{i}" for i in range(1, n)]
        js = [Joint("J0", JointType.R, "ground", "link1", ((Z, Z), (Z, Z)))]
        for i in range(1, n - 1):
            js.append(Joint(f"J{i}", JointType.R, f"link{i}", f"link{i + 1}",
                            ((ls[i - 1], Z), (Z, Z))))
        js.append(Joint(f"J{n - 1}", JointType.R, f"link{n - 1}", "ground",
                        ((ls[n - 2], Z), (ls[n - 1], Z))))
        return mech(f"{n}R chain", ps, links, js)
    if name == "rrrp":
        ps = [par("d0", True, 1.0), par("l1", True, 2.0), par("l2", True, 1.5),
              par("d3", True, 0.5)]
        d0, l1, l2, d3 = [p.symbol for p in ps]
        js = [Joint("J0", JointType.R, "ground", "link1", ((Z, d0), (Z, Z))),
              Joint("J1", JointType.R, "link1", "link2", ((l1, Z), (Z, Z))),
              Joint("J2", JointType.R, "link2", "link3", ((l2, Z), (Z, Z))),
              Joint("J3", JointType.P, "ground", "link3", ((Z, Z), (Z, -d3)),
                    ((O, Z), (O, Z)))]
        return mech("RRRP linkage", ps, ["ground", "link1", "link2", "link3"], js)
    if name == "3rpr":
        ps = [par(n, value=v) for n, v in zip(["d1", "d2", "d3", "d4", "d5", "d6"],
                                              [0.3, 0.2, 0.25, 0.35, 0.15, 0.1])]
        ps += [par("b1", True, 4.0), par("b2", True, 3.0), par("beta", value=1.2, angle=True),
               par("a1", True, 1.5), par("a2", True, 1.2), par("alpha", value=0.9, angle=True)]
        S = {p.name: p.symbol for p in ps}
        c, s = sympy.cos, sympy.sin
        js = [Joint("J1", JointType.R, "link1", "ground", ((Z, Z), (Z, Z))),
              Joint("J2", JointType.R, "link2", "ground", ((Z, Z), (S["b1"], Z))),
              Joint("J3", JointType.R, "link3", "ground",
                    ((Z, Z), (S["b2"] * c(S["beta"]), S["b2"] * s(S["beta"])))),
              Joint("J4", JointType.P, "link4", "link1", ((Z, Z), (Z, S["d1"])), ((O, Z), (O, Z))),
              Joint("J5", JointType.P, "link5", "link2", ((Z, Z), (Z, S["d2"])), ((O, Z), (O, Z))),
              Joint("J6", JointType.P, "link6", "link3", ((Z, Z), (Z, S["d3"])), ((O, Z), (O, Z))),
              Joint("J7", JointType.R, "link4", "link7", ((Z, S["d4"]), (Z, Z))),
              Joint("J8", JointType.R, "link5", "link7", ((Z, S["d5"]), (S["a1"], Z))),
              Joint("J9", JointType.R, "link6", "link7",
                    ((Z, S["d6"]), (S["a2"] * c(S["alpha"]), S["a2"] * s(S["alpha"]))))]
        return mech("3-RPR", ps, ["ground"] + [f"link{i}" for i in range(1, 8)], js)
    return None


def load(source: str):
    """A Mechanism from a YAML path (the project's loader) or `builtin:NAME`."""
    if source.startswith("builtin:"):
        m = _builtin(source.split(":", 1)[1])
        if m is None:
            raise SystemExit(f"no built-in mechanism {source}")
        return m
    from kcm_cli.io.loader import load_mechanism
    return load_mechanism(source)


def loader_available() -> bool:
    return (ROOT / "kcm_cli" / "loader.py").exists()


# ---------------------------------------------------------------------------------------
# The singularity systems (worker side: sympy is imported only here)


class System:
    """The singularity system of one benchmark case, as polynomials.

    F = 0 (θ through c = cos θ, s = sin θ), λᵀ J = 0, c² + s² − 1 = 0, ε² − 1 = 0, and the
    relations cos² + sin² − 1 of angle design parameters. `charts()` normalises λ.
    """

    def __init__(self, equations, pose, signs, lam, design, relations):
        self.equations = equations  # everything except the design relations
        self.pose, self.signs, self.lam = pose, signs, lam
        self.design = design  # the block ordered last (kept)
        self.relations = relations  # cos² + sin² − 1 of angle design parameters

    def charts(self, mode="all"):
        """(equations, variables to eliminate) per cokernel chart.

        Chart i: λ1 = … = λ(i−1) = 0, λi = 1 — together they cover every non-zero λ, so the
        union of the charts' conditions is the complete corank ≥ 1 condition. mode "first":
        only λ1 = 1.
        """
        import sympy

        out = []
        for i in range(len(self.lam) if mode == "all" else 1):
            sub = {l: 0 for l in self.lam[:i]}
            sub[self.lam[i]] = 1
            eqs = [sympy.expand(e.xreplace(sub)) for e in self.equations]
            eqs = [e for e in eqs if e != 0] + list(self.relations)
            out.append((eqs, list(self.pose) + list(self.signs) + list(self.lam[i + 1:])))
        return out

    def size(self):
        import sympy

        gens = list(self.pose) + list(self.signs) + list(self.lam) + list(self.design)
        eqs = self.equations + self.relations
        return {"equations": len(eqs), "eliminate": len(gens) - len(self.design) - 1,
                "design": len(self.design), "charts": len(self.lam),
                "max_degree": max(sympy.Poly(e, *gens).total_degree() for e in eqs)}


def _polynomial_system(kcm_eqs, jac_vars, signs, mech) -> System:
    """Build the System from equations in cos/sin of the angle variables among `jac_vars`
    and in the other variables; `signs`: branch signs ε (eliminated, with ε² = 1)."""
    import sympy

    eqs = [sympy.expand(e, trig=True) for e in kcm_eqs]
    cs, pose, rel = {}, [], []
    for v in jac_vars:
        if v.name.startswith("theta_"):
            link = v.name[len("theta_"):]
            c, s = sympy.Symbol(f"c_{link}"), sympy.Symbol(f"s_{link}")
            cs[v] = (c, s)
            pose += [c, s]
            rel.append(c ** 2 + s ** 2 - 1)
        else:
            pose.append(v)
    sub, angle = {}, {}
    for p in mech.parameters:
        if p.angle:
            c, s = sympy.Symbol(f"cos_{p.name}"), sympy.Symbol(f"sin_{p.name}")
            sub[sympy.cos(p.symbol)], sub[sympy.sin(p.symbol)] = c, s
            angle[p.symbol] = (c, s)
    for v, (c, s) in cs.items():
        sub[sympy.cos(v)], sub[sympy.sin(v)] = c, s
    F = [sympy.expand(e.xreplace(sub)) for e in eqs]
    bad = [e for e in F if not e.is_polynomial(*e.free_symbols)]
    if bad:
        raise ValueError(f"not polynomial after the c/s substitution: {bad[0]}")
    # JF by the chain rule: ∂/∂θ = −s ∂/∂c + c ∂/∂s.
    cols = []
    for v in jac_vars:
        if v in cs:
            c, s = cs[v]
            cols.append([sympy.expand(-s * sympy.diff(f, c) + c * sympy.diff(f, s)) for f in F])
        else:
            cols.append([sympy.diff(f, v) for f in F])
    lam = [sympy.Symbol(f"lam{i}") for i in range(1, len(F) + 1)]
    stress = [sympy.expand(sum(l * d for l, d in zip(lam, col))) for col in cols]
    system = [e for e in F + stress + rel + [e ** 2 - 1 for e in signs] if e != 0]
    present = set().union(*(e.free_symbols for e in system))
    design, drel = [], []
    for p in mech.parameters:
        if p.symbol in angle:
            c, s = angle[p.symbol]
            if c in present or s in present:
                design += [c, s]
                drel.append(c ** 2 + s ** 2 - 1)
        elif p.symbol in present:
            design.append(p.symbol)
    return System(system, pose, list(signs), lam, design, drel)


def build_system(spec) -> System:
    """The system of one benchmark case (`variant`: raw, presolved or loop)."""
    from kcm_cli.kinematics.kcm import compile_kcm, reduce_kcm

    mech = load(spec["source"])
    kcm = compile_kcm(mech)
    variant = spec["variant"]
    if variant == "raw":
        return _polynomial_system(list(kcm.equations), list(kcm.pose.symbols), [], mech)
    red = reduce_kcm(kcm)
    if variant == "presolved":
        return _polynomial_system(list(red.equations), list(red.variables), list(red.signs), mech)
    if variant == "loop_presolved":
        # One 2-RPR loop of the 3-RPR with one P-branch: reduced rows 1-2 (legs 1 and 2 and
        # the platform, Eq. 18), every ε = +1.
        eqs = [e.xreplace({s: 1 for s in red.signs}) for e in list(red.equations)[:2]]
        free = set().union(*(e.free_symbols for e in eqs))
        return _polynomial_system(eqs, [v for v in red.variables if v in free], [], mech)
    if variant == "loop_raw":
        # The same loop from the raw KCM: the joints of the first independent loop, the
        # P joints' angle equations replaced by their ε = +1 branch, translations kept.
        return _polynomial_system(*_raw_loop(mech), [], mech)
    raise SystemExit(f"unknown variant {variant}")


def _raw_loop(mech):
    """KCM rows of the first loop of the mechanism graph, one P-branch (every ε = +1)."""
    import dataclasses

    import sympy
    from kcm_cli.kinematics.graph import build_graph
    from kcm_cli.kinematics.kcm import compile_kcm, reduce_kcm

    loop = build_graph(mech).loops[0]
    sub = dataclasses.replace(
        mech, links=tuple(l for l in mech.links if l.name in loop.links),
        joints=tuple(j for j in mech.joints if j.name in loop.joints))
    kcm = compile_kcm(sub)
    branches = reduce_kcm(kcm).branches
    drop = {b.row for b in branches}
    eqs = [e for i, e in enumerate(kcm.equations) if i not in drop]
    gone = set()
    for b in branches:  # forward order: a branch's values use only angles still present
        th = kcm.pose.theta(b.link)
        rule = {sympy.cos(th): b.cos_value.subs(b.sign, 1),
                sympy.sin(th): b.sin_value.subs(b.sign, 1)}
        eqs = [e.xreplace(rule) for e in eqs]
        gone.add(th)
    return eqs, [v for v in kcm.pose.symbols if v not in gone]


def _factors(polys, design, relations):
    """Distinct irreducible non-constant factors of the gcd of `polys` (the codim-1 part),
    after dropping generators that the angle relations alone imply; None if none is left
    (the elimination ideal holds for every design: every design is singular in this chart)."""
    import sympy

    if relations:
        R = sympy.groebner(relations, *design, order="lex")
        polys = [p for p in polys if R.reduce(p)[1] != 0]
    polys = [sympy.Poly(p, *design) for p in polys]
    if not polys:
        return None
    g = polys[0]
    for p in polys[1:]:
        g = g.gcd(p)
    if g.total_degree() == 0:
        return []
    return [str(f.as_expr()) for f, _ in g.factor_list()[1] if f.total_degree() > 0]


def _expr(text, extra=None):
    """Parse an expression string with every identifier a plain symbol (no `beta()`)."""
    import sympy

    loc = {n: sympy.Symbol(n) for n in set(re.findall(r"[A-Za-z_]\w*", text))}
    loc.update(extra or {})
    return sympy.sympify(text, locals=loc)


def _union(lists):
    """Union of factor lists, up to sign."""
    import sympy

    out = []
    for fs in lists:
        for f in fs or []:
            e = _expr(f)
            if not any(sympy.expand(e + h) == 0 or sympy.expand(e - h) == 0 for h in out):
                out.append(e)
    return [str(e) for e in out]


def worker(spec):
    """Child process: build the system, say ready, eliminate chart by chart, say done,
    factor, report (protocol: see run_worker)."""
    sys.path.insert(0, str(ROOT))
    import sympy

    S = build_system(spec)
    say = lambda obj: (sys.stdout.write(json.dumps(obj) + "\n"), sys.stdout.flush())
    charts = S.charts(spec.get("charts", "all"))
    if spec["task"] == "singular":
        Path(spec["script"]).write_text(singular_script(charts, S.design, S.relations))
        say({"ready": S.size()})
        say({"result": {"names": {f"p{i + 1}": str(d) for i, d in enumerate(S.design)}}})
        return
    say({"ready": S.size()})
    t0 = time.perf_counter()
    bases = []
    for k, (eqs, elim) in enumerate(charts):
        t = time.perf_counter()
        G = sympy.groebner(eqs, *elim, *S.design, order="lex")
        bases.append((G, elim))
        say({"chart": k + 1, "seconds": time.perf_counter() - t})
    say({"done": time.perf_counter() - t0})
    per_chart = []
    for G, elim in bases:
        kept = [g for g in G.exprs if not (g.free_symbols & set(elim))]
        per_chart.append(_factors(kept, S.design, S.relations))
    say({"result": {"chart_factors": per_chart, "all_designs": any(f is None for f in per_chart),
                    "factors": _union(per_chart)}})


# ---------------------------------------------------------------------------------------
# Singular


def _singular_poly(expr, gens, names):
    import sympy

    terms = []
    for mon, coeff in sympy.Poly(expr, *gens).terms():
        coeff = sympy.Rational(coeff)
        parts = [f"{names[g]}^{k}" if k > 1 else names[g] for g, k in zip(gens, mon) if k]
        c = str(abs(coeff.p)) + (f"/{coeff.q}" if coeff.q != 1 else "")
        sign = "-" if coeff < 0 else "+"
        body = "*".join(([c] if c != "1" or not parts else []) + parts)
        terms.append(f"{sign}{body}")
    s = "".join(terms) or "0"
    return s[1:] if s.startswith("+") else s


def singular_script(charts, design, relations):
    """A Singular script: one ring (pose/λ variables v_i, design p_i, dp ordering); per
    chart `eliminate(I, product of the chart's pose and λ variables)`, then the factors of
    the gcd of the generators that the angle relations do not already give."""
    allv = []
    for _, elim in charts:
        allv += [v for v in elim if v not in allv]
    names = {v: f"v{i + 1}" for i, v in enumerate(allv)}
    names.update({d: f"p{i + 1}" for i, d in enumerate(design)})
    gens = allv + list(design)
    rel = ", ".join(_singular_poly(e, gens, names) for e in relations) or "0"
    parts = [f"""// generated by bench/run.py
system("--ticks-per-sec", 1000);
ring r = 0, ({",".join(names[g] for g in gens)}), dp;
short = 0;
ideal R = std(ideal({rel}));
ideal I; ideal E; poly g; list L; int i; int t0; int t1; int total = 0;
"""]
    for k, (eqs, elim) in enumerate(charts):
        polys = ",\n  ".join(_singular_poly(e, gens, names) for e in eqs)
        product = "*".join(names[v] for v in elim) or "1"
        parts.append(f"""I = ideal(
  {polys});
t0 = rtimer;
E = eliminate(I, {product});
t1 = rtimer; total = total + t1 - t0;
"CHART {k + 1} MS " + string(t1 - t0);
E = simplify(reduce(E, R), 2);
if (size(E) == 0) {{ "ZERO {k + 1}"; }}
else {{
  g = E[1];
  for (i = 2; i <= ncols(E); i++) {{ g = gcd(g, E[i]); }}
  L = factorize(g);
  for (i = 1; i <= size(L[1]); i++) {{
    if (deg(L[1][i]) > 0) {{ "FACTOR {k + 1} " + string(L[1][i]); }}
  }}
}}
""")
    parts.append('"ELIMINATE_MS " + string(total);\n"END";\nquit;\n')
    return "".join(parts)


def run_singular(source, variant, timeout, tmp, charts="all"):
    """Generate the script in a worker (untimed), then run `Singular -q` with the time-out."""
    exe = shutil.which("Singular")
    if exe is None:
        return {"status": "missing", "error": "Singular not on PATH"}
    script = Path(tmp) / f"{Path(source).stem.replace(':', '-')}-{variant}.sing"
    gen = run_worker({"task": "singular", "source": source, "variant": variant,
                      "script": str(script), "charts": charts}, timeout=300.0)
    if gen.get("status") != "ok":
        return gen
    names = gen.pop("names")
    res = run_timed([exe, "-q", "--no-rc", str(script)], timeout, limit=True)
    out = dict(gen, wall=res["wall"])
    if res["status"] is None:
        out.update(status="timeout", seconds=timeout)
        return out
    text = res["stdout"]
    m = re.search(r"ELIMINATE_MS (\d+)", text)
    if res["status"] != 0 or not m or "END" not in text:
        err = (res["stderr"] or text).strip().splitlines()
        out.update(status="error", error=err[-1] if err else f"exit {res['status']}")
        return out
    back = lambda s: re.sub(r"\bp(\d+)\b", lambda k: names[f"p{k.group(1)}"], s)
    n = gen.get("charts", 1) if charts == "all" else 1
    per_chart = []
    for k in range(1, n + 1):
        if re.search(rf"^ZERO {k}$", text, re.M):
            per_chart.append(None)
        else:
            per_chart.append([back(f) for f in re.findall(rf"^FACTOR {k} (.*)$", text, re.M)])
    out.update(status="ok", seconds=int(m.group(1)) / 1000.0, chart_factors=per_chart,
               all_designs=any(f is None for f in per_chart),
               chart_ms=[int(x) for x in re.findall(r"^CHART \d+ MS (\d+)$", text, re.M)])
    out["factors"] = _union(per_chart)  # parent side: sympy imported lazily here
    return out


# ---------------------------------------------------------------------------------------
# kcm itself


def kcm_command():
    """How to call the CLI: `kcm` on PATH, else `python -m kcm_cli.cli` from the checkout."""
    exe = shutil.which("kcm")
    if exe:
        return [exe], "kcm"
    return [sys.executable, "-m", "kcm_cli.cli"], "python -m kcm_cli.cli"


def grashof_available(kcm):
    res = run_timed(kcm + ["grashof", "--help"], 60)
    return res["status"] == 0


def run_kcm_grashof(kcm, path, runs, timeout):
    """`runs` runs, each right after a `python -c "import sympy"` run (paired, so that the
    ratio is taken under the same machine load)."""
    cmd = kcm + ["grashof", str(path), "--format", "json", "--timeout", str(timeout)]
    walls, imports, last = paired_runs(cmd, runs, timeout + 30)
    out = {"command": " ".join(["kcm"] + cmd[len(kcm):]), "runs": [round(w, 3) for w in walls],
           "import_sympy_runs": [round(w, 3) for w in imports],
           "import_sympy": statistics.median(imports) if imports else None}
    if last["status"] is None:
        out.update(status="timeout", seconds=timeout + 30)
        return out
    if last["status"] != 0:
        err = last["stderr"].strip().splitlines()
        out.update(status="timeout" if last["status"] == 3 else "error",
                   exit=last["status"], error=err[-1] if err else "")
        if last["status"] == 3:
            out["seconds"] = last["wall"]
        return out
    out.update(status="ok", seconds=statistics.median(walls))
    try:
        data = json.loads(last["stdout"])
        conds = data.get("conditions", [])
        c1 = [c for c in conds if c.get("corank") == 1]
        out["conditions"] = len(conds)
        out["corank1"] = len(c1)
        out["factors"] = sum(len(c.get("factors") or []) for c in c1)
        out["dropped"] = sum(len(c.get("dropped") or []) for c in c1)
        # What an elimination finds: the listed factors and those dropped by assumptions.
        out["factor_list"] = [f for c in c1 for f in (c.get("factors") or [])] + [
            d["factor"] if isinstance(d, dict) else d for c in c1 for d in (c.get("dropped") or [])]
        out["implicit"] = sum(1 for c in conds if c.get("system"))
        out["corank2"] = sum(1 for c in conds if (c.get("corank") or 0) >= 2)
        out["complete"] = data.get("complete")
    except (ValueError, AttributeError) as e:
        out["parse_error"] = str(e)
    return out


def sympy_import(runs):
    walls, last = median_runs([sys.executable, "-c", "import sympy"], runs, 120)
    return statistics.median(walls) if walls else None


# ---------------------------------------------------------------------------------------
# Comparing factor sets (parent side, after all timings)


def same_factors(kcm_factors, alt_factors, mech_source, implicit=0):
    """Do the alternative's factors equal kcm's (up to constants), ignoring factors that the
    parameters' positivity rules out? None when either side has nothing to compare."""
    if not kcm_factors or alt_factors is None or implicit:
        return None
    import sympy
    sys.path.insert(0, str(ROOT))
    try:
        mech = load(mech_source)
    except Exception:  # noqa: BLE001 - comparison is a courtesy, never fatal
        return None
    loc = {p.name: p.symbol for p in mech.parameters}
    sub = {}
    for p in mech.parameters:
        if p.angle:
            loc[f"cos_{p.name}"] = sympy.Symbol(f"cos_{p.name}")
            loc[f"sin_{p.name}"] = sympy.Symbol(f"sin_{p.name}")
            sub[sympy.cos(p.symbol)] = loc[f"cos_{p.name}"]
            sub[sympy.sin(p.symbol)] = loc[f"sin_{p.name}"]
    positive = {p.symbol for p in mech.parameters if p.positive}

    def norm(strings):
        out = set()
        for s in strings:
            e = sympy.expand(sympy.sympify(s, locals=loc).xreplace(sub))
            if not e.free_symbols:
                continue
            if e.is_Mul or e.is_Symbol or e.is_Pow:  # a monomial: ruled out by positivity?
                if e.free_symbols <= positive:
                    continue
            p = sympy.Poly(e, *sorted(e.free_symbols, key=str)).primitive()[1]
            if p.LC() < 0:
                p = -p
            out.add(str(p.as_expr()))
        return out

    try:
        return norm(kcm_factors) == norm(alt_factors)
    except Exception:  # noqa: BLE001
        return None


# ---------------------------------------------------------------------------------------
# Formatting


def fmt_time(r, timeout=None):
    if r is None:
        return "—"
    st = r.get("status")
    if st == "ok":
        s = r["seconds"]
        t = f"{s:.3f} s" if s < 10 else f"{s:.1f} s"
        if "wall" in r:  # Singular: eliminate time, then the whole process
            t += f" ({r['wall']:.2f} s wall)"
        return t
    if st == "timeout":
        done = r.get("chart_seconds")
        part = f", {len(done)}/{r['charts']} charts done" if done and r.get("charts") else ""
        return f"> {r.get('seconds') or timeout:.0f} s (timeout{part})"
    if st == "oom":
        return "out of memory (8 GB)"
    if st == "missing":
        return "n/a (" + r.get("error", "missing") + ")"
    if st == "skipped":
        return "skipped"
    return "error: " + str(r.get("error", ""))[:60]


def fmt_factors(r):
    if not r or r.get("status") != "ok":
        return ""
    f = r.get("factors") or []
    n = f if isinstance(f, int) else len(f)  # kcm's entry holds a count
    return f" [{n} f" + (", all designs" if r.get("all_designs") else "") + "]"


def table(headers, rows):
    w = [max(len(str(x)) for x in col) for col in zip(headers, *rows)]
    line = lambda r: "| " + " | ".join(str(x).ljust(k) for x, k in zip(r, w)) + " |"
    return "\n".join([line(headers), "|" + "|".join("-" * (k + 2) for k in w) + "|"]
                     + [line(r) for r in rows])


def machine_facts():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    sing = shutil.which("Singular")
    sver = None
    if sing:
        r = run_timed([sing, "--version"], 30)
        sver = (r["stdout"] or r["stderr"]).strip().splitlines()[0] if r["status"] == 0 else None
    sym = run_timed([sys.executable, "-c", "import sympy; print(sympy.__version__)"], 60)
    head = run_timed(["git", "rev-parse", "--short", "HEAD"], 30)
    dirty = run_timed(["git", "status", "--porcelain", "--", "kcm_cli"], 30)
    return {"nproc": os.cpu_count(), "cpu": cpu, "python": platform.python_version(),
            "sympy": sym["stdout"].strip(), "singular": sver, "platform": platform.platform(),
            "git": head["stdout"].strip() + (" + uncommitted kcm_cli changes"
                                             if dirty["stdout"].strip() else ""),
            "load_start": os.getloadavg(),
            "date": time.strftime("%Y-%m-%d %H:%M:%S %Z")}


# ---------------------------------------------------------------------------------------
# Main


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="small time-outs (10 s; 5 s in the growth table), 1 kcm run, n ≤ 7")
    ap.add_argument("--timeout", type=float, default=None, metavar="S",
                    help="time-out of each alternative and of kcm (default 120; quick 10)")
    ap.add_argument("--only", action="append", metavar="NAME",
                    help="only these mechanisms (repeatable; 'growth' for the nR table)")
    ap.add_argument("--runs", type=int, default=None, help="kcm runs per median (default 3)")
    ap.add_argument("--charts", choices=("all", "first"), default="all",
                    help="cokernel charts for the alternatives: all (complete, default) or "
                         "only λ1 = 1 (incomplete)")
    ap.add_argument("--no-growth", action="store_true", help="skip the nR-chain table")
    ap.add_argument("--no-write", action="store_true", help="do not write bench/results.*")
    ap.add_argument("--worker", metavar="SPEC", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return worker(json.loads(args.worker))

    T = args.timeout or (10.0 if args.quick else 120.0)
    runs = args.runs or (1 if args.quick else 3)
    growth_T = min(T, 5.0 if args.quick else 30.0)
    growth_n = [n for n in GROWTH if n <= (7 if args.quick else 10)]
    only = set(args.only or [])
    names = [m for m in MECHANISMS if not only or m in only]
    do_growth = not args.no_growth and (not only or "growth" in only)
    tmp = tempfile.mkdtemp(prefix="kcm-bench-")
    atexit.register(shutil.rmtree, tmp, True)
    kcm, kcm_how = kcm_command()
    has_loader = loader_available()

    facts = machine_facts()
    print(f"machine: {facts['nproc']} × {facts['cpu']}; Python {facts['python']}, "
          f"sympy {facts['sympy']}, Singular: {facts['singular'] or 'not installed'}")
    print(f"mode: {'quick' if args.quick else 'full'}, time-out {T:g} s, kcm via `{kcm_how}`",
          flush=True)
    has_grashof = grashof_available(kcm)
    if not has_grashof:
        print("note: `kcm grashof` is not available yet; the kcm column is empty", flush=True)

    results = {"machine": facts, "mode": "quick" if args.quick else "full", "timeout": T,
               "charts": args.charts,
               "kcm_command": kcm_how, "runs": runs, "mechanisms": {}, "growth": {},
               "startup": {}}
    imp = sympy_import(3)
    results["import_sympy"] = imp
    print(f'python -c "import sympy": {imp:.3f} s (median of 3)', flush=True)

    def source_of(name):
        path = ROOT / "mechanisms" / f"{name}.yaml"
        if path.exists() and has_loader:
            return str(path), path
        if _has_builtin(name):
            return f"builtin:{name}", None
        return None, None

    for name in names:
        src, path = source_of(name)
        entry = {"source": src if src is None or src.startswith("builtin:")
                 else f"mechanisms/{name}.yaml"}
        results["mechanisms"][name] = entry
        if src is None:
            entry["missing"] = f"mechanisms/{name}.yaml not found"
            print(f"{name}: missing (mechanisms/{name}.yaml)", flush=True)
            continue
        if has_grashof and path is not None:
            print(f"{name}: kcm grashof ...", flush=True)
            entry["kcm"] = run_kcm_grashof(kcm, path, runs, T)
        else:
            entry["kcm"] = {"status": "missing", "error": "no kcm grashof" if path else
                            "no file"}
        variants = ["raw", "presolved"] + (["loop_raw", "loop_presolved"]
                                           if name == "3rpr" else [])
        for v in variants:
            print(f"{name}: sympy groebner ({v}) ...", flush=True)
            entry[f"groebner_{v}"] = run_worker(
                {"task": "groebner", "source": src, "variant": v, "charts": args.charts}, T)
            print(f"{name}: Singular eliminate ({v}) ...", flush=True)
            entry[f"singular_{v}"] = run_singular(src, v, T, tmp, args.charts)
        k = entry["kcm"]
        for key in [x for x in entry if x.startswith(("groebner_", "singular_"))
                    and "loop" not in x]:  # a loop is only part of the answer
            if entry[key].get("status") == "ok":
                entry[key]["same_factors_as_kcm"] = same_factors(
                    k.get("factor_list"), entry[key].get("factors"), src, k.get("implicit"))
        print("   " + "; ".join(f"{key} {fmt_time(entry[key], T)}{fmt_factors(entry[key])}"
                                for key in entry if isinstance(entry[key], dict)), flush=True)

    if do_growth:
        for n in growth_n:
            path = Path(tmp) / f"chain{n}.yaml"
            path.write_text(chain_yaml(n))
            g = {"expected_factors": 2 ** (n - 1), "file": path.name}
            results["growth"][n] = g
            if has_grashof and has_loader:
                g["kcm"] = run_kcm_grashof(kcm, path, runs, T)
            else:
                g["kcm"] = {"status": "missing", "error": "no kcm grashof"}
            src = str(path) if has_loader else f"builtin:chain{n}"
            if n in GROWTH_GROEBNER:
                for v in ("raw", "presolved"):
                    g[f"groebner_{v}"] = run_worker({"task": "groebner", "source": src,
                                                     "variant": v, "charts": args.charts},
                                                    growth_T)
            g["singular_presolved"] = run_singular(src, "presolved", growth_T, tmp, args.charts)
            print(f"{n}R chain: kcm {fmt_time(g['kcm'], T)}, factors "
                  f"{g['kcm'].get('factors', '—')} / {2 ** (n - 1)}"
                  + "".join(f"; {key} {fmt_time(g[key], growth_T)}{fmt_factors(g[key])}"
                            for key in ("groebner_raw", "groebner_presolved",
                                        "singular_presolved") if key in g),
                  flush=True)

    f3 = ROOT / "mechanisms" / "3rpr.yaml"
    if f3.exists():
        for cmd in ("equations", "jacobian"):
            walls, imports, last = paired_runs(kcm + [cmd, str(f3)], 3, 120)
            results["startup"][cmd] = {
                "status": "ok" if walls else "error", "seconds":
                statistics.median(walls) if walls else None,
                "import_sympy": statistics.median(imports) if imports else None,
                "error": None if walls else (last["stderr"].strip().splitlines() or [""])[-1]}
            print(f"kcm {cmd} mechanisms/3rpr.yaml: {fmt_time(results['startup'][cmd])}",
                  flush=True)

    results["machine"]["load_end"] = os.getloadavg()
    md = render(results, T, growth_T)
    print()
    print(md)
    if not args.no_write:
        (BENCH / "results.md").write_text(md)
        (BENCH / "results.json").write_text(json.dumps(results, indent=2, default=str) + "\n")
        print(f"\nwrote {BENCH / 'results.md'} and {BENCH / 'results.json'}")
    return 0


def _has_builtin(name):
    return name in ("rrrp", "3rpr", "fourbar", "fivebar")


def render(res, T, growth_T):
    m = res["machine"]
    imp = res["import_sympy"]
    out = ["# kcm benchmark", "",
           f"Machine: {m['nproc']} × {m['cpu']}; Python {m['python']}, sympy {m['sympy']}, "
           f"{m['singular'] or 'Singular not installed'}. {m['date']}; kcm at git "
           f"{m.get('git') or '?'}; load average {m['load_start'][0]:.2f} at the start, "
           f"{m.get('load_end', (0,))[0]:.2f} at the end.",
           f"Mode: {res['mode']}; time-out per alternative {T:g} s; kcm via "
           f"`{res['kcm_command']}`, median of {res['runs']} run(s); "
           f'`python -c "import sympy"` = **{imp:.3f} s** (median of 3, same run).', ""]
    headers = ["mechanism", "kcm grashof", "× import sympy (paired)", "kcm factors",
               "sympy groebner raw", "sympy groebner presolved", "Singular raw",
               "Singular presolved"]
    rows = []

    def alt(r):
        if r is None:
            return "—"
        s = fmt_time(r, T) + fmt_factors(r)
        if r.get("same_factors_as_kcm") is True:
            s += " ✓"
        elif r.get("same_factors_as_kcm") is False:
            s += " ≠"
        return s

    notes = []
    for name, e in res["mechanisms"].items():
        if "missing" in e:
            rows.append([name, "file missing"] + [""] * 6)
            continue
        k = e["kcm"]
        base = k.get("import_sympy") or imp
        ratio = (f"{k['seconds'] / base:.2f}× ({base:.2f} s)"
                 if k.get("status") == "ok" and base else "")
        kf = (f"{k.get('factors')}" + (f" (+{k['dropped']} dropped)" if k.get("dropped") else "")
              + f" in {k.get('corank1')} cond."
              + (f", {k['implicit']} implicit" if k.get("implicit") else "")
              + (f"; {k['corank2']} corank-2" if k.get("corank2") else "")
              if k.get("status") == "ok" else "")
        label = name + (" (built-in copy)" if e["source"].startswith("builtin:") else "")
        rows.append([label, fmt_time(k, T), ratio, kf, alt(e.get("groebner_raw")),
                     alt(e.get("groebner_presolved")), alt(e.get("singular_raw")),
                     alt(e.get("singular_presolved"))])
        if "groebner_loop_raw" in e:
            rows.append([f"{name}: one loop, one P-branch", "", "", "",
                         alt(e.get("groebner_loop_raw")), alt(e.get("groebner_loop_presolved")),
                         alt(e.get("singular_loop_raw")), alt(e.get("singular_loop_presolved"))])
        for key in ("groebner_raw", "groebner_presolved", "groebner_loop_raw",
                    "groebner_loop_presolved"):
            r = e.get(key)
            if r and "equations" in r:
                notes.append(f"{name} {key.split('_', 1)[1]}: {r['equations']} equations, "
                             f"{r['eliminate']} variables to eliminate, {r['design']} design "
                             f"variables, max degree {r['max_degree']}")
    out += [table(headers, rows), ""]
    charts = ("every cokernel chart (λ1 = … = λ(i−1) = 0, λi = 1 for i = 1 … c, run one after "
              "the other; times are totals), which together are complete"
              if res.get("charts", "all") == "all" else
              "only the chart λ1 = 1, which misses every component where λ1 = 0")
    out += ["`[k f]`: distinct irreducible factors of the elimination ideal (of the gcd of its "
            "generators), united over the charts; ✓ / ≠: the same set as kcm's corank-1 "
            "factors, up to constants and factors that positivity rules out. Singular: the "
            "time of `eliminate` itself, then the whole `Singular -q` process. The "
            f"alternatives use {charts}.", ""]
    if notes:
        out += ["System sizes:", ""] + [f"- {n}" for n in notes] + [""]
    if res["growth"]:
        out += ["## Growth: single-loop nR chains (condition Σ ± lᵢ = 0, 2ⁿ⁻¹ factors)", ""]
        rows = []
        for n, g in res["growth"].items():
            k = g["kcm"]
            nf = k.get("factors") if k.get("status") == "ok" else None
            nd = k.get("dropped") or 0
            per = (f"{1000 * k['seconds'] / (nf + nd):.1f} ms" if nf else "")
            rows.append([f"{n}R", fmt_time(k, T), "" if nf is None else
                         f"{nf}" + (f" + {nd} dropped" if nd else ""),
                         str(g["expected_factors"]), per,
                         fmt_time(g["groebner_raw"], growth_T) + fmt_factors(g["groebner_raw"])
                         if "groebner_raw" in g else "—",
                         fmt_time(g["groebner_presolved"], growth_T)
                         + fmt_factors(g["groebner_presolved"])
                         if "groebner_presolved" in g else "—",
                         fmt_time(g.get("singular_presolved"), growth_T)
                         + fmt_factors(g.get("singular_presolved"))])
        out += [table(["chain", "kcm grashof", "factors", "expected", "time per factor",
                       f"sympy groebner raw ({growth_T:g} s)",
                       f"sympy groebner presolved ({growth_T:g} s)",
                       f"Singular presolved ({growth_T:g} s)"], rows), ""]
    if res["startup"]:
        out += ["## Start-up", ""]
        rows = [[f'python -c "import sympy"', f"{imp:.3f} s", "1.00×"]]
        for cmd, s in res["startup"].items():
            base = s.get("import_sympy") or imp
            rows.append([f"kcm {cmd} mechanisms/3rpr.yaml", fmt_time(s),
                         f"{s['seconds'] / base:.2f}× ({base:.2f} s)" if s.get("seconds")
                         else ""])
        out += [table(["command", "wall (median of 3)", "× import sympy (paired)"], rows), ""]
    return "\n".join(out)


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        sys.exit(130)
    finally:
        for p in list(LIVE):
            _kill(p)
