"""Design check: is a numeric design on a Grashof-type condition, and how far is it from one?

Pipeline: `Mechanism` + `Analysis` (the conditions of part 2) + a design δ0 → `CheckResult`.
Every condition is evaluated at δ0, and the distance from δ0 to its zero set is computed in
the design space, in the parameters' own units (Euclidean on the raw values, angles in
radians), respecting the declared assumptions (`positive` parameters stay ≥ 0):

- a factor g (the design is on the condition when g = 0): the first-order distance
  |g(δ0)| / |∇g(δ0)|, then the exact one, min |δ − δ0| subject to g(δ) = 0, by Newton
  projection followed by SLSQP;
- `all_of` (codimension ≥ 2): the same with all equations at once (least-squares projection,
  then SLSQP), each equation split into its factors;
- `system` (implicit): min over (δ, unknowns) with the system's equations as constraints,
  started from the condition's witness and from the best fit of the unknowns at δ0.

The margin is the distance to the nearest condition; a design is regular when the margin is
above a small tolerance (1e-9 of the design's size).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.deadline import Deadline
from kcm_cli.singular.conditions import Analysis, Condition
from kcm_cli.io.design import resolve_design
from kcm_cli.io.model import Mechanism
from kcm_cli.io.printing import ordered_sstr


@dataclass(frozen=True)
class Nearest:
    """The nearest singular design for one condition (or overall)."""

    id: str
    factor: str  # the factor (or the simultaneous equations, joined by "; ")
    distance: float
    design: Dict[str, float]
    first_order: Optional[float] = None  # |g|/|∇g| at the design, when there is one g
    value: Optional[float] = None  # g at the design


@dataclass(frozen=True)
class ConditionCheck:
    id: str
    corank: int
    kind: str  # "factors", "all_of" or "system"
    on: bool
    nearest: Optional[Nearest]  # None when no real singular design was found for it
    note: str = ""
    complete: bool = True  # False when the deadline cut its search short


@dataclass(frozen=True)
class CheckResult:
    mechanism: str
    design: Dict[str, float]
    regular: bool
    margin: Optional[float]  # None when there is no reachable condition at all
    nearest: Optional[Nearest]
    conditions: Tuple[ConditionCheck, ...]
    tolerance: float
    complete: bool = True  # False when the analysis ran out of time
    notes: Tuple[str, ...] = field(default=())

    def passes(self, min_margin: float = 0.0) -> bool:
        """Exit status 0 of `kcm check`: regular, and at least `min_margin` from singular."""
        if not self.regular:
            return False
        return self.margin is None or self.margin >= min_margin


# ---------------------------------------------------------------------------------------
# Expressions in the design parameters as numeric functions


class _Fn:
    """A scalar expression g(δ) with its gradient, over the full design vector."""

    def __init__(self, expr: sympy.Expr, params: Sequence[sympy.Symbol]):
        self.expr = expr
        self.params = tuple(params)
        grad = [sympy.diff(expr, s) for s in params]
        self._f = sympy.lambdify([params], expr, modules="numpy")
        self._g = sympy.lambdify([params], grad, modules="numpy")
        self.support = np.array([s in expr.free_symbols for s in params], dtype=bool)

    def __call__(self, x) -> float:
        return float(self._f(np.asarray(x, float)))

    def grad(self, x) -> np.ndarray:
        return np.array(self._g(np.asarray(x, float)), dtype=float).reshape(len(self.params))


def canonical(expr, by_name: Dict[str, sympy.Symbol]) -> sympy.Expr:
    """Rename free symbols to the mechanism's own symbols (same name, its assumptions)."""
    expr = sympy.sympify(expr)
    sub = {s: by_name[s.name] for s in expr.free_symbols
           if s.name in by_name and s != by_name[s.name]}
    return expr.xreplace(sub) if sub else expr


def split_factors(expr: sympy.Expr) -> List[sympy.Expr]:
    """The non-constant factors of a product (a power counts once)."""
    expr = sympy.sympify(expr)
    parts = expr.args if expr.is_Mul else (expr,)
    out = []
    for a in parts:
        if a.is_Pow and a.exp.is_Integer and a.exp > 0:
            a = a.base
        if a.free_symbols:
            out.append(a)
    return out or [expr]


# ---------------------------------------------------------------------------------------
# Distances


class _Space:
    """The design space: start point, bounds from assumptions, and a tolerance."""

    def __init__(self, mech: Mechanism, delta0: np.ndarray):
        self.mech = mech
        self.params = mech.design_symbols
        self.names = [p.name for p in mech.parameters]
        self.x0 = np.asarray(delta0, float)
        self.lower = np.array([0.0 if p.positive else -np.inf for p in mech.parameters])
        self.bounds = [(0.0, None) if p.positive else (None, None) for p in mech.parameters]
        self.tol = 1e-9 * max(1.0, float(np.linalg.norm(self.x0)))

    def clip(self, x):
        return np.maximum(x, self.lower)

    def as_dict(self, x) -> Dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, x)}


def _project(fns: Sequence[_Fn], x: np.ndarray, space: _Space, maxit: int = 60):
    """Gauss–Newton projection onto {g_i = 0}: minimum-norm steps from x."""
    x = np.array(x, float)
    for _ in range(maxit):
        G = np.array([f(x) for f in fns])
        if np.max(np.abs(G)) <= 1e-13 * max(1.0, np.linalg.norm(x)):
            return x
        D = np.array([f.grad(x) for f in fns])
        if not np.all(np.isfinite(D)) or np.linalg.norm(D) == 0:
            return None
        step = np.linalg.lstsq(D, G, rcond=None)[0]
        x = space.clip(x - step)
    G = np.array([f(x) for f in fns])
    return x if np.max(np.abs(G)) <= 1e-10 * max(1.0, np.linalg.norm(x)) else None


def _slsqp(fns: Sequence[_Fn], start: np.ndarray, space: _Space) -> Optional[np.ndarray]:
    from scipy.optimize import minimize

    x0 = space.x0
    cons = [{"type": "eq", "fun": f, "jac": f.grad} for f in fns]
    sol = minimize(lambda x: float((x - x0) @ (x - x0)), start, jac=lambda x: 2 * (x - x0),
                   method="SLSQP", constraints=cons, bounds=space.bounds,
                   options={"maxiter": 300, "ftol": 1e-16})
    x = sol.x
    # Polish onto the set exactly (SLSQP stops at ~1e-8 feasibility).
    y = _project(fns, x, space, maxit=20)
    return y if y is not None else None


def _nearest_on(fns: Sequence[_Fn], space: _Space,
                deadline: Optional[Deadline] = None) -> Optional[np.ndarray]:
    """The point of {all g_i = 0} nearest to δ0 (None if no real point was reached); past
    the deadline no further start is tried (the first one always is)."""
    best = None
    starts = [space.x0]
    # A few deterministic perturbations guard against a projection that lands on a far
    # sheet of a curved zero set.
    rng = np.random.default_rng(0)
    size = max(1.0, float(np.linalg.norm(space.x0)))
    if any(not _is_linear(f) for f in fns):
        starts += [space.clip(space.x0 + 0.05 * size * rng.standard_normal(len(space.x0)))
                   for _ in range(3)]
    for k, s in enumerate(starts):
        if k and _late(deadline):
            break
        p = _project(fns, s, space)
        cands = [p] if p is not None else []
        q = _slsqp(fns, p if p is not None else s, space)
        if q is not None:
            cands.append(q)
        for c in cands:
            if best is None or np.linalg.norm(c - space.x0) < np.linalg.norm(best - space.x0):
                best = c
    return best


def _is_linear(f: _Fn) -> bool:
    try:
        return sympy.Poly(f.expr, *[s for s in f.params if s in f.expr.free_symbols]).total_degree() <= 1
    except (sympy.PolynomialError, sympy.GeneratorsNeeded):
        return False


def _first_order(f: _Fn, x0) -> float:
    g = f(x0)
    n = float(np.linalg.norm(f.grad(x0)))
    if g == 0:
        return 0.0
    return abs(g) / n if n > 0 else math.inf


def _check_factors(cond: Condition, space: _Space, by_name,
                   deadline: Optional[Deadline] = None) -> ConditionCheck:
    best: Optional[Nearest] = None
    done = True
    for k, g in enumerate(cond.factors):
        if k and _late(deadline):
            done = False
            break
        expr = canonical(g, by_name)
        f = _Fn(expr, space.params)
        val = f(space.x0)
        fo = _first_order(f, space.x0)
        if val == 0:
            x = space.x0.copy()
        else:
            x = _nearest_on([f], space, deadline)
        if x is None:
            continue
        d = float(np.linalg.norm(x - space.x0))
        cand = Nearest(cond.id, ordered_sstr(expr, space.names), d, space.as_dict(x), fo, val)
        if best is None or cand.distance < best.distance:
            best = cand
    on = best is not None and best.distance <= space.tol
    if not done:
        note = (f"partly checked: the time budget ran out after {k} of {len(cond.factors)} "
                "factors")
    else:
        note = "" if best else "no real design on any factor was reached"
    return ConditionCheck(cond.id, cond.corank, "factors", on, best, note, done)


def _check_all_of(cond: Condition, space: _Space, by_name, top: int = 2,
                  max_combos: int = 64, deadline: Optional[Deadline] = None) -> ConditionCheck:
    # Each simultaneous equation may be a product; the set is the union over choices of one
    # factor per equation. Try the factors nearest to first order.
    choices = []
    done = True
    for e in cond.all_of:
        if _late(deadline):
            done = False
            break
        fs = [_Fn(canonical(a, by_name), space.params) for a in split_factors(e)]
        fs.sort(key=lambda f: _first_order(f, space.x0))
        choices.append(fs[:top])
    best: Optional[Nearest] = None
    combos = itertools.islice(itertools.product(*choices), max_combos) if done else ()
    for k, combo in enumerate(combos):
        if k and _late(deadline):
            done = False
            break
        x = _nearest_on(list(combo), space, deadline)
        if x is None:
            continue
        d = float(np.linalg.norm(x - space.x0))
        if best is None or d < best.distance:
            text = "; ".join(ordered_sstr(f.expr, space.names) for f in combo)
            best = Nearest(cond.id, text, d, space.as_dict(x))
    on = best is not None and best.distance <= space.tol
    note = _note(done, best, "no real design on the simultaneous set was reached")
    return ConditionCheck(cond.id, cond.corank, "all_of", on, best, note, done)


def _check_system(cond: Condition, space: _Space, by_name, starts: int = 12,
                  deadline: Optional[Deadline] = None) -> ConditionCheck:
    from scipy.optimize import least_squares, minimize

    sysm = cond.system
    if _late(deadline):
        return ConditionCheck(cond.id, cond.corank, "system", False, None,
                              "not checked: the time budget ran out", False)
    eqs = [canonical(e, by_name) for e in sysm.equations]
    unknowns = [canonical(u, by_name) for u in sysm.unknowns]
    n, m = len(space.params), len(unknowns)
    allv = list(space.params) + list(unknowns)
    E = sympy.lambdify([allv], eqs, modules="numpy")
    # The Jacobian entry by entry where a variable occurs: a big system (hundreds of
    # equations, each in a few unknowns) is sparse, and its dense symbolic Jacobian alone
    # would take longer than any time budget.
    col = {v: k for k, v in enumerate(allv)}
    where, entries = [], []
    for i, e in enumerate(eqs):
        for v in sorted(e.free_symbols & set(col), key=col.get):
            where.append((i, col[v]))
            entries.append(sympy.diff(e, v))
        if _late(deadline):
            return ConditionCheck(cond.id, cond.corank, "system", False, None,
                                  "not checked: the time budget ran out", False)
    DE = sympy.lambdify([allv], entries, modules="numpy")
    rows = np.array([w[0] for w in where], dtype=int)
    cols = np.array([w[1] for w in where], dtype=int)

    def res(z):
        return np.array(E(z), dtype=float).reshape(len(eqs))

    def jac(z):
        out = np.zeros((len(eqs), n + m))
        if entries:
            out[rows, cols] = np.array(DE(z), dtype=float).reshape(len(entries))
        return out

    rng = np.random.default_rng(0)
    L = max(1.0, float(np.median(np.abs(space.x0[space.x0 != 0]))) if np.any(space.x0) else 1.0)
    w = cond.witness
    z_starts = []
    if w is not None:
        z_starts.append(np.array([float(w.pose.get(u.name, w.design.get(u.name, 0.0)))
                                  for u in unknowns]))
    z_starts += [L * rng.standard_normal(m) for _ in range(starts)]
    # 1. Is δ0 itself on the condition? Fit the unknowns with δ held at δ0.
    best_z, best_r = None, math.inf
    done = True
    for z0 in z_starts:
        if _late(deadline):
            done = False
            break
        def r_at(z):
            return res(np.concatenate([space.x0, z]))

        def j_at(z):
            return jac(np.concatenate([space.x0, z]))[:, n:]

        method = "lm" if len(eqs) >= m else "trf"
        try:
            sol = least_squares(r_at, z0, jac=j_at, method=method, xtol=1e-15, ftol=1e-15,
                                gtol=1e-15, max_nfev=2000)
        except ValueError:
            continue
        r = float(np.max(np.abs(sol.fun), initial=0.0))
        if r < best_r:
            best_z, best_r = sol.x, r
    if best_z is not None and best_r <= 1e-10:
        x = space.x0.copy()
        return ConditionCheck(cond.id, cond.corank, "system", True,
                              Nearest(cond.id, "; ".join(map(str, eqs)), 0.0, space.as_dict(x)))
    # 2. The nearest design: minimise |δ − δ0|² over (δ, z) with E(δ, z) = 0.
    starts_dz = []
    if w is not None:
        wd = np.array([float(w.design.get(nm, v)) for nm, v in zip(space.names, space.x0)])
        starts_dz.append(np.concatenate([wd, z_starts[0]]))
    if best_z is not None:
        starts_dz.append(np.concatenate([space.x0, best_z]))
    x0 = space.x0
    bounds = space.bounds + [(None, None)] * m
    best: Optional[Nearest] = None
    for s in starts_dz:
        if _late(deadline):
            done = False
            break
        sol = minimize(lambda z: float((z[:n] - x0) @ (z[:n] - x0)), s,
                       jac=lambda z: np.concatenate([2 * (z[:n] - x0), np.zeros(m)]),
                       method="SLSQP", bounds=bounds,
                       constraints=[{"type": "eq", "fun": res, "jac": jac}],
                       options={"maxiter": 500, "ftol": 1e-16})
        z = sol.x
        if np.max(np.abs(res(z)), initial=0.0) > 1e-7 * max(1.0, L):
            continue
        d = float(np.linalg.norm(z[:n] - x0))
        if best is None or d < best.distance:
            best = Nearest(cond.id, "; ".join(map(str, eqs)), d, space.as_dict(z[:n]))
    on = best is not None and best.distance <= space.tol
    note = _note(done, best, "no real solution of the system was reached")
    return ConditionCheck(cond.id, cond.corank, "system", on, best, note, done)


def _note(done: bool, best: Optional[Nearest], unreached: str) -> str:
    """What a search-based check says about itself: cut short, nothing reached, or nothing."""
    if not done:
        return "partly checked: the time budget ran out"
    return "" if best else unreached


def _late(deadline: Optional[Deadline]) -> bool:
    return deadline is not None and deadline.expired()


def check_design(mech: Mechanism, analysis: Analysis, design: Optional[Dict] = None,
                 deadline: Optional[Deadline] = None) -> CheckResult:
    """Evaluate every condition of `analysis` at the design (file values overridden by
    `design`, a {name: value} mapping) and find the nearest singular design.

    >>> # r = check_design(mech, analyse(mech), {"d0": 0.5, "l1": 2, "l2": 1.5, "d3": 1})
    >>> # r.regular, r.nearest.factor  ->  (False, 'd0 + l1 - l2 - d3') for the RRRP
    """
    x0 = resolve_design(mech, design).vector
    space = _Space(mech, x0)
    by_name = {p.name: p.symbol for p in mech.parameters}
    checks: List[ConditionCheck] = []
    notes: List[str] = list(analysis.notes)
    complete = analysis.complete
    for cond in analysis.conditions:
        if _late(deadline):
            # Out of time: say so instead of going on.
            checks.append(ConditionCheck(cond.id, cond.corank, "none", False, None,
                                         "not checked: the time budget ran out", False))
            complete = False
        elif cond.factors:
            checks.append(_check_factors(cond, space, by_name, deadline=deadline))
        elif cond.all_of:
            checks.append(_check_all_of(cond, space, by_name, deadline=deadline))
        elif cond.system is not None:
            checks.append(_check_system(cond, space, by_name, deadline=deadline))
        else:
            checks.append(ConditionCheck(cond.id, cond.corank, "none", False, None,
                                         "the condition has no equations to evaluate"))
    complete = complete and all(c.complete for c in checks)
    reached = [c for c in checks if c.nearest is not None]
    # Nearest overall; on ties the lower corank (the corank-2 sets lie inside corank 1).
    reached.sort(key=lambda c: (c.nearest.distance, c.corank, c.id))
    nearest = reached[0].nearest if reached else None
    margin = nearest.distance if nearest else None
    regular = not any(c.on for c in checks)
    if margin is not None and margin <= space.tol:
        margin = 0.0
    return CheckResult(analysis.mechanism, space.as_dict(x0), regular, margin, nearest,
                       tuple(checks), space.tol, complete, tuple(notes))
