"""`kcm check` on a `DoubleRoot` condition (a platform's all-legs component): how close is
the design to one whose forward-kinematics polynomial P has a double real root?

P(t) = Σ a_k t^k, t = tan(φ/2), degree n, is read on the whole circle of φ as the
trigonometric polynomial f(u) = cos^n(u) P(tan u) = Σ a_k sin^k(u) cos^(n−k)(u), u = φ/2
(φ = π, t = ∞, is u = π/2: no special case). Its zeros are P's real roots (the platform's
assembly modes, `assemblies`); P has a double real root exactly where a critical value of f
is 0. f is evaluated from the legs' geometry (`DoubleRoot.legs`: the same elimination as
the symbolic one, in numbers, at sample angles, fitted exactly to the basis above; tests
check it equals the reported P on the circle) — the sextic's printed coefficients are long,
the geometry is a dozen short expressions.

For each sign choice of the legs' lengths and each critical point u_c of f at δ0, the
function g(δ) = f_δ(u_c(δ)) / N (u_c(δ) the critical point of f_δ reached by Newton's
method from u_c(δ0); N the size of f's coefficients at δ0, a constant) has the
`distance.Fn` interface: it vanishes exactly on the designs where that critical point is a
double root, and by the envelope theorem (f'(u_c) = 0) its gradient is ∂f/∂δ at u = u_c,
exact by complex-step differentiation through the (real) arithmetic. Each is one candidate
"factor" of the condition, searched like any other (`distance.nearest_on`); the
verification (`numeric.realise`) is seeded with the platform's pose at the double root.
Scale-free: every coefficient is homogeneous of one degree in the lengths, so g is
invariant under lengths ×1000 and its distances scale by 1000.
"""
from __future__ import annotations

import functools
import math
from itertools import product
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.numeric.distance import Space, canonical
from kcm_cli.singular.conditions import Condition, DoubleRoot
from kcm_cli.singular.factors import sign_family

GRID = 256  # samples of u ∈ [0, π) to bracket f's critical points


def double_root_of(cond: Condition) -> Optional[DoubleRoot]:
    """The condition's `DoubleRoot` part, when it has one."""
    for p in cond.compact_form.parts:
        if isinstance(p, DoubleRoot):
            return p
    return None


def _mm(A, B):
    """A @ B with a complex factor split into real matmuls (numpy's complex matmul was
    ~500× slower than two real ones at these sizes; the same values to rounding)."""
    A, B = np.asarray(A), np.asarray(B)
    if not np.iscomplexobj(A) and not np.iscomplexobj(B):
        return A @ B
    if not np.iscomplexobj(B):
        return (A.real @ B) + 1j * (A.imag @ B)
    if not np.iscomplexobj(A):
        return (A @ B.real) + 1j * (A @ B.imag)
    return (A.real @ B.real - A.imag @ B.imag) + 1j * (A.real @ B.imag + A.imag @ B.real)


@functools.lru_cache(maxsize=8)
def _laurent(n: int) -> np.ndarray:
    """M with f(u) = Re Σ_j (M a)_j e^{i j u}, j = −n … n: sin^k cos^(n−k) in powers of z."""
    from numpy.polynomial import polynomial as npoly

    M = np.zeros((2 * n + 1, n + 1), complex)
    s = np.array([-1.0, 0.0, 1.0]) / 2j  # (z² − 1)/(2i z): coefficients of z^0..z^2, / z
    c = np.array([1.0, 0.0, 1.0]) / 2.0  # (z² + 1)/(2 z)
    for k in range(n + 1):
        p = np.array([1.0 + 0j])
        for _ in range(k):
            p = npoly.polymul(p, s)
        for _ in range(n - k):
            p = npoly.polymul(p, c)
        M[:len(p), k] = p  # the coefficients of z^(m − n), m = 0 … 2n
    return M


class Trig:
    """f and its u-derivatives from the coefficients a (constant first)."""

    def __init__(self, n: int):
        self.n = n
        self.M = _laurent(n)
        self.j = np.arange(-n, n + 1)
        self._w = {r: (1j * self.j) ** r for r in (0, 1, 2)}

    def derivs(self, a, u, orders=(0, 1, 2)):
        b = _mm(self.M, np.asarray(a))
        e = np.exp(1j * np.outer(np.atleast_1d(u), self.j))
        return [np.real(_mm(e, b * self._w[r])) for r in orders]

    def critical(self, a) -> List[float]:
        """Every critical point of f in [0, π) (bracketed on a grid, refined)."""
        u = np.linspace(0.0, math.pi, GRID, endpoint=False)
        d1 = self.derivs(a, u, (1,))[0]
        out = []
        for k in range(GRID):
            k2 = (k + 1) % GRID
            if d1[k] == 0 or d1[k] * d1[k2] < 0:
                lo, hi = u[k], u[k] + math.pi / GRID
                flo = d1[k]
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    fm = self.derivs(a, mid, (1,))[0][0]
                    if (fm < 0) == (flo < 0):
                        lo, flo = mid, fm
                    else:
                        hi = mid
                out.append(0.5 * (lo + hi))
        return out

    def track(self, a, u0: float) -> float:
        """The critical point of f reached by Newton's method from u0 (damped); u0 when
        it does not settle."""
        b = _mm(self.M, np.asarray(a))
        b12 = np.stack([b * self._w[1], b * self._w[2]])
        br, bi = b12.real.copy(), b12.imag.copy()
        u = u0
        for _ in range(50):
            d1, d2 = (br @ np.cos(u * self.j) - bi @ np.sin(u * self.j)).tolist()  # Re Σ b e^{iju}
            if d2 == 0 or not math.isfinite(d2):
                break
            step = -d1 / d2
            step = max(-0.2, min(0.2, step))
            u += step
            if abs(step) < 1e-15:
                break
        return u

    def track_many(self, A, u0: float) -> np.ndarray:
        """`track` for a batch of coefficient rows A (K, n + 1) at once (the same damped
        Newton steps, each row stopping on its own; NaN for a row with a non-finite
        coefficient)."""
        A = np.asarray(A)
        B = _mm(A, self.M.T)  # row k: M @ A[k]
        B1, B2 = B * self._w[1], B * self._w[2]
        u = np.full(len(A), float(u0))
        ok = np.all(np.isfinite(A), axis=1)
        active = ok.copy()
        for _ in range(50):
            if not active.any():
                break
            c, s = np.cos(u[:, None] * self.j), np.sin(u[:, None] * self.j)
            d1 = np.sum(c * B1.real - s * B1.imag, axis=1)
            d2 = np.sum(c * B2.real - s * B2.imag, axis=1)
            active &= (d2 != 0) & np.isfinite(d2)
            with np.errstate(all="ignore"):
                step = np.clip(-d1 / d2, -0.2, 0.2)
            u = np.where(active, u + step, u)
            active &= ~(np.abs(step) < 1e-15)
        return np.where(ok, u, math.nan)


def _degree(kinds) -> int:
    """n of f(u) = Σ a_k sin^k u cos^(n−k) u for the elimination below: 2K, K the power of
    1 + t² its terms carry (by the structure: 1, 2, 4, 6 for 0 … 3 distance legs; 4 for
    two pinned bodies on two bars, `pair_coefficients`)."""
    if all(k == "pair" for k in kinds):
        return 8
    return 2 * {0: 1, 1: 2, 2: 4, 3: 6}[sum(k == "distance" for k in kinds)]


@functools.lru_cache(maxsize=8)
def _fit(n: int):
    """(u samples, the least-squares map from f at them to the coefficients a_k)."""
    m = 2 * n + 2
    u = (np.arange(m) + 0.5) * math.pi / m
    k = np.arange(n + 1)
    basis = np.sin(u)[:, None] ** k * np.cos(u)[:, None] ** (n - k)
    return u, np.linalg.pinv(basis)


def fk_coefficients(kinds, geo, lengths, batch: Tuple[int, ...] = ()) -> np.ndarray:
    """The platform's forward-kinematics equation as numbers (the elimination of
    `singular.platforms.fk_equation`: X, Y by Cramer's rule) from the legs' geometry `geo`
    (per leg: anchor x, y, point x, y, normal x, y; scalars or a batch) and `lengths`,
    evaluated at sample angles and fitted: the coefficients a_k (constant first, along the
    last axis) of f(u) = Σ a_k sin^k u cos^(n−k) u, u = φ/2 — cos^n(u) P(tan u) with P
    times the powers of 1 + t² the symbolic P has removed: the same f. Linear in the
    samples, so complex-step derivatives pass through exactly. `batch`: the batch shape
    of the result when no single input has all of it."""
    n = _degree(kinds)
    u, fit = _fit(n)
    c, s = np.cos(2 * u), np.sin(2 * u)
    ex = lambda v: np.asarray(v)[..., None]  # noqa: E731  (batch, samples)
    if all(k == "pair" for k in kinds):
        eq = pair_equation(c, s, [[ex(v) for v in g] for g in geo], [ex(e) for e in lengths])
        eq = np.broadcast_to(eq, np.broadcast_shapes(eq.shape, u.shape))
        return eq @ fit.T
    lin, circles = [], []
    for kind, (ax, ay, px, py, nx, ny), e in zip(kinds, geo, lengths):
        ax, ay, px, py, nx, ny, e = (ex(v) for v in (ax, ay, px, py, nx, ny, e))
        w = (c * px - s * py - ax, s * px + c * py - ay)
        if kind == "line":
            lin.append((nx, ny, w[0] * nx + w[1] * ny - e))
        else:
            circles.append((w, w[0] * w[0] + w[1] * w[1] - e * e))
    for w, k in circles[1:]:
        w0, k0 = circles[0]
        lin.append((2.0 * (w[0] - w0[0]), 2.0 * (w[1] - w0[1]), k - k0))
    if not circles:
        (a1, b1, k1), (a2, b2, k2), (a3, b3, k3) = lin
        eq = a1 * (b2 * k3 - b3 * k2) - b1 * (a2 * k3 - a3 * k2) + k1 * (a2 * b3 - a3 * b2)
    else:
        (a1, b1, k1), (a2, b2, k2) = lin[:2]
        det = a1 * b2 - a2 * b1
        xn = -(k1 * b2 - k2 * b1)
        yn = -(a1 * k2 - a2 * k1)
        w0, k0 = circles[0]
        eq = xn * xn + yn * yn + 2.0 * det * (xn * w0[0] + yn * w0[1]) + det * det * k0
    eq = np.broadcast_to(eq, np.broadcast_shapes(eq.shape, tuple(batch) + u.shape))
    return _mm(eq, fit.T)


def pair_equation(c, s, geo, lengths):
    """`singular.platforms.pair_equation` in numbers: two bodies pinned to the base on two
    bars (per bar: offset a1 − a2, P − q1, Q − q2 as six numbers), body 2's angle
    eliminated by Cramer's rule; at cos θ = c, sin θ = s of body 1."""
    rows = []
    for (ox, oy, vx, vy, wx, wy), e in zip(geo, lengths):
        rx, ry = c * vx - s * vy, s * vx + c * vy
        dx, dy = ox + rx, oy + ry
        d2 = ox * ox + oy * oy + vx * vx + vy * vy + 2.0 * (ox * rx + oy * ry)
        rows.append((2.0 * (dx * wx + dy * wy), 2.0 * (dy * wx - dx * wy),
                     d2 + wx * wx + wy * wy - e * e))
    (a1, b1, k1), (a2, b2, k2) = rows
    return (k1 * b2 - k2 * b1) ** 2 + (a1 * k2 - a2 * k1) ** 2 - (a1 * b2 - a2 * b1) ** 2


def cramer_ratio(kinds, geo, lengths, phi: float) -> float:
    """|det| / (the size of its terms) of the Cramer system the elimination solves at the
    angle φ (the platform's X, Y; for two pinned bodies the second one's cos, sin): near 0
    where it degenerates. There the elimination's equation vanishes with its numerators,
    to second order — a double root of P from two assemblies at the same angle (two X, or
    two θ2), not from a double assembly: not the condition. 1.0 when there is no such
    system (three line legs)."""
    c, s = math.cos(phi), math.sin(phi)
    if all(k == "pair" for k in kinds):
        rows = []
        for (ox, oy, vx, vy, wx, wy), e in zip(geo, lengths):
            rx, ry = c * vx - s * vy, s * vx + c * vy
            dx, dy = ox + rx, oy + ry
            rows.append((2.0 * (dx * wx + dy * wy), 2.0 * (dy * wx - dx * wy)))
    else:
        ws = [(c * px - s * py - ax, s * px + c * py - ay)
              for kind, (ax, ay, px, py, nx, ny) in zip(kinds, geo) if kind != "line"]
        lines = [(nx, ny) for kind, (ax, ay, px, py, nx, ny) in zip(kinds, geo)
                 if kind == "line"]
        if not ws:
            return 1.0
        rows = lines + [(2.0 * (w[0] - ws[0][0]), 2.0 * (w[1] - ws[0][1])) for w in ws[1:]]
    (a1, b1), (a2, b2) = rows[:2]
    size = (abs(a1) + abs(b1)) * (abs(a2) + abs(b2))
    return abs(a1 * b2 - a2 * b1) / size if size > 0 else 0.0


class LegGeometry:
    """The legs' anchors, points and normals (`DoubleRoot.legs`) lambdified once, and the
    forward-kinematics equation's coefficients from them at a design, for one sign choice of
    the lengths (their values lambdified too); complex designs (complex-step gradients)
    pass through."""

    def __init__(self, part: DoubleRoot, params, lengths: Sequence[sympy.Expr],
                 pool: Optional[Sequence[sympy.Expr]] = None):
        exprs = []
        for leg in part.legs:
            exprs += list(leg.numbers())
        self.kinds = [leg.kind for leg in part.legs]
        self.params = tuple(params)
        self._g = _lambdified(tuple(sympy.sympify(e) for e in exprs), self.params, ())
        lengths = tuple(sympy.sympify(v) for v in lengths)
        if pool is None:
            self._s = _lambdified(lengths, self.params, ())
        else:
            # `pool`: the lengths of every sign choice, lambdified once for all of them
            pool = tuple(sympy.sympify(v) for v in pool)
            every = _lambdified(pool, self.params, ())
            pick = [pool.index(v) for v in lengths]
            self._s = lambda x: (lambda v: [v[k] for k in pick])(every(x))  # noqa: E731

    def cramer(self, x, phi: float) -> float:
        """`cramer_ratio` at the design x (real) and the angle φ."""
        g = [float(np.real(v)) for v in self._g(np.asarray(x, float))]
        e = [float(np.real(v)) for v in self._s(np.asarray(x, float))]
        return cramer_ratio(self.kinds, [g[6 * i:6 * i + 6] for i in range(len(self.kinds))],
                            e, phi)

    def coefficients(self, x) -> np.ndarray:
        x = np.asarray(x)
        with np.errstate(all="ignore"):
            g = [np.asarray(v) for v in self._g(x)]
            e = [np.asarray(v) for v in self._s(x)]
        if not np.iscomplexobj(x):
            g = [v.real if np.iscomplexobj(v) else v for v in g]
            e = [v.real if np.iscomplexobj(v) else v for v in e]
        shape = np.broadcast_shapes(*[v.shape for v in g + e])
        geo = [g[6 * i:6 * i + 6] for i in range(len(self.kinds))]
        return fk_coefficients(self.kinds, geo, e, batch=shape)


class CriticalValue:
    """g(δ) = f_δ(u_c(δ)) / N for one sign choice and one critical point u_c = φ_c / 2 of
    f(u) = Σ a_k sin^k u cos^(n−k) u (module docstring), with the interface of
    `distance.Fn`."""

    def __init__(self, geo: LegGeometry, trig: Trig, u0: float, norm: float, label: str,
                 choice: Tuple[sympy.Expr, ...]):
        self.geo, self.trig, self.u0, self.norm = geo, trig, u0, norm
        self.params = geo.params
        self.label, self.choice = label, choice
        # not a polynomial in the design (distance.is_linear reads it so: curved)
        self.expr = sympy.Function("double_root")(*geo.params)

    def _at(self, x):
        """(coefficients, u_c) at x; the last one kept (value and gradient are asked for at
        the same design in turn)."""
        x = np.asarray(x, float)
        key = x.tobytes()
        if getattr(self, "_last", None) is not None and self._last[0] == key:
            return self._last[1], self._last[2]
        a = self.geo.coefficients(x)
        u = self.trig.track(a, self.u0) if np.all(np.isfinite(a)) else math.nan
        self._last = (key, a, u)
        return a, u

    def u(self, x) -> float:
        return self._at(x)[1]

    def phi(self, x) -> float:
        return 2.0 * self.u(x)

    def __call__(self, x) -> float:
        a, u = self._at(x)
        if not np.all(np.isfinite(a)) or not math.isfinite(u):
            return math.nan
        return float(self.trig.derivs(a, u, (0,))[0][0]) / self.norm

    def grad(self, x) -> np.ndarray:
        x = np.asarray(x, float)
        u = self.u(x)  # f'(u_c) = 0: the gradient is ∂f/∂δ at u_c (envelope theorem)
        n = len(x)
        h = 1e-30 * np.maximum(1.0, np.abs(x))
        X = x[:, None] + 1j * np.diag(h)
        A = self.geo.coefficients(X)  # (n, deg + 1): one design per column of X
        k = np.arange(self.trig.n + 1)
        basis = np.sin(u) ** k * np.cos(u) ** (self.trig.n - k)
        return (np.asarray(A).reshape(n, -1).imag @ basis) / h / self.norm

    def grads(self, P) -> np.ndarray:
        """`grad` at every row of P (K, n) at once: the K critical points tracked together
        (`Trig.track_many`), the K·n complex-step designs in one evaluation of the legs'
        geometry."""
        P = np.asarray(P, float)
        K, n = P.shape
        u = self.trig.track_many(np.asarray(self.geo.coefficients(P.T)).reshape(K, -1),
                                 self.u0)
        h = 1e-30 * np.maximum(1.0, np.abs(P))  # (K, n)
        X = np.repeat(P.T[:, :, None], n, axis=2) + 1j * (np.eye(n)[:, None, :]
                                                          * h.T[:, :, None])
        A = np.asarray(self.geo.coefficients(X.reshape(n, K * n))).reshape(K, n, -1)
        k = np.arange(self.trig.n + 1)
        basis = np.sin(u)[:, None] ** k * np.cos(u)[:, None] ** (self.trig.n - k)
        return np.einsum("kqd,kd->kq", A.imag, basis) / h / self.norm


def assemblies(coeffs: np.ndarray, tol: float = 1e-7) -> np.ndarray:
    """The angles φ of P's real roots (numpy.roots; φ = π when P's degree drops: the
    leading coefficient negligible against the others)."""
    a = np.asarray(coeffs, float)
    scale = float(np.max(np.abs(a))) if a.size else 0.0
    if scale == 0:
        return np.zeros(0)
    n = len(a) - 1
    while n > 0 and abs(a[n]) <= 1e-12 * scale:
        n -= 1
    r = np.roots(a[:n + 1][::-1]) if n > 0 else np.zeros(0)
    real = r[np.abs(r.imag) <= tol * (1 + np.abs(r))].real
    phis = list(2 * np.arctan(real))
    if n < len(a) - 1:
        phis.append(math.pi)
    return np.sort(np.array(phis))


def _choices(part: DoubleRoot, cond: Condition, by_name) -> List[Tuple[Dict, Tuple]]:
    """Every sign choice of the lets: ({let symbol: value}, the values)."""
    lets = cond.compact_form.let
    fams = []
    for x in lets:
        fam = [canonical(v, by_name) for v in sign_family(list(x.value.terms))]
        fams.append(fam + [sympy.expand(-v) for v in fam] if x.either_sign else fam)
    out = []
    for vals in product(*fams):
        out.append(({x.symbol: v for x, v in zip(lets, vals)}, vals))
    return out


@functools.lru_cache(maxsize=16)
def _lambdified(exprs: Tuple[sympy.Expr, ...], params: Tuple[sympy.Symbol, ...],
                lets: Tuple[sympy.Symbol, ...], extra: Tuple[sympy.Symbol, ...] = ()):
    """exprs as one numpy function of (design vector, *lets, *extra), made once per
    condition (the coefficients of a sextic are long: cse keeps them fast)."""
    by_name = {s.name: s for s in params + lets + extra}
    named = [e.xreplace({s: by_name[s.name] for s in e.free_symbols if s.name in by_name})
             for e in exprs]
    return sympy.lambdify([list(params)] + list(lets) + list(extra), named, modules="numpy",
                          cse=True)


def critical_fns(cond: Condition, space: Space, by_name) -> List[CriticalValue]:
    """One `CriticalValue` per sign choice and critical point of f at δ0."""
    part = double_root_of(cond)
    lets = [x.symbol for x in cond.compact_form.let]
    out = []
    choices = _choices(part, cond, by_name)
    per_choice = [[dict(zip(lets, vals))[leg.length] for leg in part.legs]
                  for _, vals in choices]
    pool = list(dict.fromkeys(sympy.sympify(v) for ls in per_choice for v in ls))
    for (sub, vals), ls in zip(choices, per_choice):
        geo = LegGeometry(part, space.params, ls, pool)
        a0 = geo.coefficients(space.x0)
        if not np.all(np.isfinite(a0)) or not np.any(a0):
            continue
        trig = Trig(len(a0) - 1)
        norm = float(np.sum(np.abs(a0)))
        label = ", ".join(f"{k} = {sympy.sstr(v)}" for k, v in zip(lets, vals))
        for u0 in trig.critical(a0):
            out.append(CriticalValue(geo, trig, u0, norm, label, vals))
    return out


def double_root_value(cond: Condition, mech, delta) -> Optional[float]:
    """min |g| over the condition's critical values at the design `delta` (0 on it; None
    when the condition is not a `DoubleRoot`), spurious double roots (`cramer_ratio`)
    left out."""
    if double_root_of(cond) is None:
        return None
    space = Space(mech, np.asarray(delta, float))
    fns = critical_fns(cond, space, {p.name: p.symbol for p in mech.parameters})
    return min((abs(f(space.x0)) for f in fns
                if f.geo.cramer(space.x0, f.phi(space.x0)) >= DEGENERATE), default=math.inf)


def platform_pose(cond: Condition, fn: CriticalValue, x, mech) -> Dict[str, float]:
    """The platform's pose at the critical point of `fn` at design x (a hint for the
    verification): its angle, and its position by Cramer's rule when known."""
    from kcm_cli.io.model import pose_names

    part = double_root_of(cond)
    if part.relative_to is not None:
        return _relative_pose(cond, part, fn, x, mech)
    phi = float(np.angle(np.exp(1j * fn.phi(x))))
    pose = {part.angle: phi}
    if part.position is None:
        return pose
    link = next((l for l in mech.mobile_links if pose_names(l)[0] == part.angle), None)
    if link is None:
        return pose
    th = sympy.Symbol(part.angle, real=True)
    lets = tuple(l.symbol for l in cond.compact_form.let)
    f = _lambdified(tuple(part.position), tuple(mech.design_symbols), lets, (th,))
    s_vals = sympy.lambdify([list(mech.design_symbols)], list(fn.choice), modules="numpy")(
        np.asarray(x, float))
    xn, yn, den = (float(np.real(v)) for v in f(np.asarray(x, float), *s_vals, phi))
    if den != 0:
        _, xname, yname = pose_names(link)
        pose[xname], pose[yname] = xn / den, yn / den
    return pose


def _relative_pose(cond: Condition, part: DoubleRoot, fn: CriticalValue, x, mech
                   ) -> Dict[str, float]:
    """A platform on a moving reference body (after a two-force step, `DoubleRoot.pivot`):
    its pose relative to the reference at the double root (angle; position by Cramer's
    rule), the reference placed by its pin on the base and the leg through it; {} when
    that is not known."""
    from kcm_cli.io.model import pose_names

    if part.pivot is None or part.position is None:
        return {}
    pin_base, pin_ref, toward, k = part.pivot
    links = {pose_names(l)[0]: l for l in mech.mobile_links}
    body = links.get(part.angle.strip("()").split(" - ")[0])
    ref = links.get(part.relative_to)
    if body is None or ref is None:
        return {}
    from kcm_cli.singular.platforms import C_PHI, S_PHI

    phi = float(np.angle(np.exp(1j * fn.phi(x))))
    design = tuple(mech.design_symbols)
    lets = tuple(l.symbol for l in cond.compact_form.let)
    x = np.asarray(x, float)
    s_vals = [float(np.real(v)) for v in sympy.lambdify([list(design)], list(fn.choice),
                                                         modules="numpy")(x)]
    xn, yn, den = (float(np.real(v)) for v in _lambdified(tuple(part.position), design, lets,
                                                           (C_PHI, S_PHI))(
        x, *s_vals, math.cos(phi), math.sin(phi)))
    num = sympy.lambdify([list(design)], [*pin_base, *pin_ref, *toward,
                                          *part.legs[k].point], modules="numpy")
    ob0, ob1, or0, or1, a0, a1, p0, p1 = (float(np.real(v)) for v in num(x))
    if den == 0:
        return {}
    X, Y = xn / den, yn / den
    c, s = math.cos(phi), math.sin(phi)
    r = (X + c * p0 - s * p1 - or0, Y + s * p0 + c * p1 - or1)  # pin → leg's joint (ref frame)
    sign = 1.0 if s_vals[k] >= 0 else -1.0
    th_r = math.atan2(sign * (a1 - ob1), sign * (a0 - ob0)) - math.atan2(r[1], r[0])
    cr, sr = math.cos(th_r), math.sin(th_r)
    xr, yr = ob0 - (cr * or0 - sr * or1), ob1 - (sr * or0 + cr * or1)
    tb, xb, yb = pose_names(body)
    tr, xr_, yr_ = pose_names(ref)
    return {tr: th_r, xr_: xr, yr_: yr, tb: th_r + phi,
            xb: xr + cr * X - sr * Y, yb: yr + sr * X + cr * Y}


EXACT = 2  # critical values whose exact distance is computed (nearest to first order) ...
MORE = 4  # ... and up to this many when within 1.5 × the nearest exact distance
# `cramer_ratio` below this: a spurious double root, skipped. Seen at the nearest designs of
# the catalogue and literature files: spurious 1.6e-8 … 5.1e-6 (Stephenson II's nearest,
# 5.1e-6, passed a 1e-6 threshold), real ones 0.45 … 0.62.
DEGENERATE = 1e-4


def double_root_candidates(cond: Condition, space: Space, by_name, work, mech):
    """The nearest design on each of the most promising critical values, nearest first,
    each with the platform's pose there (`Nearest.pose`, a hint for the verification); and
    whether every one was looked at."""
    from kcm_cli.numeric.check_result import Nearest
    from kcm_cli.numeric.distance import first_order, nearest_on

    fns = critical_fns(cond, space, by_name)
    fos = [first_order(f, space.x0, space) for f in fns]
    order = sorted(range(len(fns)), key=lambda k: fos[k])
    cands = []
    done = True
    looked = 0
    for n, k in enumerate(order):
        if n and work.stop():
            done = False
            break
        if looked >= MORE:
            break
        if looked >= EXACT and (not cands or fos[k] > 1.5 * min(c.distance for c in cands)):
            break
        f = fns[k]
        val = f(space.x0)
        x = space.x0.copy() if val == 0 else nearest_on([f], space, work)
        if x is None:
            looked += 1
            continue
        if f.geo.cramer(x, f.phi(x)) < DEGENERATE:
            # two assemblies at one angle, not a double assembly (cramer_ratio): looked at
            # further down the list until a real one is found, then counted like one (on
            # the 3-RPR five such searches came after the three nearest real ones: 2.5 s)
            if cands and looked >= EXACT:
                looked += 1
            continue
        looked += 1
        try:
            pose = platform_pose(cond, f, x, mech)
        except (TypeError, ValueError, ZeroDivisionError):
            pose = {}
        part = double_root_of(cond)
        text = (f"discriminant_{part.variable} P ({f.label}; the double root at {part.angle} "
                f"≈ {pose.get(part.angle, math.nan):.6g})")
        cands.append(Nearest(cond.id, text, space.distance(x), space.as_dict(x), fos[k], val,
                             pose=pose))
    cands.sort(key=lambda c: c.distance)
    return cands, done
