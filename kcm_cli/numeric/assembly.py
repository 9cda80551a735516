"""Numbers on the C-space: assembling a design and tracing its configuration curve.

Pipeline stage "numeric designs" (part 3): `NumericKCM` + a design δ →

- `assemble`: the assembly modes, solutions of F(u; δ) = 0 (Eq. 7) with some pose parameters
  (the inputs) held fixed, each with the rank of JF there (Eq. 8);
- `trace_cspace`: for a 1-dof mechanism, the curves that make up C_δ, traced by
  pseudo-arclength continuation, and their connected components;
- `singular_point`: a configuration where JF drops rank, refined from a nearby guess.

Everything is deterministic: random starts come from `numpy.random.default_rng(seed)`, and
the work budget of a trace counts Newton iterations, not seconds. Every long loop also stops
at the command's `Deadline` when given one; the results then say they are incomplete.
The translations enter F linearly for fixed angles (Eqs. 4, 10), so every random start first
gets its translations by linear least squares: starts are then on-scale, and Newton from them
converges in a few steps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from kcm_cli.deadline import Deadline, OutOfTime
from kcm_cli.kinematics.joints import kind_of
from kcm_cli.numeric.lambdified import NumericKCM

TWO_PI = 2.0 * math.pi

class Work:
    """What a numeric search may still spend: the command's `Deadline` and a
    number of Newton iterations (deterministic: a file stops at the same place on every
    machine). Loops ask `stop()`; `stopped` then says the result is incomplete."""

    def __init__(self, deadline: Optional[Deadline] = None, iterations: Optional[float] = None):
        self.deadline = deadline
        self.iterations = iterations
        self.used = 0
        self.stopped = False  # some loop stopped early: the result is incomplete
        self.out_of_time = False  # ... because the deadline passed

    def spend(self, n: int = 1) -> None:
        self.used += n

    def exhausted(self, limit: Optional[float] = None) -> bool:
        """Over the deadline, the iteration budget, or `limit` iterations (a phase's share)."""
        if self.deadline is not None and self.deadline.expired():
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


class AssemblyError(ValueError):
    """The request cannot be met (unknown input name, no assembly, wrong number of inputs)."""



# ---------------------------------------------------------------------------------------
# Designs that cannot be evaluated, mechanisms with nothing to compute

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
    return np.array(num.kcm.pose.angle_mask, dtype=bool)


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
            raise OutOfTime("assembly", "the time budget ran out before the design was assembled "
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
    pose = num.kcm.pose
    cranks = [kind_of(j).base_input(j, pose, mech.base) for j in mech.joints]
    order = [s.name for s in cranks if s is not None and s.name in names]
    order += [n for n in names if pose.is_angle(n) and n not in order]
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
        values[names[i]] = float(wrap(u[i])) if pose.is_angle(names[i]) else float(u[i])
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
             seed: int = 0, deadline: Optional[Deadline] = None) -> Assembly:
    """Assembly modes of the design (file values overridden by `design`).

    `inputs` maps pose parameter names to the values held fixed; by default the inputs are
    chosen by `default_inputs`. Solutions are found by Newton from `starts` seeded random
    starts, deduplicated modulo 2π on the angles, and sorted. Past the
    `deadline` no new start is tried: the result has `complete=False` (or `OutOfTime` is
    raised when nothing at all was found).

    >>> from kcm_cli.io.loader import load_mechanism
    >>> from kcm_cli.kinematics.kcm import compile_kcm
    >>> num = NumericKCM(compile_kcm(load_mechanism("mechanisms/fourbar.yaml")))
    >>> len(assemble(num, inputs={"theta_crank": 0.3}).modes)
    2
    """
    delta = num.design_vector(design)
    why = nothing_to_compute(num, "assemble")
    if why:
        raise AssemblyError(why)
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
