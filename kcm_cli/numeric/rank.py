"""THE rank rule of kcm, and the σ_min that says how far a configuration is from singular.

A matrix M — JF of Eq. 8, the reduced Jacobian of Eqs. 12 and 17, the gradients of a
condition's equations — with singular values σ_1 ≥ σ_2 ≥ … has the numerical rank

    rank M = #{ i : σ_i > RTOL · max(σ_1, 1) },      RTOL = 1e-9,

relative to its largest singular value, floored at 1: JF's entries are 1 (each R joint's
rows in the translations of its links, Eq. 10) and lengths, so σ_1 ≥ 1 for any JF with an
R joint and the rule is purely relative there; the floor keeps a matrix of round-off
(a reduced Jacobian evaluated on its singular set) at rank 0 instead of full rank.
A column subset of M is ranked against the σ_1 of the whole of M (`scale`), so that
leaving out a column cannot move the threshold.

The corank of a c-row matrix is c − rank (the cokernel dimension of Sec. 3). How singular
a configuration is, as a number: σ_min/σ_max of its c × p JF (`relative_sigma_min`), 0 when
JF has fewer than c singular values (p < c), 1 when there is no equation at all.

>>> import numpy as np
>>> rank(np.array([[1.0, 0.0], [0.0, 1e-12]])), rank(np.array([[1e-12]]))
(1, 0)
>>> relative_sigma_min(singular_values(np.diag([2.0, 0.5])), 2)
0.25
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

RTOL = 1e-9


def singular_values(matrix) -> np.ndarray:
    """The singular values of `matrix`, descending (none for an empty matrix)."""
    m = np.asarray(matrix, dtype=float)
    if m.ndim != 2 or 0 in m.shape:
        return np.zeros(0)
    return np.linalg.svd(m, compute_uv=False)


def rank_of(s: Sequence[float], rtol: float = RTOL, scale: Optional[float] = None) -> int:
    """The rank that the descending singular values `s` give: #{σ_i > rtol · max(σ_1, 1)},
    σ_1 replaced by `scale` when given (a column subset ranked against the whole)."""
    s = np.asarray(s, dtype=float)
    top = (float(s[0]) if len(s) else 0.0) if scale is None else float(scale)
    return int(np.sum(s > rtol * max(top, 1.0)))


def rank(matrix, rtol: float = RTOL, scale: Optional[float] = None) -> int:
    """The numerical rank of `matrix` (see the module docstring)."""
    return rank_of(singular_values(matrix), rtol, scale)


def sigma_min(s: Sequence[float], rows: int) -> float:
    """The smallest of the `rows` singular values of a rows × p matrix (0 at a singular
    configuration of JF; 0 when there are fewer than `rows` of them; 1 with no rows)."""
    if rows == 0:
        return 1.0
    return float(s[-1]) if len(s) >= rows else 0.0


def relative_sigma_min(s: Sequence[float], rows: int) -> float:
    """σ_min/σ_max of a rows × p matrix from its descending singular values `s`, with the
    conventions of `sigma_min`."""
    if rows == 0:
        return 1.0
    if len(s) < rows:
        return 0.0
    return float(s[-1] / max(s[0], 1e-300))
