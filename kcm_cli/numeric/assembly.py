"""Numbers on the C-space: assembling a design and tracing its configuration curve.

Pipeline stage "numeric designs" (part 3): `NumericKCM` + a design δ →

- `assemble`: the assembly modes, solutions of F(u; δ) = 0 (Eq. 7) with some pose parameters
  (the inputs) held fixed, each with the rank of JF there (Eq. 8);
- `trace_cspace`: for a 1-dof mechanism, the curves that make up C_δ, traced by
  pseudo-arclength continuation, and their connected components;
- `singular_point`: a configuration where JF drops rank, refined from a nearby guess.

Everything is deterministic: random starts come from `numpy.random.default_rng(seed)`, and
the work budget of a trace counts Newton iterations, not seconds. Every long loop also stops
at a `time.monotonic()` deadline when given one; the results then say they are incomplete.
The translations enter F linearly for fixed angles (Eqs. 4, 10), so every random start first
gets its translations by linear least squares: starts are then on-scale, and Newton from them
converges in a few steps.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from kcm_cli.numeric.lambdified import NumericKCM

TWO_PI = 2.0 * math.pi

# Newton iterations × p² a C-space trace may spend (p = number of pose parameters): a
# four-bar (p = 9, needs ~4000) may do ~74000; three chained four-bars (p = 21, needs
# ~8700) ~13600; six (p = 39, needs ~33000, 30 s) ~3900, about 3 s: tracing with many links
# stops at a budget, and says so.
TRACE_WORK = 6e6


class Work:
    """What a numeric search may still spend: a wall-clock `time.monotonic()` deadline and a
    number of Newton iterations (deterministic: a file stops at the same place on every
    machine). Loops ask `stop()`; `stopped` then says the result is incomplete."""

    def __init__(self, deadline: Optional[float] = None, iterations: Optional[float] = None):
        self.deadline = deadline
        self.iterations = iterations
        self.used = 0
        self.stopped = False  # some loop stopped early: the result is incomplete
        self.out_of_time = False  # ... because the deadline passed

    def spend(self, n: int = 1) -> None:
        self.used += n

    def exhausted(self, limit: Optional[float] = None) -> bool:
        """Over the deadline, the iteration budget, or `limit` iterations (a phase's share)."""
        if self.deadline is not None and time.monotonic() > self.deadline:
            self.out_of_time = True
            return True
        cap = self.iterations if limit is None else limit
        return cap is not None and self.used >= cap

    def stop(self, limit: Optional[float] = None) -> bool:
        """`exhausted`, and remember that something was left undone."""
        if self.exhausted(limit):
            self.stopped = True
            return True
        return False


def trace_work(num: NumericKCM) -> float:
    """The iteration budget of one C-space trace of this mechanism (`TRACE_WORK` / p²)."""
    return TRACE_WORK / max(num.p, 1) ** 2


class AssemblyError(ValueError):
    """The request cannot be met (unknown input name, no assembly, wrong number of inputs)."""


class OutOfTime(AssemblyError):
    """The deadline passed before there was anything to show (exit status 3)."""


# ---------------------------------------------------------------------------------------
# Designs that cannot be evaluated, mechanisms with nothing to compute

_COORDS: Dict[int, tuple] = {}  # id(mechanism): (mechanism, items, lambdified coordinates)


def _coordinates(mech):
    import sympy

    hit = _COORDS.get(id(mech))
    if hit is not None and hit[0] is mech:
        return hit[1], hit[2]
    items = []  # (joint, what (its path in the file), expr, is a direction)
    for n, j in enumerate(mech.joints):
        for side, pt in enumerate(j.points):
            for axis, e in enumerate(pt):
                items.append((j, f"joints[{n}].points[{side}][{axis}]", e, False))
        for side, r in enumerate(j.directions or ()):
            if any(getattr(e, "free_symbols", None) for e in r):  # both, to see r = 0
                for axis, e in enumerate(r):
                    items.append((j, f"joints[{n}].directions[{side}][{axis}]", e, True))
    items = [it for it in items if it[3] or getattr(it[2], "free_symbols", None)]
    fn = None
    if items:
        fn = sympy.lambdify([list(mech.design_symbols)], [it[2] for it in items],
                            modules="numpy")
    if len(_COORDS) > 16:
        _COORDS.clear()
    _COORDS[id(mech)] = (mech, items, fn)
    return items, fn


def design_problems(mech, delta: Sequence[float]) -> List[str]:
    """Why the design δ cannot be evaluated: joint coordinates that are not finite real
    numbers there (1/(l1 − l2) at l1 = l2, sqrt(l3 − 2) at l3 = 1), slide directions that
    vanish. The loader refuses these at the file's own values; `--set` can still reach them.
    [] when the design is fine."""
    items, fn = _coordinates(mech)
    if fn is None:
        return []
    delta = np.asarray(delta, float)
    with np.errstate(all="ignore"):
        values = fn(delta)
    names = [p.name for p in mech.parameters]
    out: List[str] = []
    zero: Dict[str, List[float]] = {}  # 'joints[n].directions[s]': its two components
    for (j, what, e, is_dir), v in zip(items, values):
        x = np.asarray(v)
        real = x.dtype.kind in "biuf" or (x.dtype.kind == "c" and np.all(x.imag == 0))
        fin = bool(np.all(np.isfinite(x)))
        used = ", ".join(f"{n} = {d:g}" for n, d in zip(names, delta)
                         if n in {s.name for s in e.free_symbols})
        where = f", {j.where}" if j.where is not None else ""
        if not fin or not real:
            kind = "not finite" if not fin and real and not np.any(np.isnan(x)) else \
                "not a real number"
            out.append(f"{what} = {e} is {kind} at {used} (joint {j.name}{where})")
        elif is_dir:
            zero.setdefault(what[:what.rindex("[")], []).append(float(np.real(x)))
    for n, j in enumerate(mech.joints):
        for side in range(2 if j.directions else 0):
            key = f"joints[{n}].directions[{side}]"
            comps = zero.get(key)
            if comps is not None and len(comps) == 2 and comps[0] == 0 and comps[1] == 0:
                where = f", {j.where}" if j.where is not None else ""
                out.append(f"{key}: zero slide direction at this design (joint {j.name}"
                           f"{where})")
    return out


def nothing_to_compute(num: NumericKCM, what: str) -> Optional[str]:
    """A reason when the KCM has no pose parameter at all (only the base): nothing to
    assemble, trace or draw."""
    if num.p == 0:
        return f"no pose parameters (the base is the only link): nothing to {what}"
    return None


# ---------------------------------------------------------------------------------------
# Small helpers on pose vectors


def angle_mask(num: NumericKCM) -> np.ndarray:
    """True for the θ columns of the KCM (periodic, 2π)."""
    return np.array([s.name.startswith("theta_") for s in num.pose], dtype=bool)


def wrap(a):
    """Angles to (−π, π]."""
    a = np.asarray(a, dtype=float)
    out = np.mod(a + math.pi, TWO_PI) - math.pi
    out = np.where(out <= -math.pi, out + TWO_PI, out)
    # Values already in range stay bit-for-bit as given (held inputs print as typed).
    return np.where((a > -math.pi) & (a <= math.pi), a, out)


def wrap_pose(u: np.ndarray, mask: np.ndarray) -> np.ndarray:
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


def pose_dict(num: NumericKCM, u: Sequence[float]) -> Dict[str, float]:
    mask = angle_mask(num)
    w = wrap_pose(np.asarray(u, float), mask)
    return {s.name: float(x) for s, x in zip(num.pose, w)}


def _residual(num: NumericKCM, u, delta) -> float:
    r = num.F(u, delta)
    return float(np.max(np.abs(r))) if r.size else 0.0


# ---------------------------------------------------------------------------------------
# Newton with fixed inputs


def newton(num: NumericKCM, u0: np.ndarray, delta: np.ndarray, free: np.ndarray,
           tol: float = 1e-12, maxit: int = 60, work: Optional[Work] = None
           ) -> Tuple[np.ndarray, float, bool]:
    """Solve F(u) = 0 for the columns `free` (a boolean mask), the others held fixed.

    Minimum-norm Gauss–Newton steps (lstsq), with backtracking on |F|: this is Newton for a
    square system and converges quadratically to a nearby point of F = 0 when there are more
    free unknowns than equations. Each iteration is charged to `work`; an exhausted `work`
    ends the iteration (not converged).
    """
    u = np.array(u0, dtype=float)
    r = num.F(u, delta)
    nr = float(np.linalg.norm(r))
    slow = 0
    for _ in range(maxit):
        if np.max(np.abs(r), initial=0.0) <= tol:
            return u, float(np.max(np.abs(r), initial=0.0)), True
        if work is not None:
            if work.stop():
                break
            work.spend()
        J = num.J(u, delta)[:, free]
        step = np.linalg.lstsq(J, r, rcond=None)[0]
        t = 1.0
        while True:
            trial = u.copy()
            trial[free] -= t * step
            rt = num.F(trial, delta)
            nt = float(np.linalg.norm(rt))
            if nt < (1.0 - 0.25 * t) * nr or t < 1e-3:
                break
            t *= 0.5
        if not np.all(np.isfinite(rt)):
            break
        if nt >= nr and t < 1e-3:
            break  # stuck on a local minimum of |F|: no real solution near this start
        # Near a real solution Newton converges quadratically; three slow steps in a row
        # mean a local minimum of |F| that is not a solution.
        slow = slow + 1 if nt > 0.8 * nr else 0
        u, r, nr = trial, rt, nt
        if slow >= 3:
            break
    res = float(np.max(np.abs(r), initial=0.0))
    return u, res, res <= tol


def _linear_translations(num: NumericKCM, u: np.ndarray, delta: np.ndarray,
                         free: np.ndarray) -> np.ndarray:
    """For fixed angles F is affine in the translations (Eqs. 4, 10): solve them exactly."""
    mask = ~angle_mask(num) & free
    if not mask.any():
        return u
    u = np.array(u, dtype=float)
    u[mask] = 0.0
    r0 = num.F(u, delta)
    Jt = num.J(u, delta)[:, mask]
    u[mask] = -np.linalg.lstsq(Jt, r0, rcond=None)[0]
    return u


def random_starts(num: NumericKCM, delta: np.ndarray, fixed: Dict[int, float], n: int,
                  seed: int) -> List[np.ndarray]:
    """`n` starts: uniform angles, translations solved linearly, fixed inputs in place."""
    rng = np.random.default_rng(seed)
    mask = angle_mask(num)
    free = np.ones(num.p, dtype=bool)
    for i in fixed:
        free[i] = False
    starts = []
    R = reach(num, delta)
    for _ in range(n):
        u = np.where(mask, rng.uniform(-math.pi, math.pi, num.p), rng.uniform(-R, R, num.p))
        for i, v in fixed.items():
            u[i] = v
        starts.append(_linear_translations(num, u, delta, free))
    return starts


def solve_tolerance(num: NumericKCM, delta) -> float:
    return 1e-12 * max(1.0, length_scale(num, delta))


# ---------------------------------------------------------------------------------------
# Assembly modes


@dataclass(frozen=True)
class AssemblyMode:
    """One solution of F = 0 with the inputs held: an assembly mode of the design."""

    pose: Dict[str, float]  # every pose parameter, angles in (−π, π]
    residual: float  # max |F|
    rank: int  # numerical rank of JF (c × p) there
    sigma_min: float  # smallest singular value of JF relative to the largest

    @property
    def vector(self) -> np.ndarray:
        return np.array(list(self.pose.values()))


@dataclass(frozen=True)
class Assembly:
    mechanism: str
    design: Dict[str, float]
    inputs: Dict[str, float]  # the pose parameters held fixed, and their values
    modes: Tuple[AssemblyMode, ...]
    rows: int  # c
    cols: int  # p
    dof: int  # p − rank JF at a regular configuration: how many inputs were needed
    starts: int
    notes: Tuple[str, ...] = ()
    complete: bool = True  # False when the deadline stopped the search early

    @property
    def full_rank(self) -> int:
        return self.rows


def dedupe(points: Sequence[np.ndarray], mask: np.ndarray, scale: np.ndarray,
           tol: float = 1e-6) -> List[np.ndarray]:
    """Distinct points modulo 2π on the angles, compared in scaled coordinates."""
    out: List[np.ndarray] = []
    for u in points:
        if all(np.max(np.abs(pose_difference(u, v, mask) / scale)) > tol for v in out):
            out.append(u)
    return out


def pose_scale(num: NumericKCM, delta) -> np.ndarray:
    """Per-column scale: 1 rad for angles, the design's length scale for translations."""
    L = length_scale(num, delta)
    return np.where(angle_mask(num), 1.0, L)


def solve_all(num: NumericKCM, delta: np.ndarray, fixed: Dict[int, float], starts: int = 48,
              seed: int = 0, work: Optional[Work] = None,
              extra: Sequence[np.ndarray] = ()) -> List[np.ndarray]:
    """Every distinct solution reached from the `extra` starts and `starts` seeded random
    starts (sorted); fewer when `work` runs out (then `work.stopped`)."""
    free = np.ones(num.p, dtype=bool)
    for i in fixed:
        free[i] = False
    tol = solve_tolerance(num, delta)
    mask = angle_mask(num)
    found = []
    firsts = []
    for u in extra:
        u = np.array(u, dtype=float)
        for i, v in fixed.items():
            u[i] = v
        firsts.append(u)
    for k, u0 in enumerate(firsts + random_starts(num, delta, fixed, starts, seed)):
        # The extra starts are tried even out of time: they are solutions found already,
        # and Newton returns on them before it asks the budget.
        if work is not None and k >= len(firsts) and work.stop():
            break
        u, res, ok = newton(num, u0, delta, free, tol=tol, work=work)
        if ok:
            if num.relative_sigma_min(u, delta) < 1e-5:
                # Newton converges only to ~√ε of a singular (double) solution: refine it
                # as a singular point, so its rank is read right and its copies merge.
                v = singular_point(num, u, delta, free=free, work=work)
                if v is not None and np.max(np.abs(pose_difference(v, u, mask))) < 1e-4:
                    u = v
            found.append(wrap_pose(u, mask))
    sols = dedupe(found, mask, pose_scale(num, delta))
    return sorted(sols, key=lambda u: tuple(np.round(u, 9)))


def default_inputs(num: NumericKCM, delta: np.ndarray, seed: int = 0,
                   starts: int = 24, work: Optional[Work] = None) -> Tuple[Dict[str, float], int]:
    """Choose inputs (pose parameters to hold) and values at which the design assembles.

    Returns ({name: value}, dof). The θ of links jointed to the base by an R joint (cranks)
    are preferred, then the other angles, then translations; a parameter is taken when the
    remaining columns of JF keep its rank at a configuration found with nothing held.
    """
    values, dof, _ = _default_inputs(num, delta, seed, starts, work)
    return values, dof


def _default_inputs(num, delta, seed=0, starts=24, work=None):
    """`default_inputs`, and the configuration it found (a start for the held solve)."""
    sols = solve_all(num, delta, {}, starts=starts, seed=seed, work=work)
    if not sols:
        if work is not None and work.stopped:
            raise OutOfTime("the time budget ran out before the design was assembled "
                            "(no solution of F = 0 found yet)")
        over = (f" (c = {num.c} equations > p = {num.p} pose parameters: over-constrained, "
                "it assembles only for special designs)") if num.c > num.p else ""
        raise AssemblyError("the design does not assemble: no real solution of F = 0 found "
                            f"from {starts} starts{over}")
    # The most regular configuration found, so that the choice of inputs is generic.
    u = max(sols, key=lambda v: (num.relative_sigma_min(v, delta), -len(sols)))
    J = num.J(u, delta)
    rank = np.linalg.matrix_rank(J, tol=1e-9 * max(1.0, np.linalg.norm(J, 2)))
    dof = num.p - rank
    mech = num.kcm.mechanism
    names = [s.name for s in num.pose]
    cranks = []
    for j in mech.joints:
        if j.type.value == "R" and mech.base in j.links:
            other = j.other(mech.base)
            cranks.append(f"theta_{other}")
    order = [n for n in cranks if n in names]
    order += [n for n in names if n.startswith("theta_") and n not in order]
    order += [n for n in names if n not in order]
    chosen: List[int] = []
    keep = list(range(num.p))
    for n in order:
        if len(chosen) == dof:
            break
        i = names.index(n)
        rest = [k for k in keep if k != i]
        sub = J[:, rest]
        if np.linalg.matrix_rank(sub, tol=1e-9 * max(1.0, np.linalg.norm(J, 2))) == rank:
            chosen.append(i)
            keep = rest
    values = {}
    for i in sorted(chosen):
        values[names[i]] = float(wrap(u[i])) if names[i].startswith("theta_") else float(u[i])
    # Round to readable values when the design still assembles there (from u first: a
    # mechanism with many links is rarely assembled from random starts).
    rounded = {k: round(v, 2) for k, v in values.items()}
    idx = {names.index(k): v for k, v in rounded.items()}
    near = solve_all(num, delta, idx, starts=8, seed=seed, work=work, extra=[u])
    if near:
        values = rounded
        return values, dof, near
    return values, dof, [u]


def assemble(num: NumericKCM, design: Optional[Dict] = None,
             inputs: Optional[Dict[str, float]] = None, starts: int = 64,
             seed: int = 0, deadline: Optional[float] = None) -> Assembly:
    """Assembly modes of the design (file values overridden by `design`).

    `inputs` maps pose parameter names to the values held fixed; by default the inputs are
    chosen by `default_inputs`. Solutions are found by Newton from `starts` seeded random
    starts, deduplicated modulo 2π on the angles, and sorted. Past the `time.monotonic()`
    `deadline` no new start is tried: the result has `complete=False` (or `OutOfTime` is
    raised when nothing at all was found).

    >>> from kcm_cli.loader import load_mechanism                      # doctest: +SKIP
    >>> from kcm_cli.kcm import compile_kcm                            # doctest: +SKIP
    >>> num = NumericKCM(compile_kcm(load_mechanism("mechanisms/fourbar.yaml")))  # +SKIP
    >>> len(assemble(num, inputs={"theta_link1": 0.3}).modes)          # doctest: +SKIP
    2
    """
    delta = num.design_vector(design)
    why = nothing_to_compute(num, "assemble")
    if why:
        raise AssemblyError(why)
    bad = design_problems(num.kcm.mechanism, delta)
    if bad:
        raise AssemblyError("; ".join(bad))
    work = Work(deadline)
    names = [s.name for s in num.pose]
    notes: List[str] = []
    found: List[np.ndarray] = []
    if inputs is None:
        inputs, dof, found = _default_inputs(num, delta, seed=seed, work=work)
    else:
        unknown = sorted(set(inputs) - set(names))
        if unknown:
            raise AssemblyError("unknown pose parameter(s) " + ", ".join(unknown)
                                + "; expected some of " + ", ".join(names))
        dof = None
    fixed = {names.index(k): float(v) for k, v in inputs.items()}
    sols = solve_all(num, delta, fixed, starts=starts, seed=seed, work=work, extra=found)
    if work.stopped:
        notes.append("the time budget ran out: not every start was tried, modes may be "
                     "missing")
    modes = []
    for u in sols:
        modes.append(AssemblyMode(pose_dict(num, u), _residual(num, u, delta),
                                  num.rank(u, delta), num.relative_sigma_min(u, delta)))
    if dof is None:
        dof = _dof(num, delta, sols)
        if dof is not None and dof != len(inputs):
            notes.append(f"the mechanism has {dof} degree(s) of freedom here but "
                         f"{len(inputs)} input(s) were held: the modes found need not be "
                         "isolated")
    design_out = {p.name: float(v) for p, v in zip(num.kcm.mechanism.parameters, delta)}
    return Assembly(num.kcm.mechanism.name, design_out, dict(inputs), tuple(modes), num.c,
                    num.p, dof if dof is not None else num.p - num.c, starts, tuple(notes),
                    not work.stopped)


def _dof(num, delta, sols) -> Optional[int]:
    if not sols:
        return None
    return int(max(num.p - num.rank(u, delta) for u in sols[:1]))


# ---------------------------------------------------------------------------------------
# Singular configurations


def singular_point(num: NumericKCM, u0: np.ndarray, delta: np.ndarray,
                   tol: float = 1e-10, free: Optional[np.ndarray] = None,
                   work: Optional[Work] = None) -> Optional[np.ndarray]:
    """A configuration near u0 with F = 0 and λᵀJF = 0 for some unit λ (a self-stress).

    Least squares on (u, λ) for F(u) = 0, JF(u)ᵀλ = 0, λ·λ0 = 1 (λ0 the left singular vector
    of the smallest singular value at u0), moving only the `free` columns (default all);
    None when that does not converge to a solution.
    """
    from scipy.optimize import least_squares

    J0 = num.J(u0, delta)
    U, s, _ = np.linalg.svd(J0)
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
    u, res, ok = newton(num, u, delta, free, tol=solve_tolerance(num, delta), work=work)
    if not ok or res > tol:
        return None
    if num.relative_sigma_min(u, delta) > 1e-7:
        return None
    return wrap_pose(u, angle_mask(num))


def self_stress(num: NumericKCM, u: np.ndarray, delta: np.ndarray, k: int = 1) -> np.ndarray:
    """The left null vectors of JF at u (λᵀJF = 0): the last k left singular vectors,
    columns of a c × k array, each of unit length, sign fixed so its largest entry is > 0."""
    U, s, _ = np.linalg.svd(num.J(u, delta))
    lam = U[:, num.c - k:][:, ::-1]
    for j in range(lam.shape[1]):
        i = int(np.argmax(np.abs(lam[:, j])))
        if lam[i, j] < 0:
            lam[:, j] = -lam[:, j]
    return lam


# ---------------------------------------------------------------------------------------
# C-space curves of a 1-dof mechanism


@dataclass(frozen=True)
class Curve:
    """A traced piece of C_δ: points on F = 0, angles continuous along the curve."""

    points: np.ndarray  # (n, p), KCM column order
    closed: bool
    sigma: np.ndarray  # relative σ_min of JF at each point
    residual: float  # max |F| over the points


@dataclass(frozen=True)
class CSpace:
    """The traced C-space of a 1-dof design: curves, grouped into connected components."""

    names: Tuple[str, ...]
    design: Dict[str, float]
    curves: Tuple[Curve, ...]
    components: Tuple[Tuple[int, ...], ...]  # indices into curves
    singular_points: Tuple[Dict[str, float], ...] = ()
    step: float = 0.05
    notes: Tuple[str, ...] = field(default=())
    complete: bool = True  # False when the work budget or the deadline cut the trace short

    @property
    def n_components(self) -> int:
        return len(self.components)

    @property
    def residual(self) -> float:
        return max((c.residual for c in self.curves), default=0.0)


class NotOneDof(AssemblyError):
    pass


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
        cand, res, ok = newton(num, pred, delta, free, tol=tol, maxit=12, work=work)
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
    res = max(_residual(num, x, delta) for x in P)
    return Curve(P, closed, np.array(sig), res)


def _near(points: np.ndarray, q: np.ndarray, mask, scale, tol) -> bool:
    if len(points) == 0:
        return False
    d = pose_difference(points, q[None, :], mask) / scale
    return bool(np.min(np.linalg.norm(d, axis=1)) < tol)


def _curves_meet(a: np.ndarray, b: np.ndarray, mask, scale, tol) -> bool:
    return bool(_meeting_pairs([a, b], mask, scale, tol))


def _embed(points: np.ndarray, mask, scale) -> np.ndarray:
    """Angles as (cos, sin), translations scaled: Euclidean distances there are at most the
    wrapped, scaled distances of `pose_difference` (a chord is shorter than its arc)."""
    P = np.asarray(points, float)
    return np.hstack([np.cos(P[:, mask]), np.sin(P[:, mask]), P[:, ~mask] / scale[~mask]])


def _meeting_pairs(curves: Sequence[np.ndarray], mask, scale, tol) -> set:
    """{(i, j)}, i < j: the curves that come within `tol` of each other (scaled, angles
    modulo 2π). A k-d tree over all points proposes pairs, the exact distance decides:
    linear in the number of points where comparing every point with every other is not."""
    from scipy.spatial import cKDTree

    if len(curves) < 2:
        return set()
    owner = np.concatenate([np.full(len(c), k) for k, c in enumerate(curves)])
    allp = np.vstack(curves)
    tree = cKDTree(_embed(allp, mask, scale))
    pairs = tree.query_pairs(tol, output_type="ndarray")
    if len(pairs) == 0:
        return set()
    pairs = pairs[owner[pairs[:, 0]] != owner[pairs[:, 1]]]
    if len(pairs) == 0:
        return set()
    d = pose_difference(allp[pairs[:, 0]], allp[pairs[:, 1]], mask) / scale
    close = pairs[np.linalg.norm(d, axis=1) < tol]
    out = set()
    for a, b in close:
        i, j = int(owner[a]), int(owner[b])
        out.add((min(i, j), max(i, j)))
    return out


def cspace_seeds(num: NumericKCM, delta: np.ndarray, n_values: int = 24, starts: int = 6,
                 seed: int = 0, work: Optional[Work] = None,
                 limit: Optional[float] = None) -> List[np.ndarray]:
    """Points of C_δ to trace from: every angle held in turn at n_values values, plus free
    starts (so that a component on which all angles are constant is not missed). Stops
    when `work` runs out or has spent `limit` iterations (the seeding's share)."""
    names = [s.name for s in num.pose]
    mask = angle_mask(num)
    seeds: List[np.ndarray] = []
    values = -math.pi + TWO_PI * (np.arange(n_values) + 0.5) / n_values

    def out():
        return work is not None and work.stop(limit)

    for i, n in enumerate(names):
        if not mask[i]:
            continue
        for k, v in enumerate(values):
            if out():
                return seeds
            seeds.extend(solve_all(num, delta, {i: float(v)}, starts=starts,
                                   seed=seed + 1000 * i + k, work=work))
    if not out():
        seeds.extend(solve_all(num, delta, {}, starts=4 * n_values, seed=seed + 7, work=work))
    return seeds


def one_dof_problem(p: int, c: int) -> Optional[str]:
    """Why a mechanism with p pose parameters and c equations has no curve to trace (its
    mobility μ = p − c is not 1); None when μ = 1. From the counts alone, before any work."""
    mu = p - c
    if p == 0:
        return "no pose parameters (the base is the only link): nothing to trace"
    if mu == 1:
        return None
    if mu == 0:
        return (f"μ = p − c = 0 (p = {p}, c = {c}): a structure, the C-space is a set of "
                "points, nothing to trace")
    if mu < 0:
        return (f"μ = p − c = {mu} (c = {c} equations > p = {p} pose parameters): "
                "over-constrained, the C-space is generically empty or a set of points; "
                "the C-space is traced for 1-dof mechanisms (μ = 1)")
    return (f"μ = p − c = {mu}: the C-space has dimension {mu}; it is traced as curves "
            "for 1-dof mechanisms (μ = 1) only")


def trace_cspace(num: NumericKCM, design: Optional[Dict] = None, step: float = 0.05,
                 n_values: int = 24, seed: int = 0, singular: bool = True,
                 deadline: Optional[float] = None,
                 max_work: Optional[float] = None) -> CSpace:
    """Trace every curve of C_δ reachable from the seeds; count connected components.

    A seed lying on an already traced curve is skipped; curves that come within 1.2 steps of
    each other (they meet at a singular point, where branches cross) are merged. So two
    components closer than about one step (0.05 rad by default) count as one: the count is
    exact away from that band around a Grashof-type condition.

    The work is bounded: at most `max_work` Newton iterations (default `trace_work`, scaled
    by the size of JF; at most 40 % of it on seeding) and nothing new after the
    `time.monotonic()` `deadline`. A trace cut short has `complete=False` and says so in
    its notes: what was traced is kept.
    """
    delta = num.design_vector(design)
    why = one_dof_problem(num.p, num.c)
    if why:
        raise NotOneDof(why)
    bad = design_problems(num.kcm.mechanism, delta)
    if bad:
        raise AssemblyError("; ".join(bad))
    work = Work(deadline, trace_work(num) if max_work is None else max_work)
    mask = angle_mask(num)
    scale = pose_scale(num, delta)
    seed_share = None if work.iterations is None else 0.4 * work.iterations
    seeds = cspace_seeds(num, delta, n_values=n_values, seed=seed, work=work,
                         limit=seed_share)
    cut: List[str] = []  # what each phase left undone
    if work.stopped:
        cut.append("seeding stopped early (components may be missing)")
    work.stopped = False  # each phase says for itself what it left undone
    curves: List[Curve] = []
    allpts = np.zeros((0, num.p))
    for s in seeds:
        if work.stop():
            break
        if _near(allpts, s, mask, scale, 1.0 * step):
            continue
        c = trace_curve(num, s, delta, step=step, work=work)
        if not c.closed:
            # Trace the other way too, and join: the curve ran into something it could not
            # pass (in practice only at a singular point it approached head-on).
            back = trace_curve(num, s, delta, step=step, direction=-1.0, work=work)
            pts = np.vstack([back.points[::-1], c.points[1:]])
            c = Curve(pts, False, np.concatenate([back.sigma[::-1], c.sigma[1:]]),
                      max(c.residual, back.residual))
        curves.append(c)
        allpts = np.vstack([allpts, c.points])
    # Union-find over curves that meet.
    parent = list(range(len(curves)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    if work.stopped:
        cut.append(f"tracing stopped after {len(curves)} curve(s) (curves may be "
                   "unfinished, components missing)")
    work.stopped = False
    for i, j in sorted(_meeting_pairs([c.points for c in curves], mask, scale, 1.2 * step)):
        if find(i) != find(j):
            parent[find(j)] = find(i)
    groups: Dict[int, List[int]] = {}
    for i in range(len(curves)):
        groups.setdefault(find(i), []).append(i)
    components = tuple(sorted(tuple(g) for g in groups.values()))
    sing = _singular_points(num, delta, curves, work=work) if singular else ()
    if work.stopped:
        cut.append("not every singular point candidate was refined")
    notes = (_budget_note(work, num.p, cut),) if cut else ()
    design_out = {p.name: float(v) for p, v in zip(num.kcm.mechanism.parameters, delta)}
    return CSpace(tuple(s.name for s in num.pose), design_out, tuple(curves), components,
                  sing, step, notes, not cut)


def _budget_note(work: Work, p: int, cut: Sequence[str]) -> str:
    if work.out_of_time:
        head = "the time budget ran out"
    else:
        head = (f"the work budget ran out ({work.iterations:.0f} Newton iterations for "
                f"p = {p} pose parameters)")
    return f"{head}: " + "; ".join(cut)


def _singular_points(num, delta, curves, threshold: float = 0.05,
                     work: Optional[Work] = None) -> Tuple[Dict[str, float], ...]:
    """Refine local minima of σ_min along the curves into exact singular configurations,
    the smallest first (so that a budget running out leaves the likeliest ones done)."""
    mask = angle_mask(num)
    scale = pose_scale(num, delta)
    found: List[np.ndarray] = []
    cands = []
    for c in curves:
        s = c.sigma
        n = len(s)
        for k in range(n):
            if s[k] > threshold:
                continue
            left, right = s[(k - 1) % n], s[(k + 1) % n]
            if not (s[k] <= left and s[k] <= right):
                continue
            cands.append((float(s[k]), len(cands), c.points[k]))
    for _, _, point in sorted(cands, key=lambda t: (t[0], t[1])):
        if work is not None and work.stop():
            break
        u = singular_point(num, point, delta, work=work)
        if u is not None:
            found.append(u)
    pts = dedupe(found, mask, scale, tol=1e-5)
    pts = sorted(pts, key=lambda u: tuple(np.round(u, 9)))
    return tuple(pose_dict(num, u) for u in pts)


# ---------------------------------------------------------------------------------------
# Output


def assembly_json(a: Assembly) -> dict:
    """`kcm assemble --format json`."""
    return {"mechanism": a.mechanism, "design": a.design, "inputs": a.inputs,
            "rows": a.rows, "cols": a.cols, "dof": a.dof, "starts": a.starts,
            "modes": [{"pose": m.pose, "rank": m.rank, "corank": a.rows - m.rank,
                       "singular": m.rank < a.rows, "sigma_min": m.sigma_min,
                       "residual": m.residual} for m in a.modes],
            "notes": list(a.notes), "complete": a.complete}


def assembly_text(a: Assembly) -> str:
    held = ", ".join(f"{k}={v:.6g}" for k, v in a.inputs.items()) or "none"
    design = ", ".join(f"{k}={v:.6g}" for k, v in a.design.items()) or "(no parameters)"
    lines = [f"{a.mechanism}: design {design}",
             f"inputs held: {held}  ({a.dof} degree(s) of freedom)",
             f"{len(a.modes)} assembly mode(s) from {a.starts} starts; JF is {a.rows} x "
             f"{a.cols}, full rank {a.rows}"]
    for k, m in enumerate(a.modes, 1):
        kind = "regular" if m.rank == a.rows else f"SINGULAR (corank {a.rows - m.rank})"
        lines.append(f"mode {k}: rank {m.rank} {kind}, sigma_min/sigma_max "
                     f"{m.sigma_min:.3g}, residual {m.residual:.1e}")
        # Round-off (1e-17 where the value is 0) is printed as 0; JSON keeps the numbers.
        pose = [f"{n}={0.0 if abs(v) < 1e-12 else v:.6g}" for n, v in m.pose.items()
                if n not in a.inputs]
        for i in range(0, len(pose), 3):
            lines.append("    " + "  ".join(pose[i:i + 3]))
    for note in a.notes:
        lines.append(f"note: {note}")
    return "\n".join(lines)
