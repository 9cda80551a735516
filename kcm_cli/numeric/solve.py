"""THE Gauss–Newton of kcm: minimum-norm steps x ← x − J⁺ r(x), for every numeric solve.

It solves F(u; δ) = 0 (Eq. 7) with some pose columns held (assembly, C-space continuation),
the singular system F = 0, JFᵀλ = 0, |λ| = 1 of a witness, and g_i(δ) = 0 when `kcm check`
projects a design onto a condition. These systems are square or under-determined: the
minimum-norm step (`numpy.linalg.lstsq`) is Newton's step for a square system, and
converges quadratically onto a nearby point of the solution set otherwise.

What differs between the callers is how a step is taken (`rule`):

- ``"backtrack"``: halve the step until |r|₂ falls by the factor 1 − t/4; give up when no
  step helps, or after three slow steps in a row (a local minimum of |r| that is not a
  solution: no real solution near this start);
- ``"decrease"``: the full step, kept only while max |r| decreases;
- ``"full"``: always the full step, then clipped to the lower bounds (a projection that
  may climb over a hump of |r| on its way to the zero set).

Convergence is max |r| ≤ tol (times max(1, |x|) when `relative`); after the last step a
looser `final_tol` may accept the point.

>>> import numpy as np
>>> s = gauss_newton(lambda x: np.array([x[0] ** 2 - 2.0]), lambda x: np.array([[2 * x[0]]]),
...                  [1.0], tol=1e-14, maxit=20)
>>> s.converged, round(float(s.x[0]), 12)
(True, 1.414213562373)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Tuple

import numpy as np

from kcm_cli.numeric.work import Work

Vector = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Solution:
    """Where Gauss–Newton stopped."""

    x: np.ndarray
    error: float  # max |r(x)|
    converged: bool
    iterations: int


def max_abs(r: np.ndarray) -> float:
    """max |r_i| (0 for an empty system)."""
    return float(np.max(np.abs(r), initial=0.0))


def gauss_newton(residual: Vector, jacobian: Vector, x0: Sequence[float], *, tol: float,
                 maxit: int, rule: str = "backtrack", free: Optional[np.ndarray] = None,
                 relative: bool = False, final_tol: Optional[float] = None,
                 diverged: float = math.inf, lower: Optional[np.ndarray] = None,
                 work: Optional[Work] = None) -> Solution:
    """Solve r(x) = 0 from x0 by minimum-norm Gauss–Newton steps.

    Parameters
    ----------
    residual, jacobian
        r(x) (m values) and its m × n Jacobian.
    x0
        The start.
    tol, relative, final_tol
        Converged when max |r| ≤ tol (× max(1, |x|) if `relative`); after the last
        iteration, max |r| ≤ `final_tol` (default `tol`) accepts the point too.
    maxit
        Most iterations.
    rule
        "backtrack", "decrease" or "full" (see the module docstring).
    free
        Boolean mask of the unknowns that move (default all); the others are held.
    diverged
        Give up when max |r| exceeds this (the start is too far out).
    lower
        Lower bounds, applied after each step of the "full" rule.
    work
        Charged one unit per iteration; an exhausted `work` ends the iteration.

    Returns
    -------
    Solution
        The last point, its max |r|, whether it converged, the iterations used. A
        Jacobian that is not finite, or zero, ends the iteration unconverged.
    """
    x = np.array(x0, dtype=float)
    r = residual(x)
    err = max_abs(r)
    norm2 = float(np.linalg.norm(r))
    slow = 0
    done = 0
    for done in range(maxit):
        if err <= _limit(tol, x, relative):
            return Solution(x, err, True, done)
        if err > diverged:
            break
        if work is not None:
            if work.stop():
                break
            work.spend()
        J = jacobian(x)
        if free is not None:
            J = J[:, free]
        if not np.all(np.isfinite(J)) or not np.any(J):
            return Solution(x, err, False, done)
        step = np.linalg.lstsq(J, r, rcond=None)[0]
        if rule == "backtrack":
            trial, rt, nt, t = _backtrack(residual, x, step, free, norm2)
            if not np.all(np.isfinite(rt)) or (nt >= norm2 and t < 1e-3):
                break  # no step helps: no real solution near this start
            slow = slow + 1 if nt > 0.8 * norm2 else 0
            x, r, err, norm2 = trial, rt, max_abs(rt), nt
            if slow >= 3:
                break
        elif rule == "decrease":
            trial = _moved(x, step, free, 1.0)
            rt = residual(trial)
            if max_abs(rt) >= err:
                break
            x, r, err = trial, rt, max_abs(rt)
        else:  # "full"
            x = _moved(x, step, free, 1.0)
            if lower is not None:
                x = np.maximum(x, lower)
            r = residual(x)
            err = max_abs(r)
    ok = err <= _limit(tol if final_tol is None else final_tol, x, relative)
    return Solution(x, err, ok, done + 1 if maxit else 0)


def _limit(tol: float, x: np.ndarray, relative: bool) -> float:
    return tol * max(1.0, float(np.linalg.norm(x))) if relative else tol


def _moved(x: np.ndarray, step: np.ndarray, free: Optional[np.ndarray], t: float) -> np.ndarray:
    if free is None:
        return x - t * step
    out = x.copy()
    out[free] -= t * step
    return out


def _backtrack(residual: Vector, x, step, free, norm2: float
               ) -> Tuple[np.ndarray, np.ndarray, float, float]:
    """The step x − t·step, t halved from 1 until |r|₂ < (1 − t/4)|r(x)|₂ or t < 1e-3."""
    t = 1.0
    while True:
        trial = _moved(x, step, free, t)
        rt = residual(trial)
        nt = float(np.linalg.norm(rt))
        if nt < (1.0 - 0.25 * t) * norm2 or t < 1e-3:
            return trial, rt, nt, t
        t *= 0.5


def solve_pose(num, u0: np.ndarray, delta: np.ndarray, free: np.ndarray, tol: float = 1e-12,
               maxit: int = 60, work: Optional[Work] = None) -> Tuple[np.ndarray, float, bool]:
    """F(u; δ) = 0 (Eq. 7) for the pose columns `free` (a boolean mask), the others held.

    `num` is the `NumericKCM`; "backtrack" steps, each iteration charged to `work`.
    Returns (u, max |F|, converged)."""
    s = gauss_newton(lambda u: num.F(u, delta), lambda u: num.J(u, delta), u0, tol=tol,
                     maxit=maxit, rule="backtrack", free=free, work=work)
    return s.x, s.error, s.converged
