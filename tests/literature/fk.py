"""Forward kinematics of a planar platform held by three legs of fixed reach, and its
double assemblies — the all-legs component of the three-legged platforms (issue 9).

Independent of kcm and of the oracle: plain plane geometry on numbers.

A platform with anchors p_i (in its own frame) is placed by X (its origin) and φ, so its
anchors are at X + R(φ) p_i. Two kinds of leg constraint:

- *distance* (R-R-R at a straight or folded leg, R-P-R at its extreme):
  |X + R(φ) p_i − B_i| = e_i;
- *line* (P-R-R at its extreme: the rod perpendicular to its guide):
  n_i · (X + R(φ) p_i) = h_i (n_i the unit normal of guide i).

Eliminating X leaves one equation in φ; with t = tan((φ − φ0)/2) it is a polynomial P(t)
(the forward-kinematics polynomial; φ0 a fixed offset keeps φ = φ0 + π away from t = ∞).
The platform held by the three legs has a *double assembly* when P has a double real root:
`double_root_measure` is 0 then, small near such designs, and is the quantity whose zero
set is the all-legs component (the discriminant of P restricted to real roots).
"""
from __future__ import annotations

import math
from itertools import product
from typing import List, Sequence, Tuple

import numpy as np
from numpy.polynomial import polynomial as npoly

PHI0 = 0.3711  # the offset of t = tan((φ − φ0)/2); any value not special to a design


class Trig:
    """A trigonometric polynomial in φ as num(t) / (1 + t²)^k, t = tan((φ − φ0)/2)."""

    def __init__(self, num, k: int):
        self.num = np.atleast_1d(np.asarray(num, float))
        self.k = k

    @staticmethod
    def const(a: float) -> "Trig":
        return Trig([a], 0)

    @staticmethod
    def cos_sin() -> Tuple["Trig", "Trig"]:
        # cos(φ0 + ψ), sin(φ0 + ψ) with cos ψ = (1 − t²)/(1 + t²), sin ψ = 2t/(1 + t²)
        c0, s0 = math.cos(PHI0), math.sin(PHI0)
        cps, sps = np.array([1.0, 0.0, -1.0]), np.array([0.0, 2.0, 0.0])
        return Trig(c0 * cps - s0 * sps, 1), Trig(s0 * cps + c0 * sps, 1)

    def _lift(self, k: int) -> np.ndarray:
        out = self.num
        for _ in range(k - self.k):
            out = npoly.polymul(out, [1.0, 0.0, 1.0])
        return out

    def __add__(self, other):
        other = other if isinstance(other, Trig) else Trig.const(other)
        k = max(self.k, other.k)
        return Trig(npoly.polyadd(self._lift(k), other._lift(k)), k)

    __radd__ = __add__

    def __neg__(self):
        return Trig(-self.num, self.k)

    def __sub__(self, other):
        return self + (-(other if isinstance(other, Trig) else Trig.const(other)))

    def __rsub__(self, other):
        return (-self) + other

    def __mul__(self, other):
        if not isinstance(other, Trig):
            return Trig(self.num * float(other), self.k)
        return Trig(npoly.polymul(self.num, other.num), self.k + other.k)

    __rmul__ = __mul__


def _rot(c: Trig, s: Trig, p) -> Tuple[Trig, Trig]:
    return c * p[0] - s * p[1], s * p[0] + c * p[1]


def distance_fk_polynomial(B: Sequence, p: Sequence, e: Sequence[float]) -> np.ndarray:
    """P(t) (coefficients, low to high) for |X + R(φ)p_i − B_i| = e_i, i = 1, 2, 3."""
    B = [np.asarray(b, float) for b in B]
    p = [np.asarray(q, float) for q in p]
    c, s = Trig.cos_sin()
    V = [_rot(c, s, q) for q in p]  # R p_i
    W = [(V[i][0] - B[i][0], V[i][1] - B[i][1]) for i in range(3)]  # R p_i − B_i
    sq = [W[i][0] * W[i][0] + W[i][1] * W[i][1] for i in range(3)]  # |R p_i − B_i|²
    # eq_i − eq_1: 2 X·(W_i − W_1) + sq_i − sq_1 − (e_i² − e_1²) = 0
    A = [[(W[i][0] - W[0][0]) * 2.0, (W[i][1] - W[0][1]) * 2.0] for i in (1, 2)]
    r = [-(sq[i] - sq[0]) + (e[i] ** 2 - e[0] ** 2) for i in (1, 2)]
    det = A[0][0] * A[1][1] - A[0][1] * A[1][0]
    Xn = A[1][1] * r[0] - A[0][1] * r[1]  # X = (Xn, Yn) / det
    Yn = A[0][0] * r[1] - A[1][0] * r[0]
    eq = Xn * Xn + Yn * Yn + (Xn * W[0][0] + Yn * W[0][1]) * det * 2.0 + det * det * (sq[0] - e[0] ** 2)
    return np.trim_zeros(eq.num, "b")


def line_fk_polynomial(n: Sequence, p: Sequence, h: Sequence[float]) -> np.ndarray:
    """P(t) for n_i·(X + R(φ)p_i) = h_i: the 3 × 3 determinant [n_i, n_i·R p_i − h_i]."""
    n = [np.asarray(v, float) for v in n]
    c, s = Trig.cos_sin()
    col = []
    for i in range(3):
        vx, vy = _rot(c, s, p[i])
        col.append(vx * n[i][0] + vy * n[i][1] - h[i])
    w = [n[1][0] * n[2][1] - n[1][1] * n[2][0], n[2][0] * n[0][1] - n[2][1] * n[0][0],
         n[0][0] * n[1][1] - n[0][1] * n[1][0]]  # cofactors of the third column
    D = col[0] * w[0] + col[1] * w[1] + col[2] * w[2]
    return np.trim_zeros(D.num, "b")


def line_fk_closed_form(n: Sequence, p: Sequence, h: Sequence[float]) -> float:
    """A² + B² − C² for D(φ) = A cos φ + B sin φ + C of `line_fk_polynomial`, with
    w_i = n_j × n_k (i, j, k cyclic): A = Σ w_i n_i·p_i, B = −Σ w_i n_i × p_i,
    C = −Σ w_i h_i. Zero ⇔ a double root of D (D has real roots iff ≥ 0)."""
    n = [np.asarray(v, float) for v in n]
    p = [np.asarray(v, float) for v in p]
    cr = lambda a, b: a[0] * b[1] - a[1] * b[0]
    w = [cr(n[1], n[2]), cr(n[2], n[0]), cr(n[0], n[1])]
    A = sum(w[i] * float(n[i] @ p[i]) for i in range(3))
    Bc = -sum(w[i] * cr(n[i], p[i]) for i in range(3))
    C = -sum(w[i] * h[i] for i in range(3))
    return A * A + Bc * Bc - C * C


def real_roots(P: np.ndarray, tol: float = 1e-7) -> np.ndarray:
    """Real roots of P (|imaginary part| ≤ tol·(1 + |root|))."""
    if len(P) < 2:
        return np.zeros(0)
    r = npoly.polyroots(P)
    return np.sort(r[np.abs(r.imag) <= tol * (1 + np.abs(r))].real)


def double_root_measure(P: np.ndarray) -> float:
    """How close P is to having a double real root, scale-free: the least, over the real
    critical points t* of P (P'(t*) = 0), of |P(t*)| / Σ_k |a_k| |t*|^k (the size of the
    terms there), and over real roots closer than 1e-6 (in φ) to each other, 0.
    Exactly 0 at a double real root; large (≈ 1) when P is far from one."""
    P = np.trim_zeros(np.asarray(P, float), "b")
    if len(P) < 3:
        return 1.0
    crit = real_roots(npoly.polyder(P), tol=1e-6)
    best = 1.0
    for t in crit:
        size = float(np.sum(np.abs(P) * np.abs(t) ** np.arange(len(P))))
        best = min(best, abs(float(npoly.polyval(t, P))) / max(size, 1e-300))
    phis = np.sort(2 * np.arctan(real_roots(P)))
    if len(phis) > 1 and np.min(np.diff(phis)) < 1e-6:
        best = 0.0
    return best


def assemblies(P: np.ndarray) -> np.ndarray:
    """The platform angles φ of the real roots of P (the assembly modes)."""
    return np.sort(np.angle(np.exp(1j * (PHI0 + 2 * np.arctan(real_roots(P))))))


def sign_choices(short: Sequence[float], long: Sequence[float]) -> List[Tuple[float, ...]]:
    """Every choice (one of short_i, long_i for each leg)."""
    return [tuple(v) for v in product(*zip(short, long))]
