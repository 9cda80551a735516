"""C-spaces of dimension μ ≥ 2, by sampling: connected components and joint motions.

A 1-dof C-space is a set of curves and is traced (`numeric.cspace`); a C-space of
dimension μ ≥ 2 is sampled instead, deterministically (one seed):

1. **Samples.** `starts` poses, angles uniform in [−π, π), translations uniform in
   [−R, R] (R = Σ |lengths| of the design, `poses.reach`), each projected onto F = 0 by
   minimum-norm Gauss–Newton steps u ← u − Jᵀ(JJᵀ + εI)⁻¹F, all poses at once
   (`BatchKCM`: F and JF lambdified entry by entry, evaluated on arrays). Points that do
   not converge, or land outside the box |translation| ≤ 2R (the *sampling box*: kcm's
   slides are unbounded, so a C-space may be too), are dropped; duplicates merged.
2. **Components.** Each sample is joined to its `neighbours` nearest samples (metric:
   angles in radians, modulo 2π, translations in units of R/π) when a *continuation*
   holds: from one sample towards the other, each step moving 1/(steps left) of the way
   and projected back onto F = 0, every projection converging and no step jumping more
   than twice the planned step (length / steps, at most `step`). Union–find on the joined
   pairs gives the components; then, in rounds, every component is tried once more at
   its `merge_tries` closest pairs of samples to samples outside it (finer, more steps).
   Two samples are in one component only when such a chain joins them, so a count can be
   too high (sampling too sparse) and is too low only if two components come within a
   step's jump of each other.
3. **Joint motions**, per component. An R joint's relative angle θ₊ − θ₋ is read on the
   samples and on the continuation chains (the short arcs between consecutive points of
   a chain are swept). Each gap of the covered circle wider than `gap` rad is probed: from
   the samples at its two ends, continuation on F = 0 with the angle pushed into the gap
   in steps of `gap`/2; points reached are added. The angle *turns* when no gap wider
   than `gap` is left; otherwise its range is the complement of the largest gap. A P
   joint's slide range is [min, max] over the samples (an inner estimate), `clipped` when
   the samples reach half the sampling box (the slide is then bounded by the box, not by
   the mechanism). (The probing and the reading are `numeric.cell.sampled_cell`'s.)

The result says its method and its sample counts (`Sampling`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.deadline import Deadline
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.poses import TWO_PI, angle_mask, length_scale, reach

METHOD = ("sampled: seeded starts projected onto F = 0 by Gauss-Newton, joined by "
          "continuation between nearest neighbours (union-find); angle gaps probed by "
          "continuation")


class BatchKCM:
    """F and JF of a KCM evaluated on many poses at once: U of shape (n, p)."""

    def __init__(self, num: NumericKCM):
        self.num = num
        self.c, self.p = num.c, num.p
        args = list(num.pose) + list(num.params)
        J = num.kcm.jacobian()
        self._F = sympy.lambdify(args, list(num.kcm.equations), modules="numpy", cse=True)
        self._J = sympy.lambdify(args, list(J), modules="numpy", cse=True)

    def _eval(self, f, U: np.ndarray, delta: np.ndarray, width: int) -> np.ndarray:
        vals = f(*U.T, *delta)
        out = np.empty((U.shape[0], width))
        for k, v in enumerate(vals):
            out[:, k] = v
        return out

    def F(self, U: np.ndarray, delta: np.ndarray) -> np.ndarray:
        return self._eval(self._F, U, delta, self.c)

    def J(self, U: np.ndarray, delta: np.ndarray) -> np.ndarray:
        return self._eval(self._J, U, delta, self.c * self.p).reshape(-1, self.c, self.p)


def project(bk: BatchKCM, U: np.ndarray, delta: np.ndarray, tol: float, maxit: int = 30,
            extra=None, max_step: float = math.inf) -> Tuple[np.ndarray, np.ndarray]:
    """Gauss–Newton onto F = 0 (and the rows `extra(U) -> (r, J)` appended), all rows of U
    at once: (the points, converged mask). Steps longer than `max_step` are shortened."""
    U = np.array(U, float)
    done = np.zeros(len(U), dtype=bool)
    for _ in range(maxit):
        live = ~done
        if not live.any():
            break
        V = U[live]
        r = bk.F(V, delta)
        J = bk.J(V, delta)
        if extra is not None:
            re, Je = extra(V, live)
            r = np.concatenate([r, re], axis=1)
            J = np.concatenate([J, Je], axis=1)
        err = np.abs(r).max(axis=1)
        ok = err <= tol
        idx = np.flatnonzero(live)
        done[idx[ok]] = True
        if ok.all():
            break
        A = J @ np.swapaxes(J, 1, 2)
        eps = 1e-12 * np.maximum(np.trace(A, axis1=1, axis2=2), 1e-300)
        A = A + eps[:, None, None] * np.eye(A.shape[1])
        y = np.linalg.solve(A, r[:, :, None])
        step = (np.swapaxes(J, 1, 2) @ y)[:, :, 0]
        n = np.linalg.norm(step, axis=1)
        shrink = np.where(n > max_step, max_step / np.where(n > 0, n, 1.0), 1.0)
        step = step * shrink[:, None]
        keep = ~ok
        U[idx[keep]] = V[keep] - step[keep]
    bad = ~np.isfinite(U).all(axis=1)
    done &= ~bad
    return U, done


MAX_STEPS = 24  # most continuation steps between two samples


class _Union:
    def __init__(self, n: int):
        self.parent = list(range(n))

    def find(self, i: int) -> int:
        while self.parent[i] != i:
            self.parent[i] = self.parent[self.parent[i]]
            i = self.parent[i]
        return i

    def join(self, a: int, b: int) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[max(ra, rb)] = min(ra, rb)


@dataclass(frozen=True)
class Sampling:
    """What the sampling did (for the JSON and the notes)."""

    method: str
    starts: int
    samples: int  # distinct points on the C-space kept
    box: float  # |translation| ≤ box
    seed: int
    probes: int = 0  # angle-gap probes run


@dataclass
class SampledComponent:
    points: np.ndarray  # (n, p) on F = 0
    chains: List[np.ndarray]  # continuation chains (each (m, p)) inside the component


@dataclass
class SampledCSpace:
    components: List[SampledComponent]
    sampling: Sampling
    singular: bool = False
    complete: bool = True
    notes: Tuple[str, ...] = ()


class _Space:
    """The helpers of one sampling run: metric, continuation, probing."""

    def __init__(self, num: NumericKCM, delta: np.ndarray, step: float):
        self.num = num
        self.bk = BatchKCM(num)
        self.delta = np.asarray(delta, float)
        self.mask = angle_mask(num)
        self.L = length_scale(num, delta)
        self.R = reach(num, delta)
        # Translations in units of R/π: the sampled box weighs about as much as a turn.
        self.scale = np.where(self.mask, 1.0, self.R / math.pi)
        self.tol = 1e-10 * max(1.0, self.L)
        self.step = step

    def diff(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(b − a) with angles the short way round (broadcasts)."""
        d = b - a
        d[..., self.mask] = np.mod(d[..., self.mask] + math.pi, TWO_PI) - math.pi
        return d

    def dist(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.linalg.norm(self.diff(a, b) / self.scale, axis=-1)

    def chains(self, A: np.ndarray, B: np.ndarray, step: float,
               max_steps: int = None) -> Tuple[np.ndarray, List]:
        """Continuation from every A[i] towards B[i], all at once: each step moves the
        current point 1/(steps left) of the way to B[i] and projects it back onto F = 0;
        held when every projection converges and no step jumps more than twice the
        planned step (length / steps).
        Returns (held mask, chains of points). Pairs farther than MAX_STEPS steps are not
        tried (not held)."""
        n = len(A)
        if n == 0:
            return np.zeros(0, dtype=bool), []
        length = np.linalg.norm(self.diff(A, B) / self.scale, axis=1)
        top = max_steps or MAX_STEPS
        held = length <= top * step
        M = int(max(1, min(top, np.ceil(length[held].max() / step)))) if held.any() else 1
        nominal = length / M  # each edge's planned step
        cur = np.array(A, float)
        seq = [cur.copy()]
        for k in range(M - 1):
            live = np.flatnonzero(held)
            if len(live) == 0:
                break
            aim = self.diff(cur[live], B[live]) / (M - k)
            P, ok = project(self.bk, cur[live] + aim, self.delta, self.tol, maxit=12,
                            max_step=2 * step * self.R)
            jump = self.dist(cur[live], P)
            good = ok & (jump <= 2.0 * nominal[live] + 1e-9)
            held[live[~good]] = False
            cur[live[good]] = P[good]
            seq.append(cur.copy())
        last = self.dist(cur, B)
        held &= last <= 2.0 * nominal + 1e-9
        seq.append(np.array(B, float))
        S = np.stack(seq, axis=1)
        return held, [S[i] for i in range(n)]


def sample_cspace(num: NumericKCM, delta: Sequence[float], starts: int = 600, seed: int = 0,
                  neighbours: int = 10, step: float = 0.25, merge_tries: int = 3,
                  deadline: Optional[Deadline] = None) -> SampledCSpace:
    """The components of the C-space of a design, sampled (see the module docstring)."""
    sp = _Space(num, np.asarray(delta, float), step)
    box = 2.0 * sp.R
    U = _seed_samples(sp, starts, seed, box)
    n = len(U)
    if n == 0:
        return SampledCSpace([], Sampling(METHOD, starts, 0, box, seed), notes=(
            f"no start of {starts} reached the C-space: the design does not assemble "
            "(sampled)",))
    uf = _Union(n)
    edge_chains: Dict[Tuple[int, int], Optional[np.ndarray]] = {}
    _join_neighbours(sp, U, uf, edge_chains, neighbours, step)
    _merge_components(sp, U, uf, edge_chains, merge_tries, step, deadline)
    lab = np.array([uf.find(i) for i in range(n)])
    comps = []
    for r in sorted(set(lab.tolist())):
        chains = [c for (i, j), c in sorted(edge_chains.items(), key=lambda kv: kv[0])
                  if c is not None and lab[i] == r]
        comps.append(SampledComponent(U[np.flatnonzero(lab == r)], chains))
    # Singular points: the smallest singular value of JF, relative, on the samples.
    sv = np.linalg.svd(sp.bk.J(U, sp.delta), compute_uv=False)
    singular = bool((sv[:, num.c - 1] <= 1e-6 * sv[:, 0]).any()) if num.c else False
    return SampledCSpace(comps, Sampling(METHOD, starts, n, box, seed), singular=singular,
                         complete=not (deadline is not None and deadline.expired()))


def _seed_samples(sp: "_Space", starts: int, seed: int, box: float) -> np.ndarray:
    """Seeded starts (angles uniform, translations uniform in ±R) projected onto F = 0;
    the converged ones inside the box, angles wrapped, near-duplicates dropped."""
    rng = np.random.default_rng(seed)
    p = sp.num.p
    U0 = np.where(sp.mask, rng.uniform(-math.pi, math.pi, (starts, p)),
                  rng.uniform(-sp.R, sp.R, (starts, p)))
    U, ok = project(sp.bk, U0, sp.delta, sp.tol, maxit=40, max_step=0.5 * sp.R)
    U = U[ok]
    U[:, sp.mask] = np.mod(U[:, sp.mask] + math.pi, TWO_PI) - math.pi
    U = U[(np.abs(U[:, ~sp.mask]) <= box).all(axis=1)] if (~sp.mask).any() else U
    return _distinct(sp, U, 1e-6)


def _join_neighbours(sp, U, uf: _Union, edge_chains, neighbours: int, step: float) -> None:
    """Join every sample to its `neighbours` nearest where a continuation holds."""
    n = len(U)
    pairs = set()
    k = min(neighbours, n - 1)
    for s in range(0, n, 256):  # nearest neighbours, in blocks
        Dm = sp.dist(U[s:s + 256, None, :], U[None, :, :])
        for r, row in enumerate(Dm):
            i = s + r
            for j in np.argsort(row, kind="stable")[1:k + 1]:
                pairs.add((min(i, int(j)), max(i, int(j))))
    pairs = sorted(pairs)
    if not pairs:
        return
    a = np.array([q[0] for q in pairs])
    b = np.array([q[1] for q in pairs])
    held, ch = sp.chains(U[a], U[b], step)
    for t, (i, j) in enumerate(pairs):
        if held[t]:
            uf.join(i, j)
            edge_chains[(i, j)] = ch[t]


def _merge_components(sp, U, uf: _Union, edge_chains, merge_tries: int, step: float,
                      deadline: Optional[Deadline], rounds: int = 12) -> None:
    """Merge attempts: from every component, its `merge_tries` closest pairs of samples to
    samples outside it, with finer and more steps; rounds until nothing joins. A pair
    tried and not held is recorded (None) and not tried again."""
    n = len(U)
    Dall = None
    for _ in range(rounds):
        lab = np.array([uf.find(i) for i in range(n)])
        roots = sorted(set(lab.tolist()))
        if len(roots) <= 1 or (deadline is not None and deadline.expired()):
            return
        if Dall is None:
            Dall = np.vstack([sp.dist(U[s:s + 256, None, :], U[None, :, :])
                              for s in range(0, n, 256)])
        tries = set()
        for r in roots:
            inside = lab == r
            sub = np.where(inside[:, None] & ~inside[None, :], Dall, np.inf)
            for f in np.argsort(sub, axis=None, kind="stable")[:merge_tries]:
                i, j = divmod(int(f), n)
                if np.isfinite(sub[i, j]):
                    tries.add((min(i, j), max(i, j)))
        tries = sorted(t for t in tries if t not in edge_chains)
        if not tries:
            return
        ta = [t[0] for t in tries]
        tb = [t[1] for t in tries]
        held, ch = sp.chains(U[ta], U[tb], step / 2.0, max_steps=4 * MAX_STEPS)
        joined = False
        for t in range(len(ta)):
            edge_chains[(ta[t], tb[t])] = ch[t] if held[t] else None
            if held[t]:
                joined |= uf.find(ta[t]) != uf.find(tb[t])
                uf.join(ta[t], tb[t])
        if not joined:
            return


def _distinct(sp: _Space, U: np.ndarray, tol: float) -> np.ndarray:
    """U without near-duplicates (first kept), deterministic."""
    if len(U) == 0:
        return U
    keep = []
    for i in range(len(U)):
        if not keep or sp.dist(U[keep], U[i]).min() > tol:
            keep.append(i)
    return U[keep]


def probe_angle(num: NumericKCM, sp: "_Space", comp: SampledComponent, columns: Tuple,
                values: np.ndarray, lo: float, hi: float, gap: float) -> List[np.ndarray]:
    """Continuation from the samples at the two ends of the gap (lo, hi) of the angle
    a(u) = u[plus] − u[minus] (None: the base's 0), pushed into the gap in steps of gap/2:
    the chains of points reached (empty when the gap is a real limit)."""
    ip, im = columns
    g = np.zeros(num.p)
    if ip is not None:
        g[ip] += 1.0
    if im is not None:
        g[im] -= 1.0

    def angle(U):
        a = (U[:, ip] if ip is not None else 0.0) - (U[:, im] if im is not None else 0.0)
        return np.broadcast_to(a, (len(U),))

    d_lo = np.abs(np.mod(values - lo + math.pi, TWO_PI) - math.pi)
    d_hi = np.abs(np.mod(values - hi + math.pi, TWO_PI) - math.pi)
    ends = [(int(np.argmin(d_lo)), +1.0), (int(np.argmin(d_hi)), -1.0)]
    width = np.mod(hi - lo, TWO_PI)
    out = []
    h = gap / 2.0
    for idx, direction in ends:
        u = comp.points[idx].copy()
        a0 = float(angle(u[None, :])[0])
        chain = [u.copy()]
        steps = int(math.ceil(width / 2.0 / h)) + 1
        for s in range(1, steps + 1):
            target = a0 + direction * h * s

            def extra(V, live, target=target):
                r = (angle(V) - target)[:, None]
                return r, np.broadcast_to(g, (len(V), 1, num.p))

            P, ok = project(sp.bk, u[None, :], sp.delta, sp.tol, maxit=15, extra=extra,
                            max_step=2 * h * sp.R)
            if not ok[0] or sp.dist(P[0], u) > 4 * h * max(1.0, np.abs(g).sum()):
                break
            u = P[0]
            chain.append(u.copy())
        if len(chain) > 1:
            out.append(np.array(chain))
    return out
