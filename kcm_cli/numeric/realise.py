"""Is a condition realised at a design? A configuration with a self-stress on its support.

A condition's factor (or system) is only necessary: a design on it is singular only when
the mechanism has, at that design, a configuration u with

    F(u; δ) = 0,   JF(u; δ)ᵀ λ = 0,   |λ| = 1,   λ = 0 off the support S,

every joint of S carrying part of λ — the support in its singular configuration AND the
rest of the mechanism closed around it (a loop's factor vanishes, but the other dyad may
not reach). `realise` searches for one, in stages, all seeded (`_Search` holds what they
share: the scaling, the support's rows and columns, the ties of its angles, the best point):

0. the hints (partial poses, e.g. the fit of the condition's implicit system), the rest
   assembled around them (`_Search.from_hints`);
1. the support alone (`_Search.from_support`): F = 0 on S's rows and the self-stress on
   S, from random starts (angles uniform, translations solved linearly), over the links S
   touches — the support's singular configurations;
2. the rest around each of them (`_Search._rest_around`): F = 0 on the other links with
   the support's held (least squares; its smallest residual is how far the rest is from
   closing), then the whole system from there;
3. the whole system (`_Search.from_whole`) from assembled configurations of the whole
   mechanism (C-space points with the smallest σ of S's rows first).

Scale-free: translations in units of L (the RMS of the design's lengths), each row of F
divided by its unit (an R row by L; a P joint's direction row by |r+||r−|, its line row by
L|r−|), so the residual reads as a distance in units of L. Found when that residual is
≤ `RESIDUAL` and σ_min/σ_max of the scaled JF ≤ `SIGMA`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.io.model import JointType, Mechanism
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.poses import angle_mask, wrap_pose
from kcm_cli.numeric.solve import gauss_newton
from kcm_cli.numeric.work import Work

RESIDUAL = 1e-9  # max |scaled residual| at a realised singular configuration (units of L)
SIGMA = 1e-7  # σ_min/σ_max of the scaled JF there
LOADED = 1e-6  # a support joint carries load when its part of |λ| = 1 is above this


@dataclass(frozen=True)
class Realisation:
    """What `realise` found at one design."""

    found: bool
    residual: float  # smallest scaled residual of the whole singular system reached
    sigma: float  # σ_min/σ_max of the scaled JF at the best point (nan if none)
    pose: Dict[str, float] = field(default_factory=dict)
    rest_gap: Optional[float] = None  # stage 2: how far the rest is from closing (× L)
    gap_joint: Optional[str] = None  # the joint of the rest that misses most
    support_found: bool = False  # stage 1 found the support's singular configuration
    # λ at the best point, for the raw rows (unit norm), named lambda_<joint>_<row>
    stress: Dict[str, float] = field(default_factory=dict)


class Units:
    """The scaling of the module docstring at one design."""

    def __init__(self, num: NumericKCM, delta: np.ndarray, L: float):
        mech = num.kcm.mechanism
        self.L = L
        self.col = np.where(angle_mask(num), 1.0, L)
        subs = dict(zip(mech.design_symbols, [float(v) for v in delta]))
        rho = []
        for jn, k in num.kcm.rows:
            j = mech.joint(jn)
            if j.type is JointType.R:
                rho.append(L)
                continue
            nrm = [_norm(d, subs) for d in j.directions]  # |r+|, |r−|
            rho.append(nrm[0] * nrm[1] if k == 0 else L * nrm[1])
        self.row = np.maximum(np.array(rho, float), 1e-300)


def _norm(vec, subs) -> float:
    v = [complex(sympy.sympify(e).xreplace(subs).evalf()).real for e in vec]
    return math.hypot(*v) or 1.0


class StressSystem:
    """The scaled singular system on rows `rows` and columns `cols` (a mask) at a fixed
    design, the other columns held at `base`: unknowns z = (ũ on cols, λ on rows)."""

    def __init__(self, num: NumericKCM, delta, units: Units, rows: Sequence[int],
                 cols: np.ndarray, base: np.ndarray, eq_rows: Optional[Sequence[int]] = None):
        self.num, self.delta, self.units = num, np.asarray(delta, float), units
        self.rows = np.array(list(rows), int)
        self.eq = np.array(list(range(num.c)) if eq_rows is None else list(eq_rows), int)
        self.cols = np.asarray(cols, bool)
        self.base = np.array(base, float)
        self.nc = int(self.cols.sum())
        self.angles = angle_mask(num) & self.cols
        self.fast = fast_jacobian(num)

    def u_of(self, z):
        u = self.base.copy()
        u[self.cols] = z[:self.nc] * self.units.col[self.cols]
        return u

    def residual(self, z):
        u = self.u_of(z)
        lam = z[self.nc:]
        F = self.num.F(u, self.delta)[self.eq] / self.units.row[self.eq]
        J = self.num.J(u, self.delta)
        Js = (J[self.rows] / self.units.row[self.rows, None]) * self.units.col
        stat = (Js.T @ lam)[self.cols]
        return np.concatenate([F, stat, [lam @ lam - 1.0]])

    def jacobian(self, z):
        u = self.u_of(z)
        lam = z[self.nc:]
        J = self.num.J(u, self.delta)
        cu = self.units.col
        Jsc = (J / self.units.row[:, None]) * cu  # scaled JF
        top = np.hstack([Jsc[np.ix_(self.eq, self.cols)], np.zeros((len(self.eq), len(lam)))])
        # ∂/∂ũ of (scaled J_S)ᵀλ: complex step on each moving column whose JF entries
        # depend on it (every angle; a translation through a P joint's line row).
        mid = np.zeros((self.nc, self.nc + len(lam)))
        colidx = np.flatnonzero(self.cols)
        pos = {c: k for k, c in enumerate(colidx)}
        h = 1e-30
        w = lam / self.units.row[self.rows]
        ang = np.flatnonzero(self.cols & self.fast.moves)
        if len(ang):
            U = np.repeat(u.astype(complex)[:, None], len(ang), axis=1)
            U[ang, np.arange(len(ang))] += 1j * h
            dJ = self.fast(U, self.delta).imag / h  # (k, c, p): ∂JF/∂u_c, each column c
            M = np.einsum("kij,i->kj", dJ[:, self.rows, :], w) * cu  # (k, p)
            mid[:, [pos[c] for c in ang]] = M[:, self.cols].T * cu[ang]
        mid[:, self.nc:] = Jsc[np.ix_(self.rows, self.cols)].T
        bottom = np.concatenate([np.zeros(self.nc), 2 * lam])[None, :]
        return np.vstack([top, mid, bottom])

    def start_lambda(self, u) -> np.ndarray:
        J = self.num.J(u, self.delta)
        Js = ((J / self.units.row[:, None]) * self.units.col)[np.ix_(self.rows, self.cols)]
        U, _, _ = np.linalg.svd(Js)
        return U[:, -1]


class FastJacobian:
    """JF at many poses at once: its non-constant entries lambdified entry by entry, so a
    (p, m) array of poses (complex allowed) gives m matrices in one call."""

    def __init__(self, num: NumericKCM):
        J = num.kcm.jacobian()
        self.c, self.p = J.shape
        args = list(num.pose) + list(num.params)
        self.const = np.zeros((self.c, self.p))
        self.where, exprs = [], []
        for i in range(self.c):
            for k in range(self.p):
                e = J[i, k]
                if e.free_symbols & set(num.pose):
                    self.where.append((i, k))
                    exprs.append(e)
                else:
                    self.const[i, k] = 0.0 if e == 0 else np.nan  # design-only: per call
                    if e != 0:
                        self.where.append((i, k))
                        exprs.append(e)
        self._f = sympy.lambdify(args, exprs, modules="numpy", cse=True)
        self.rows = np.array([w[0] for w in self.where], int)
        self.cols = np.array([w[1] for w in self.where], int)
        self.np = len(num.pose)
        used = set()
        for e in exprs:
            used |= e.free_symbols
        self.moves = np.array([s in used for s in num.pose], bool)  # JF depends on it

    def __call__(self, U, delta) -> np.ndarray:
        U = np.asarray(U)
        m = U.shape[1]
        vals = self._f(*U, *np.asarray(delta, float))
        out = np.zeros((m, self.c, self.p), dtype=U.dtype)
        flat = np.empty((len(vals), m), dtype=U.dtype)
        for n, v in enumerate(vals):
            flat[n] = v
        out[:, self.rows, self.cols] = flat.T
        return out


_FAST: Dict[int, Tuple[NumericKCM, FastJacobian]] = {}


def fast_jacobian(num: NumericKCM) -> FastJacobian:
    """The `FastJacobian` of `num`, made once."""
    hit = _FAST.get(id(num))
    if hit is None or hit[0] is not num:
        hit = (num, FastJacobian(num))
        _FAST[id(num)] = hit
    return hit[1]


def _solve(ss: StressSystem, z0, max_nfev: int = 100) -> Tuple[np.ndarray, float]:
    from scipy.optimize import least_squares

    with np.errstate(all="ignore"):
        try:
            sol = least_squares(ss.residual, z0, jac=ss.jacobian, method="lm", xtol=1e-15,
                                ftol=1e-15, gtol=1e-15, max_nfev=max_nfev)
            z = sol.x
        except (ValueError, np.linalg.LinAlgError):
            return np.asarray(z0, float), math.inf
        s = gauss_newton(ss.residual, ss.jacobian, z, tol=1e-14, maxit=12, rule="decrease")
    err = s.error
    return s.x, err if math.isfinite(err) else math.inf


def _linear_translations(num, u, delta, cols, eq):
    """F is affine in the translations: solve those of `cols` exactly for the rows `eq`."""
    mask = ~angle_mask(num) & cols
    if not mask.any():
        return u
    u = np.array(u, float)
    u[mask] = 0.0
    r0 = num.F(u, delta)[eq]
    Jt = num.J(u, delta)[np.ix_(eq, np.flatnonzero(mask))]
    u[mask] = -np.linalg.lstsq(Jt, r0, rcond=None)[0]
    return u


def _assemble(num, delta, units, u, cols, eq) -> Tuple[np.ndarray, float]:
    """F = 0 on rows `eq` moving `cols` (least squares, scaled): (u, max scaled |F|)."""
    from scipy.optimize import least_squares

    cu = units.col[cols]
    rho = units.row[eq]

    def r(z):
        v = u.copy()
        v[cols] = z * cu
        return num.F(v, delta)[eq] / rho

    def j(z):
        v = u.copy()
        v[cols] = z * cu
        return (num.J(v, delta)[np.ix_(eq, np.flatnonzero(cols))] / rho[:, None]) * cu

    with np.errstate(all="ignore"):
        try:
            sol = least_squares(r, u[cols] / cu, jac=j, method="trf", xtol=1e-14, ftol=1e-14,
                                gtol=1e-14, max_nfev=200)
        except (ValueError, np.linalg.LinAlgError):
            return u, math.inf
    v = u.copy()
    v[cols] = sol.x * cu
    res = r(sol.x)
    return v, float(np.max(np.abs(res), initial=0.0))


def _scaled_sigma(num, delta, units, u) -> float:
    J = (num.J(u, delta) / units.row[:, None]) * units.col
    s = np.linalg.svd(J, compute_uv=False)
    if len(s) < num.c:
        return 0.0
    return float(s[-1] / max(s[0], 1e-300))


def _loaded(num, rows, lam) -> bool:
    share: Dict[str, float] = {}
    for i, l in zip(rows, lam):
        jn = num.kcm.rows[i][0]
        share[jn] = share.get(jn, 0.0) + l * l
    return all(math.sqrt(v) > LOADED for v in share.values())


class _Search:
    """The state one `realise` call shares between its stages: the design, the scaling,
    the support's rows and columns, its ties (angle constraints), the seeded generator and
    the best point reached so far."""

    def __init__(self, num: NumericKCM, delta, support: Sequence[str], L: float, seed: int,
                 work: Optional[Work], angles):
        self.num, self.L, self.work = num, L, work
        self.delta = delta = np.asarray(delta, float)
        kcm = self.kcm = num.kcm
        mech: Mechanism = kcm.mechanism
        self.units = Units(num, delta, L)
        sup = set(support)
        self.rows = [i for i, (jn, _) in enumerate(kcm.rows) if jn in sup]
        links = set()
        for jn in sup:
            links.update(mech.joint(jn).links)
        self.names = kcm.pose.names
        self.scols = np.array([kcm.pose.link_of(s) in links for s in kcm.pose.symbols], bool)
        self.allc = np.ones(num.p, bool)
        self.everything = list(range(num.c))
        self.rng = np.random.default_rng(seed)
        self.amask = angle_mask(num)
        self.best = (math.inf, None, math.nan)  # (residual, u, sigma)
        self.best_lam = {}
        self.gap, self.gap_joint, self.support_found = None, None, False
        self.theta = {kcm.pose.link_of(s): k for k, s in enumerate(kcm.pose.symbols)
                      if self.amask[k]}
        self.ties = self._ties(mech, sup, angles)
        self.whole = bool(self.scols.all()) and len(self.rows) == num.c
        self.rest = ~self.scols
        rows = set(self.rows)
        self.rest_rows = [i for i in self.everything if i not in rows]

    def _ties(self, mech, sup, angles):
        """Angle constraints θ_a = θ_b + c + n·period (b None: the base): the condition's
        angle relations and the support's P joints (parallel slides: the dir row)."""
        subs = dict(zip(mech.design_symbols, [float(v) for v in self.delta]))
        ties = [(a, None if (b is None or b == mech.base) else b, c, per)
                for a, b, c, per in angles]
        for jn in sup:
            j = mech.joint(jn)
            if j.type is JointType.P:
                ang = [math.atan2(*reversed([complex(sympy.sympify(e).xreplace(subs).evalf()).real
                                             for e in d])) for d in j.directions]
                plus = None if j.plus == mech.base else j.plus
                minus = None if j.minus == mech.base else j.minus
                if plus is None:
                    plus, minus, ang = minus, None, ang[::-1]
                ties.append((plus, minus, ang[1] - ang[0], math.pi))
        return [t for t in ties if t[0] in self.theta and (t[1] is None or t[1] in self.theta)]

    # ------------------------------------------------------------------ bookkeeping

    def stop(self) -> bool:
        return self.work is not None and self.work.stop()

    def raw_stress(self, lam):
        kcm, rows = self.kcm, self.rows
        raw = np.asarray(lam, float) / self.units.row[rows]
        raw = raw / max(float(np.linalg.norm(raw)), 1e-300)
        return {f"lambda_{kcm.rows[i][0]}_{kcm.rows[i][1]}": float(v) for i, v in zip(rows, raw)}

    def accept(self, ss, z, err) -> bool:
        """Keep the best point; whether z is a realised singular configuration."""
        u = ss.u_of(z)
        if err < self.best[0]:
            self.best = (err, u, math.nan)
            self.best_lam = self.raw_stress(z[ss.nc:])
        if err > RESIDUAL:
            return False
        sig = _scaled_sigma(self.num, self.delta, self.units, u)
        self.best = (err, u, sig) if err <= self.best[0] else self.best
        return sig <= SIGMA and _loaded(self.num, self.rows, z[ss.nc:])

    def done(self, u, err) -> Realisation:
        sig = _scaled_sigma(self.num, self.delta, self.units, u)
        pose = {n: float(v) for n, v in zip(self.names, wrap_pose(u, self.amask))}
        return Realisation(True, err, sig, pose, self.gap, self.gap_joint, True, self.best_lam)

    def failed(self) -> Realisation:
        err, u, sig = self.best
        pose = {} if u is None else {n: float(v) for n, v in
                                     zip(self.names, wrap_pose(u, self.amask))}
        return Realisation(False, err, sig, pose, self.gap, self.gap_joint, self.support_found,
                           self.best_lam)

    def solve_from(self, u) -> Optional[Realisation]:
        """The whole singular system from u (λ from the SVD of the support's rows)."""
        ss = StressSystem(self.num, self.delta, self.units, self.rows, self.allc, u)
        z, err = _solve(ss, np.concatenate([u / self.units.col, ss.start_lambda(u)]))
        return self.done(ss.u_of(z), err) if self.accept(ss, z, err) else None

    def support_sigma(self, u, cols=None) -> float:
        """σ_min/σ_max of the support's rows of the scaled JF at u (on `cols`)."""
        J = (self.num.J(u, self.delta) / self.units.row[:, None]) * self.units.col
        J = J[self.rows] if cols is None else J[np.ix_(self.rows, cols)]
        sv = np.linalg.svd(J, compute_uv=False)
        return float(sv[-1] / max(sv[0], 1e-300)) if len(sv) >= len(self.rows) else 0.0

    # ---------------------------------------------------------------------- starts

    def related_angles(self, r, ns=None):
        """Angles obeying the ties, propagated from the base (n random, or `ns`; random
        seeds for links no tie reaches)."""
        ties, theta, rng = self.ties, self.theta, self.rng
        known = {}
        pending = list(ties)
        order = {t: k for k, t in enumerate(ties)}
        while pending:
            progress = False
            for t in list(pending):
                a, b, c, per = t
                n = per * (rng.integers(0, 2) if ns is None else ns[order[t]])
                if b is None or b in known:
                    if a not in known:
                        known[a] = (0.0 if b is None else known[b]) + c + n
                    pending.remove(t)
                    progress = True
                elif a in known:
                    known[b] = known[a] - c - n
                    pending.remove(t)
                    progress = True
            if not progress:
                a = pending[0][0]
                known[a] = float(r[theta[a]])
        for link, v in known.items():
            r[theta[link]] = v
        return r

    def random_pose(self):
        num = self.num
        return np.where(self.amask, self.rng.uniform(-math.pi, math.pi, num.p),
                        self.rng.normal(0.0, self.L, num.p))

    def random_u(self, cols, eq, u=None, related=False):
        """Random angles and linearly solved translations on `cols` (the rest of `u`
        kept); with `related`, the angles obey the ties (random n)."""
        r = self.random_pose()
        if related and self.ties:
            r = self.related_angles(r)
        u = r if u is None else np.where(cols, r, u)
        return _linear_translations(self.num, u, self.delta, cols, eq)

    def branch_starts(self):
        """Every choice of the ties' n (up to 128): angles set, translations solved
        linearly; those whose support closes best first (a loop's singular configuration
        closes on few of the branches)."""
        import itertools

        ties, num, rows = self.ties, self.num, self.rows
        if not ties or len(ties) > 7:
            return []
        scored = []
        base = self.random_pose()
        for ns in itertools.product((0, 1), repeat=len(ties)):
            r = self.related_angles(base.copy(), ns)
            u = _linear_translations(num, r, self.delta, self.scols, rows)
            res = float(np.max(np.abs(num.F(u, self.delta)[rows] / self.units.row[rows])))
            scored.append((res, len(scored), u))
        scored.sort(key=lambda s: (s[0], s[1]))
        return [u for _, _, u in scored[:4]]

    def stage1_starts(self, support_starts: int):
        """The best branches of the ties; two random starts; then assembled configurations
        of the support, smallest σ of its rows first (its singular configurations are where
        that σ vanishes); then the other random starts."""
        related = bool(self.ties)
        for u0 in self.branch_starts():
            yield u0
        for t in range(min(2, support_starts)):
            yield self.random_u(self.scols, self.rows, related=related)
        samples = []
        for t in range(2 * support_starts):
            if self.stop():
                return
            u0 = self.random_u(self.scols, self.rows, related=related and t % 4 != 3)
            u0, res = _assemble(self.num, self.delta, self.units, u0, self.scols, self.rows)
            samples.append((res + self.support_sigma(u0, self.scols), t, u0))
            if t == 7:
                # the best of the first eight first, the rest after
                samples.sort(key=lambda s: (s[0], s[1]))
                yield samples.pop(0)[2]
        samples.sort(key=lambda s: (s[0], s[1]))
        for _, _, u0 in samples[:support_starts // 2]:
            yield u0
        for t in range(2, support_starts):
            yield self.random_u(self.scols, self.rows, related=related and t % 4 != 3)

    # ---------------------------------------------------------------------- stages

    def from_hints(self, hints) -> Optional[Realisation]:
        """Stage 0: each hint's columns held, the rest assembled around them from several
        starts (it may close on several branches), smallest σ of the support's rows first,
        then the whole system."""
        num, delta, units = self.num, self.delta, self.units
        index = {n: k for k, n in enumerate(self.names)}
        for hint in hints:
            if self.stop():
                break
            held = np.zeros(num.p, bool)
            u = self.random_u(self.allc, self.everything)
            for n, v in hint.items():
                if n in index:
                    held[index[n]] = True
                    u[index[n]] = v
            partial = held.any() and (~held).any()
            tries = []
            for t in range(12 if partial else 1):
                if self.stop():
                    break
                v = u.copy()
                if partial:
                    v = self.random_u(~held, self.everything, v)
                    v, res = _assemble(num, delta, units, v, ~held, self.everything)
                else:
                    res = 0.0
                tries.append((res + self.support_sigma(v), t, v))
            tries.sort(key=lambda s: (s[0], s[1]))
            for _, _, v in tries[:3]:
                found = self.solve_from(v)
                if found is not None:
                    return found
        return None

    def from_support(self, support_starts: int, rest_starts: int) -> Optional[Realisation]:
        """Stages 1 and 2: the support's singular configurations alone (from
        `stage1_starts`), then the rest closed around each new one and the whole system
        from there."""
        num, delta, units, amask = self.num, self.delta, self.units, self.amask
        found_cfg: List[np.ndarray] = []
        for u0 in self.stage1_starts(support_starts):
            if self.stop():
                break
            ss = StressSystem(num, delta, units, self.rows, self.scols, u0, eq_rows=self.rows)
            z0 = np.concatenate([u0[self.scols] / units.col[self.scols], ss.start_lambda(u0)])
            z, err = _solve(ss, z0)
            if self.whole:
                if self.accept(ss, z, err):
                    return self.done(ss.u_of(z), err)
                continue
            if not (err <= RESIDUAL and _loaded(num, self.rows, z[ss.nc:])):
                continue
            u_s, lam = ss.u_of(z), z[ss.nc:]
            if any(np.max(np.abs(_diff(u_s, v, amask) / units.col)) <= 1e-6 for v in found_cfg):
                continue
            found_cfg.append(u_s)
            self.support_found = True
            found = self._rest_around(u_s, lam, rest_starts)
            if found is not None:
                return found
            if len(found_cfg) >= 4:
                break
        return None

    def _rest_around(self, u_s, lam, rest_starts: int) -> Optional[Realisation]:
        """Stage 2 at one support configuration: the rest assembled around it (its
        smallest residual is how far the rest is from closing), then the whole system."""
        num, delta, units = self.num, self.delta, self.units
        for _ in range(rest_starts if self.rest.any() else 1):
            if self.stop():
                break
            u = u_s.copy()
            if self.rest.any():
                u = self.random_u(self.rest, self.rest_rows, u)
                u, g = _assemble(num, delta, units, u, self.rest, self.rest_rows)
                if self.gap is None or g < self.gap:
                    self.gap = g
                    r = np.abs(num.F(u, delta) / units.row)
                    self.gap_joint = self.kcm.rows[int(np.argmax(r))][0]
            ss2 = StressSystem(num, delta, units, self.rows, self.allc, u)
            z, err = _solve(ss2, np.concatenate([u / units.col, lam]))
            if self.accept(ss2, z, err):
                return self.done(ss2.u_of(z), err)
        return None

    def from_whole(self, whole_starts: int) -> Optional[Realisation]:
        """Stage 3: the whole mechanism assembled, smallest σ of the support's rows first,
        then the whole system from the best."""
        cands = []
        for _ in range(whole_starts):
            if self.stop():
                break
            u0 = self.random_u(self.allc, self.everything)
            u, res = _assemble(self.num, self.delta, self.units, u0, self.allc,
                               self.everything)
            cands.append((res + self.support_sigma(u), u))
        cands.sort(key=lambda t: t[0])
        for _, u in cands[:max(4, whole_starts // 3)]:
            if self.stop():
                break
            found = self.solve_from(u)
            if found is not None:
                return found
        return None


def realise(num: NumericKCM, delta, support: Sequence[str], L: float, seed: int = 0,
            work: Optional[Work] = None, support_starts: int = 8, rest_starts: int = 4,
            whole_starts: int = 12, hints: Sequence[Dict[str, float]] = (),
            angles: Sequence[Tuple[str, Optional[str], float, float]] = ()) -> Realisation:
    """Search for a singular configuration with its self-stress on `support` at the design
    `delta` (module docstring). `hints` are partial poses ({pose name: value}, e.g. the
    unknowns of the condition's implicit system fitted at this design, or its witness)
    tried first: the hinted columns held, the others assembled, then the whole system.
    `angles` are the condition's angle relations θ_link = θ_other + offset + n·period
    (`other` None: the base), (link, other, offset, period) at this design: the starts of
    stage 1 obey them (random n)."""
    search = _Search(num, delta, support, L, seed, work, angles)
    if not search.rows:
        return Realisation(False, math.inf, math.nan)
    if search.whole:
        support_starts = max(support_starts, 24)  # no rest to close: more starts instead
    found = (search.from_hints(hints) or search.from_support(support_starts, rest_starts)
             or search.from_whole(whole_starts))
    return found if found is not None else search.failed()


def _diff(a, b, mask):
    d = np.asarray(a, float) - np.asarray(b, float)
    d[mask] = np.mod(d[mask] + math.pi, 2 * math.pi) - math.pi
    return d
