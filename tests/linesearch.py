"""An independent numerical search for singular designs along lines in design space.

Test helper for the completeness cross-check (tests/crosscheck.py, used by
tests/singular/test_crosscheck*.py). The search (`Line`, `search`) is written from scratch
on purpose: it uses only the compiled KCM (`kcm_cli.kinematics.kcm.compile_kcm`) and its
numeric form (`kcm_cli.numeric.lambdified.NumericKCM`), nothing of `kcm_cli/singular/` or
`numeric/witness.py`, so that the designs it finds cannot share their mistakes. Only the
second part (`locate`, "is it on a condition?") reads kcm's results — the conditions being
checked — and decides a factor's regions with kcm's numeric region test
(`numeric.check_region`), and a condition kind without equations with kcm's own numeric
evaluation of it (`EVALUATORS`).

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

import functools
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import least_squares

from kcm_cli.kinematics.kcm import KCM
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.platform_check import double_root_value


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
    """|e(δ)| over the sum of the |terms| of e at δ (a scale for 'vanishes'); a product
    by its factor nearest to vanishing (not multiplied out)."""
    import sympy

    if isinstance(expr, sympy.Mul) or (isinstance(expr, sympy.Pow) and expr.exp.is_Integer
                                       and expr.exp > 0):
        parts = [a.base if isinstance(a, sympy.Pow) and a.exp.is_Integer else a
                 for a in sympy.Mul.make_args(expr) if not a.is_number]
        return min((relative_value(a, values) for a in parts), default=1.0)
    syms, terms = _terms_fn(expr)
    with np.errstate(all="ignore"):
        v = np.asarray(terms(*[complex(values[s]) for s in syms]), complex).ravel()
    if not np.all(np.isfinite(v)):
        return np.inf
    return float(abs(np.sum(v)) / max(float(np.sum(np.abs(v))), 1e-300))


@functools.lru_cache(maxsize=None)
def _terms_fn(expr):
    """The expanded expression's terms as one numeric function of its symbols (complex
    arithmetic: a square root of a negative number stays finite)."""
    import sympy

    e = sympy.expand(expr)
    syms = tuple(sorted(e.free_symbols, key=lambda s: s.name))
    return syms, sympy.lambdify(syms, list(sympy.Add.make_args(e)), modules="numpy")


def system_residual(equations: Sequence, unknowns: Sequence, values: Dict,
                    guess: Dict[str, float], rng, tries: int = 6) -> float:
    """The smallest max |equation| (relative to each equation's terms) over solves of an
    implicit `system` for its unknowns at the design `values`, the first solve starting
    from `guess` (the found configuration and self-stress), the others from random starts."""
    unknowns = list(unknowns)
    params = tuple(sorted(values, key=lambda s: s.name))
    f, terms, n_eqs = _compiled_system(tuple(equations), tuple(unknowns), params)
    p = [float(values[s]) for s in params]
    if not unknowns:
        return float(np.max(np.abs(f([], p))), initial=0.0)

    def rel(x):
        vals = np.asarray(f(x, p), dtype=float)
        scales = np.maximum([float(np.sum(np.abs(np.asarray(tf(x, p), float))))
                             for tf in terms], 1e-12)
        return float(np.max(np.abs(vals) / scales)) if len(vals) else 0.0

    def fun(x):
        return np.asarray(f(x, p), dtype=float).ravel()

    starts = [np.array([guess.get(u.name, 0.0) for u in unknowns])]
    starts += [rng.normal(size=len(unknowns)) for _ in range(tries - 1)]
    best = np.inf
    for x0 in starts:
        try:
            sol = least_squares(fun, x0, method="trf" if n_eqs < len(unknowns) else "lm",
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
        except (ValueError, np.linalg.LinAlgError):
            continue
        best = min(best, rel(sol.x))
        if best < 1e-9:
            break
    return best


@functools.lru_cache(maxsize=64)
def _compiled_system(equations, unknowns, params):
    """An implicit system's equations and each one's |terms| (expanded in the unknowns and
    the design parameters) as numeric functions of (unknowns, parameters): compiled once
    per system, evaluated at every design."""
    import sympy

    eqs = [sympy.expand(sympy.sympify(e)) for e in equations]
    eqs = [e for e in eqs if e != 0]
    f = sympy.lambdify([list(unknowns), list(params)], eqs, modules="numpy")
    terms = [sympy.lambdify([list(unknowns), list(params)],
                            [sympy.Abs(t) for t in sympy.Add.make_args(e)], "numpy")
             for e in eqs]
    return f, terms, len(eqs)


# Distance of a found singular design from a reported condition (the cross-checks' rule).
FACTOR_TOL = 1e-6
SYSTEM_TOL = 1e-8


def on_condition(cond, kcm, mech, found, rng) -> float:
    """How far the found design is from `cond` (≤ `FACTOR_TOL`: on it, and inside one of
    the vanishing factor's regions when it has any); `locate` also says why not."""
    return locate(cond, kcm, mech, found, rng)[0]


def locate(cond, kcm, mech, found, rng) -> Tuple[float, str]:
    """(distance, why not): the found design against `cond`.

    - factors: the smallest relative value of a factor that vanishes there *and* whose
      regions (when it has any) hold there (`region_verdict`); a vanishing factor outside
      every region of its branch does not count (the distance is then inf, and `why` says
      which region failed);
    - all of `all_of`; an implicit `system` solved for its unknowns from the found
      configuration and self-stress;
    - any other kind: the condition's own numeric evaluation (`numeric_value`), when kcm
      has one; inf (with the reason) when it has none.
    """
    values = {p.symbol: found.design[p.name] for p in mech.parameters}
    if cond.all_of:
        return max(relative_value(e, values) for e in cond.all_of), ""
    if cond.factors:
        nearest, why = np.inf, ""
        for f in cond.factors:
            v = relative_value(f, values)
            if v > FACTOR_TOL:
                nearest = min(nearest, v)
                continue
            ok, reason = region_verdict(cond, mech, found.design, f, guess=found.pose)
            if ok:
                return v, ""
            why = (f"{f} = 0 there ({v:.1e}) but "
                   + ("outside every region of it" if ok is False else
                      "its region is undecided") + f": {reason}")
        return (np.inf, why) if why else (nearest, "")
    if cond.system is not None:
        guess = dict(found.pose)
        guess.update({f"lambda_{jn}_{k}": float(v) for (jn, k), v in zip(kcm.rows, found.lam)})
        r = system_residual(cond.system.equations, cond.system.unknowns, values,
                                       guess, rng)
        return r * FACTOR_TOL / SYSTEM_TOL, ""  # on the factor scale
    if cond.compact == "every design":
        return 0.0, ""
    v = numeric_value(cond, mech, found.design, rng)
    if v is None:
        return np.inf, f"{cond.id}: a condition kind without a numeric evaluation"
    return v, ""


# Numeric evaluations of condition kinds that are neither factors, all_of nor a system
# (kcm's own: e.g. a platform's double root, `numeric.platform_check.double_root_value`):
# each takes (cond, mech, δ) and returns a value that is 0 on
# the condition, or None when the condition is not of its kind.
EVALUATORS = (double_root_value,)


def numeric_value(cond, mech, design: Dict[str, float], rng=None,
                  step: float = 1e-3) -> Optional[float]:
    """The condition's distance by kcm's own numeric evaluation of its kind (None: no
    evaluator knows it), on the factors' scale: its value at the design over the median of
    its values at designs moved by `step` (relative, random directions), times `step`
    (an evaluator's value need not be relative: a platform's critical values are small
    everywhere)."""
    rng = rng if rng is not None else np.random.default_rng(0)
    x = np.array([design[p.name] for p in mech.parameters], float)
    for fn in EVALUATORS:
        v = fn(cond, mech, x)
        if v is None:
            continue
        moved = [fn(cond, mech, x * (1 + step * rng.standard_normal(len(x))))
                 for _ in range(5)]
        ref = float(np.median([m for m in moved if m is not None] or [np.inf]))
        if not np.isfinite(ref):
            return np.inf
        return step * float(v) / ref if ref > 0 else (0.0 if v == 0 else np.inf)
    return None


# ------------------------------------------------------------- inside a factor's region


def _same_up_to_sign(a, b) -> bool:
    import sympy

    return sympy.expand(a - b) == 0 or sympy.expand(a + b) == 0


def regions_of(cond, factor) -> list:
    """The condition's regions that belong to `factor` (their factor ±it)."""
    return [r for r in cond.regions if r.factor is not None and _same_up_to_sign(r.factor, factor)]


def region_verdict(cond, mech, design: Dict[str, float], factor,
                   guess: Optional[Dict[str, float]] = None) -> Tuple[Optional[bool], str]:
    """Whether the design (on `factor`) is inside one of the factor's regions: True (or
    the factor has none), False with the reason, None when an implicit part was not
    solved. Decided by kcm's numeric region test (`numeric.check_region`) on the regions
    whose branch vanishes at the design (all of the factor's when none seems to); an
    implicit part left undecided there is solved once more from `guess` (a configuration
    found at the design)."""
    from kcm_cli.io.model import pose_names
    from kcm_cli.numeric.check_region import RegionNum, SystemPart
    from kcm_cli.numeric.distance import Space
    from kcm_cli.numeric.work import Work

    regs = regions_of(cond, factor)
    if not regs:
        return True, ""
    values = {p.symbol: design[p.name] for p in mech.parameters}
    near = [r for r in regs if relative_value(r.branch, values) <= FACTOR_TOL]
    x = np.array([design[p.name] for p in mech.parameters], float)
    space = Space(mech, x)
    by_name = {p.name: p.symbol for p in mech.parameters}
    names = [n for link in mech.mobile_links for n in pose_names(link)]
    whys, undecided = [], False
    for r in near or regs:
        num = RegionNum(r, space, by_name, names)
        ok, why = num.decide(x, Work())
        if ok is None and guess is not None:
            parts = [p for p in num.parts if isinstance(p, SystemPart)]
            rng = np.random.default_rng(0)
            if all(system_residual(p.part.equations, p.part.unknowns, values, guess, rng)
                   <= SYSTEM_TOL for p in parts):
                ok = all(q.decide(x)[0] for q in num.explicit()) or None
        if ok:
            return True, ""
        undecided = undecided or ok is None
        whys.append(f"[{r.text()}] {why}")
    return (None if undecided else False), "; ".join(whys[:3])


def vanishing_factors(cond, mech, design: Dict[str, float], tol: float = FACTOR_TOL) -> list:
    """The condition's factors that vanish at the design (relative value ≤ tol)."""
    values = {p.symbol: design[p.name] for p in mech.parameters}
    return [f for f in cond.factors if relative_value(f, values) <= tol]
