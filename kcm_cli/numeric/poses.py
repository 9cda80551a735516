"""Pose vectors u (the KCM's columns): angles modulo 2π, scales, distances, duplicates.

Which columns are angles is the KCM's `Pose.angle_mask`; the angles are periodic, so two
configurations are compared modulo 2π on them (shortest way round), and the translations
in units of the design's length scale.
"""
from __future__ import annotations

import math
from typing import Dict, List, Sequence

import numpy as np

from kcm_cli.numeric.lambdified import NumericKCM

TWO_PI = 2.0 * math.pi


def angle_mask(num: NumericKCM) -> np.ndarray:
    """True for the θ columns of the KCM (periodic, 2π)."""
    return np.array(num.kcm.pose.angle_mask, dtype=bool)


def wrap(a):
    """Angles to (−π, π]."""
    a = np.asarray(a, dtype=float)
    out = np.mod(a + math.pi, TWO_PI) - math.pi
    out = np.where(out <= -math.pi, out + TWO_PI, out)
    # Values already in range stay bit-for-bit as given (held inputs print as typed).
    return np.where((a > -math.pi) & (a <= math.pi), a, out)


def wrap_pose(u: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """`u` with its angle columns wrapped to (−π, π]."""
    u = np.array(u, dtype=float)
    u[..., mask] = wrap(u[..., mask])
    return u


def pose_difference(a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """a − b with the angle components taken modulo 2π (shortest way round)."""
    d = np.asarray(a, float) - np.asarray(b, float)
    d[..., mask] = wrap(d[..., mask])
    return d


def length_scale(num: NumericKCM, delta: Sequence[float]) -> float:
    """A characteristic length of the design: the median size of its non-angle parameters."""
    mech = num.kcm.mechanism
    sizes = [abs(float(v)) for p, v in zip(mech.parameters, delta) if not p.angle and v != 0]
    return float(np.median(sizes)) if sizes else 1.0


def reach(num: NumericKCM, delta: Sequence[float]) -> float:
    """An upper bound on how far any link frame can be from the base: Σ |lengths|."""
    mech = num.kcm.mechanism
    total = sum(abs(float(v)) for p, v in zip(mech.parameters, delta) if not p.angle)
    return max(total, 1.0)


def pose_scale(num: NumericKCM, delta) -> np.ndarray:
    """Per-column scale: 1 rad for angles, the design's length scale for translations."""
    L = length_scale(num, delta)
    return np.where(angle_mask(num), 1.0, L)


def solve_tolerance(num: NumericKCM, delta) -> float:
    """max |F| below which a configuration is on the C-space (scaled by the design's size)."""
    return 1e-12 * max(1.0, length_scale(num, delta))


def residual(num: NumericKCM, u, delta) -> float:
    """max |F(u; δ)|."""
    r = num.F(u, delta)
    return float(np.max(np.abs(r))) if r.size else 0.0


def pose_dict(num: NumericKCM, u: Sequence[float]) -> Dict[str, float]:
    """{pose name: value}, angles wrapped to (−π, π]."""
    w = wrap_pose(np.asarray(u, float), angle_mask(num))
    return {s.name: float(x) for s, x in zip(num.pose, w)}


def dedupe(points: Sequence[np.ndarray], mask: np.ndarray, scale: np.ndarray,
           tol: float = 1e-6) -> List[np.ndarray]:
    """Distinct points modulo 2π on the angles, compared in scaled coordinates."""
    out: List[np.ndarray] = []
    for u in points:
        if all(np.max(np.abs(pose_difference(u, v, mask) / scale)) > tol for v in out):
            out.append(u)
    return out
