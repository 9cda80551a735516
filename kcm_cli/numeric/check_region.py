"""Where a condition's factor is realised: its regions (`singular/regions.py`) as numbers.

A factor with regions (`Condition.regions`, one `Region` per branch, i.e. sign choice) is
realised on a design only where one of its regions holds: in the singular configuration
that branch fixes, the unloaded rest of the mechanism closes. Without regions a factor is
not restricted by them (`kcm check` then verifies numerically, `numeric.realise`).

- **Explicit parts** (`Closes`): the polygon of a chain's sides (its arms and the span of
  its ends, expressions in the design) exists — every side at most the sum of the others —
  or, for a chain of at most one link, span = arm. Decided with a relative tolerance:
  `TOL` × max(Σ sides, L) (L the design's length scale), so every length ×1000 gives the
  same decision.
- **Implicit parts** (`System`: the rest's joint equations with the branch's loop placed,
  in the unknowns of what stays free): least squares from seeded starts, translations in
  units of L, each equation divided by its gradient (`numeric.check_system`); the part
  holds when a real solution with relative residual ≤ `check_system.ON` is found, and is
  *undecided* (None) otherwise: a failed solve is not a proof that none exists.

`nearest_inside` finds the design nearest to δ0 on a factor *inside* one of its regions:
the nearest design on the factor (and the region's equations) when the region holds
there, else the nearest with one inequality of the region active (each tried, then pairs),
kept only where the whole region holds; an implicit part joins the search as constraints
over (δ, its unknowns).
"""
from __future__ import annotations

import itertools
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.numeric.distance import Fn, Space, canonical, nearest_on
from kcm_cli.numeric.work import Work
from kcm_cli.singular.conditions import Closes, Condition, Region, System

TOL = 1e-9  # relative tolerance of an explicit region part (of max(Σ sides, L))
BRANCH = 1e-7  # a branch vanishes at a candidate when it is this close (× the design size)


class RegionPart:
    """One `Closes` part as numbers: its sides (span first, then the arms) at a design."""

    def __init__(self, part: Closes, space: Space, by_name):
        self.part = part
        self.space = space
        sides = [canonical(part.span, by_name)] + [canonical(a, by_name) for a in part.arms]
        self._sides = sympy.lambdify([list(space.params)], sides, modules="numpy")
        self.by_name = by_name
        self._fns = None

    def sides(self, x) -> np.ndarray:
        with np.errstate(all="ignore"):
            v = [complex(s) for s in self._sides(np.asarray(x, float))]
        return np.array([a.real if abs(a.imag) <= 1e-12 * max(1.0, abs(a.real)) else math.nan
                         for a in v])

    def fns(self) -> List[Fn]:
        """The part as functions: its equation (one), or its inequalities (each ≥ 0)."""
        if self._fns is None:
            p = self.part
            exprs = [p.equation] if p.equation is not None else list(p.inequalities())
            self._fns = [Fn(canonical(e, self.by_name), self.space.params) for e in exprs]
        return self._fns

    def decide(self, x) -> Tuple[Optional[bool], str]:
        """(holds, why not) at the design x (None: the sides are not real there)."""
        s = self.sides(x)
        if not np.all(np.isfinite(s)):
            return None, "its sides are not real at this design"
        tol = TOL * max(float(np.sum(np.abs(s))), self.space.L)
        chain = "–".join(self.part.joints)
        span = f"|{self.part.joints[0]} {self.part.joints[-1]}|"
        if len(s) <= 2:  # span = arm (or span = 0)
            arm = s[1] if len(s) == 2 else 0.0
            if abs(s[0] - arm) <= tol:
                return True, ""
            what = "link" if len(s) == 2 else "joint"
            return False, (f"the {what} {chain} does not reach: {span} = {s[0]:.6g}, "
                           f"not {arm:.6g}")
        total = float(np.sum(s))
        k = int(np.argmax(s))
        if total - 2 * s[k] >= -tol:
            return True, ""
        if len(s) == 3 and k == 0:
            return False, (f"the dyad {chain} cannot close: {span} = {s[0]:.6g} > "
                           f"{s[1] + s[2]:.6g}, the sum of its arms")
        if len(s) == 3:
            return False, (f"the dyad {chain} cannot close: {span} = {s[0]:.6g} < "
                           f"{abs(s[1] - s[2]):.6g}, the difference of its arms")
        return False, (f"the chain {chain} cannot close: a side of {s[k]:.6g} is longer than "
                       f"the others together ({total - s[k]:.6g})")


class SystemPart:
    """One `System` part (the rest's closure, implicit) as numbers."""

    def __init__(self, part: System, space: Space, by_name, pose_names: Sequence[str]):
        from kcm_cli.numeric.check_system import SystemProblem

        names = set(pose_names) | {"x_loop", "y_loop"}
        self.part = part
        self.problem = SystemProblem(part, space, by_name, Work(), names,
                                     angles=("theta_", "phi_"))
        self.space = space

    def decide(self, x, work: Work, starts: int = 12) -> Tuple[Optional[bool], str]:
        """True when a real solution is found at the design x; None (undecided) when not."""
        from kcm_cli.numeric.check_system import ON, fit_at, seeded_starts

        z, r = fit_at(self.problem, self.space.xi_of(x), seeded_starts(self.problem, starts),
                      work)
        if z is not None and r <= ON:
            return True, ""
        return None, (f"its implicit part ({len(self.part.equations)} equations in "
                      f"{len(self.part.unknowns)} unknowns) was not solved there (best "
                      f"relative residual {r:.2g})")


class RegionNum:
    """One `Region` as numbers: its branch and its parts, built on first use."""

    def __init__(self, region: Region, space: Space, by_name, pose_names=()):
        self.region = region
        self.space, self.by_name, self.pose_names = space, by_name, tuple(pose_names)
        self._branch = None
        self._parts = None

    @property
    def branch(self) -> Fn:
        if self._branch is None:
            self._branch = Fn(canonical(self.region.branch, self.by_name), self.space.params)
        return self._branch

    @property
    def parts(self):
        if self._parts is None:
            self._parts = [RegionPart(p, self.space, self.by_name) if isinstance(p, Closes)
                           else SystemPart(p, self.space, self.by_name, self.pose_names)
                           for p in self.region.parts]
        return self._parts

    def explicit(self) -> List[RegionPart]:
        return [p for p in self.parts if isinstance(p, RegionPart)]

    def decide(self, x, work: Work) -> Tuple[Optional[bool], str]:
        """(holds, why not): False as soon as an explicit part fails; None when only an
        implicit part is left undecided."""
        undecided = ""
        for p in sorted(self.parts, key=lambda q: isinstance(q, SystemPart)):
            ok, why = p.decide(x, work) if isinstance(p, SystemPart) else p.decide(x)
            if ok is False:
                return False, why
            if ok is None:
                undecided = undecided or why
        return (None, undecided) if undecided else (True, "")


class ConditionRegions:
    """The regions of one condition, matched to the functions `kcm check` evaluates."""

    def __init__(self, cond: Condition, space: Space, by_name, pose_names=()):
        self.space = space
        regs = [r for r in cond.regions if r.factor is not None]
        self.regions = [RegionNum(r, space, by_name, pose_names) for r in regs]
        self._keys = None
        if regs:
            exprs = ([canonical(r.factor, by_name) for r in regs]
                     + [canonical(r.branch, by_name) for r in regs])
            f = sympy.lambdify([list(space.params)], exprs, modules="numpy")
            self._points = _probe_points(space)
            with np.errstate(all="ignore"):
                vals = np.array([[complex(v) for v in f(p)] for p in self._points])
            self._factor_vals = vals[:, :len(regs)]
            self._branch_vals = vals[:, len(regs):]

    def __bool__(self) -> bool:
        return bool(self.regions)

    def of(self, fn) -> List[RegionNum]:
        """The regions of the factor (or the branch) `fn` stands for: those whose factor,
        or whose branch, equals ±fn (compared at seeded designs)."""
        if not self.regions:
            return []
        with np.errstate(all="ignore"):
            g = np.array([complex(fn(p)) for p in self._points])
        out = []
        for k, r in enumerate(self.regions):
            if _same_up_to_sign(g, self._factor_vals[:, k]) or \
                    _same_up_to_sign(g, self._branch_vals[:, k]):
                out.append(r)
        return out

    def at(self, fn, x) -> List[RegionNum]:
        """The regions of `fn` whose branch vanishes at its design x (all of them when none
        seems to: a factor of several branches is realised where the vanishing one is)."""
        regs = self.of(fn)
        if len(regs) <= 1:
            return regs
        from kcm_cli.numeric.distance import first_order

        near = [r for r in regs if first_order(r.branch, x, self.space)
                <= BRANCH * self.space.size]
        return near or regs


def _probe_points(space: Space) -> List[np.ndarray]:
    rng = np.random.default_rng(7)
    base = np.where(space.x0 == 0, space.L, space.x0)
    return [base * (1.0 + 0.3 * rng.uniform(0.1, 1.0, len(base))) for _ in range(2)]


def _same_up_to_sign(a: np.ndarray, b: np.ndarray) -> bool:
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        return False
    scale = np.abs(a) + np.abs(b)
    if np.all(scale == 0):
        return True
    tol = 1e-9 * np.maximum(scale, 1e-300)
    return bool(np.all(np.abs(a - b) <= tol) or np.all(np.abs(a + b) <= tol))


def decide(regions: Sequence[RegionNum], x, work: Work) -> Tuple[Optional[bool], str]:
    """Whether one of `regions` holds at x (True), none can (False, with the reason of the
    first), or it could not be decided (None: an implicit part was not solved)."""
    whys, undecided = [], False
    for r in regions:
        ok, why = r.decide(x, work)
        if ok:
            return True, ""
        undecided = undecided or ok is None
        whys.append(why)
    return (None if undecided else False), whys[0] if whys else ""


def nearest_inside(fn, regions: Sequence[RegionNum], space: Space, work: Work, at=None,
                   pairs: bool = True) -> Optional[Tuple[np.ndarray, RegionNum]]:
    """The design nearest δ0 on {fn = 0} inside one of `regions` (module docstring), with
    the region it is in; None when no such design was reached. `at` is the nearest design
    on fn alone (when known)."""
    best, best_d = None, math.inf
    for r in regions:
        if work.stop():
            break
        found = _inside_one(fn, r, space, work, at, pairs)
        if found is not None:
            d = space.distance(found)
            if d < best_d:
                best, best_d = (found, r), d
    return best


def _inside_one(fn, r: RegionNum, space: Space, work: Work, at, pairs: bool):
    parts = r.explicit()
    eqs = [fn] + [f for p in parts if p.part.equation is not None for f in p.fns()]
    ineqs = [f for p in parts if p.part.equation is None for f in p.fns()]
    implicit = [p for p in r.parts if isinstance(p, SystemPart)]
    base = at if (at is not None and len(eqs) == 1) else nearest_on(eqs, space, work)

    def inside(x) -> bool:
        ok, _ = r.decide(x, work)
        return ok is True

    if base is not None and inside(base):
        return base
    cands = []
    # One inequality active: those violated at the nearest design on the factor first (the
    # constrained nearest has one of them active); the others only when none of those gave
    # a design inside; pairs only when no single one did.
    if base is not None:
        violated = [f for f in ineqs if f(base) < 0]
        ineqs = violated + [f for f in ineqs if not f(base) < 0]
    else:
        violated = []
    active = [(f,) for f in ineqs]
    if pairs:
        active += list(itertools.combinations(ineqs, 2))
    for k, extra in enumerate(active):
        if cands and (len(extra) == 2 or extra[0] not in violated):
            break
        if k and work.stop():
            break
        x = nearest_on(eqs + list(extra), space, work)
        if x is not None and inside(x):
            cands.append(x)
    if not cands and implicit and base is not None:
        x = _with_system(eqs, ineqs, implicit, space, base, work)
        if x is not None and inside(x):
            cands.append(x)
    if not cands:
        return None
    return min(cands, key=space.distance)


def _fits(implicit, xi, work: Work) -> Optional[List[np.ndarray]]:
    """Each implicit part's unknowns fitted at the design ξ (its equations normalised
    there), or None when one has no fit."""
    from kcm_cli.numeric.check_system import fit_at, seeded_starts

    zs = []
    for p in implicit:
        z, _ = fit_at(p.problem, xi, seeded_starts(p.problem, 12), work)
        if z is None:
            return None
        zs.append(z)
        p.problem.normalise_at(np.concatenate([xi, z]))
    return zs


def _with_system(eqs, ineqs, implicit, space: Space, start, work: Work):
    """min d(δ, δ0) over (δ, the implicit parts' unknowns) with the factor, the equations
    and the systems = 0 and the inequalities ≥ 0 (SLSQP, scaled), from `start` and the
    parts' fits there."""
    from scipy.optimize import minimize

    from kcm_cli.numeric.distance import Scaled

    sc_eq, sc_in = Scaled(eqs, space), (Scaled(ineqs, space) if ineqs else None)
    n = len(space.x0)
    xi_start = space.xi_of(start)
    zs = _fits(implicit, xi_start, work)
    if zs is None:
        return None
    cut = np.cumsum([n] + [p.problem.m for p in implicit])

    def split(w):
        return [w[a:b] for a, b in zip(cut[:-1], cut[1:])]

    def eq(w):
        xi = w[:n]
        return np.concatenate([sc_eq.r(xi)] + [p.problem.res(np.concatenate([xi, z]))
                                              for p, z in zip(implicit, split(w))])

    def eq_jac(w):
        xi = w[:n]
        rows = [np.hstack([sc_eq.jac(xi), np.zeros((len(eqs), len(w) - n))])]
        for k, (p, z) in enumerate(zip(implicit, split(w))):
            J = p.problem.jac(np.concatenate([xi, z]))
            block = np.zeros((J.shape[0], len(w)))
            block[:, :n] = J[:, :n]
            block[:, cut[k]:cut[k + 1]] = J[:, n:]
            rows.append(block)
        return np.vstack(rows)

    cons = [{"type": "eq", "fun": eq, "jac": eq_jac}]
    if sc_in is not None:
        cons.append({"type": "ineq", "fun": lambda w: sc_in.r(w[:n]),
                     "jac": lambda w: np.hstack([sc_in.jac(w[:n]),
                                                 np.zeros((len(ineqs), len(w) - n))])})
    xi0 = space.xi0
    w0 = np.concatenate([xi_start] + zs)
    bounds = space.bounds + [(None, None)] * (len(w0) - n)
    with np.errstate(all="ignore"):
        sol = minimize(lambda w: float((w[:n] - xi0) @ (w[:n] - xi0)), w0,
                       jac=lambda w: np.concatenate([2 * (w[:n] - xi0), np.zeros(len(w) - n)]),
                       method="SLSQP", bounds=bounds, constraints=cons,
                       options={"maxiter": 150, "ftol": 1e-16})
    r = eq(sol.x)
    if not np.all(np.isfinite(r)) or np.max(np.abs(r), initial=0.0) > 1e-9:
        return None
    return space.wrapped(space.x_of(sol.x[:n]))
