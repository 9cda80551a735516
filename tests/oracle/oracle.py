"""An independent numerical oracle for C-space singularities of planar R/P mechanisms.

Ground truth for kcm's multi-loop work (issue 9) and atlas (issue 10). It uses kcm only to
read a mechanism file and compile its constraint equations F (all through `kcmapi`); every
derivative, scaling, solve and decision here is its own, and nothing of kcm's symbolic
analysis (singular, statics, supports, witness, check) is used.

Definitions (the paper, FORMAT.md)
----------------------------------
F(u; δ) is the KCM: c = 2t equations in the p = 3k pose parameters u = (θ, x, y) of the
mobile links, δ the design parameters. A design δ is *singular* when its C-space
F(·; δ) = 0 has a configuration u where JF = ∂F/∂u drops rank, i.e. a self-stress λ ≠ 0
with λᵀ JF = 0. The *support* of λ is the set of joints whose two rows carry a non-zero
part of λ (the joints that transmit a force in the self-stress).

Scale-freeness
--------------
Every tolerance is relative to the design's own length scale

    L(δ) = RMS of the values of the length (non-`angle`) parameters

(1 if there are none or all are zero). The oracle works in dimensionless variables fixed at
a reference design δ0: translations x/L, lengths δ/L (angles as they are), the rows of F
divided by their units (an R row by L; a P joint's direction row by |r+||r−|, its line row
by L|r−|). F is linear in the translations, so with coordinates homogeneous of degree 1 in
the length parameters (true of every file here) multiplying every length by 1000 multiplies
L by 1000 and leaves the dimensionless system unchanged: every result (verdicts,
residuals, σ ratios, parameters t on a line) is the same to rounding. Random starts are drawn
in the dimensionless variables from seeded generators, so results are deterministic.

Functions
---------
- `singular_configuration(model, design)`: best (residual, u, λ) of F = 0, JFᵀλ = 0,
  |λ| = 1 at a fixed design (vectorised seeded sampling of the C-space and of the local
  minima of |F| off it, batched screening, then multi-start Levenberg–Marquardt).
- `sigma_profile(model, design)`: sampled C-space configurations with σ_min/σ_max of the
  dimensionless JF at each, and whether the design assembles.
- `singular_designs_on_line(model, v, ...)`: the t where δ0 + t·v is singular.
- `construct_singular_design(model, support)`: a design, configuration and self-stress
  supported exactly on the given joints.
- `is_singular(model, design)`: the verdict, with its evidence and decision rule.
- `trace_cspace(model, design)`: a 1-dof C-space traced into its closed curves, with the
  range of every R joint's relative angle on each (does it turn fully?).
- `candidate_supports(model)`, `component_codimension(...)`: the joint sets that can carry
  a self-stress (graph counting), and the codimension in design space of a component at a
  constructed point.

Limits (measured, see tests): on designs found singular along random lines the fixed-design
search agreed 99/99 times (1000 samples); isolated singular points of 3-dof C-spaces at
near-cusp designs of the discriminant (three FK roots close) may need `samples=3000`.
Designs within ~1e-8 (relative) of a singular one are called singular.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from itertools import combinations
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import sympy
from scipy.optimize import least_squares

try:  # imported as a package module (tests/oracle on sys.path or not)
    from . import kcmapi  # type: ignore
except ImportError:  # pragma: no cover
    import kcmapi  # type: ignore

Model = kcmapi.Model

# Thresholds, all dimensionless (see the module docstring).
ASSEMBLED = 1e-11  # max |F̃| of a configuration on the C-space
SINGULAR_RESIDUAL = 1e-8  # ‖(F̃, JF̃ᵀλ, |λ|² − 1)‖ at which a design counts as singular
SINGULAR_SIGMA = 1e-6  # σ_min/σ_max of JF̃ there, confirming it
LOADED = 1e-4  # a joint carries the self-stress when its part of λ is above this (|λ| = 1)


# ----------------------------------------------------------------------------- loading


def load(path) -> Model:
    """The oracle's `Model` of a mechanism file (through kcmapi)."""
    return kcmapi.load(path)


def load_text(text: str, filename: str = "<string>") -> Model:
    return kcmapi.load_text(text, filename)


# ----------------------------------------------------------------- numeric functions


class Numeric:
    """F, JF and the second-order terms of a `Model`, lambdified once (own derivatives).

    All in the file's units: u in pose order, δ in parameter order, λ in row order.
    """

    def __init__(self, model: Model):
        self.model = model
        u = sympy.Matrix(model.pose_symbols)
        dl = sympy.Matrix(model.design_symbols)
        lam = sympy.Matrix(sympy.symbols(f"lam0:{model.c}", real=True))
        F = sympy.Matrix(model.equations)
        c, p, d = model.c, model.p, model.d
        J = F.jacobian(u) if c and p else sympy.zeros(c, p)
        g = J.T * lam  # JFᵀλ
        H = g.jacobian(u) if p else sympy.zeros(p, p)  # Σ λ_i ∇²F_i
        Fd = F.jacobian(dl) if d else sympy.zeros(c, 0)
        Gd = g.jacobian(dl) if d else sympy.zeros(p, 0)
        args = (u, dl)
        self._FJ = sympy.lambdify(args, [F, J], modules="numpy", cse=True)
        # the same, entry by entry, for many configurations at once (arrays in, arrays out)
        flat = list(F) + list(J)
        self._FJb = sympy.lambdify(list(model.pose_symbols) + list(model.design_symbols),
                                   flat, modules="numpy", cse=True)
        self._H = sympy.lambdify((u, dl, lam), H, modules="numpy", cse=True)
        self._Hb = sympy.lambdify(list(model.pose_symbols) + list(model.design_symbols)
                                  + list(lam), list(H), modules="numpy", cse=True)
        self._Fd = sympy.lambdify(args, Fd, modules="numpy", cse=True)
        self._Gd = sympy.lambdify((u, dl, lam), Gd, modules="numpy", cse=True)
        # Direction lengths |r+|, |r−| of the P joints, as functions of δ.
        dirs = []
        for j in model.joints:
            if j.type == "P":
                (a, b) = j.directions
                dirs += [sympy.sqrt(sympy.sympify(a[0]) ** 2 + sympy.sympify(a[1]) ** 2),
                         sympy.sqrt(sympy.sympify(b[0]) ** 2 + sympy.sympify(b[1]) ** 2)]
        self._dirs = sympy.lambdify([dl], dirs, modules="numpy") if dirs else None
        self.c, self.p, self.d = c, p, d

    @staticmethod
    def _arr(x, shape):
        return np.asarray(x, dtype=float).reshape(shape)

    def FJ(self, u, delta):
        F, J = self._FJ(np.asarray(u, float), np.asarray(delta, float))
        return self._arr(F, (self.c,)), self._arr(J, (self.c, self.p))

    def FJ_batch(self, U, delta):
        """F (n, c) and JF (n, c, p) at n configurations U (n, p), one design."""
        U = np.asarray(U, float)
        n = U.shape[0]
        vals = self._FJb(*U.T, *np.asarray(delta, float))
        out = np.empty((len(vals), n))
        for k, v in enumerate(vals):
            out[k] = v
        F = out[:self.c].T
        J = out[self.c:].T.reshape(n, self.c, self.p)
        return F, J

    def H_batch(self, U, delta, LAM):
        """Σ λ_i ∇²F_i (n, p, p) at n configurations U (n, p) with n stresses LAM (n, c)."""
        U, LAM = np.asarray(U, float), np.asarray(LAM, float)
        n = U.shape[0]
        vals = self._Hb(*U.T, *np.asarray(delta, float), *LAM.T)
        out = np.empty((len(vals), n))
        for k, v in enumerate(vals):
            out[k] = v
        return out.T.reshape(n, self.p, self.p)

    def H(self, u, delta, lam):
        return self._arr(self._H(np.asarray(u, float), np.asarray(delta, float),
                                 np.asarray(lam, float)), (self.p, self.p))

    def Fd(self, u, delta):
        return self._arr(self._Fd(np.asarray(u, float), np.asarray(delta, float)),
                         (self.c, self.d))

    def Gd(self, u, delta, lam):
        return self._arr(self._Gd(np.asarray(u, float), np.asarray(delta, float),
                                  np.asarray(lam, float)), (self.p, self.d))

    def direction_norms(self, delta) -> np.ndarray:
        if self._dirs is None:
            return np.zeros(0)
        return np.asarray(self._dirs(np.asarray(delta, float)), float).ravel()


_NUMERIC: Dict[int, Numeric] = {}


def numeric(model: Model) -> Numeric:
    """The (cached) `Numeric` of a model."""
    key = id(model)
    if key not in _NUMERIC or _NUMERIC[key].model is not model:
        _NUMERIC[key] = Numeric(model)
    return _NUMERIC[key]


def design_vector(model: Model, design: Optional[Mapping[str, float]] = None) -> np.ndarray:
    """δ in parameter order: the file's values overridden by `design` (names → values)."""
    out = []
    design = dict(design or {})
    for prm in model.params:
        v = design.get(prm.name, prm.value)
        if v is None:
            raise ValueError(f"no value for parameter {prm.name}")
        out.append(float(v))
    return np.array(out)


def design_dict(model: Model, delta: Sequence[float]) -> Dict[str, float]:
    return {prm.name: float(v) for prm, v in zip(model.params, delta)}


def length_mask(model: Model) -> np.ndarray:
    return np.array([not prm.angle for prm in model.params], bool)


def length_scale(model: Model, delta: Sequence[float]) -> float:
    """L(δ): the RMS of the length (non-angle) parameters, 1 if there are none (or all 0)."""
    delta = np.asarray(delta, float)
    m = length_mask(model)
    if not m.any():
        return 1.0
    L = float(np.sqrt(np.mean(delta[m] ** 2)))
    return L if L > 0 and np.isfinite(L) else 1.0


def scaled_design(model: Model, design: Optional[Mapping[str, float]], factor: float
                  ) -> Dict[str, float]:
    """The design with every length parameter multiplied by `factor` (angles kept)."""
    delta = design_vector(model, design)
    m = length_mask(model)
    delta[m] *= factor
    return design_dict(model, delta)


class Scaled:
    """The dimensionless system at a reference design δ0 (scalings frozen at δ0).

    ũ: θ as is, translations / L. δ̃ = δ / W (W = L for lengths, 1 for angles). Rows of F
    divided by their units (module docstring). λ lives on the dimensionless rows.
    """

    def __init__(self, model: Model, delta0: Sequence[float]):
        self.model = model
        self.num = numeric(model)
        self.delta0 = np.asarray(delta0, float)
        self.L = length_scale(model, self.delta0)
        c, p = model.c, model.p
        self.c, self.p, self.d = c, p, model.d
        self.S = np.ones(p)  # u = S ũ
        self.S[1::3] = self.L
        self.S[2::3] = self.L
        self.angle_cols = np.arange(0, p, 3)
        self.trans_cols = np.array([i for i in range(p) if i % 3], int)
        self.W = np.where(length_mask(model), self.L, 1.0)  # δ = W δ̃
        D = np.full(c, 1.0 / self.L)
        norms = self.num.direction_norms(self.delta0)
        k = 0
        for j in model.joints:
            if j.type == "P":
                rp, rm = norms[k], norms[k + 1]
                k += 2
                D[j.rows[0]] = 1.0 / max(rp * rm, 1e-300)
                D[j.rows[1]] = 1.0 / max(self.L * rm, 1e-300)
        self.D = D
        self.positive = np.array([prm.positive for prm in model.params], bool)

    # conversions
    def u_of(self, ut):
        return self.S * ut

    def ut_of(self, u):
        return np.asarray(u, float) / self.S

    def delta_of(self, dt):
        return self.W * dt

    def dt_of(self, delta):
        return np.asarray(delta, float) / self.W

    # dimensionless functions at a design δ (in file units)
    def FJ(self, ut, delta):
        F, J = self.num.FJ(self.S * ut, delta)
        return self.D * F, (self.D[:, None] * J) * self.S[None, :]

    def FJ_batch(self, UT, delta):
        """F̃ (n, c) and JF̃ (n, c, p) at n dimensionless configurations."""
        F, J = self.num.FJ_batch(UT * self.S[None, :], delta)
        return F * self.D[None, :], J * self.D[None, :, None] * self.S[None, None, :]

    def H_batch(self, UT, delta, LAM):
        H = self.num.H_batch(UT * self.S[None, :], delta, LAM * self.D[None, :])
        return H * self.S[None, :, None] * self.S[None, None, :]

    def sigmas(self, UT, delta) -> np.ndarray:
        """The singular values of JF̃ (n, c) at many configurations (0-padded if c > p)."""
        if self.c == 0 or len(UT) == 0:
            return np.ones((len(UT), max(self.c, 1)))
        _, J = self.FJ_batch(np.asarray(UT), delta)
        s = np.linalg.svd(J, compute_uv=False)
        if s.shape[1] < self.c:
            s = np.concatenate([s, np.zeros((len(UT), self.c - s.shape[1]))], axis=1)
        return s

    def sigma_ratios(self, UT, delta) -> np.ndarray:
        """σ_min/σ_max of JF̃ at many configurations."""
        s = self.sigmas(UT, delta)
        return s[:, -1] / np.maximum(s[:, 0], 1e-300)

    def H(self, ut, delta, lam):
        """∂(JF̃ᵀλ)/∂ũ."""
        H = self.num.H(self.S * ut, delta, self.D * lam)
        return (self.S[:, None] * H) * self.S[None, :]

    def Fd(self, ut, delta):
        """∂F̃/∂δ̃."""
        return (self.D[:, None] * self.num.Fd(self.S * ut, delta)) * self.W[None, :]

    def Gd(self, ut, delta, lam):
        """∂(JF̃ᵀλ)/∂δ̃."""
        return (self.S[:, None] * self.num.Gd(self.S * ut, delta, self.D * lam)) * self.W[None, :]

    def sigma_ratio(self, ut, delta) -> float:
        """σ_min/σ_max of JF̃ (0 when c > p: over-constrained rank is at most p)."""
        if self.c == 0:
            return 1.0
        _, J = self.FJ(ut, delta)
        s = np.linalg.svd(J, compute_uv=False)
        if len(s) < self.c or s[0] == 0:
            return 0.0
        return float(s[-1] / s[0])

    def left_null(self, ut, delta):
        """(σ_min/σ_max, the unit left singular vector of σ_min) of JF̃."""
        _, J = self.FJ(ut, delta)
        U, s, _ = np.linalg.svd(J)
        if len(s) < self.c:
            return 0.0, U[:, -1]
        return float(s[-1] / max(s[0], 1e-300)), U[:, self.c - 1]


# ------------------------------------------------------------ C-space sampling


def _wrap(ut):
    out = np.array(ut, float)
    out[0::3] = np.angle(np.exp(1j * out[0::3]))
    return out


def _translations(sc: Scaled, angles, delta):
    """ũ with the given link angles and the translations that solve F̃ = 0 best (F is linear
    in the translations for fixed angles: one least-squares solve)."""
    ut = np.zeros(sc.p)
    ut[0::3] = angles
    F, J = sc.FJ(ut, delta)
    M = J[:, sc.trans_cols]
    x, *_ = np.linalg.lstsq(M, -F, rcond=None)
    ut[sc.trans_cols] = x
    return ut


def project(sc: Scaled, ut, delta, iters: int = 40) -> Tuple[np.ndarray, float]:
    """Gauss–Newton (minimum-norm steps, halved when they do not help) from ũ onto
    F̃(·; δ) = 0. Returns (ũ, max |F̃|)."""
    ut = np.array(ut, float)
    F, J = sc.FJ(ut, delta)
    r = float(np.max(np.abs(F))) if len(F) else 0.0
    for _ in range(iters):
        if r < 1e-14:
            break
        step, *_ = np.linalg.lstsq(J, -F, rcond=None)
        a = 1.0
        for _ in range(8):
            cand = ut + a * step
            Fc, Jc = sc.FJ(cand, delta)
            rc = float(np.max(np.abs(Fc)))
            if np.isfinite(rc) and rc < r:
                break
            a *= 0.5
        else:
            break
        ut, F, J, r = cand, Fc, Jc, rc
    return ut, r


def _lm_batch(sc: Scaled, delta, UT, iters: int = 60):
    """Levenberg–Marquardt on ‖F̃‖² for many starts at once (minimum-norm form of the step,
    Jᵀ(JJᵀ + μI)⁻¹F, μ adapted per start). Returns (ũ, F̃) after `iters` iterations: starts
    that reached the C-space (F̃ = 0) and starts stuck at local minima of ‖F̃‖ (there
    JF̃ᵀF̃ = 0: F̃/‖F̃‖ is a cokernel vector, a singular point of a nearby design)."""
    UT = np.array(UT, float)
    n = len(UT)
    if sc.c == 0 or n == 0:
        return UT, np.zeros((n, sc.c))
    F, J = sc.FJ_batch(UT, delta)
    f = np.sum(F * F, axis=1)
    mu = np.full(n, 1e-6)
    eye = np.eye(sc.c)[None]
    for _ in range(iters):
        act = np.flatnonzero((f > 1e-26) & (mu < 1e8) & np.isfinite(f))
        if not len(act):
            break
        Ja, Fa = J[act], F[act]
        G = (Ja @ np.swapaxes(Ja, 1, 2)) + mu[act, None, None] * eye
        try:
            y = np.linalg.solve(G, Fa[..., None])[..., 0]
        except np.linalg.LinAlgError:
            y = np.stack([np.linalg.lstsq(g, fa, rcond=None)[0] for g, fa in zip(G, Fa)])
        cand = UT[act] - (np.swapaxes(Ja, 1, 2) @ y[..., None])[..., 0]
        Fc, Jc = sc.FJ_batch(cand, delta)
        fc = np.sum(Fc * Fc, axis=1)
        ok = np.isfinite(fc) & (fc < f[act])
        acc, rej = act[ok], act[~ok]
        UT[acc], F[acc], J[acc], f[acc] = cand[ok], Fc[ok], Jc[ok], fc[ok]
        mu[acc] = np.maximum(mu[acc] / 5, 1e-15)
        mu[rej] *= 8
    return UT, F


def _random_starts(sc: Scaled, delta, m: int, rng) -> np.ndarray:
    """m seeded starts: link angles uniform, translations solved linearly (F̃ is linear in
    them for fixed angles: one least-squares solve per start)."""
    UT = np.zeros((m, sc.p))
    UT[:, sc.angle_cols] = rng.uniform(-np.pi, np.pi, (m, len(sc.angle_cols)))
    tc = sc.trans_cols
    if len(tc) and sc.c:
        F, J = sc.FJ_batch(UT, delta)
        M = J[:, :, tc]
        A = (np.swapaxes(M, 1, 2) @ M) + 1e-14 * np.eye(len(tc))[None]
        UT[:, tc] = -np.linalg.solve(A, (np.swapaxes(M, 1, 2) @ F[..., None])[..., 0][..., None])[..., 0]
    return UT


def sample_points(sc: Scaled, delta, n: int, rng, batch: int = 4096):
    """(C-space configurations, local minima of ‖F̃‖ off the C-space with their F̃) from n
    seeded starts (`_random_starts` + `_lm_batch`, vectorised). Angles wrapped."""
    on: List[np.ndarray] = []
    off: List[Tuple[np.ndarray, np.ndarray]] = []
    done = 0
    while done < n:
        m = min(batch, n - done)
        done += m
        UT, F = _lm_batch(sc, delta, _random_starts(sc, delta, m, rng))
        r = np.max(np.abs(F), axis=1) if sc.c else np.zeros(m)
        fin = np.all(np.isfinite(UT), axis=1) & np.isfinite(r)
        for k in np.flatnonzero(fin):
            if r[k] < ASSEMBLED:
                on.append(_wrap(UT[k]))
            else:
                off.append((_wrap(UT[k]), F[k]))
    return on, off


def sample_cspace(sc: Scaled, delta, n: int, rng) -> List[np.ndarray]:
    """Configurations on the C-space from n seeded starts: random link angles (uniform),
    translations solved linearly, Levenberg–Marquardt onto F̃ = 0 (vectorised); those that
    converge (max |F̃| < 1e-11), angles wrapped to (−π, π]."""
    return sample_points(sc, delta, n, rng)[0]


def _singular_lm_batch(sc: Scaled, delta, UT, LAM, iters: int = 10):
    """A few Levenberg–Marquardt iterations on (F̃, JF̃ᵀλ, |λ|² − 1) = 0 for many starts at
    once (normal equations, μ per start). Returns (ũ, λ, residual ‖·‖₂): a screen, the
    starts that fall fastest being the ones worth solving fully."""
    c, p = sc.c, sc.p
    X = np.concatenate([np.array(UT, float), np.array(LAM, float)], axis=1)
    n = len(X)

    def resjac(X):
        U, L = X[:, :p], X[:, p:]
        F, J = sc.FJ_batch(U, delta)
        H = sc.H_batch(U, delta, L)
        R = np.concatenate([F, (np.swapaxes(J, 1, 2) @ L[..., None])[..., 0],
                            (np.sum(L * L, axis=1) - 1.0)[:, None]], axis=1)
        M = np.zeros((len(X), c + p + 1, p + c))
        M[:, :c, :p] = J
        M[:, c:c + p, :p] = H
        M[:, c:c + p, p:] = np.transpose(J, (0, 2, 1))
        M[:, -1, p:] = 2 * L
        return R, M

    R, M = resjac(X)
    f = np.sum(R * R, axis=1)
    mu = np.full(n, 1e-3)
    eye = np.eye(p + c)[None]
    for _ in range(iters):
        A = (np.swapaxes(M, 1, 2) @ M) + mu[:, None, None] * eye
        g = (np.swapaxes(M, 1, 2) @ R[..., None])[..., 0]
        try:
            step = np.linalg.solve(A, g[..., None])[..., 0]
        except np.linalg.LinAlgError:
            break
        Xc = X - step
        Rc, Mc = resjac(Xc)
        fc = np.sum(Rc * Rc, axis=1)
        ok = np.isfinite(fc) & (fc < f)
        X[ok], R[ok], M[ok], f[ok] = Xc[ok], Rc[ok], Mc[ok], fc[ok]
        mu[ok] = np.maximum(mu[ok] / 5, 1e-12)
        mu[~ok] *= 8
    return X[:, :p], X[:, p:], np.sqrt(f)


def _diverse(order, pts, k: int, sep: float = 0.25) -> List[int]:
    """Up to k indices from `order` (best first), each at max-norm distance ≥ sep (angles
    modulo 2π) from those already taken."""
    taken: List[int] = []
    for i in order:
        ok = True
        for j in taken:
            dd = pts[i] - pts[j]
            dd[0::3] = np.angle(np.exp(1j * dd[0::3]))
            if np.max(np.abs(dd)) < sep:
                ok = False
                break
        if ok:
            taken.append(int(i))
            if len(taken) >= k:
                break
    return taken


def assembly_residual(sc: Scaled, delta, rng, starts: int = 12) -> float:
    """min over LM solves of ‖F̃‖∞ (0 when the design assembles; positive when not)."""
    best = np.inf
    for _ in range(starts):
        angles = rng.uniform(-np.pi, np.pi, len(sc.angle_cols))
        ut = _translations(sc, angles, delta)

        def fun(x):
            return sc.FJ(x, delta)[0]

        def jac(x):
            return sc.FJ(x, delta)[1]

        try:
            sol = least_squares(fun, ut, jac=jac, method="trf", xtol=1e-15, ftol=1e-15,
                                gtol=1e-15, max_nfev=200)
        except (ValueError, np.linalg.LinAlgError):
            continue
        best = min(best, float(np.max(np.abs(fun(sol.x)))))
        if best < ASSEMBLED:
            break
    return best


@dataclass
class Profile:
    """What `sigma_profile` found: configurations on the C-space and σ_min/σ_max there."""

    assembles: bool
    configurations: List[Dict[str, float]]  # pose name → value (file units)
    ratios: np.ndarray  # σ_min/σ_max of the dimensionless JF at each
    assembly_residual: float  # 0 if some start converged, else the least max |F̃| found

    @property
    def min_ratio(self) -> float:
        return float(self.ratios.min()) if len(self.ratios) else float("nan")


def sigma_profile(model: Model, design: Optional[Mapping[str, float]] = None,
                  samples: int = 200, seed: int = 0) -> Profile:
    """Sample the C-space of a design: `samples` seeded random starts (link angles uniform,
    translations solved linearly, Levenberg–Marquardt onto F = 0, vectorised); at each
    configuration reached, σ_min/σ_max of the dimensionless JF (scale-free). `assembles` is
    whether any configuration exists (when no start converges, a further LM minimisation of
    |F| decides, its least residual reported)."""
    delta = design_vector(model, design)
    sc = Scaled(model, delta)
    rng = np.random.default_rng(seed)
    pts = sample_cspace(sc, delta, samples, rng)
    ratios = sc.sigma_ratios(np.array(pts), delta) if pts else np.zeros(0)
    res = 0.0
    if not pts:
        res = assembly_residual(sc, delta, rng)
        if res < ASSEMBLED:
            pts = []  # assembles, though sampling missed it (rare): say so honestly
    names = [s.name for s in model.pose_symbols]
    confs = [dict(zip(names, map(float, sc.u_of(ut)))) for ut in pts]
    return Profile(bool(pts) or res < ASSEMBLED, confs, ratios, res)


# ------------------------------------------------ singular system at a fixed design


@dataclass
class SingularSearch:
    """The best solution found of F = 0, JFᵀλ = 0, |λ| = 1 at a fixed design."""

    residual: float  # ‖(F̃, JF̃ᵀλ, |λ|² − 1)‖₂, dimensionless (inf: nothing assembled)
    f_residual: float  # max |F̃| at the configuration (how far it is from the C-space)
    pose: Dict[str, float]  # the configuration (file units)
    lam: np.ndarray  # the self-stress on the dimensionless rows, |λ| = 1
    sigma_ratio: float  # σ_min/σ_max of the dimensionless JF at that configuration
    #                     (meaningful as a C-space ratio only when f_residual is tiny)
    assembles: bool
    samples: int  # configurations sampled on the C-space
    sample_min_ratio: float = float("nan")  # least σ_min/σ_max over those samples
    loads: Dict[str, float] = field(default_factory=dict)  # joint → |λ| on its rows

    def support(self, tol: float = LOADED) -> List[str]:
        """The joints carrying the self-stress (|λ_joint| > tol)."""
        return [j for j, v in self.loads.items() if v > tol]


def joint_loads(model: Model, lam) -> Dict[str, float]:
    lam = np.asarray(lam, float)
    return {j.name: float(np.hypot(lam[j.rows[0]], lam[j.rows[1]])) for j in model.joints}


def _singular_lm(sc: Scaled, delta, ut0, lam0, max_nfev=300):
    c, p = sc.c, sc.p

    def fun(x):
        ut, lam = x[:p], x[p:]
        F, J = sc.FJ(ut, delta)
        return np.concatenate([F, J.T @ lam, [lam @ lam - 1.0]])

    def jac(x):
        ut, lam = x[:p], x[p:]
        _, J = sc.FJ(ut, delta)
        out = np.zeros((c + p + 1, p + c))
        out[:c, :p] = J
        out[c:c + p, :p] = sc.H(ut, delta, lam)
        out[c:c + p, p:] = J.T
        out[-1, p:] = 2 * lam
        return out

    x0 = np.concatenate([ut0, lam0])
    try:
        sol = least_squares(fun, x0, jac=jac, method="lm", xtol=1e-15, ftol=1e-15,
                            gtol=1e-15, max_nfev=max_nfev)
    except (ValueError, np.linalg.LinAlgError, FloatingPointError):
        return np.inf, None
    if not np.all(np.isfinite(sol.x)):
        return np.inf, None
    x = sol.x
    x[p:] /= max(np.linalg.norm(x[p:]), 1e-300)
    r = float(np.linalg.norm(fun(x)))
    return r, x


def _project_free(fun, jac, z, iters=12, tol=1e-12):
    """Minimum-norm Gauss–Newton onto fun = 0 (an under-determined system)."""
    for _ in range(iters):
        r = fun(z)
        if not np.all(np.isfinite(r)):
            return z, np.inf
        nr = float(np.linalg.norm(r))
        if nr < tol:
            return z, nr
        step, *_ = np.linalg.lstsq(jac(z), -r, rcond=None)
        z = z + step
    r = fun(z)
    return z, float(np.linalg.norm(r)) if np.all(np.isfinite(r)) else np.inf


def screened_starts(sc: Scaled, delta, samples: int, k: int, rng):
    """Starts (ũ, λ) for the singular system at a design, best first, and what sampling saw.

    `samples` seeded starts (link angles uniform, translations solved linearly for those
    angles, then Levenberg–Marquardt on ‖F̃‖², all vectorised: `sample_points`) give
    configurations on the C-space and local minima of ‖F̃‖ off it (an isolated singular
    point of the C-space, where a component is born, is such a minimum with F̃ = 0 that no
    sample of the C-space reaches). Every one is screened by 8 batched LM iterations on
    the over-determined system (F̃, JF̃ᵀλ, |λ|² − 1) = 0 (λ started at the left singular
    vector of σ_min, or at F̃/‖F̃‖ off the C-space); the k that fell furthest, spread out
    (max-norm distance ≥ 0.25 between them), then k/4 random others, are returned.
    Returns (starts, C-space samples, their σ_min/σ_max, off-C-space minima)."""
    pts, off = sample_points(sc, delta, samples, rng)
    if not pts and not off:
        return [], pts, np.zeros(0), off
    ratios = np.zeros(0)
    U0 = np.array(pts + [u for u, _ in off])
    L0 = np.zeros((len(U0), sc.c))
    if pts:
        _, J = sc.FJ_batch(np.array(pts), delta)
        Uj, sv, _ = np.linalg.svd(J)
        L0[:len(pts)] = Uj[:, :, sc.c - 1]
        if sv.shape[1] == sc.c:
            ratios = sv[:, -1] / np.maximum(sv[:, 0], 1e-300)
        else:
            ratios = np.zeros(len(pts))
    for j, (_, f) in enumerate(off):
        L0[len(pts) + j] = f / max(np.linalg.norm(f), 1e-300)
    Us, Ls, rs = _singular_lm_batch(sc, delta, U0, L0, iters=8)
    ok = np.all(np.isfinite(Us), axis=1) & np.all(np.isfinite(Ls), axis=1) & np.isfinite(rs)
    rs[~ok] = np.inf
    Us[~ok], Ls[~ok] = U0[~ok], L0[~ok]
    Us = np.array([_wrap(u) for u in Us])
    picks = _diverse(np.argsort(rs), list(Us), k)
    rest = [i for i in range(len(Us)) if i not in set(picks)]
    if rest:
        picks += list(rng.choice(rest, size=min(len(rest), max(1, k // 4)), replace=False))
    starts = [(Us[i], Ls[i] / max(np.linalg.norm(Ls[i]), 1e-300)) for i in picks]
    return starts, pts, ratios, off


def singular_configuration(model: Model, design: Optional[Mapping[str, float]] = None,
                           samples: int = 1000, refine: int = 12, seed: int = 0
                           ) -> SingularSearch:
    """Search for (u, λ) with F(u; δ) = 0, JFᵀλ = 0, |λ| = 1 at the FIXED design δ.

    Starts from `screened_starts` (`samples` seeded random starts brought onto the C-space —
    and to the local minima of ‖F̃‖ off it — by vectorised LM, screened by a few batched LM
    iterations on the singular system), then Levenberg–Marquardt solves the over-determined
    system (F̃, JF̃ᵀλ, |λ|² − 1) = 0 fully from the `refine` best (and a few random others)
    in the dimensionless variables. Returns the best solution: a small residual
    (≤ SINGULAR_RESIDUAL) ⇔ a singular design (see `is_singular`); otherwise the residual
    measures roughly how far the design is from a singular one. Isolated singular points of
    a 3-dof C-space are needles in it: the screening (not σ_min, which ranks the samples
    near them poorly) is what finds them; raise `samples` for more certainty there (the
    cost is about linear in it).
    """
    delta = design_vector(model, design)
    sc = Scaled(model, delta)
    rng = np.random.default_rng(seed)
    starts, pts, ratios, off = screened_starts(sc, delta, samples, refine, rng)
    names = [s.name for s in model.pose_symbols]
    if not pts:
        res = min((float(np.max(np.abs(f))) for _, f in off), default=np.inf)
        if not off:
            res = assembly_residual(sc, delta, rng)
        return SingularSearch(np.inf, np.inf, {}, np.zeros(sc.c), 1.0, res < ASSEMBLED, 0)
    best = (np.inf, None)
    for ut0, lam0 in starts:
        r, x = _singular_lm(sc, delta, ut0, lam0)
        if r < best[0]:
            best = (r, x)
        if best[0] < 1e-14:
            break
    r, x = best
    if x is None:
        return SingularSearch(np.inf, np.inf, {}, np.zeros(sc.c), 1.0, True, len(pts))
    ut, lam = _wrap(x[:sc.p]), x[sc.p:]
    fres = float(np.max(np.abs(sc.FJ(ut, delta)[0]))) if sc.c else 0.0
    return SingularSearch(r, fres, dict(zip(names, map(float, sc.u_of(ut)))), lam,
                          sc.sigma_ratio(ut, delta), True, len(pts), float(ratios.min()),
                          loads=joint_loads(model, lam))


# ------------------------------------------------------------------ the verdict


@dataclass
class Verdict:
    singular: bool
    reason: str
    search: SingularSearch
    profile_min_ratio: float  # least σ_min/σ_max over the sampled C-space configurations


def is_singular(model: Model, design: Optional[Mapping[str, float]] = None,
                samples: int = 1000, refine: int = 12, seed: int = 0
                ) -> Tuple[bool, Verdict]:
    """Is the design's C-space singular? Returns (verdict, evidence).

    Decision rule (dimensionless, hence scale-free):
    - a design that does not assemble (no configuration with max |F̃| < 1e-11 from any
      start) is REGULAR: its C-space is empty;
    - otherwise it is SINGULAR iff `singular_configuration` reaches a configuration and
      self-stress with residual ‖(F̃, JF̃ᵀλ, |λ|² − 1)‖ ≤ 1e-8 and σ_min/σ_max of the
      dimensionless JF ≤ 1e-6 there;
    - else REGULAR. The evidence carries the residual (≈ the relative distance to the nearest
      singular design for a smooth crossing) and the least σ_min/σ_max over the sampled
      configurations, so a caller can demand a margin (e.g. residual > 1e-4) before trusting
      a REGULAR verdict for a design near a condition.
    """
    s = singular_configuration(model, design, samples=samples, refine=refine, seed=seed)
    if not s.assembles:
        return False, Verdict(False, "does not assemble (empty C-space)", s, float("nan"))
    minratio = s.sample_min_ratio
    if s.residual <= SINGULAR_RESIDUAL and s.sigma_ratio <= SINGULAR_SIGMA:
        return True, Verdict(True, f"singular configuration: residual {s.residual:.2e}, "
                             f"sigma ratio {s.sigma_ratio:.2e}", s, minratio)
    return False, Verdict(False, f"no singular configuration: best residual {s.residual:.2e}",
                          s, minratio)


# ------------------------------------------------------- singular designs on a line


@dataclass
class LineHit:
    """A singular design found on a line δ0 + t·v."""

    t: float
    design: Dict[str, float]
    pose: Dict[str, float]
    lam: np.ndarray  # on the dimensionless rows of the reference design δ0
    residual: float
    sigma_ratio: float
    loads: Dict[str, float]

    def support(self, tol: float = LOADED) -> List[str]:
        return [j for j, v in self.loads.items() if v > tol]


def weighted_norm(model: Model, v, delta0) -> float:
    """‖v‖ with lengths in units of L(δ0) and angles in radians."""
    W = np.where(length_mask(model), length_scale(model, delta0), 1.0)
    return float(np.linalg.norm(np.asarray(v, float) / W))


def singular_designs_on_line(model: Model, v: Sequence[float],
                             design: Optional[Mapping[str, float]] = None,
                             span: float = 0.6, grid: int = 9, starts: int = 6,
                             samples: int = 300, seed: int = 0, min_fraction: float = 0.05
                             ) -> List[LineHit]:
    """The designs δ(t) = δ0 + t·v (δ0 the file's design or `design`) whose C-space is
    singular, for t with |t|·‖v‖ ≤ span (‖v‖ weighted: lengths in units of L(δ0), angles
    in radians) and every positive parameter ≥ `min_fraction` of its δ0 value.

    Method: at `grid` designs evenly spread over the range, `screened_starts` (`samples`
    seeded starts, screened); from the `starts` best at each, Levenberg–Marquardt solves
    the square system (F̃(ũ; δ(t)), JF̃ᵀλ, |λ|² − 1) = 0 in (ũ, t, λ),
    with exact first and second derivatives. A solution inside the range whose σ_min/σ_max
    is ≤ 1e-8 is a hit; hits closer than 1e-7 (relative) in t are merged. Sorted by t.
    Scale-free: multiplying every length of δ0 and of v by the same factor gives the same t.
    """
    delta0 = design_vector(model, design)
    v = np.asarray(v, float)
    nv = weighted_norm(model, v, delta0)
    if nv == 0:
        raise ValueError("zero direction")
    sc = Scaled(model, delta0)
    vt = v / sc.W  # dimensionless direction: δ̃(t) = δ̃0 + t ṽ
    lo, hi = -span / nv, span / nv
    for i, prm in enumerate(model.params):
        if prm.positive and v[i] != 0:
            bound = -(1 - min_fraction) * delta0[i] / v[i]
            if v[i] > 0:
                lo = max(lo, bound)
            else:
                hi = min(hi, bound)
    if not lo < hi:
        return []
    c, p = sc.c, sc.p
    rng = np.random.default_rng(seed)

    def delta_at(t):
        return delta0 + t * v

    def fun(x):
        ut, t, lam = x[:p], x[p], x[p + 1:]
        F, J = sc.FJ(ut, delta_at(t))
        return np.concatenate([F, J.T @ lam, [lam @ lam - 1.0]])

    def jac(x):
        ut, t, lam = x[:p], x[p], x[p + 1:]
        d = delta_at(t)
        _, J = sc.FJ(ut, d)
        out = np.zeros((c + p + 1, p + 1 + c))
        out[:c, :p] = J
        out[c:c + p, :p] = sc.H(ut, d, lam)
        out[c:c + p, p + 1:] = J.T
        out[-1, p + 1:] = 2 * lam
        out[:c, p] = sc.Fd(ut, d) @ vt
        out[c:c + p, p] = sc.Gd(ut, d, lam) @ vt
        return out

    names = [s.name for s in model.pose_symbols]
    hits: List[LineHit] = []
    ts = lo + (hi - lo) * (np.arange(grid) + 0.5) / grid
    for t0 in ts:
        d0 = delta_at(t0)
        cands, _, _, _ = screened_starts(sc, d0, samples, starts, rng)
        for ut0, lam0 in cands:
            x0 = np.concatenate([ut0, [t0], lam0])
            try:
                sol = least_squares(fun, x0, jac=jac, method="lm", xtol=1e-15, ftol=1e-15,
                                    gtol=1e-15, max_nfev=200)
            except (ValueError, np.linalg.LinAlgError, FloatingPointError):
                continue
            x = sol.x
            if not np.all(np.isfinite(x)):
                continue
            ut, t, lam = x[:p], float(x[p]), x[p + 1:]
            if not lo <= t <= hi:
                continue
            res = float(np.linalg.norm(fun(x)))
            if res > 1e-10:
                continue
            d = delta_at(t)
            ratio = sc.sigma_ratio(ut, d)
            if ratio > 1e-8:
                continue
            lam = lam / np.linalg.norm(lam)
            if any(abs(h.t - t) * nv <= 1e-7 for h in hits):
                continue
            hits.append(LineHit(t, design_dict(model, d),
                                dict(zip(names, map(float, sc.u_of(_wrap(ut))))), lam, res,
                                ratio, joint_loads(model, lam)))
    hits.sort(key=lambda h: h.t)
    return hits


def random_direction(model: Model, rng, design=None, free: Optional[Sequence[str]] = None
                     ) -> np.ndarray:
    """A random design direction with unit weighted norm (lengths in units of L(δ0)),
    only in the `free` parameters if given."""
    delta0 = design_vector(model, design)
    W = np.where(length_mask(model), length_scale(model, delta0), 1.0)
    v = rng.normal(size=model.d)
    if free is not None:
        mask = np.array([prm.name in set(free) for prm in model.params])
        v = np.where(mask, v, 0.0)
    v /= np.linalg.norm(v) or 1.0
    return v * W


# ------------------------------------------------------- constructing singular designs


@dataclass
class Construction:
    """A design with a configuration and a self-stress supported exactly on `support`."""

    design: Dict[str, float]
    pose: Dict[str, float]
    lam: np.ndarray  # on the dimensionless rows of the construction's reference design
    residual: float
    loads: Dict[str, float]
    support: List[str]
    distance: float  # weighted distance from the starting design (units of L)

    def min_load(self) -> float:
        return min(self.loads[j] for j in self.support)

    def max_off_load(self) -> float:
        off = [v for j, v in self.loads.items() if j not in self.support]
        return max(off) if off else 0.0


def _gauss_newton(fun, jac, x, iters=60, tol=1e-14, reg=None):
    """Damped Gauss–Newton with minimum-norm steps (for square, under- or over-determined
    systems). `reg` = (weight, x_ref, mask): extra rows weight·(x − x_ref) on the mask."""
    def full(x):
        r = fun(x)
        if reg is None:
            return r
        w, xr, m = reg
        return np.concatenate([r, w * (x - xr)[m]])

    def fullj(x):
        J = jac(x)
        if reg is None:
            return J
        w, _, m = reg
        E = np.zeros((int(m.sum()), len(x)))
        E[np.arange(int(m.sum())), np.flatnonzero(m)] = w
        return np.vstack([J, E])

    r = full(x)
    nr = float(np.linalg.norm(r))
    mu = 1e-6
    for _ in range(iters):
        if float(np.linalg.norm(fun(x))) < tol and reg is None:
            break
        J = fullj(x)
        # LM step, minimum norm for the undamped case
        if mu > 0:
            A = J.T @ J + mu * np.eye(len(x))
            step = -np.linalg.solve(A, J.T @ r)
        else:
            step, *_ = np.linalg.lstsq(J, -r, rcond=None)
        cand = x + step
        rc = full(cand)
        nc = float(np.linalg.norm(rc))
        if np.isfinite(nc) and nc < nr:
            x, r, nr = cand, rc, nc
            mu = max(mu / 10, 1e-12)
        else:
            mu *= 10
            if mu > 1e8:
                break
    return x


class SupportSystem:
    """The singular system with the design free and λ restricted to a joint set:
    x = (ũ [p], δ̃ of the free parameters [nf], λ on the support rows [ns]),
    G(x) = (F̃, JF̃ᵀλ, |λ|² − 1) (c + p + 1 equations). δ̃ of the other parameters is held
    at the reference design's. `support=None`: every joint."""

    def __init__(self, sc: Scaled, support: Optional[Sequence[str]] = None,
                 free: Optional[Sequence[str]] = None):
        model = sc.model
        self.sc = sc
        names = [j.name for j in model.joints]
        support = list(names if support is None else support)
        unknown = [x for x in support if x not in names]
        if unknown:
            raise KeyError(f"no joint(s) {unknown}")
        self.support = support
        self.rows = np.array(sorted(r for j in model.joints if j.name in set(support)
                                    for r in j.rows), int)
        self.ns = len(self.rows)
        fmask = np.ones(sc.d, bool) if free is None else np.array(
            [prm.name in set(free) for prm in model.params])
        self.fidx = np.flatnonzero(fmask)
        self.nf = len(self.fidx)
        self.dt0 = sc.dt_of(sc.delta0)
        p, nf = sc.p, self.nf
        self.dslice = slice(p, p + nf)
        self.joint_rows = [[list(self.rows).index(r) for r in j.rows] for j in model.joints
                           if j.name in set(support)]

    def split(self, x):
        sc = self.sc
        p, nf = sc.p, self.nf
        dt = self.dt0.copy()
        dt[self.fidx] = x[p:p + nf]
        lam = np.zeros(sc.c)
        lam[self.rows] = x[p + nf:]
        return x[:p], dt, lam

    def pack(self, ut, dt, lam_full):
        return np.concatenate([ut, np.asarray(dt)[self.fidx], np.asarray(lam_full)[self.rows]])

    def fun(self, x):
        ut, dt, lam = self.split(x)
        F, J = self.sc.FJ(ut, self.sc.delta_of(dt))
        ls = lam[self.rows]
        return np.concatenate([F, J.T @ lam, [ls @ ls - 1.0]])

    def jac(self, x):
        sc = self.sc
        c, p, nf = sc.c, sc.p, self.nf
        ut, dt, lam = self.split(x)
        delta = sc.delta_of(dt)
        _, J = sc.FJ(ut, delta)
        out = np.zeros((c + p + 1, p + nf + self.ns))
        out[:c, :p] = J
        out[:c, p:p + nf] = sc.Fd(ut, delta)[:, self.fidx]
        out[c:c + p, :p] = sc.H(ut, delta, lam)
        out[c:c + p, p:p + nf] = sc.Gd(ut, delta, lam)[:, self.fidx]
        out[c:c + p, p + nf:] = J.T[:, self.rows]
        out[-1, p + nf:] = 2 * lam[self.rows]
        return out

    # Phase-1 variants: every support joint's load |λ_j|² also pulled towards 1/n (weight
    # 0.1), a soft push away from the smaller supports the system also admits.
    def fun_balanced(self, x):
        ls = x[self.sc.p + self.nf:]
        n = len(self.joint_rows)
        bal = [0.1 * (ls[i] @ ls[i] - 1.0 / n) for i in self.joint_rows]
        return np.concatenate([self.fun(x), bal])

    def jac_balanced(self, x):
        off = self.sc.p + self.nf
        ls = x[off:]
        B = np.zeros((len(self.joint_rows), len(x)))
        for k, i in enumerate(self.joint_rows):
            B[k, off + np.array(i)] = 0.2 * ls[i]
        return np.vstack([self.jac(x), B])

    def reach(self, ut0, lam0, pull: float = 0.05, balance: bool = True):
        """From (ũ0, δ̃0, λ0): a solution of G = 0 near it (phase 1 with a weak pull towards
        δ̃0 — and the load balance — then minimum-norm polish). Returns (x, |G|)."""
        x0 = np.concatenate([ut0, self.dt0[self.fidx], lam0])
        mask = np.zeros(len(x0), bool)
        mask[self.dslice] = True
        f, j = (self.fun_balanced, self.jac_balanced) if balance else (self.fun, self.jac)
        x = _gauss_newton(f, j, x0, iters=80, reg=(pull, x0.copy(), mask))
        x, r = _project_free(self.fun, self.jac, x, iters=30)
        return x, r


def construct_singular_design(model: Model, support: Sequence[str],
                              design: Optional[Mapping[str, float]] = None,
                              free: Optional[Sequence[str]] = None, seed: int = 0,
                              attempts: int = 24, min_load: float = 1e-3,
                              max_distance: float = 1.0, min_fraction: float = 0.05,
                              first: bool = False) -> Optional[Construction]:
    """A design δ near the file's (or `design`), a configuration u and a self-stress λ with
    F(u; δ) = 0, JF(u; δ)ᵀλ = 0, |λ| = 1, λ zero on the rows of every joint outside
    `support` and non-zero (≥ `min_load` of |λ|) on each joint in it.

    Unknowns: the dimensionless configuration, design (only the `free` parameters; all by
    default) and the λ rows of the support (`SupportSystem`). From seeded starts (C-space
    samples at the starting design, random λ on the support) a damped Gauss–Newton first
    solves the system with a weak pull (weight 0.05) towards the starting design and a weak
    push (weight 0.1) towards equal loads on the support joints, then polishes without
    either by minimum-norm steps (so the design stays near). Accepted when the residual is
    below 1e-12, every support joint carries ≥ min_load, positive parameters keep
    ≥ min_fraction of their starting values and the weighted distance from the start is
    ≤ max_distance; the nearest accepted solution over `attempts` starts is returned (None
    if none). Uses nothing but F and its derivatives: no symbolic result of kcm.
    """
    delta0 = design_vector(model, design)
    sc = Scaled(model, delta0)
    system = SupportSystem(sc, support, free)
    rng = np.random.default_rng(seed)
    pts = sample_cspace(sc, delta0, max(attempts, 8), rng)
    if not pts:
        pts = [_translations(sc, rng.uniform(-np.pi, np.pi, len(sc.angle_cols)), delta0)
               for _ in range(attempts)]
    best: Optional[Construction] = None
    for a in range(attempts):
        lam0 = rng.normal(size=system.ns)
        lam0 /= np.linalg.norm(lam0)
        x, res = system.reach(pts[a % len(pts)], lam0)
        if not res <= 1e-12:
            continue
        c = _accept(model, sc, system, x, res, delta0, min_load, max_distance, min_fraction)
        if c is not None and (best is None or c.distance < best.distance):
            best = c
            if first:
                break
    return best


def _accept(model, sc, system, x, res, delta0, min_load, max_distance, min_fraction):
    ut, dt, lam = system.split(x)
    lam = lam / np.linalg.norm(lam)
    delta = sc.delta_of(dt)
    if np.any(sc.positive & (delta < min_fraction * np.abs(delta0))):
        return None
    loads = joint_loads(model, lam)
    if min(loads[j] for j in system.support) < min_load:
        return None
    dist = float(np.linalg.norm(dt - sc.dt_of(delta0)))
    if dist > max_distance:
        return None
    pose = dict(zip([s.name for s in model.pose_symbols], map(float, sc.u_of(_wrap(ut)))))
    return Construction(design_dict(model, delta), pose, lam, res, loads,
                        list(system.support), dist)


def component_codimension(model: Model, con: Construction, rtol: float = 1e-8) -> int:
    """The codimension, in design space, of the set of designs with a self-stress on
    `con.support`, at the constructed point: d minus the rank of the projection onto the
    design coordinates of the tangent space (null space of the system's Jacobian in
    (ũ, δ̃, λ_support)). Assumes the solution set is smooth there (generic point)."""
    delta = design_vector(model, con.design)
    sc = Scaled(model, delta)
    c, p, d = sc.c, sc.p, sc.d
    rows = np.array(sorted(r for j in model.joints if j.name in set(con.support)
                           for r in j.rows), int)
    ut = sc.ut_of([con.pose[s.name] for s in model.pose_symbols])
    # λ was normalised on the construction's reference rows; redo it on this design's rows
    ratio, lam = _support_stress(sc, ut, delta, rows)
    _, J = sc.FJ(ut, delta)
    M = np.zeros((c + p + 1, p + d + len(rows)))
    M[:c, :p] = J
    M[:c, p:p + d] = sc.Fd(ut, delta)
    M[c:c + p, :p] = sc.H(ut, delta, lam)
    M[c:c + p, p:p + d] = sc.Gd(ut, delta, lam)
    M[c:c + p, p + d:] = J.T[:, rows]
    M[-1, p + d:] = 2 * lam[rows]
    _, s, Vt = np.linalg.svd(M)
    rank = int(np.sum(s > rtol * s[0]))
    N = Vt[rank:].T  # tangent directions
    P = N[p:p + d, :]
    sp = np.linalg.svd(P, compute_uv=False) if P.size else np.zeros(0)
    k = int(np.sum(sp > 1e-6)) if len(sp) else 0
    return d - k


def _support_stress(sc: Scaled, ut, delta, rows):
    """(σ ratio, unit λ on `rows`) with (JF̃ restricted to those rows)ᵀ λ smallest."""
    _, J = sc.FJ(ut, delta)
    _, s, Vt = np.linalg.svd(J[rows, :].T)
    lam = np.zeros(sc.c)
    lam[rows] = Vt[-1]
    return float(s[-1] / max(s[0], 1e-300)) if len(s) == len(rows) else 0.0, lam


# --------------------------------------------------------- supports from the graph


def candidate_supports(model: Model) -> List[Tuple[str, ...]]:
    """Every non-empty joint set S in which no link (base included) has exactly one joint:
    a necessary condition for a self-stress supported on S (a link held by a single loaded
    joint cannot be in equilibrium, and the mobile links together receive no net force from
    a single ground joint). Pure graph counting, smallest sets first."""
    names = [j.name for j in model.joints]
    ends = {j.name: (j.plus, j.minus) for j in model.joints}
    out = []
    for k in range(1, len(names) + 1):
        for S in combinations(names, k):
            deg: Dict[str, int] = {}
            for jn in S:
                for l in ends[jn]:
                    deg[l] = deg.get(l, 0) + 1
            if all(v != 1 for v in deg.values()):
                out.append(S)
    return out


# ------------------------------------------------------------- 1-dof C-space tracing


@dataclass
class Curve:
    """One closed curve (connected component) of a 1-dof C-space."""

    points: np.ndarray  # (n, p) configurations along it (file units), angles unwrapped
    closed: bool
    joints: Dict[str, Dict]  # R joint → {"turns": bool, "range": (lo, hi) or None}


def _relative_angles(model: Model, U: np.ndarray) -> Dict[str, np.ndarray]:
    idx = {l: 3 * i for i, l in enumerate(model.mobile_links)}
    out = {}
    for j in model.joints:
        if j.type != "R":
            continue
        a = U[:, idx[j.plus]] if j.plus in idx else np.zeros(len(U))
        b = U[:, idx[j.minus]] if j.minus in idx else np.zeros(len(U))
        out[j.name] = a - b
    return out


def trace_cspace(model: Model, design: Optional[Mapping[str, float]] = None,
                 step: float = 0.02, samples: int = 60, seed: int = 0,
                 max_steps: int = 20000) -> List[Curve]:
    """The connected components of a REGULAR 1-dof C-space, traced as closed curves.

    Seeded C-space samples are traced by predictor–corrector continuation (step `step` in
    the dimensionless variables along the unit null vector of JF̃, corrected by
    Gauss–Newton onto F̃ = 0) until the curve returns to its start; samples lying on a
    curve already traced are skipped. For every R joint, its relative angle θ+ − θ− (the
    joint's plus and minus links; the base has θ = 0) is followed continuously along each
    curve: it `turns` fully when its net change over the closed curve is a non-zero
    multiple of 2π, otherwise `range` is the interval it sweeps (lo ≤ hi, hi − lo < 2π,
    with lo in [−π, π)).
    """
    delta = design_vector(model, design)
    sc = Scaled(model, delta)
    if sc.p - sc.c != 1:
        raise ValueError("trace_cspace needs a 1-dof mechanism (p − c = 1)")
    rng = np.random.default_rng(seed)
    pts = sample_cspace(sc, delta, samples, rng)
    curves: List[Curve] = []
    traced: List[np.ndarray] = []

    def on_traced(ut):
        for T in traced:
            dd = T - ut
            dd[:, 0::3] = np.angle(np.exp(1j * dd[:, 0::3]))
            if np.min(np.max(np.abs(dd), axis=1)) < 3 * step:
                return True
        return False

    def tangent(ut, prev=None):
        _, J = sc.FJ(ut, delta)
        _, _, Vt = np.linalg.svd(J)
        t = Vt[-1]
        if prev is not None and t @ prev < 0:
            t = -t
        return t

    for start in pts:
        if on_traced(start):
            continue
        path = [start.copy()]
        ut = start.copy()
        tan = tangent(ut)
        closed = False
        for k in range(max_steps):
            pred = ut + step * tan
            new, r = project(sc, pred, delta, iters=20)
            h = step
            while r > ASSEMBLED and h > step / 64:
                h /= 2
                new, r = project(sc, ut + h * tan, delta, iters=20)
            if r > ASSEMBLED:
                break
            tan = tangent(new, tan)
            ut = new
            path.append(ut.copy())
            if k > 10:
                dd = ut - start
                dd[0::3] = np.angle(np.exp(1j * dd[0::3]))
                if np.max(np.abs(dd)) < 0.75 * step:
                    closed = True
                    break
        P = np.array(path)
        traced.append(P)
        U = P * sc.S[None, :]
        rel = _relative_angles(model, U)
        joints = {}
        for jn, a in rel.items():
            # a is continuous along the path (continuation never wraps angles)
            wind = round((a[-1] - a[0]) / (2 * np.pi)) if closed else 0
            if closed and wind != 0:
                joints[jn] = {"turns": True, "range": None}
            else:
                lo = float(np.min(a))
                shift = 2 * np.pi * math.floor((lo + np.pi) / (2 * np.pi))
                joints[jn] = {"turns": False,
                              "range": (lo - shift, float(np.max(a)) - shift)}
        curves.append(Curve(U, closed, joints))
    return curves
