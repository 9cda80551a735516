"""Is a condition realised at a design? A configuration with a self-stress on its support.

A condition's factor (or system) is only necessary: a design on it is singular only when
the mechanism has, at that design, a configuration u with

    F(u; δ) = 0,   JF(u; δ)ᵀ λ = 0,   |λ| = 1,   λ = 0 off the support S,

every joint of S carrying part of λ — the support in its singular configuration AND the
rest of the mechanism closed around it (a loop's factor vanishes, but the other dyad may
not reach). `realise` searches for one, in three stages, all seeded (one long search kept
in one module on purpose: the stages share their starts and screens; splitting
`realise` into its stages is a to-do):

1. the support alone: F = 0 on S's rows and the self-stress on S, from random starts
   (angles uniform, translations solved linearly), over the links S touches — the
   support's singular configurations;
2. the rest around each of them: F = 0 on the other links with the support's held (least
   squares; its smallest residual is how far the rest is from closing), then the whole
   system from there;
3. the whole system from assembled configurations of the whole mechanism (C-space points
   with the smallest σ of S's rows first).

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
    delta = np.asarray(delta, float)
    kcm = num.kcm
    mech: Mechanism = kcm.mechanism
    units = Units(num, delta, L)
    sup = set(support)
    rows = [i for i, (jn, _) in enumerate(kcm.rows) if jn in sup]
    if not rows:
        return Realisation(False, math.inf, math.nan)
    links = set()
    for jn in sup:
        links.update(mech.joint(jn).links)
    names = kcm.pose.names
    scols = np.array([kcm.pose.link_of(s) in links for s in kcm.pose.symbols], bool)
    allc = np.ones(num.p, bool)
    everything = list(range(num.c))
    rng = np.random.default_rng(seed)
    amask = angle_mask(num)
    best = (math.inf, None, math.nan)  # (residual, u, sigma)
    best_lam = {}
    gap, gap_joint, support_found = None, None, False

    def raw_stress(lam):
        raw = np.asarray(lam, float) / units.row[rows]
        raw = raw / max(float(np.linalg.norm(raw)), 1e-300)
        return {f"lambda_{kcm.rows[i][0]}_{kcm.rows[i][1]}": float(v) for i, v in zip(rows, raw)}

    def accept(ss, z, err):
        nonlocal best, best_lam
        u = ss.u_of(z)
        if err < best[0]:
            best = (err, u, math.nan)
            best_lam = raw_stress(z[ss.nc:])
        if err > RESIDUAL:
            return False
        sig = _scaled_sigma(num, delta, units, u)
        best = (err, u, sig) if err <= best[0] else best
        return sig <= SIGMA and _loaded(num, rows, z[ss.nc:])

    def done(u, err):
        sig = _scaled_sigma(num, delta, units, u)
        pose = {n: float(v) for n, v in zip(names, wrap_pose(u, amask))}
        return Realisation(True, err, sig, pose, gap, gap_joint, True, best_lam)

    theta = {kcm.pose.link_of(s): k for k, s in enumerate(kcm.pose.symbols) if amask[k]}
    # Angle constraints θ_a = θ_b + c + n·period (b None: the base): the condition's angle
    # relations and the support's P joints (parallel slides: the dir row).
    subs = dict(zip(mech.design_symbols, [float(v) for v in delta]))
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
    ties = [t for t in ties if t[0] in theta and (t[1] is None or t[1] in theta)]

    def related_angles(r, ns=None):
        """Angles obeying the ties, propagated from the base (n random, or `ns`; random
        seeds for links no tie reaches)."""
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

    def random_u(cols, eq, u=None, related=False):
        """Random angles and linearly solved translations on `cols` (the rest of `u`
        kept); with `related`, the angles obey the ties (random n)."""
        r = np.where(amask, rng.uniform(-math.pi, math.pi, num.p), rng.normal(0.0, L, num.p))
        if related and ties:
            r = related_angles(r)
        u = r if u is None else np.where(cols, r, u)
        return _linear_translations(num, u, delta, cols, eq)

    def stop():
        return work is not None and work.stop()

    whole = bool(scols.all()) and len(rows) == num.c
    if whole:
        support_starts = max(support_starts, 24)  # no rest to close: more starts instead
    rest = ~scols
    rest_rows = [i for i in everything if i not in set(rows)]
    found_cfg: List[np.ndarray] = []
    # Stage 0: the hints.
    index = {n: k for k, n in enumerate(names)}
    for hint in hints:
        if stop():
            break
        held = np.zeros(num.p, bool)
        u = random_u(allc, everything)
        for n, v in hint.items():
            if n in index:
                held[index[n]] = True
                u[index[n]] = v
        # The rest assembled around the held columns from several starts (it may close
        # on several branches), the smallest σ of the support's rows first.
        tries = []
        for t in range(12 if held.any() and (~held).any() else 1):
            if stop():
                break
            v = u.copy()
            if held.any() and (~held).any():
                v = random_u(~held, everything, v)
                v, res = _assemble(num, delta, units, v, ~held, everything)
            else:
                res = 0.0
            J = (num.J(v, delta) / units.row[:, None]) * units.col
            sv = np.linalg.svd(J[rows], compute_uv=False)
            sig = float(sv[-1] / max(sv[0], 1e-300)) if len(sv) >= len(rows) else 0.0
            tries.append((res + sig, t, v))
        tries.sort(key=lambda s: (s[0], s[1]))
        for _, _, v in tries[:3]:
            ss = StressSystem(num, delta, units, rows, allc, v)
            z, err = _solve(ss, np.concatenate([v / units.col, ss.start_lambda(v)]))
            if accept(ss, z, err):
                return done(ss.u_of(z), err)
    # Stages 1 and 2: the support alone, then the rest around each new configuration.
    def branch_starts():
        """Every choice of the ties' n (up to 128): angles set, translations solved
        linearly; those whose support closes best first (a loop's singular configuration
        closes on few of the branches)."""
        import itertools

        if not ties or len(ties) > 7:
            return []
        scored = []
        base = np.where(amask, rng.uniform(-math.pi, math.pi, num.p), rng.normal(0.0, L, num.p))
        for ns in itertools.product((0, 1), repeat=len(ties)):
            r = related_angles(base.copy(), ns)
            u = _linear_translations(num, r, delta, scols, rows)
            res = float(np.max(np.abs(num.F(u, delta)[rows] / units.row[rows])))
            scored.append((res, len(scored), u))
        scored.sort(key=lambda s: (s[0], s[1]))
        return [u for _, _, u in scored[:4]]

    def stage1_starts():
        """The best branches of the ties; two random starts; then assembled configurations
        of the support, smallest σ of its rows first (its singular configurations are where
        that σ vanishes); then the other random starts."""
        for u0 in branch_starts():
            yield u0
        for t in range(min(2, support_starts)):
            yield random_u(scols, rows, related=bool(ties))
        samples = []
        for t in range(2 * support_starts):
            if stop():
                return
            u0 = random_u(scols, rows, related=bool(ties) and t % 4 != 3)
            u0, res = _assemble(num, delta, units, u0, scols, rows)
            Js = ((num.J(u0, delta) / units.row[:, None]) * units.col)[np.ix_(rows, scols)]
            sv = np.linalg.svd(Js, compute_uv=False)
            sig = float(sv[-1] / max(sv[0], 1e-300)) if len(sv) >= len(rows) else 0.0
            samples.append((res + sig, t, u0))
            if t == 7:
                # the best of the first eight first, the rest after
                samples.sort(key=lambda s: (s[0], s[1]))
                yield samples.pop(0)[2]
        samples.sort(key=lambda s: (s[0], s[1]))
        for _, _, u0 in samples[:support_starts // 2]:
            yield u0
        for t in range(2, support_starts):
            yield random_u(scols, rows, related=bool(ties) and t % 4 != 3)

    for u0 in stage1_starts():
        if stop():
            break
        ss = StressSystem(num, delta, units, rows, scols, u0, eq_rows=rows)
        z0 = np.concatenate([u0[scols] / units.col[scols], ss.start_lambda(u0)])
        z, err = _solve(ss, z0)
        if whole:
            if accept(ss, z, err):
                return done(ss.u_of(z), err)
            continue
        if not (err <= RESIDUAL and _loaded(num, rows, z[ss.nc:])):
            continue
        u_s, lam = ss.u_of(z), z[ss.nc:]
        if any(np.max(np.abs(_diff(u_s, v, amask) / units.col)) <= 1e-6 for v in found_cfg):
            continue
        found_cfg.append(u_s)
        support_found = True
        for _ in range(rest_starts if rest.any() else 1):
            if stop():
                break
            u = u_s.copy()
            if rest.any():
                u = random_u(rest, rest_rows, u)
                u, g = _assemble(num, delta, units, u, rest, rest_rows)
                if gap is None or g < gap:
                    gap = g
                    r = np.abs(num.F(u, delta) / units.row)
                    gap_joint = kcm.rows[int(np.argmax(r))][0]
            ss2 = StressSystem(num, delta, units, rows, allc, u)
            z, err = _solve(ss2, np.concatenate([u / units.col, lam]))
            if accept(ss2, z, err):
                return done(ss2.u_of(z), err)
        if len(found_cfg) >= 4:
            break
    # Stage 3: the whole mechanism assembled, smallest σ of the support's rows first.
    cands = []
    for _ in range(whole_starts):
        if stop():
            break
        u0 = random_u(allc, everything)
        u, res = _assemble(num, delta, units, u0, allc, everything)
        J = (num.J(u, delta) / units.row[:, None]) * units.col
        s = np.linalg.svd(J[rows], compute_uv=False)
        sig = float(s[-1] / max(s[0], 1e-300)) if len(s) >= len(rows) else 0.0
        cands.append((res + sig, u))
    cands.sort(key=lambda t: t[0])
    for _, u in cands[:max(4, whole_starts // 3)]:
        if stop():
            break
        ss = StressSystem(num, delta, units, rows, allc, u)
        z, err = _solve(ss, np.concatenate([u / units.col, ss.start_lambda(u)]))
        if accept(ss, z, err):
            return done(ss.u_of(z), err)
    err, u, sig = best
    pose = {} if u is None else {n: float(v) for n, v in zip(names, wrap_pose(u, amask))}
    return Realisation(False, err, sig, pose, gap, gap_joint, support_found, best_lam)


def _diff(a, b, mask):
    d = np.asarray(a, float) - np.asarray(b, float)
    d[mask] = np.mod(d[mask] + math.pi, 2 * math.pi) - math.pi
    return d
