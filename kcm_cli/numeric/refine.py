"""A singular configuration refined from a nearby guess: F = 0 and λᵀJF = 0 (Sec. 3).

Newton on F = 0 alone converges only to about √ε of a singular (double) solution, where
JF's rank cannot be read; solving for the self-stress λ as well makes the singular point
a regular solution of the bigger system, so it is found to full precision.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.poses import angle_mask, pose_scale, solve_tolerance, wrap_pose
from kcm_cli.numeric.solve import solve_pose
from kcm_cli.numeric.work import Work

SINGULAR = 1e-7  # σ_min/σ_max at or below which a refined configuration counts as singular


def singular_point(num: NumericKCM, u0: np.ndarray, delta: np.ndarray,
                   tol: float = 1e-10, free: Optional[np.ndarray] = None,
                   work: Optional[Work] = None) -> Optional[np.ndarray]:
    """A configuration near u0 with F = 0 and λᵀJF = 0 for some unit λ (a self-stress).

    Least squares on (u, λ) for F(u) = 0, JF(u)ᵀλ = 0, λ·λ0 = 1 (λ0 the left singular vector
    of the smallest singular value at u0), moving only the `free` columns (default all),
    then Gauss–Newton on F = 0 from there; None when that does not converge to a
    configuration with σ_min/σ_max ≤ `SINGULAR`.
    """
    from scipy.optimize import least_squares

    U, s, _ = np.linalg.svd(num.J(u0, delta))
    lam0 = U[:, -1]
    scale = pose_scale(num, delta)
    c, p = num.c, num.p
    free = np.ones(p, dtype=bool) if free is None else np.asarray(free, bool)
    base = np.array(u0, dtype=float)
    nf = int(free.sum())

    def fun(z):
        u = base.copy()
        u[free] = z[:nf] * scale[free]
        lam = z[nf:]
        J = num.J(u, delta)
        return np.concatenate([num.F(u, delta), (J.T @ lam) * scale, [lam @ lam0 - 1.0]])

    z0 = np.concatenate([base[free] / scale[free], lam0])
    sol = least_squares(fun, z0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        max_nfev=200 * (c + p))
    if work is not None:
        work.spend(int(sol.nfev))  # one JF each, like a Newton iteration
    u = base.copy()
    u[free] = sol.x[:nf] * scale[free]
    u, res, ok = solve_pose(num, u, delta, free, tol=solve_tolerance(num, delta), work=work)
    if not ok or res > tol:
        return None
    if num.relative_sigma_min(u, delta) > SINGULAR:
        return None
    return wrap_pose(u, angle_mask(num))
