"""Pseudo-arclength continuation of a 1-dof C-space C_δ = F⁻¹(0) (Eq. 7): one curve.

The tangent of C_δ at a regular point is the null vector of the c × (c + 1) Jacobian JF
(Eq. 8); a step along it is corrected back onto F = 0 by the one Gauss–Newton
(`numeric.solve`), in scaled coordinates so that angles and lengths weigh alike.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.poses import (angle_mask, pose_difference, pose_scale, residual,
                                   solve_tolerance)
from kcm_cli.numeric.solve import solve_pose
from kcm_cli.numeric.work import Work


@dataclass(frozen=True)
class Curve:
    """A traced piece of C_δ: points on F = 0, angles continuous along the curve."""

    points: np.ndarray  # (n, p), KCM column order
    closed: bool
    sigma: np.ndarray  # relative σ_min of JF at each point
    residual: float  # max |F| over the points


def _tangent(Jv: np.ndarray, prev: Optional[np.ndarray]) -> np.ndarray:
    """The unit null vector of the c × p Jacobian (p = c + 1), oriented along `prev`."""
    _, _, Vt = np.linalg.svd(Jv)
    t = Vt[-1]
    if prev is not None and t @ prev < 0:
        t = -t
    return t


def trace_curve(num: NumericKCM, u0: np.ndarray, delta: np.ndarray, step: float = 0.05,
                max_points: int = 20000, direction: float = 1.0,
                work: Optional[Work] = None) -> Curve:
    """Pseudo-arclength continuation of C_δ from u0 (on F = 0) until the curve closes.

    Works in scaled coordinates v = u / s (s = 1 rad for angles, the design's length scale
    for translations), predictor along the tangent (the null vector of JF), corrector by
    minimum-norm Newton; the step halves when the corrector fails or turns too sharply.
    Stops, open, when `work` runs out.
    """
    scale = pose_scale(num, delta)
    mask = angle_mask(num)
    tol = solve_tolerance(num, delta)
    free = np.ones(num.p, dtype=bool)

    def Jv(u):
        return num.J(u, delta) * scale

    start = np.array(u0, dtype=float)
    u = start.copy()
    t = direction * _tangent(Jv(u), None)
    pts = [u.copy()]
    sig = [num.relative_sigma_min(u, delta)]
    h, h_min, h_max = step, step * 1e-4, step
    travelled = 0.0
    closed = False
    while len(pts) < max_points:
        if work is not None and work.stop():
            break
        pred = u + h * t * scale
        cand, res, ok = solve_pose(num, pred, delta, free, tol=tol, maxit=12, work=work)
        if ok:
            moved = np.linalg.norm((cand - u) / scale)
            off = np.linalg.norm((cand - pred) / scale)
            t_new = _tangent(Jv(cand), t)
            if off < 0.5 * h and t_new @ t > 0.9 and moved > 0.2 * h:
                u, t = cand, t_new
                pts.append(u.copy())
                sig.append(num.relative_sigma_min(u, delta))
                travelled += moved
                back = np.linalg.norm(pose_difference(u, start, mask) / scale)
                if travelled > 3 * h_max and back < 0.75 * h_max:
                    closed = True
                    break
                h = min(h * 1.5, h_max)
                continue
        h *= 0.5
        if h < h_min:
            break
    P = np.array(pts)
    res = max(residual(num, x, delta) for x in P)
    return Curve(P, closed, np.array(sig), res)
