"""The design check of an implicit condition: E(δ, z) = 0 for some values z of its
unknowns (a `System`: the chain statics of several loops, Eqs. 13 and 18, kept unsolved).

Scale-free throughout: the design in the coordinates ξ of `numeric.distance` (lengths / L),
the unknowns that are pose translations in units of L too (angles and force multipliers as
they are), each equation divided by the size of its gradient (or of its value) at the
point it is fitted from, so that its residual reads as a distance in units of L.

Is δ0 on it? Fit z with δ held at δ0 (least squares from the witness's values and seeded
random starts); on it when the fit's relative residual is ≤ `ON` (1e-9). How far is it?
min d(δ, δ0)² over (δ, z) subject to E(δ, z) = 0 (SLSQP), started from the witness and from
the best fit at δ0. The fitted z is also handed to `numeric.realise` as a start for the
configuration (its unknowns are pose parameters).
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.numeric.check_result import ConditionCheck, Nearest, search_note
from kcm_cli.numeric.distance import Space, canonical
from kcm_cli.numeric.work import Work

LATE = "not checked: the time budget ran out"
ON = 1e-9  # relative residual of a fit that solves the system


class SystemProblem:
    """E(δ, z) of an implicit condition as numbers, with its sparse Jacobian, in scaled
    variables w = (ξ, z̃).

    The Jacobian is built entry by entry where a variable occurs: a big system (hundreds of
    equations, each in a few unknowns) is sparse, and its dense symbolic Jacobian alone
    would take longer than any time budget. `ready` is False when `work` ran out while
    building it.
    """

    def __init__(self, sysm, space: Space, by_name, work: Work, pose_names=(),
                 angles: Sequence[str] = ("theta_",)):
        """`sysm` is a `System` (a condition's, or an implicit part of a region);
        `pose_names` the unknowns' names that are pose parameters (those starting x_ or y_
        are translations, in units of L); `angles` the name prefixes of angle unknowns."""
        self.space = space
        self.eqs = [canonical(e, by_name) for e in sysm.equations]
        self.unknowns = [canonical(u, by_name) for u in sysm.unknowns]
        self.n, self.m = len(space.params), len(self.unknowns)
        pose = set(pose_names)
        self.zunit = np.array([space.L if (u.name in pose and u.name[:2] in ("x_", "y_"))
                               else 1.0 for u in self.unknowns])
        self.is_angle = np.array([u.name.startswith(tuple(angles)) for u in self.unknowns],
                                 bool)
        self.unit = np.concatenate([space.unit, self.zunit])
        allv = list(space.params) + list(self.unknowns)
        self._E = sympy.lambdify([allv], self.eqs, modules="numpy")
        self.ready = True
        self.norms = np.ones(len(self.eqs))
        # Exact derivatives by complex step (the equations are polynomials in sines and
        # cosines); symbolic only when a piece is not analytic.
        from kcm_cli.numeric.distance import _NON_ANALYTIC

        self._analytic = not any(e.has(*_NON_ANALYTIC) for e in self.eqs)
        self._DE = None
        if not self._analytic:
            col = {v: k for k, v in enumerate(allv)}
            where, entries = [], []
            for i, e in enumerate(self.eqs):
                for v in sorted(e.free_symbols & set(col), key=col.get):
                    where.append((i, col[v]))
                    entries.append(sympy.diff(e, v))
                if work.stop():
                    self.ready = False
                    return
            self._DE = sympy.lambdify([allv], entries, modules="numpy")
            self._rows = np.array([w[0] for w in where], dtype=int)
            self._cols = np.array([w[1] for w in where], dtype=int)
            self._entries = len(entries)

    # raw variables v = unit · w
    def _res_raw(self, v) -> np.ndarray:
        with np.errstate(all="ignore"):
            return np.array(self._E(v), dtype=float).reshape(len(self.eqs))

    def _jac_raw(self, v, cols: Optional[np.ndarray] = None) -> np.ndarray:
        """∂E/∂v (raw variables), on the columns `cols` only when given."""
        k = self.n + self.m
        if self._analytic:
            v = np.asarray(v, float)
            cols = np.arange(k) if cols is None else cols
            h = 1e-30 * np.maximum(1.0, np.abs(v[cols]))
            V = np.repeat(v.astype(complex)[:, None], len(cols), axis=1)
            V[cols, np.arange(len(cols))] += 1j * h
            with np.errstate(all="ignore"):
                vals = self._E(V)
            out = np.zeros((len(self.eqs), len(cols)))
            for i, e in enumerate(vals):
                out[i] = np.broadcast_to(np.asarray(e, dtype=complex), (len(cols),)).imag / h
            return out
        out = np.zeros((len(self.eqs), k))
        if self._entries:
            with np.errstate(all="ignore"):
                values = np.array(self._DE(v), dtype=float).reshape(self._entries)
            out[self._rows, self._cols] = values
        return out if cols is None else out[:, cols]

    def normalise_at(self, w) -> None:
        """Divide each equation by the size of its gradient (in w) at `w` (its value if
        the gradient vanishes, 1 if both do): residuals then read in units of L."""
        v = w * self.unit
        J = self._jac_raw(v) * self.unit
        r = self._res_raw(v)
        n = np.linalg.norm(J, axis=1)
        n = np.where(np.isfinite(n) & (n > 0), n, np.where(np.isfinite(r) & (r != 0),
                                                          np.abs(r), 1.0))
        self.norms = n

    def res(self, w) -> np.ndarray:
        return self._res_raw(np.asarray(w, float) * self.unit) / self.norms

    def jac(self, w) -> np.ndarray:
        return (self._jac_raw(np.asarray(w, float) * self.unit) * self.unit) / self.norms[:, None]

    def jac_z(self, w) -> np.ndarray:
        """∂/∂z̃ of `res` (the design held): the unknowns' columns of `jac` alone."""
        cols = np.arange(self.n, self.n + self.m)
        return ((self._jac_raw(np.asarray(w, float) * self.unit, cols) * self.unit[cols])
                / self.norms[:, None])

    def text(self) -> str:
        """The equations, as the check reports them."""
        return "; ".join(map(str, self.eqs))


def fit_system(cond, space: Space, by_name, work: Work, pose_names=(), starts: int = 24):
    """(problem, z at δ0 in raw units or None, relative residual, finished)."""
    problem = SystemProblem(cond.system, space, by_name, work, pose_names)
    if not problem.ready:
        return problem, None, math.inf, False
    z_starts = _unknown_starts(cond, problem, space, starts)
    zt, r, done = _fit_at_design(problem, space, z_starts, work)
    z = None if zt is None else zt * problem.zunit
    return problem, z, r, done


def is_raw(cond) -> bool:
    """Whether the system is the raw self-stress system F = 0, λᵀJF = 0 on the support (its
    unknowns the whole pose and λ): then `numeric.realise` is the same question, asked
    better (structured starts), and its best point is the start of the distance search."""
    return any(type(r).__name__ in ("JointsHold", "StressBalances")
               for r in cond.pose_relations)


def check_system(cond, space: Space, by_name, work: Work, starts: int = 24, pose_names=(),
                 probe=None):
    """The `ConditionCheck` of an implicit condition (see the module docstring), and the
    fitted unknowns at δ0 as {name: value} (None when no fit was made).

    `probe(cond, design)` is `numeric.realise` at a design (a `Realisation`): for the raw
    self-stress system it decides membership at δ0 instead of the fit, and its best point
    starts the distance search."""
    if work.stop():
        return ConditionCheck(cond.id, cond.corank, "system", False, None, LATE, False), None
    if probe is not None and is_raw(cond):
        problem = SystemProblem(cond.system, space, by_name, work, pose_names)
        rz = probe(cond, space.as_dict(space.x0))
        if rz.found:
            return ConditionCheck(cond.id, cond.corank, "system", True,
                                  Nearest(cond.id, problem.text(), 0.0,
                                          space.as_dict(space.x0.copy()), realised=True,
                                          residual=rz.residual, sigma_min=rz.sigma,
                                          pose=dict(rz.pose))), dict(rz.pose)
        known = {**rz.pose, **rz.stress}
        z = (np.array([known.get(u.name, 0.0) for u in problem.unknowns])
             if rz.pose else None)
        r, done = math.inf, True
    else:
        problem, z, r, done = fit_system(cond, space, by_name, work, pose_names, starts)
    if not problem.ready:
        return ConditionCheck(cond.id, cond.corank, "system", False, None, LATE, False), None
    hint = None if z is None else {u.name: float(v) for u, v in zip(problem.unknowns, z)}
    if z is not None and r <= ON:
        return ConditionCheck(cond.id, cond.corank, "system", True,
                              Nearest(cond.id, problem.text(), 0.0,
                                      space.as_dict(space.x0.copy()))), hint
    w_starts = []
    wit = cond.witness
    if wit is not None and wit.found:
        wd = np.array([float(wit.design.get(nm, v)) for nm, v in zip(space.names, space.x0)])
        z0 = np.array([float(wit.pose.get(u.name, wit.design.get(u.name, 0.0)))
                       for u in problem.unknowns])
        w_starts.append(np.concatenate([wd / space.unit, z0 / problem.zunit]))
    if z is not None:
        w_starts.append(np.concatenate([space.xi0, z / problem.zunit]))
    best, finished = _nearest_design(problem, space, w_starts, work)
    best = None if best is None else Nearest(cond.id, problem.text(), best[0],
                                             space.as_dict(best[1]))
    on = best is not None and best.distance <= space.tol
    note = search_note(done and finished, best, "no real solution of the system was reached")
    return (ConditionCheck(cond.id, cond.corank, "system", on, best, note, done and finished),
            hint)


def _unknown_starts(cond, problem: SystemProblem, space: Space, starts: int
                    ) -> List[np.ndarray]:
    """Starts for the scaled unknowns z̃ — the witness's values first, then `starts` seeded
    ones (angles uniform, the rest standard normal)."""
    out = []
    w = cond.witness
    if w is not None and w.found:
        out.append(np.array([float(w.pose.get(u.name, w.design.get(u.name, 0.0)))
                             for u in problem.unknowns]) / problem.zunit)
    return out + seeded_starts(problem, starts)


def seeded_starts(problem: SystemProblem, starts: int) -> List[np.ndarray]:
    """`starts` seeded starts for the scaled unknowns z̃: angles spread evenly round the
    circle (then shuffled a little), the rest standard normal."""
    rng = np.random.default_rng(0)
    out = []
    for k in range(starts):
        z = rng.standard_normal(problem.m)
        na = int(problem.is_angle.sum())
        z[problem.is_angle] = (-math.pi + 2 * math.pi * (k + rng.uniform(0, 1, na)) / starts)
        out.append(z)
    return out


def fit_at(problem: SystemProblem, xi, z_starts: Sequence[np.ndarray], work: Work
           ) -> Tuple[Optional[np.ndarray], float]:
    """The best least-squares fit of z̃ with the design held at ξ: (z̃, relative max |E|)."""
    z, r, _ = _fit_at_design(problem, None, z_starts, work, xi)
    return z, r


def _fit_at_design(problem: SystemProblem, space: Optional[Space],
                   z_starts: Sequence[np.ndarray], work: Work, xi=None
                   ) -> Tuple[Optional[np.ndarray], float, bool]:
    """The best least-squares fit of z̃ with δ held at δ0 (or at ξ): (z̃, relative max |E|,
    finished). Each fit's residual is measured with the equations normalised at the point
    it reached (a relative residual: the value of each equation over its gradient)."""
    from scipy.optimize import least_squares

    n = problem.n
    xi0 = space.xi0 if xi is None else np.asarray(xi, float)

    def w_of(z):
        return np.concatenate([xi0, z])

    method = "lm" if len(problem.eqs) >= problem.m else "trf"
    best_z, best_r = None, math.inf
    for k, z0 in enumerate(z_starts):
        if k and work.stop():
            return best_z, best_r, False
        problem.normalise_at(w_of(z0))
        try:
            with np.errstate(all="ignore"):
                sol = least_squares(lambda z: problem.res(w_of(z)),
                                    z0, jac=lambda z: problem.jac_z(w_of(z)),
                                    method=method, xtol=1e-15, ftol=1e-15, gtol=1e-15,
                                    max_nfev=40)
        except ValueError:
            continue
        problem.normalise_at(w_of(sol.x))
        rr = problem.res(w_of(sol.x))
        r = float(np.max(np.abs(rr), initial=0.0)) if np.all(np.isfinite(rr)) else math.inf
        if r < best_r:
            best_z, best_r = sol.x, r
        if best_r <= ON:
            break
    return best_z, best_r, True


def _nearest_design(problem: SystemProblem, space: Space, starts: Sequence[np.ndarray],
                    work: Work) -> Tuple[Optional[Tuple[float, np.ndarray]], bool]:
    """min |ξ − ξ0|² over (ξ, z̃) with E = 0 from each start: ((distance, δ) of the nearest
    feasible solution or None, finished)."""
    from scipy.optimize import minimize

    n, m, xi0 = problem.n, problem.m, space.xi0
    bounds = space.bounds + [(None, None)] * m
    best = None
    for s in starts:
        if work.stop():
            return best, False
        problem.normalise_at(s)
        with np.errstate(all="ignore"):
            sol = minimize(lambda w: float((w[:n] - xi0) @ (w[:n] - xi0)), s,
                           jac=lambda w: np.concatenate([2 * (w[:n] - xi0), np.zeros(m)]),
                           method="SLSQP", bounds=bounds or None,
                           constraints=[{"type": "eq", "fun": problem.res,
                                         "jac": problem.jac}],
                           options={"maxiter": 150, "ftol": 1e-16})
        w = sol.x
        problem.normalise_at(w)
        rr = problem.res(w)
        if not np.all(np.isfinite(rr)) or np.max(np.abs(rr), initial=0.0) > 1e-7:
            continue
        x = space.wrapped(w[:n] * space.unit)
        d = space.distance(x)
        if best is None or d < best[0]:
            best = (d, x)
    return best, True


def pose_hint(hint: Optional[Dict[str, float]], pose_names) -> Dict[str, float]:
    """The fitted unknowns that are pose parameters (a start for the configuration)."""
    if not hint:
        return {}
    names = set(pose_names)
    return {k: v for k, v in hint.items() if k in names}
