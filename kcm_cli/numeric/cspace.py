"""The C-space of a 1-dof mechanism, traced: its curves, components and singular points.

`trace_cspace` follows every curve of C_δ = F⁻¹(0) (Eq. 7) reachable from seeds by
pseudo-arclength continuation (tangent = null vector of JF), groups the curves into
connected components and refines local minima of σ_min into exact singular configurations;
`sweep_cspace` does it for designs along one parameter, to see the topology change as a
Grashof-type condition is crossed. The work is bounded by Newton iterations (deterministic)
and by the command's `Deadline`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from kcm_cli.deadline import Deadline
from kcm_cli.io.design import resolve_design
from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.kcm import KCM, compile_kcm
from kcm_cli.numeric.assembly import AssemblyError, solve_all
from kcm_cli.numeric.continuation import Curve, trace_curve
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.poses import (TWO_PI, angle_mask, dedupe, pose_dict, pose_difference,
                                   pose_scale)
from kcm_cli.numeric.refine import singular_point
from kcm_cli.numeric.work import Work

# Newton iterations × p² a C-space trace may spend (p = number of pose parameters): a
# four-bar (p = 9, needs ~4000) may do ~74000; three chained four-bars (p = 21, needs
# ~8700) ~13600; six (p = 39, needs ~33000, 30 s) ~3900, about 3 s: tracing with many links
# stops at a budget, and says so.
TRACE_WORK = 6e6


def trace_work(num: NumericKCM) -> float:
    """The iteration budget of one C-space trace of this mechanism (`TRACE_WORK` / p²)."""
    return TRACE_WORK / max(num.p, 1) ** 2



@dataclass(frozen=True)
class CSpace:
    """The traced C-space of a 1-dof design: curves, grouped into connected components."""

    names: Tuple[str, ...]  # the pose parameters, KCM column order
    angles: Tuple[bool, ...]  # which of them are angles (the KCM's Pose.angle_mask)
    design: Dict[str, float]
    curves: Tuple[Curve, ...]
    components: Tuple[Tuple[int, ...], ...]  # indices into curves
    singular_points: Tuple[Dict[str, float], ...] = ()
    step: float = 0.05
    notes: Tuple[str, ...] = field(default=())
    complete: bool = True  # False when the work budget or the deadline cut the trace short

    def is_angle(self, name: str) -> bool:
        """Whether the pose parameter `name` is an angle (periodic, 2π)."""
        return bool(self.angles[self.names.index(name)])

    @property
    def n_components(self) -> int:
        return len(self.components)

    @property
    def residual(self) -> float:
        return max((c.residual for c in self.curves), default=0.0)


class NotOneDof(AssemblyError):
    pass


def _near(points: np.ndarray, q: np.ndarray, mask, scale, tol) -> bool:
    if len(points) == 0:
        return False
    d = pose_difference(points, q[None, :], mask) / scale
    return bool(np.min(np.linalg.norm(d, axis=1)) < tol)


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
                 deadline: Optional[Deadline] = None,
                 max_work: Optional[float] = None) -> CSpace:
    """Trace every curve of C_δ reachable from the seeds; count connected components.

    A seed lying on an already traced curve is skipped; curves that come within 1.2 steps of
    each other (they meet at a singular point, where branches cross) are merged. So two
    components closer than about one step (0.05 rad by default) count as one: the count is
    exact away from that band around a Grashof-type condition.

    The work is bounded: at most `max_work` Newton iterations (default `trace_work`, scaled
    by the size of JF; at most 40 % of it on seeding) and nothing new after the
    `deadline`. A trace cut short has `complete=False` and says so in
    its notes: what was traced is kept.
    """
    delta = num.design_vector(design)
    why = one_dof_problem(num.p, num.c)
    if why:
        raise NotOneDof(why)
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
    curves = _trace_seeds(num, delta, seeds, step, work)
    if work.stopped:
        cut.append(f"tracing stopped after {len(curves)} curve(s) (curves may be "
                   "unfinished, components missing)")
    work.stopped = False
    pairs = _meeting_pairs([c.points for c in curves], mask, scale, 1.2 * step)
    components = connected(len(curves), pairs)
    sing = _singular_points(num, delta, curves, work=work) if singular else ()
    if work.stopped:
        cut.append("not every singular point candidate was refined")
    notes = (_budget_note(work, num.p, cut),) if cut else ()
    design_out = {p.name: float(v) for p, v in zip(num.kcm.mechanism.parameters, delta)}
    return CSpace(tuple(s.name for s in num.pose), tuple(num.kcm.pose.angle_mask), design_out,
                  tuple(curves), components, sing, step, notes, not cut)


def _trace_seeds(num: NumericKCM, delta: np.ndarray, seeds: Sequence[np.ndarray], step: float,
                 work: Work) -> List[Curve]:
    """A curve through every seed that no curve traced before passes within a step of."""
    mask = angle_mask(num)
    scale = pose_scale(num, delta)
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
    return curves


def connected(n: int, pairs: Iterable[Tuple[int, int]]) -> Tuple[Tuple[int, ...], ...]:
    """The connected components of the graph on 0 … n−1 with edges `pairs`, each sorted,
    in sorted order (scipy's connected components).

    >>> connected(4, [(0, 2)])
    ((0, 2), (1,), (3,))
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    if n == 0:
        return ()
    edges = np.array(sorted(pairs), dtype=int).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    groups: Dict[int, List[int]] = {}
    for i, label in enumerate(labels):
        groups.setdefault(int(label), []).append(i)
    return tuple(sorted(tuple(g) for g in groups.values()))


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
# Sweeps of one design parameter


@dataclass(frozen=True)
class Sweep:
    """One design parameter run over values: the number of C-space components of each."""

    parameter: str
    values: Tuple[float, ...]
    components: Tuple[int, ...]
    singular: Tuple[int, ...]  # how many singular points were found on each C-space
    spaces: Tuple[CSpace, ...]
    requested: int = 0  # N of --sweep; fewer values when the time budget ran out

    @property
    def complete(self) -> bool:
        return len(self.spaces) >= self.requested and all(s.complete for s in self.spaces)


def sweep_cspace(mech: Mechanism, parameter: str, a: float, b: float, n: int,
                 design: Optional[Dict] = None, kcm: Optional[KCM] = None, step: float = 0.05,
                 deadline: Optional[Deadline] = None) -> Sweep:
    """The C-space for n designs with `parameter` from a to b, and its component counts.
    Each design's trace has its own work budget; past the `deadline` no further design is
    traced (the sweep then has fewer values than `requested`)."""
    resolve_design(mech, {**dict(design or {}), parameter: a})  # a design at the start
    refuse_not_one_dof(mech)
    num = NumericKCM(kcm or compile_kcm(mech))
    values = tuple(float(v) for v in np.linspace(a, b, n)) if n > 1 else (float(a),)
    spaces = []
    work = Work(deadline)
    for v in values:
        if spaces and work.stop():
            break
        d = dict(design or {})
        d[parameter] = v
        spaces.append(trace_cspace(num, d, step=step, deadline=deadline))
    values = values[:len(spaces)]
    return Sweep(parameter, values, tuple(s.n_components for s in spaces),
                 tuple(len(s.singular_points) for s in spaces), tuple(spaces), n)


def default_axes(cs: CSpace) -> Tuple[str, str]:
    """The first and the last angle that vary along the C-space (input and output of a
    four-bar), then the translations that vary most."""
    # How much each parameter moves along a curve (not across curves: the slider's θ is 0
    # on some curves and π on others, but never moves).
    span = np.zeros(len(cs.names))
    for c in cs.curves:
        span = np.maximum(span, c.points.max(axis=0) - c.points.min(axis=0))
    names = list(cs.names)
    moving = [i for i, a in enumerate(cs.angles) if a and span[i] > 1e-6]
    order = moving[:1] + moving[-1:] if len(moving) >= 2 else moving
    order += sorted((i for i, a in enumerate(cs.angles) if not a and span[i] > 1e-6),
                    key=lambda i: -span[i])
    order += [i for i in range(len(names)) if i not in order]
    return names[order[0]], names[order[1]]


def sweep_axes(sw: Sweep) -> Tuple[str, str]:
    """The axes of a sweep's picture: `default_axes` of its first C-space with a curve."""
    first = next((c for c in sw.spaces if c.curves), sw.spaces[0])
    return default_axes(first)


def check_axes(names: Sequence[str], axes: Sequence[str]) -> None:
    bad = [a for a in axes if a not in names]
    if len(axes) != 2 or bad or axes[0] == axes[1]:
        raise ValueError("--axes wants two different pose parameters out of "
                         + ", ".join(names) + (f" (unknown: {', '.join(bad)})" if bad else ""))


def refuse_not_one_dof(mech: Mechanism) -> None:
    """NotOneDof at once, from the counts of the file (p = 3k, c = 2t), when μ ≠ 1: before
    any compiling or tracing."""
    why = one_dof_problem(3 * len(mech.mobile_links), 2 * len(mech.joints))
    if why:
        raise NotOneDof(why)
