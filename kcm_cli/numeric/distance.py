"""Distances in the design space, scale-free: from a design δ0 to the zero set of a
condition's equations g_i(δ) = 0, respecting the declared assumptions (`positive`
parameters stay ≥ 0).

The metric
----------
L = the RMS of the design's length (non-`angle`) parameters at δ0 (1 when there are none,
or all are 0). The distance of two designs is

    d(δ, δ0)² = Σ_lengths (δ_i − δ0_i)² + L² Σ_angles wrap(δ_i − δ0_i)²,

wrap to (−π, π]: an angle parameter enters only through sin and cos (docs/format.md), so
it is compared modulo 2π, and it weighs as an arc of radius L. Every length ×1000 gives
L ×1000 and every distance ×1000. The work is done in the dimensionless coordinates
ξ = δ / L (lengths) and ξ = δ (angles), with each g_i divided by the size of its gradient
at ξ0 (so its value reads as a distance in units of L); every tolerance is relative.

The nearest point
-----------------
First order, |g(δ0)| / |∇g(δ0)| (in the metric above). Exactly, min d(δ, δ0) subject to
g_i(δ) = 0, by the closest-point Newton iteration (project ξ0 onto the linearisation of the
set at the current point, repeat; quadratic near a well-curved set), falling back on SLSQP
when the bounds are active or the iteration does not settle; from ξ0 and, for a curved
set, a few seeded perturbations of it. Gradients are exact: complex-step differentiation
of the lambdified factor (no symbolic differentiation), symbolic only for factors with
non-analytic pieces (Abs, sign, Piecewise).
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence

import numpy as np
import sympy

from kcm_cli.io.model import Mechanism
from kcm_cli.numeric.solve import gauss_newton
from kcm_cli.numeric.work import Work

TWO_PI = 2.0 * math.pi
_NON_ANALYTIC = (sympy.Abs, sympy.sign, sympy.Piecewise, sympy.Max, sympy.Min,
                 sympy.floor, sympy.ceiling, sympy.Heaviside, sympy.re, sympy.im)


def wrap(a):
    """Angles to (−π, π]."""
    a = np.asarray(a, dtype=float)
    out = np.mod(a + math.pi, TWO_PI) - math.pi
    return np.where(out <= -math.pi, out + TWO_PI, out)


class Fn:
    """A scalar expression g(δ) with its exact gradient, over the full design vector."""

    def __init__(self, expr: sympy.Expr, params: Sequence[sympy.Symbol]):
        self.expr = expr
        self.params = tuple(params)
        self._f = sympy.lambdify([list(params)], expr, modules="numpy")
        self._analytic = not expr.has(*_NON_ANALYTIC)
        self._g = None

    def __call__(self, x) -> float:
        with np.errstate(all="ignore"):
            v = self._f(np.asarray(x, float))
        v = complex(v)
        return v.real if abs(v.imag) <= 1e-12 * max(1.0, abs(v.real)) else math.nan

    def grad(self, x) -> np.ndarray:
        x = np.asarray(x, float)
        n = len(x)
        if self._analytic:
            h = 1e-30 * np.maximum(1.0, np.abs(x))
            X = x[:, None] + 1j * np.diag(h)  # column k: x + i h_k e_k
            with np.errstate(all="ignore"):
                v = np.broadcast_to(np.asarray(self._f(X), dtype=complex), (n,))
            g = v.imag / h
            if np.all(np.isfinite(g)):
                return g.astype(float)
        if self._g is None:
            grad = [sympy.diff(self.expr, s) for s in self.params]
            self._g = sympy.lambdify([list(self.params)], grad, modules="numpy")
        with np.errstate(all="ignore"):
            return np.array(self._g(x), dtype=float).reshape(n)


class Terms:
    """The arms ρ_0 … ρ_m of a signed sum ρ_0 ± ρ_1 ± … = rhs (and rhs), lambdified once:
    values and exact (complex-step) gradients of all at once."""

    def __init__(self, terms: Sequence[sympy.Expr], rhs: sympy.Expr,
                 params: Sequence[sympy.Symbol]):
        self.terms, self.rhs = tuple(terms), rhs
        self.params = tuple(params)
        self._f = sympy.lambdify([list(params)], list(terms) + [rhs], modules="numpy")
        self.k = len(terms) + 1
        # The last point's values and gradients: the sign choices of one sum (and the
        # Newton steps of one search) ask for them at the same point again and again.
        self._last_v = self._last_g = (None, None)

    def values(self, x) -> np.ndarray:
        x = np.asarray(x, float)
        key = x.tobytes()
        if self._last_v[0] == key:
            return self._last_v[1]
        with np.errstate(all="ignore"):
            v = [complex(a) for a in self._f(x)]
        out = np.array([a.real if abs(a.imag) <= 1e-12 * max(1.0, abs(a.real)) else math.nan
                        for a in v])
        self._last_v = (key, out)
        return out

    def grads(self, x) -> np.ndarray:
        x = np.asarray(x, float)
        key = x.tobytes()
        if self._last_g[0] == key:
            return self._last_g[1]
        n = len(x)
        h = 1e-30 * np.maximum(1.0, np.abs(x))
        X = x[:, None] + 1j * np.diag(h)
        out = np.zeros((self.k, n))
        with np.errstate(all="ignore"):
            for i, v in enumerate(self._f(X)):
                v = np.asarray(v, dtype=complex)
                if v.ndim:  # a constant term (a number) has no gradient
                    out[i] = v.imag / h
        self._last_g = (key, out)
        return out


class SumFn:
    """One sign choice of a signed sum, s · (ρ_0, …, ρ_m) − rhs, with the `Fn` interface."""

    def __init__(self, terms: Terms, signs: Sequence[int]):
        self.t = terms
        self.s = np.concatenate([np.asarray(signs, float), [-1.0]])
        self.params = terms.params
        self.expr = sum((int(a) * b for a, b in zip(signs, terms.terms)), sympy.Integer(0)) \
            - terms.rhs

    def __call__(self, x) -> float:
        return float(self.s @ self.t.values(x))

    def grad(self, x) -> np.ndarray:
        return self.s @ self.t.grads(x)


def signed_sum_fns(terms: Sequence[sympy.Expr], rhs, params) -> List[SumFn]:
    """Every sign choice of ρ_0 ± ρ_1 ± … ± ρ_m = rhs (the first sign +, or both when
    rhs ≠ 0)."""
    import itertools

    t = Terms(terms, rhs, params)
    m = len(terms)
    first = (1,) if rhs == 0 else (1, -1)
    return [SumFn(t, (a,) + rest) for a in first
            for rest in itertools.product((1, -1), repeat=m - 1)]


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


def length_scale_of(mech: Mechanism, x) -> float:
    """L: the RMS of the length (non-angle) parameters of the design `x` (1 if none or all
    zero)."""
    x = np.asarray(x, float)
    lengths = np.array([v for p, v in zip(mech.parameters, x) if not p.angle], float)
    if lengths.size == 0 or not np.any(lengths):
        return 1.0
    return float(np.sqrt(np.mean(lengths ** 2)))


class Space:
    """The design space at δ0: the metric (module docstring), bounds from the assumptions,
    and the tolerance below which a distance is 0 (1e-9 of the design's size |δ0|, in the
    metric)."""

    def __init__(self, mech: Mechanism, delta0: np.ndarray):
        self.mech = mech
        self.params = mech.design_symbols
        self.names = [p.name for p in mech.parameters]
        self.x0 = np.asarray(delta0, float)
        self.angle = np.array([p.angle for p in mech.parameters], bool)
        self.positive = np.array([p.positive for p in mech.parameters], bool)
        self.L = length_scale_of(mech, self.x0)
        self.unit = np.where(self.angle, 1.0, self.L)  # δ = unit · ξ
        self.xi0 = self.x0 / self.unit
        self.lower = np.where(self.positive, 0.0, -np.inf)
        self.bounds = [(0.0, None) if p.positive else (None, None) for p in mech.parameters]
        self.size = self.L * max(1.0, float(np.linalg.norm(self.xi0)))
        self.tol = 1e-9 * self.size

    # ------------------------------------------------------------- coordinates, metric

    def x_of(self, xi) -> np.ndarray:
        return np.asarray(xi, float) * self.unit

    def xi_of(self, x) -> np.ndarray:
        return np.asarray(x, float) / self.unit

    def wrapped(self, x) -> np.ndarray:
        """The same design with every angle parameter within π of δ0's."""
        x = np.array(x, dtype=float)
        x[self.angle] = self.x0[self.angle] + wrap(x[self.angle] - self.x0[self.angle])
        return x

    def distance(self, x) -> float:
        """d(δ, δ0) of the module docstring."""
        d = (np.asarray(x, float) - self.x0) / self.unit
        d[self.angle] = wrap(d[self.angle])
        return self.L * float(np.linalg.norm(d))

    def clip(self, x):
        return np.maximum(x, self.lower)

    def as_dict(self, x) -> Dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, x)}


class Scaled:
    """The equations g_i in ξ, each divided by |∇g| + |g| at δ0 (its value then reads
    about as a distance in units of L)."""

    def __init__(self, fns: Sequence[Fn], space: Space):
        self.fns, self.space = list(fns), space
        x0 = space.x0
        norms = []
        for f in self.fns:
            # |∇g| + |g| at δ0 (both of g's degree in the lengths: scale-free), 1 if both 0
            g = f.grad(x0) * space.unit
            n = float(np.linalg.norm(g)) if np.all(np.isfinite(g)) else 0.0
            v = abs(f(x0))
            n += v if math.isfinite(v) else 0.0
            norms.append(n if n > 0 else 1.0)
        self.norms = np.array(norms)

    def r(self, xi) -> np.ndarray:
        x = self.space.x_of(xi)
        return np.array([f(x) for f in self.fns]) / self.norms

    def jac(self, xi) -> np.ndarray:
        x = self.space.x_of(xi)
        return np.array([f.grad(x) * self.space.unit for f in self.fns]) / self.norms[:, None]

    def jac_many(self, xis) -> np.ndarray:
        """`jac` at every row of xis (K, n): (K, m, n); a function with a batched `grads`
        (a platform's critical value) is asked once for all rows."""
        X = self.space.x_of(xis)
        cols = []
        for f in self.fns:
            if hasattr(f, "grads"):
                cols.append(np.asarray(f.grads(X), float))
            else:
                cols.append(np.array([f.grad(x) for x in X], float))
        G = np.stack(cols, axis=1) * self.space.unit  # (K, m, n)
        return G / self.norms[None, :, None]


def first_order(f: Fn, x0, space: Optional[Space] = None) -> float:
    """|g(δ0)| / |∇g(δ0)| in the metric, the distance to {g = 0} to first order (0 on it,
    inf where the gradient vanishes off it)."""
    g = f(x0)
    if g == 0:
        return 0.0
    grad = f.grad(x0)
    if space is not None:
        grad = grad * space.unit / space.L  # ∂g/∂(metric units)
    n = float(np.linalg.norm(grad))
    if not math.isfinite(g):
        return math.inf
    return abs(g) / n if n > 0 else math.inf


def _closest_newton(sc: Scaled, start: np.ndarray, maxit: int = 40) -> Optional[np.ndarray]:
    """The point of {g = 0} nearest ξ0 by Newton's method on its optimality conditions
    (ξ − ξ0 + Aᵀμ = 0, g = 0; the Hessians of g by central differences of the exact
    gradients), from the first-order point of `start`; None when it does not settle."""
    xi0 = sc.space.xi0
    xi = np.array(start, float)
    n = len(xi)
    A = sc.jac(xi)
    r = sc.r(xi)
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(A))) or not np.any(A):
        return None
    # the first-order point: ξ0 projected onto the linearisation at the start
    xi = xi0 - A.T @ np.linalg.lstsq(A @ A.T, A @ (xi0 - xi) + r, rcond=None)[0]
    A = sc.jac(xi)
    mu = np.linalg.lstsq(A.T, xi0 - xi, rcond=None)[0]
    size = 1.0 + float(np.linalg.norm(xi0))
    for _ in range(maxit):
        r = sc.r(xi)
        A = sc.jac(xi)
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(A))):
            return None
        gl = (xi - xi0) + A.T @ mu
        if (float(np.max(np.abs(r))) <= 1e-14 * size
                and float(np.linalg.norm(gl)) <= 1e-12 * size):
            break
        H = np.eye(n)
        h = 1e-6 * np.maximum(1.0, np.abs(xi))
        J = sc.jac_many(np.concatenate([xi + np.diag(h), xi - np.diag(h)]))  # (2n, m, n)
        for k in range(n):
            H[:, k] += ((J[k] - J[n + k]).T @ mu) / (2 * h[k])
        H = 0.5 * (H + H.T)
        m = len(r)
        K = np.block([[H, A.T], [A, np.zeros((m, m))]])
        step = np.linalg.lstsq(K, -np.concatenate([gl, r]), rcond=None)[0]
        if not np.all(np.isfinite(step)) or np.linalg.norm(step[:n]) > 10.0 * size:
            return None
        xi = xi + step[:n]
        mu = mu + step[n:]
    r = sc.r(xi)
    A = sc.jac(xi)
    gl = (xi - xi0) + A.T @ mu
    if (not np.all(np.isfinite(r)) or float(np.max(np.abs(r))) > 1e-10 * size
            or float(np.linalg.norm(gl)) > 1e-7 * size):
        return None
    return xi


def project(sc: Scaled, xi: np.ndarray, maxit: int = 60) -> Optional[np.ndarray]:
    """Projection onto {g_i = 0} by the one Gauss–Newton ("full" minimum-norm steps from ξ,
    kept within the bounds); None when it does not reach the set."""
    lower = sc.space.lower / sc.space.unit
    s = gauss_newton(sc.r, sc.jac, xi, tol=1e-13, final_tol=1e-10, relative=True,
                     maxit=maxit, rule="full", lower=lower)
    return s.x if s.converged else None


def _slsqp(sc: Scaled, start: np.ndarray) -> Optional[np.ndarray]:
    """min |ξ − ξ0|² subject to g_i = 0 and the bounds, from `start`, polished by `project`;
    None when the polish does not reach the set."""
    from scipy.optimize import minimize

    xi0 = sc.space.xi0
    cons = [{"type": "eq", "fun": sc.r, "jac": sc.jac}]
    with np.errstate(all="ignore"):
        sol = minimize(lambda z: float((z - xi0) @ (z - xi0)), start,
                       jac=lambda z: 2 * (z - xi0), method="SLSQP", constraints=cons,
                       bounds=sc.space.bounds or None, options={"maxiter": 200, "ftol": 1e-16})
    return project(sc, sol.x, maxit=20)


def _in_bounds(space: Space, xi: np.ndarray) -> bool:
    return bool(np.all(xi[space.positive] >= 0.0))


def nearest_on(fns: Sequence[Fn], space: Space, work: Work) -> Optional[np.ndarray]:
    """The design of {all g_i = 0} nearest to δ0 in the metric (angles wrapped to within π
    of δ0's), or None if no real point was reached; when `work` is exhausted no further
    start is tried (the first one always is)."""
    sc = Scaled(fns, space)
    xi0 = space.xi0
    starts = [xi0]
    if any(not is_linear(f) for f in fns):
        # A few deterministic perturbations guard against a projection that lands on a far
        # sheet of a curved zero set.
        rng = np.random.default_rng(0)
        scale = 0.05 * max(1.0, float(np.linalg.norm(xi0)))
        starts += [np.maximum(xi0 + scale * rng.standard_normal(len(xi0)),
                              space.lower / space.unit) for _ in range(2)]
    best, best_d = None, math.inf

    def attempt(s, fallback: bool):
        nonlocal best, best_d
        cands = []
        p = _closest_newton(sc, s)
        if p is not None and _in_bounds(space, p):
            cands.append(p)
        elif fallback:
            q = project(sc, s)
            q = _slsqp(sc, q if q is not None else s)
            if q is not None:
                cands.append(q)
        for c in cands:
            x = space.wrapped(space.x_of(c))
            d = space.distance(x)
            if d > 100.0 * space.size:
                continue  # ran off to a far sheet: not a nearest design
            if d < best_d:
                best, best_d = x, d

    for k, s in enumerate(starts):
        if k and work.stop():
            break
        attempt(s, k == 0 or best is None)
    if best is None and np.any(space.angle):
        # Nothing reached from δ0 (e.g. sin ψ = 0 from ψ = π/2, where its gradient
        # vanishes): each angle parameter turned by ±π/4, ±π/2 in turn.
        for i in np.flatnonzero(space.angle):
            for shift in (math.pi / 4, -math.pi / 4, math.pi / 2, -math.pi / 2):
                if work.stop():
                    return best
                s = xi0.copy()
                s[i] += shift
                attempt(s, False)
    return best


def is_linear(f) -> bool:
    """Whether g is a polynomial of degree ≤ 1 (its zero set a plane: one start is enough)."""
    try:
        gens = [s for s in f.params if s in f.expr.free_symbols]
        return sympy.Poly(f.expr, *gens).total_degree() <= 1
    except (sympy.PolynomialError, sympy.GeneratorsNeeded):
        return False
