"""Distances in the design space: from a design δ0 to the zero set of a condition's
equations g_i(δ) = 0, in the parameters' own units (Euclidean on the raw values, angles in
radians), respecting the declared assumptions (`positive` parameters stay ≥ 0).

First order, |g(δ0)| / |∇g(δ0)|; exactly, min |δ − δ0| subject to g_i(δ) = 0, by the
Gauss–Newton projection (`numeric.solve`) followed by SLSQP, from δ0 and, for a curved set,
a few deterministic perturbations of it.
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence

import numpy as np
import sympy

from kcm_cli.io.model import Mechanism
from kcm_cli.numeric.solve import gauss_newton
from kcm_cli.numeric.work import Work


class Fn:
    """A scalar expression g(δ) with its gradient, over the full design vector."""

    def __init__(self, expr: sympy.Expr, params: Sequence[sympy.Symbol]):
        self.expr = expr
        self.params = tuple(params)
        grad = [sympy.diff(expr, s) for s in params]
        self._f = sympy.lambdify([params], expr, modules="numpy")
        self._g = sympy.lambdify([params], grad, modules="numpy")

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


class Space:
    """The design space: the start δ0, bounds from the assumptions, and the tolerance
    (1e-9 of the design's size) below which a distance is 0."""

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


def project(fns: Sequence[Fn], x: np.ndarray, space: Space, maxit: int = 60):
    """Projection onto {g_i = 0} by the one Gauss–Newton ("full" minimum-norm steps from x,
    kept within the assumptions' bounds); None when it does not reach the set."""
    s = gauss_newton(lambda y: np.array([f(y) for f in fns]),
                     lambda y: np.array([f.grad(y) for f in fns]), x, tol=1e-13,
                     final_tol=1e-10, relative=True, maxit=maxit, rule="full",
                     lower=space.lower)
    return s.x if s.converged else None


def _slsqp(fns: Sequence[Fn], start: np.ndarray, space: Space) -> Optional[np.ndarray]:
    """min |δ − δ0|² subject to g_i(δ) = 0 and the bounds, from `start`, polished by
    `project`; None when the polish does not reach the set."""
    from scipy.optimize import minimize

    x0 = space.x0
    cons = [{"type": "eq", "fun": f, "jac": f.grad} for f in fns]
    sol = minimize(lambda x: float((x - x0) @ (x - x0)), start, jac=lambda x: 2 * (x - x0),
                   method="SLSQP", constraints=cons, bounds=space.bounds,
                   options={"maxiter": 300, "ftol": 1e-16})
    # Polish onto the set exactly (SLSQP stops at ~1e-8 feasibility).
    return project(fns, sol.x, space, maxit=20)


def nearest_on(fns: Sequence[Fn], space: Space, work: Work) -> Optional[np.ndarray]:
    """The point of {all g_i = 0} nearest to δ0 (None if no real point was reached); when
    `work` is exhausted no further start is tried (the first one always is)."""
    best = None
    starts = [space.x0]
    # A few deterministic perturbations guard against a projection that lands on a far
    # sheet of a curved zero set.
    rng = np.random.default_rng(0)
    size = max(1.0, float(np.linalg.norm(space.x0)))
    if any(not is_linear(f) for f in fns):
        starts += [space.clip(space.x0 + 0.05 * size * rng.standard_normal(len(space.x0)))
                   for _ in range(3)]
    for k, s in enumerate(starts):
        if k and work.stop():
            break
        p = project(fns, s, space)
        cands = [p] if p is not None else []
        q = _slsqp(fns, p if p is not None else s, space)
        if q is not None:
            cands.append(q)
        for c in cands:
            if best is None or np.linalg.norm(c - space.x0) < np.linalg.norm(best - space.x0):
                best = c
    return best


def is_linear(f: Fn) -> bool:
    """Whether g is a polynomial of degree ≤ 1 (its zero set a plane: one start is enough)."""
    try:
        return sympy.Poly(f.expr, *[s for s in f.params if s in f.expr.free_symbols]).total_degree() <= 1
    except (sympy.PolynomialError, sympy.GeneratorsNeeded):
        return False


def first_order(f: Fn, x0) -> float:
    """|g(δ0)| / |∇g(δ0)|, the distance to {g = 0} to first order (0 on it, inf where the
    gradient vanishes off it)."""
    g = f(x0)
    n = float(np.linalg.norm(f.grad(x0)))
    if g == 0:
        return 0.0
    return abs(g) / n if n > 0 else math.inf
