"""Numerical witnesses: a design on a condition and a singular configuration of it.

For a component with support S we solve, in (pose u, design δ, stresses λ_k),

    F(u; δ) = 0,   JF(u; δ)ᵀ λ_k = 0,   |λ_k| = 1,   λ_k = 0 off S_k,   (λ_j · λ_k = 0)

by Levenberg–Marquardt from seeded random starts, with positive parameters as exp(w) so the
design respects its assumptions. A solution is an independent check of the symbolic result:
its design must lie on the reported condition (a factor, the all-of set, or the implicit
system), and JF's smallest singular value there must vanish.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.deadline import Deadline, OutOfTime, as_deadline
from kcm_cli.singular.analyse import unfinished
from kcm_cli.singular.conditions import Analysis, Condition, Witness
from kcm_cli.kinematics.kcm import KCM, compile_kcm
from kcm_cli.io.model import Mechanism
from kcm_cli.numeric import rank as ranks
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.solve import gauss_newton
from kcm_cli.numeric.work import Work
from kcm_cli.io.printing import ordered_sstr

RES_TOL = 1e-10  # max |r| of the singular system at a witness


class DesignMap:
    """δ = exp(w) for positive parameters, δ = w otherwise (assumptions kept by design)."""

    def __init__(self, mech: Mechanism):
        self.positive = np.array([p.positive for p in mech.parameters], bool)
        self.values = np.array([1.0 if p.value is None else float(p.value)
                                for p in mech.parameters])

    def delta(self, w):
        return np.where(self.positive, np.exp(np.clip(w, -30, 30)), w)

    def w_of(self, delta):
        return np.where(self.positive, np.log(np.maximum(delta, 1e-300)), delta)

    def start(self, rng, spread: float = 0.4) -> np.ndarray:
        base = self.w_of(np.where(self.positive, np.abs(self.values) + 1e-3, self.values))
        jitter = rng.normal(0.0, spread, size=base.shape)
        scale = np.where(self.positive, 1.0, np.maximum(np.abs(self.values), 0.5))
        return base + jitter * scale


def rows_of(kcm: KCM, joints: Sequence[str]) -> List[int]:
    return [i for i, (jn, _) in enumerate(kcm.rows) if jn in joints]


def lambdify_design(exprs: Sequence[sympy.Expr], mech: Mechanism) -> Callable:
    f = sympy.lambdify([sympy.Matrix(mech.design_symbols)], list(exprs), modules="numpy")
    return lambda d: np.asarray(f(np.asarray(d, float)), dtype=float).reshape(-1)


class SingularSystem:
    """F = 0, JFᵀλ_k = 0, |λ_k|² = 1 (and extra design equations), with exact Jacobian.

    Unknowns z = (u, w, λ_1, …): δ = exp(w) for positive parameters (DesignMap)."""

    def __init__(self, kcm: KCM, stress_rows: Sequence[Sequence[int]],
                 extra: Sequence[sympy.Expr] = ()):
        mech = kcm.mechanism
        self.kcm, self.rows = kcm, [list(r) for r in stress_rows]
        self.dm = DesignMap(mech)
        u, d = list(kcm.pose.symbols), list(mech.design_symbols)
        J = kcm.jacobian()
        lams, res = [], list(kcm.equations)
        for k, rows in enumerate(self.rows):
            lam = [sympy.Symbol(f"_lam{k}_{i}") for i in rows]
            lams.extend(lam)
            for col in range(J.shape[1]):
                res.append(sum(l * J[i, col] for l, i in zip(lam, rows)))
            res.append(sum(l ** 2 for l in lam) - 1)
        res.extend(extra)
        z = u + d + lams
        self.np, self.nd, self.nl = len(u), len(d), len(lams)
        R = sympy.Matrix(res)
        self._f = sympy.lambdify([z], res, modules="numpy", cse=True)
        self._j = sympy.lambdify([z], R.jacobian(z), modules="numpy", cse=True)
        self.m = len(res)

    def _full(self, x):
        """x = (u, w, λ) → z = (u, δ, λ)."""
        z = np.array(x, float)
        z[self.np:self.np + self.nd] = self.dm.delta(x[self.np:self.np + self.nd])
        return z

    def residual(self, x):
        r = np.asarray(self._f(self._full(x)), float).ravel()
        return np.where(np.isfinite(r), r, 1e6)

    def jacobian(self, x):
        z = self._full(x)
        jm = np.array(self._j(z), float).reshape(self.m, len(x))
        sl = slice(self.np, self.np + self.nd)
        jm[:, sl] *= np.where(self.dm.positive, z[sl], 1.0)  # chain rule through exp(w)
        return np.where(np.isfinite(jm), jm, 0.0)

    def split(self, x):
        z = self._full(x)
        u, delta = z[:self.np], z[self.np:self.np + self.nd]
        lams, k = [], self.np + self.nd
        for rows in self.rows:
            lam = np.zeros(self.kcm.c)
            lam[rows] = z[k:k + len(rows)]
            lams.append(lam)
            k += len(rows)
        return u, delta, lams


def solve_singular(nk: NumericKCM, mech: Mechanism, stress_rows: Sequence[Sequence[int]],
                   extra: Sequence[sympy.Expr] = (), tries: int = 40, seed: int = 0,
                   deadline: Optional[Deadline] = None, system: Optional[SingularSystem] = None,
                   accept: Optional[Callable] = None, keep: int = 2):
    """(u, δ, [λ_k]) with F = 0 and JFᵀλ_k = 0 on the given rows, or None.

    Each try first assembles the mechanism (F = 0 at a jittered design) and starts the
    stresses from JF's left singular vectors there, then solves the whole system."""
    from scipy.optimize import least_squares

    ss = system or SingularSystem(nk.kcm, stress_rows, extra)
    rng = np.random.default_rng(seed)
    dm = ss.dm
    scale = max(1.0, float(np.max(np.abs(dm.values)))) if len(dm.values) else 1.0
    found = []
    work = Work(deadline)
    for t in range(tries):
        if work.stop() or len(found) >= keep:
            break
        # Start near the file's design, wider as tries fail: witnesses a user recognises.
        w0 = dm.start(rng, spread=min(0.4, 0.05 * (1 + t)))
        delta0 = dm.delta(w0)
        u0 = np.empty(nk.p)
        u0[0::3] = rng.uniform(-np.pi, np.pi, nk.p // 3)
        u0[1::3] = rng.normal(0, scale, nk.p // 3)
        u0[2::3] = rng.normal(0, scale, nk.p // 3)
        try:
            a = least_squares(lambda u: nk.F(u, delta0), u0, jac=lambda u: nk.J(u, delta0),
                              method="lm" if nk.c >= nk.p else "trf", max_nfev=200)
            uu = a.x
            U, _, _ = np.linalg.svd(nk.J(uu, delta0))
            parts = [uu, w0]
            for rows in ss.rows:
                v = U[rows, -1] if np.linalg.norm(U[rows, -1]) > 1e-3 else rng.normal(size=len(rows))
                parts.append(v / np.linalg.norm(v))
            x0 = np.concatenate(parts)
            # MINPACK's "lm" on the two-stress system of a corank-2 component gave other
            # points from the same start, bit for bit the same residuals and Jacobians,
            # in 1 run of 3-8 (issue 12: 3rpr.yaml, 3rrr.yaml); "trf" is reproducible.
            method = "lm" if ss.m >= len(x0) and len(ss.rows) == 1 else "trf"
            sol = least_squares(ss.residual, x0, jac=ss.jacobian, method=method,
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=300)
            x, err = newton(ss, sol.x)
        except (ValueError, np.linalg.LinAlgError, FloatingPointError):
            continue
        if err < RES_TOL:
            u, delta, lams = ss.split(x)
            if np.any(dm.positive & (np.abs(delta) < 1e-3 * scale)):
                continue  # a positive length driven to ~0: degenerate, not a design
            if accept is not None and not accept(delta):
                continue
            # Every joint of the support must carry load: otherwise it is another component.
            if all(_loaded(lam, rows, nk.kcm) for lam, rows in zip(lams, ss.rows)):
                found.append((u, delta, lams))
    if not found:
        return None
    ref = dm.values
    return min(found, key=lambda f: float(np.linalg.norm((f[1] - ref) / np.maximum(np.abs(ref), 1.0))))


def newton(ss: SingularSystem, x, steps: int = 30):
    """Polish a least-squares solution of the singular system by Gauss–Newton ("decrease"
    steps: minimum-norm, kept while max |r| falls): quadratic convergence onto the
    solution set of an under- or well-determined system from a nearby point."""
    s = gauss_newton(ss.residual, ss.jacobian, x, tol=1e-14, maxit=steps, rule="decrease",
                     diverged=1e3)
    return s.x, s.error


def _loaded(lam, rows, kcm, tol=1e-7) -> bool:
    joints = {}
    for i in rows:
        joints.setdefault(kcm.rows[i][0], 0.0)
        joints[kcm.rows[i][0]] += lam[i] ** 2
    return all(v ** 0.5 > tol for v in joints.values())


def make_witness(nk: NumericKCM, mech: Mechanism, u, delta, factor: Optional[str] = None) -> Witness:
    """The witness found at (u, δ): its design and pose, max |F|, σ_min/σ_max of JF and the
    corank of JF there (the one rank rule, `numeric.rank`)."""
    s = nk.singular_values(u, delta)
    return Witness({p.name: float(v) for p, v in zip(mech.parameters, delta)},
                   {n: float(v) for n, v in zip(nk.kcm.pose.names, u)},
                   float(np.max(np.abs(nk.F(u, delta)))), ranks.relative_sigma_min(s, nk.c),
                   nk.c - ranks.rank_of(s), factor, True)


def nearest_factor(factors: Sequence[sympy.Expr], mech: Mechanism, delta) -> Tuple[int, float]:
    """Index of the factor closest to vanishing at δ, and its first-order distance |g|/|∇g|."""
    syms = mech.design_symbols
    g = lambdify_design(factors, mech)(delta)
    grads = lambdify_design([sympy.diff(f, s) for f in factors for s in syms], mech)(delta)
    grads = grads.reshape(len(factors), len(syms))
    d = np.abs(g) / np.maximum(np.linalg.norm(grads, axis=1), 1e-300)
    i = int(np.nanargmin(d))
    return i, float(d[i])


def check_system(cond: Condition, mech: Mechanism, kcm: KCM, u, delta, lams) -> float:
    """Max residual of an implicit condition's equations at a numerically found point."""
    from scipy.optimize import least_squares

    sysm = cond.system
    vals = dict(zip(mech.design_symbols, [float(x) for x in delta]))
    pose = dict(zip(kcm.pose.symbols, [float(x) for x in u]))
    known = {s: pose[s] for s in sysm.unknowns if s in pose}
    lam_names = {f"lambda_{jn}_{k}": i for i, (jn, k) in enumerate(kcm.rows)}
    for s in sysm.unknowns:
        if s.name in lam_names:
            known[s] = float(lams[0][lam_names[s.name]])
    free = [s for s in sysm.unknowns if s not in known]
    exprs = [e.xreplace({**vals, **known}) for e in sysm.equations]
    if not free:
        return float(max(abs(complex(sympy.N(e))) for e in exprs))
    f = sympy.lambdify([free], exprs, modules="numpy")
    sol = least_squares(lambda z: np.asarray(f(z), float), np.ones(len(free)), xtol=1e-15,
                        ftol=1e-15, gtol=1e-15)
    return float(np.max(np.abs(sol.fun)))


def relative_residual(exprs, mech, delta) -> float:
    """How far δ is from the common zero of the all-of equations: the largest over the
    equations of |g|/|∇g|, a product counting by its nearest factor."""
    worst = 0.0
    for e in exprs:
        parts = list(e.args) if isinstance(e, sympy.Mul) else [e]
        worst = max(worst, nearest_factor(parts, mech, delta)[1])
    return worst


def witness_for(cond: Condition, mech: Mechanism, kcm: KCM, nk: NumericKCM, seed: int = 0,
                deadline=None, factor: Optional[sympy.Expr] = None, tries: int = 60):
    """A checked witness for a condition (optionally on one given factor), or a flagged one."""
    if cond.corank == 1:
        stress = [rows_of(kcm, cond.support)]
    else:
        stress = [rows_of(kcm, loop) for loop in cond.loops[:cond.corank]]
    extra = [factor] if factor is not None else []
    accept = None
    if factor is not None and len(cond.factors) > 1:
        others = [f for f in cond.factors if f != factor]
        # On the given factor only: a design where two factors meet proves less.
        accept = lambda delta: nearest_factor(others, mech, delta)[1] > 1e-6
    found = solve_singular(nk, mech, stress, extra=extra, seed=seed, deadline=deadline,
                           tries=tries, accept=accept)
    if found is None:
        return Witness({}, {}, float("nan"), float("nan"), 0, None, False), None
    u, delta, lams = found
    label = None
    if cond.factors:
        i, _ = nearest_factor(cond.factors, mech, delta)
        label = ordered_sstr(cond.factors[i], [p.name for p in mech.parameters])
    return make_witness(nk, mech, u, delta, label), (u, delta, lams)


def attach_witnesses(analysis: Analysis, mech: Mechanism, kcm: Optional[KCM] = None,
                     deadline: Optional[Deadline] = None, seed: int = 0) -> Analysis:
    """`analysis` with a checked witness on every condition; `PartialAnalysis` (the
    conditions without witnesses) when the `deadline` passes first."""
    deadline = as_deadline(deadline)
    kcm = kcm or compile_kcm(mech)
    try:
        conditions = _witnessed(analysis.conditions, mech, kcm, deadline, seed)
    except OutOfTime as e:
        raise unfinished(analysis, e.where) from None
    return replace(analysis, conditions=tuple(conditions))


def _witnessed(conditions: Sequence[Condition], mech: Mechanism, kcm: KCM, deadline: Deadline,
               seed: int) -> List[Condition]:
    nk = NumericKCM(kcm)
    work = Work(deadline)
    out = []
    for n, cond in enumerate(conditions):
        work.check(f"witness for {cond.id}")
        w, found = witness_for(cond, mech, kcm, nk, seed=seed + n, deadline=deadline)
        notes = tuple(cond.notes) + tuple(_witness_notes(cond, w, found, mech, kcm))
        out.append(replace(cond, witness=w, notes=notes))
    return out


def _witness_notes(cond: Condition, w: Witness, found, mech: Mechanism, kcm: KCM) -> List[str]:
    """What the witness says about the symbolic result: where it is not on the condition
    as reported (no listed factor, not all of the equations, another rank, not the system)."""
    notes = []
    delta = np.array(list(w.design.values()))
    if not w.found:
        notes.append("no real witness found by the numerical search")
    elif cond.factors:
        _, dist = nearest_factor(cond.factors, mech, delta)
        if dist > 1e-6:
            notes.append(f"the witness design lies on no listed factor (distance {dist:.1e})")
    elif cond.all_of:
        dist = relative_residual(cond.all_of, mech, delta)
        if dist > 1e-6:
            notes.append(f"the witness design misses the all-of conditions (distance {dist:.1e})")
        # Independent simultaneous conditions: the rank of their gradients there.
        rank = _design_rank(cond.all_of, mech, delta)
        if rank != cond.codimension - (kcm.p - kcm.c):
            notes.append(f"at the witness the all-of conditions have rank {rank}, not "
                         f"{cond.codimension - (kcm.p - kcm.c)} as counted")
    if w.found and not cond.factors and not cond.all_of:
        from kcm_cli.numeric.platform_check import double_root_value

        v = double_root_value(cond, mech, delta)
        if v is not None and v > 1e-6:
            notes.append(f"the witness design is not on the double-root condition (nearest "
                         f"critical value of P {v:.1e})")
    if w.found and cond.system is not None:
        r = check_system(cond, mech, kcm, *found)
        if r > 1e-6:
            notes.append(f"witness does not satisfy the implicit system (residual {r:.1e})")
    return notes


def _design_rank(exprs, mech, delta, tol=1e-6) -> int:
    """Number of independent equations among `exprs` at δ. A product of factors counts by
    the factor that vanishes there (its gradient, normalised). The rank rule of
    `numeric.rank` with a looser `tol`: a witness design is on the conditions only to the
    accuracy of its search, so nearly parallel gradients there count as one."""
    syms = mech.design_symbols
    rows = []
    for e in exprs:
        parts = list(e.args) if isinstance(e, sympy.Mul) else [e]
        i, _ = nearest_factor(parts, mech, delta)
        g = lambdify_design([sympy.diff(parts[i], s) for s in syms], mech)(delta)
        rows.append(g / max(np.linalg.norm(g), 1e-300))
    return ranks.rank(np.array(rows), rtol=tol)
