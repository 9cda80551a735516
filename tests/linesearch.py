"""An independent numerical search for singular designs along lines in design space.

Test helper for the completeness cross-check (tests/singular/test_crosscheck.py). Written
from scratch on purpose: it uses only the compiled KCM (`kcm_cli.kinematics.kcm.compile_kcm`)
and its numeric form (`kcm_cli.numeric.lambdified.NumericKCM`), nothing of
`kcm_cli/singular/` or `numeric/witness.py`, so that it cannot share their mistakes.

Along the line δ(t) = δ0 + t·v it solves, for (u, t, λ),

    F(u; δ(t)) = 0,    JF(u; δ(t))ᵀ λ = 0,    |λ|² = 1,

a square system (c + p + 1 equations and unknowns), by Levenberg–Marquardt
(`scipy.optimize.least_squares`) from seeded random starts. Its Jacobian is exact in u and
λ for the F and |λ| rows (JF itself) and by central differences of JF for the λᵀ JF rows
(second derivatives of F) and for t. A solution is a design on the line whose C-space has a
singular configuration u (λ is the self-stress). Positive parameters stay positive: t is
confined to where every `positive: true` parameter keeps at least 5 % of its value.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

import numpy as np
from scipy.optimize import least_squares

from kcm_cli.kinematics.kcm import KCM
from kcm_cli.numeric.lambdified import NumericKCM


@dataclass(frozen=True)
class Singular:
    """One singular design found on a line, with its configuration and self-stress."""

    t: float
    design: Dict[str, float]  # parameter name → value
    pose: Dict[str, float]  # pose name → value
    lam: np.ndarray  # the cokernel vector, in KCM row order
    residual: float  # max |F| there
    sigma_min: float  # smallest singular value of JF there, relative to the largest


class Line:
    """The design line δ0 + t·v of a mechanism, and the singular system on it."""

    def __init__(self, kcm: KCM, v: np.ndarray, nk: Optional[NumericKCM] = None):
        self.kcm = kcm
        self.nk = nk or NumericKCM(kcm)
        self.params = kcm.mechanism.parameters
        self.delta0 = self.nk.design_vector()
        self.v = np.asarray(v, float)
        self.c, self.p = kcm.c, kcm.p
        self.t_range = self._range()
        # A length scale for starting translations: the design's own size.
        self.scale = max(1.0, float(np.max(np.abs(self.delta0))) if len(self.delta0) else 1.0)

    def _range(self):
        lo, hi = -3.0, 3.0
        for i, prm in enumerate(self.params):
            if prm.positive and self.v[i] != 0:
                # δ0_i + t v_i ≥ 0.05 δ0_i
                bound = -0.95 * self.delta0[i] / self.v[i]
                if self.v[i] > 0:
                    lo = max(lo, bound)
                else:
                    hi = min(hi, bound)
        return lo, hi

    def delta(self, t: float) -> np.ndarray:
        return self.delta0 + t * self.v

    # The unknowns x = (u [p], t [1], λ [c]).
    def split(self, x):
        return x[: self.p], x[self.p], x[self.p + 1:]

    def residual(self, x) -> np.ndarray:
        u, t, lam = self.split(x)
        d = self.delta(t)
        J = self.nk.J(u, d)
        return np.concatenate([self.nk.F(u, d), J.T @ lam, [lam @ lam - 1.0]])

    def jacobian(self, x) -> np.ndarray:
        u, t, lam = self.split(x)
        d = self.delta(t)
        c, p = self.c, self.p
        J = self.nk.J(u, d)
        out = np.zeros((c + p + 1, p + 1 + c))
        out[:c, :p] = J  # ∂F/∂u
        out[c:c + p, p + 1:] = J.T  # ∂(Jᵀλ)/∂λ
        out[-1, p + 1:] = 2 * lam
        h = 1e-6
        for k in range(p):  # ∂(Jᵀλ)/∂u_k by central differences of JF
            e = np.zeros(p)
            e[k] = h
            out[c:c + p, k] = (self.nk.J(u + e, d).T @ lam - self.nk.J(u - e, d).T @ lam) / (2 * h)
        dp, dm = self.delta(t + h), self.delta(t - h)  # ∂/∂t
        out[:c, p] = (self.nk.F(u, dp) - self.nk.F(u, dm)) / (2 * h)
        out[c:c + p, p] = (self.nk.J(u, dp).T @ lam - self.nk.J(u, dm).T @ lam) / (2 * h)
        return out

    def start(self, rng) -> np.ndarray:
        u = np.empty(self.p)
        for i in range(0, self.p, 3):  # (θ, x, y) per mobile link
            u[i] = rng.uniform(-np.pi, np.pi)
            u[i + 1: i + 3] = rng.uniform(-self.scale, self.scale, 2)
        t = rng.uniform(*self.t_range)
        lam = rng.normal(size=self.c)
        return np.concatenate([u, [t], lam / np.linalg.norm(lam)])

    def solve(self, x0) -> Optional[Singular]:
        try:
            sol = least_squares(self.residual, x0, jac=self.jacobian, method="lm",
                                xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=200)
        except (ValueError, FloatingPointError, np.linalg.LinAlgError):
            return None
        x = sol.x
        if not np.all(np.isfinite(x)) or np.max(np.abs(self.residual(x))) > 1e-10:
            return None
        u, t, lam = self.split(x)
        lo, hi = self.t_range
        if not lo < t < hi:
            return None
        d = self.delta(t)
        s = self.nk.singular_values(u, d)
        rel = float(s[-1] / max(s[0], 1e-300)) if len(s) >= self.c else 0.0
        if rel > 1e-8:  # a converged λ must make JF singular; otherwise not a solution
            return None
        u = np.array([np.angle(np.exp(1j * v)) if i % 3 == 0 else v for i, v in enumerate(u)])
        return Singular(float(t), {prm.name: float(val) for prm, val in zip(self.params, d)},
                        dict(zip(self.kcm.pose.names, map(float, u))), lam,
                        float(np.max(np.abs(self.nk.F(u, d)))), rel)


def search(kcm: KCM, lines: int = 2, starts: int = 12, seed: int = 0,
           nk: Optional[NumericKCM] = None) -> List[Singular]:
    """Singular designs found on `lines` random lines through the file's design, from
    `starts` random starts each (seeded: the same every run)."""
    nk = nk or NumericKCM(kcm)
    rng = np.random.default_rng(seed)
    d = len(kcm.mechanism.parameters)
    found: List[Singular] = []
    for _ in range(lines):
        v = rng.normal(size=d)
        v /= np.linalg.norm(v) or 1.0
        line = Line(kcm, v, nk)
        for _ in range(starts):
            s = line.solve(line.start(rng))
            if s is not None:
                found.append(s)
    return found


# --------------------------------------------------------------- is it on a condition?


def relative_value(expr, values: Dict) -> float:
    """|e(δ)| over the sum of the |terms| of e at δ (a scale for 'vanishes')."""
    import sympy

    e = sympy.expand(expr)
    num = complex(e.evalf(30, subs=values))
    scale = sum(abs(complex(term.evalf(30, subs=values))) for term in sympy.Add.make_args(e))
    return abs(num) / max(scale, 1e-300)


def system_residual(equations: Sequence, unknowns: Sequence, values: Dict,
                    guess: Dict[str, float], rng, tries: int = 6) -> float:
    """The smallest max |equation| (relative to each equation's terms) over solves of an
    implicit `system` for its unknowns at the design `values`, the first solve starting
    from `guess` (the found configuration and self-stress), the others from random starts."""
    import sympy

    eqs = [sympy.expand(sympy.sympify(e).xreplace(values)) for e in equations]
    unknowns = list(unknowns)
    if not unknowns:
        return max((abs(complex(e.evalf())) for e in eqs), default=0.0)
    f = sympy.lambdify([unknowns], eqs, modules="numpy")
    terms = [sympy.lambdify([unknowns], [abs(t) for t in sympy.Add.make_args(e)], "numpy")
             for e in eqs]

    def rel(x):
        vals = np.asarray(f(x), dtype=float)
        scales = np.array([max(float(np.sum(np.abs(np.asarray(tf(x), float)))), 1e-12)
                           for tf in terms])
        return float(np.max(np.abs(vals) / scales)) if len(vals) else 0.0

    def fun(x):
        return np.asarray(f(x), dtype=float).ravel()

    starts = [np.array([guess.get(u.name, 0.0) for u in unknowns])]
    starts += [rng.normal(size=len(unknowns)) for _ in range(tries - 1)]
    best = np.inf
    for x0 in starts:
        try:
            sol = least_squares(fun, x0, method="trf" if len(eqs) < len(unknowns) else "lm",
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
        except (ValueError, np.linalg.LinAlgError):
            continue
        best = min(best, rel(sol.x))
        if best < 1e-9:
            break
    return best


# Distance of a found singular design from a reported condition (the cross-checks' rule).
FACTOR_TOL = 1e-6
SYSTEM_TOL = 1e-8


def on_condition(cond, kcm, mech, found, rng) -> float:
    """How far the found design is from `cond` (≤ tolerance: on it)."""
    values = {p.symbol: found.design[p.name] for p in mech.parameters}
    if cond.all_of:
        return max(relative_value(e, values) for e in cond.all_of)
    if cond.factors:
        return min(relative_value(f, values) for f in cond.factors)
    if cond.system is not None:
        guess = dict(found.pose)
        guess.update({f"lambda_{jn}_{k}": float(v) for (jn, k), v in zip(kcm.rows, found.lam)})
        r = system_residual(cond.system.equations, cond.system.unknowns, values,
                                       guess, rng)
        return r * FACTOR_TOL / SYSTEM_TOL  # on the factor scale
    if cond.compact == "every design":
        return 0.0
    from kcm_cli.numeric.platform_check import double_root_of, double_root_value

    if double_root_of(cond) is not None:  # P(t) has a double real root: its critical values
        delta = np.array([found.design[p.name] for p in mech.parameters], float)
        return double_root_value(cond, mech, delta)
    return np.inf
