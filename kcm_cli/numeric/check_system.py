"""The design check of an implicit condition: E(δ, z) = 0 for some values z of its
unknowns (a `System`: the chain statics of several loops, Eqs. 13 and 18, kept unsolved).

Is δ0 on it? Fit z with δ held at δ0 (least squares from the witness's values and seeded
random starts). How far is it? min |δ − δ0|² over (δ, z) subject to E(δ, z) = 0 (SLSQP),
started from the witness and from the best fit at δ0.
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.numeric.check_result import ConditionCheck, Nearest, search_note
from kcm_cli.numeric.distance import Space, canonical
from kcm_cli.numeric.work import Work

LATE = "not checked: the time budget ran out"


class SystemProblem:
    """E(δ, z) of an implicit condition as numbers, with its sparse Jacobian.

    The Jacobian is built entry by entry where a variable occurs: a big system (hundreds of
    equations, each in a few unknowns) is sparse, and its dense symbolic Jacobian alone
    would take longer than any time budget. `ready` is False when `work` ran out while
    building it.
    """

    def __init__(self, cond, space: Space, by_name, work: Work):
        sysm = cond.system
        self.eqs = [canonical(e, by_name) for e in sysm.equations]
        self.unknowns = [canonical(u, by_name) for u in sysm.unknowns]
        self.n, self.m = len(space.params), len(self.unknowns)
        allv = list(space.params) + list(self.unknowns)
        self._E = sympy.lambdify([allv], self.eqs, modules="numpy")
        col = {v: k for k, v in enumerate(allv)}
        where, entries = [], []
        self.ready = True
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

    def res(self, z) -> np.ndarray:
        return np.array(self._E(z), dtype=float).reshape(len(self.eqs))

    def jac(self, z) -> np.ndarray:
        out = np.zeros((len(self.eqs), self.n + self.m))
        if self._entries:
            values = np.array(self._DE(z), dtype=float).reshape(self._entries)
            out[self._rows, self._cols] = values
        return out

    def text(self) -> str:
        """The equations, as the check reports them."""
        return "; ".join(map(str, self.eqs))


def check_system(cond, space: Space, by_name, work: Work, starts: int = 12):
    """The `ConditionCheck` of an implicit condition (see the module docstring)."""
    if work.stop():
        return ConditionCheck(cond.id, cond.corank, "system", False, None, LATE, False)
    problem = SystemProblem(cond, space, by_name, work)
    if not problem.ready:
        return ConditionCheck(cond.id, cond.corank, "system", False, None, LATE, False)
    z_starts, L = _unknown_starts(cond, problem.unknowns, space, starts)
    best_z, best_r, done = _fit_at_design(problem, space, z_starts, work)
    if best_z is not None and best_r <= 1e-10:
        return ConditionCheck(cond.id, cond.corank, "system", True,
                              Nearest(cond.id, problem.text(), 0.0,
                                      space.as_dict(space.x0.copy())))
    dz_starts = []
    w = cond.witness
    if w is not None:
        wd = np.array([float(w.design.get(nm, v)) for nm, v in zip(space.names, space.x0)])
        dz_starts.append(np.concatenate([wd, z_starts[0]]))
    if best_z is not None:
        dz_starts.append(np.concatenate([space.x0, best_z]))
    best, finished = _nearest_design(problem, space, dz_starts, L, work)
    best = None if best is None else Nearest(cond.id, problem.text(), best[0],
                                             space.as_dict(best[1]))
    on = best is not None and best.distance <= space.tol
    note = search_note(done and finished, best, "no real solution of the system was reached")
    return ConditionCheck(cond.id, cond.corank, "system", on, best, note, done and finished)


def _unknown_starts(cond, unknowns: Sequence[sympy.Symbol], space: Space, starts: int
                    ) -> Tuple[List[np.ndarray], float]:
    """Starts for the unknowns z — the witness's values first, then `starts` seeded normal
    ones at the design's length scale L — and L."""
    rng = np.random.default_rng(0)
    x0 = space.x0
    L = max(1.0, float(np.median(np.abs(x0[x0 != 0]))) if np.any(x0) else 1.0)
    out = []
    w = cond.witness
    if w is not None:
        out.append(np.array([float(w.pose.get(u.name, w.design.get(u.name, 0.0)))
                             for u in unknowns]))
    out += [L * rng.standard_normal(len(unknowns)) for _ in range(starts)]
    return out, L


def _fit_at_design(problem: SystemProblem, space: Space, z_starts: Sequence[np.ndarray],
                   work: Work) -> Tuple[Optional[np.ndarray], float, bool]:
    """The best least-squares fit of z with δ held at δ0: (z, max |E|, finished)."""
    from scipy.optimize import least_squares

    n, x0 = problem.n, space.x0

    def r_at(z):
        return problem.res(np.concatenate([x0, z]))

    def j_at(z):
        return problem.jac(np.concatenate([x0, z]))[:, n:]

    method = "lm" if len(problem.eqs) >= problem.m else "trf"
    best_z, best_r = None, math.inf
    for z0 in z_starts:
        if work.stop():
            return best_z, best_r, False
        try:
            sol = least_squares(r_at, z0, jac=j_at, method=method, xtol=1e-15, ftol=1e-15,
                                gtol=1e-15, max_nfev=2000)
        except ValueError:
            continue
        r = float(np.max(np.abs(sol.fun), initial=0.0))
        if r < best_r:
            best_z, best_r = sol.x, r
    return best_z, best_r, True


def _nearest_design(problem: SystemProblem, space: Space, starts: Sequence[np.ndarray],
                    L: float, work: Work) -> Tuple[Optional[Tuple[float, np.ndarray]], bool]:
    """min |δ − δ0|² over (δ, z) with E(δ, z) = 0 from each start: ((distance, δ) of the
    nearest feasible solution or None, finished)."""
    from scipy.optimize import minimize

    n, m, x0 = problem.n, problem.m, space.x0
    bounds = space.bounds + [(None, None)] * m
    best = None
    for s in starts:
        if work.stop():
            return best, False
        sol = minimize(lambda z: float((z[:n] - x0) @ (z[:n] - x0)), s,
                       jac=lambda z: np.concatenate([2 * (z[:n] - x0), np.zeros(m)]),
                       method="SLSQP", bounds=bounds,
                       constraints=[{"type": "eq", "fun": problem.res, "jac": problem.jac}],
                       options={"maxiter": 500, "ftol": 1e-16})
        z = sol.x
        if np.max(np.abs(problem.res(z)), initial=0.0) > 1e-7 * max(1.0, L):
            continue
        d = float(np.linalg.norm(z[:n] - x0))
        if best is None or d < best[0]:
            best = (d, z[:n])
    return best, True
