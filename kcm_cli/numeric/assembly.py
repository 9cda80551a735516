"""Assembly modes of a design: the solutions of F(u; δ) = 0 (Eq. 7) with some pose
parameters (the inputs) held fixed, each with the rank of JF there (Eq. 8).

Everything is deterministic: random starts come from `numpy.random.default_rng(seed)`.
Every long loop stops at the command's `Deadline` (through `Work`); the result then says it
is incomplete. The translations enter F linearly for fixed angles (Eqs. 4, 10), so every
random start first gets its translations by linear least squares: starts are then
on-scale, and Newton from them converges in a few steps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from kcm_cli.deadline import Deadline, OutOfTime
from kcm_cli.io.design import design_problems
from kcm_cli.kinematics.joints import kind_of
from kcm_cli.numeric import rank as ranks
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.poses import (angle_mask, dedupe, pose_dict, pose_difference, pose_scale,
                                   reach, residual, solve_tolerance, wrap, wrap_pose)
from kcm_cli.numeric.refine import singular_point
from kcm_cli.numeric.solve import solve_pose
from kcm_cli.numeric.work import Work

# Newton converges only to ~√ε of a singular (double) solution: below this σ_min/σ_max a
# solution is refined as a singular point, so that its rank is read right.
NEAR_SINGULAR = 1e-5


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
# Starts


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


# ---------------------------------------------------------------------------------------
# Assembly modes


@dataclass(frozen=True)
class AssemblyMode:
    """One solution of F = 0 with the inputs held: an assembly mode of the design."""

    pose: Dict[str, float]  # every pose parameter, angles in (−π, π]
    residual: float  # max |F|
    rank: int  # numerical rank of JF (c × p) there
    sigma_min: float  # smallest singular value of JF relative to the largest


@dataclass(frozen=True)
class Assembly:
    """The assembly modes of one design with its inputs held (`kcm assemble`)."""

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
        u, res, ok = solve_pose(num, u0, delta, free, tol=tol, work=work)
        if ok:
            if num.relative_sigma_min(u, delta) < NEAR_SINGULAR:
                # Refined, its copies merge too.
                v = singular_point(num, u, delta, free=free, work=work)
                if v is not None and np.max(np.abs(pose_difference(v, u, mask))) < 1e-4:
                    u = v
            found.append(wrap_pose(u, mask))
    sols = dedupe(found, mask, pose_scale(num, delta))
    return sorted(sols, key=lambda u: tuple(np.round(u, 9)))


def assembles(num: NumericKCM, delta: np.ndarray, starts: int = 24, seed: int = 0,
              work: Optional[Work] = None) -> bool:
    """Whether some configuration closes at δ: `solve_all`'s seeded starts, stopping at the
    first one that converges (no refinement, no deduplication: only the yes/no)."""
    free = np.ones(num.p, dtype=bool)
    tol = solve_tolerance(num, delta)
    for u0 in random_starts(num, delta, {}, starts, seed):
        if work is not None and work.stop():
            break
        if solve_pose(num, u0, delta, free, tol=tol, work=work)[2]:
            return True
    return False


def choose_inputs(num: NumericKCM, delta: np.ndarray, seed: int = 0, starts: int = 24,
                  work: Optional[Work] = None
                  ) -> Tuple[Dict[str, float], int, List[np.ndarray]]:
    """Inputs (pose parameters to hold) and values at which the design assembles.

    Returns ({name: value}, dof, configurations found there). The θ of links jointed to
    the base by an R joint (cranks) are preferred, then the other angles, then
    translations; a parameter is taken when the remaining columns of JF keep its rank at
    the most regular configuration found with nothing held. The values are rounded to two
    decimals when the design still assembles there.
    """
    sols = solve_all(num, delta, {}, starts=starts, seed=seed, work=work)
    if not sols:
        raise _unassembled(num, starts, work)
    # The most regular configuration found, so that the choice of inputs is generic.
    u = max(sols, key=lambda v: (num.relative_sigma_min(v, delta), -len(sols)))
    J = num.J(u, delta)
    s = ranks.singular_values(J)
    rank = ranks.rank_of(s)
    dof = num.p - rank
    names = [sym.name for sym in num.pose]
    mask = angle_mask(num)
    chosen = _held_columns(J, rank, dof, _input_order(num), names,
                           float(s[0]) if len(s) else 0.0)
    values = {names[i]: float(wrap(u[i])) if mask[i] else float(u[i]) for i in sorted(chosen)}
    # Round to readable values when the design still assembles there (from u first: a
    # mechanism with many links is rarely assembled from random starts).
    rounded = {k: round(v, 2) for k, v in values.items()}
    idx = {names.index(k): v for k, v in rounded.items()}
    near = solve_all(num, delta, idx, starts=8, seed=seed, work=work, extra=[u])
    if near:
        return rounded, dof, near
    return values, dof, [u]


def _unassembled(num: NumericKCM, starts: int, work: Optional[Work]) -> Exception:
    """Why no configuration was found: out of time, or no real solution of F = 0."""
    if work is not None and work.stopped:
        return OutOfTime("assembly", "the time budget ran out before the design was assembled "
                         "(no solution of F = 0 found yet)")
    over = (f" (c = {num.c} equations > p = {num.p} pose parameters: over-constrained, "
            "it assembles only for special designs)") if num.c > num.p else ""
    return AssemblyError("the design does not assemble: no real solution of F = 0 found "
                         f"from {starts} starts{over}")


def _input_order(num: NumericKCM) -> List[str]:
    """Pose names in the order they are tried as inputs: the θ of cranks (links jointed to
    the base by an R joint), the other angles, then the translations."""
    mech, pose = num.kcm.mechanism, num.kcm.pose
    names = list(pose.names)
    cranks = [kind_of(j).base_input(j, pose, mech.base) for j in mech.joints]
    order = [s.name for s in cranks if s is not None and s.name in names]
    order += [n for n, a in zip(names, pose.angle_mask) if a and n not in order]
    order += [n for n in names if n not in order]
    return order


def _held_columns(J: np.ndarray, rank: int, dof: int, order: Sequence[str],
                  names: Sequence[str], scale: float) -> List[int]:
    """`dof` columns of J, tried in `order`, whose removal keeps the rank of J (ranked at
    the scale of the whole J): held, they leave the rest of the configuration isolated."""
    chosen: List[int] = []
    keep = list(range(len(names)))
    for n in order:
        if len(chosen) == dof:
            break
        i = names.index(n)
        rest = [k for k in keep if k != i]
        if ranks.rank(J[:, rest], scale=scale) == rank:
            chosen.append(i)
            keep = rest
    return chosen


def assemble(num: NumericKCM, design: Optional[Dict] = None,
             inputs: Optional[Dict[str, float]] = None, starts: int = 64,
             seed: int = 0, deadline: Optional[Deadline] = None) -> Assembly:
    """Assembly modes of the design (file values overridden by `design`).

    `inputs` maps pose parameter names to the values held fixed; by default the inputs are
    chosen by `choose_inputs`. Solutions are found by Newton from `starts` seeded random
    starts, deduplicated modulo 2π on the angles, and sorted. Past the
    `deadline` no new start is tried: the result has `complete=False` (or `OutOfTime` is
    raised when nothing at all was found).

    >>> from pathlib import Path
    >>> import kcm_cli
    >>> from kcm_cli.io.loader import load_mechanism
    >>> from kcm_cli.kinematics.kcm import compile_kcm
    >>> path = Path(kcm_cli.__file__).parents[1] / "mechanisms" / "fourbar.yaml"
    >>> a = assemble(NumericKCM(compile_kcm(load_mechanism(path))), inputs={"theta_crank": 0.3})
    >>> len(a.modes), [m.rank for m in a.modes]
    (2, [8, 8])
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
        inputs, dof, found = choose_inputs(num, delta, seed=seed, work=work)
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
        modes.append(AssemblyMode(pose_dict(num, u), residual(num, u, delta),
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
