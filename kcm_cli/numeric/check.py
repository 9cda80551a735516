"""Design check: is a numeric design singular, and how far is it from a singular one?

`Mechanism` + `Analysis` (its Grashof-type conditions) + a design δ0 → `CheckResult`.
(Over 400 lines on purpose: the three steps below share the per-condition rows; the pieces
that stand alone live in distance.py, check_region.py, check_system.py and realise.py.)
`check_design` runs them: `_candidates` per condition, `_Verification`, `_condition_check`
per condition and `_result`.

1. **Candidates.** Every condition is evaluated at δ0 and the distance from δ0 to its zero
   set is computed in the scale-free metric of `numeric.distance` (lengths in their units,
   angle parameters modulo 2π weighed by L, the RMS of the design's lengths), respecting
   the declared assumptions (`positive` parameters stay ≥ 0):

   - factors g (on the condition when one vanishes): every factor's first-order distance
     |g(δ0)| / |∇g(δ0)|, then the exact one, min d(δ, δ0) subject to g(δ) = 0, for the
     `EXACT` nearest to first order (and any within `WITHIN` × the nearest);
   - `all_of` (simultaneous equations): the same with all equations at once, each split
     into its factors;
   - `system` (implicit): the unknowns fitted at δ0 (on it when the relative residual is
     ≤ 1e-9), else min over (δ, unknowns) with the system as constraints
     (`numeric.check_system`).

2. **Verification.** A condition's equations are necessary, not sufficient: a loop's factor
   vanishes also where the rest of the mechanism cannot close around the loop's singular
   configuration. So a candidate design counts only where it is *realised*: it has a
   configuration with F = 0 and a self-stress λ ≠ 0 (JFᵀλ = 0) supported exactly on the
   condition's support. Candidates are taken nearest first (a heap) until the nearest
   realised one is known:

   - a candidate on a factor with **regions** (`Condition.regions`: the rest must close in
     the branch's singular configuration) is decided by them (`numeric.check_region`):
     inside one, realised (its configuration then searched by `numeric.realise`, for the
     record); outside every one, not realised, and the nearest design on that factor
     *inside* a region joins the heap; undecided (an implicit part not solved), the
     numerical search decides;
   - any other candidate is searched (`numeric.realise`), up to `VERIFY` per condition.

   A condition farther than the nearest realised design is not verified (`realised` None),
   except on a factor with explicit regions: those decide its nearest candidate there too
   (`_Verification.settle`).

The margin is the distance to the nearest *verified* singular design (corank 1: the
corank-2 sets lie inside them); the design is singular when a realised candidate is within
the tolerance (1e-9 of the design's size in the metric). Every length ×1000 gives the same
verdicts and nearest conditions and the margin ×1000 (the metric, the residuals and every
solver tolerance are relative to L).
"""
from __future__ import annotations

import heapq
import itertools
import math
from dataclasses import dataclass, field, replace
from typing import Dict, List, Optional, Tuple

import numpy as np
import sympy

from kcm_cli.deadline import Deadline
from kcm_cli.singular.conditions import Analysis, Condition, SignedSum, Vanishes
from kcm_cli.io.design import resolve_design
from kcm_cli.io.model import Mechanism
from kcm_cli.io.printing import ordered_sstr
from kcm_cli.numeric.check_region import (ConditionRegions, SystemPart, decide,
                                          nearest_inside)
from kcm_cli.numeric.check_result import CheckResult, ConditionCheck, Nearest, search_note
from kcm_cli.numeric.check_system import check_system, pose_hint
from kcm_cli.numeric.distance import (Fn, Space, canonical, first_order, is_linear, nearest_on,
                                      signed_sum_fns, split_factors)
from kcm_cli.numeric.platform_check import double_root_candidates, double_root_of
from kcm_cli.numeric.work import Work

EXACT = 4  # factors per condition whose exact distance is computed (nearest first order)
WITHIN = 1.5  # ... and every curved factor within this × the nearest first-order distance
VERIFY = 3  # candidates per condition verified numerically, nearest first


# ------------------------------------------------------------------------- candidates


def _factor_candidates(cond: Condition, space: Space, by_name, work: Work
                       ) -> Tuple[List[Nearest], List, bool]:
    """The nearest design on each of the condition's most promising factors, nearest
    first, the function each is on, and whether every factor was looked at."""
    fns = _equations(cond, space, by_name)
    fos = [first_order(f, space.x0, space) for f in fns]
    order = sorted(range(len(fns)), key=lambda k: fos[k])
    lead = fos[order[0]] if order else math.inf
    chosen = [k for n, k in enumerate(order)
              if n < EXACT or (math.isfinite(lead) and fos[k] <= WITHIN * lead
                               and not is_linear(fns[k]))][:2 * EXACT]
    found = []
    done = True
    for n, k in enumerate(chosen):
        if n and work.stop():
            done = False
            break
        f = fns[k]
        val = f(space.x0)
        x = space.x0.copy() if val == 0 else nearest_on([f], space, work)
        if x is None:
            continue
        found.append((Nearest(cond.id, ordered_sstr(f.expr, space.names), space.distance(x),
                              space.as_dict(x), fos[k], val), f))
    found.sort(key=lambda c: c[0].distance)
    return [c for c, _ in found], [f for _, f in found], done


def signed_sum_of(cond: Condition, space: Space):
    """The condition's compact form when it is one signed sum ρ_0 ± ρ_1 ± … = rhs in the
    design alone (its zero set is the factors' zero set: the factors are its radicals
    multiplied out); None otherwise."""
    form = cond.compact_form
    parts = getattr(form, "parts", ()) if form is not None else ()
    if len(parts) != 1 or not isinstance(parts[0], SignedSum) or not parts[0].terms:
        return None
    known = set(s.name for s in space.params)
    exprs = list(parts[0].terms) + [parts[0].rhs]
    if any(s.name not in known for e in exprs for s in sympy.sympify(e).free_symbols):
        return None
    return parts[0]


def _equations(cond: Condition, space: Space, by_name) -> List:
    """The functions whose zeros make up the condition: the sign choices of its signed sum
    (evaluated in their ± form, radicals kept), else its factors."""
    ss = signed_sum_of(cond, space)
    if ss is not None:
        return signed_sum_fns([canonical(t, by_name) for t in ss.terms],
                              canonical(ss.rhs, by_name), space.params)
    return [Fn(canonical(g, by_name), space.params) for g in cond.factors]


def _simultaneous(cond: Condition, space: Space, by_name):
    """For each simultaneous equation, the functions one of which must vanish: from the
    compact parts when they are all signed sums and equations in the design (radicals kept
    in ± form), else from `all_of`, each split into its factors."""
    form = cond.compact_form
    parts = getattr(form, "parts", ()) if form is not None else ()
    known = set(s.name for s in space.params)

    def design_only(exprs):
        return all(s.name in known for e in exprs for s in sympy.sympify(e).free_symbols)

    if parts and all((isinstance(p, SignedSum) and p.terms
                      and design_only(list(p.terms) + [p.rhs]))
                     or (isinstance(p, Vanishes) and design_only([p.expr])) for p in parts):
        out = []
        for p in parts:
            if isinstance(p, SignedSum):
                out.append(signed_sum_fns([canonical(t, by_name) for t in p.terms],
                                          canonical(p.rhs, by_name), space.params))
            else:
                out.append([Fn(canonical(a, by_name), space.params)
                            for a in split_factors(p.expr)])
        return out
    return [[Fn(canonical(a, by_name), space.params) for a in split_factors(e)]
            for e in cond.all_of]


def _all_of_candidates(cond: Condition, space: Space, by_name, work: Work, top: int = 2,
                       max_combos: int = 16) -> Tuple[List[Nearest], bool]:
    """The nearest designs where all the condition's equations vanish at once."""
    # Each simultaneous equation may be a product; the set is the union over choices of one
    # factor per equation. Try the factors nearest to first order.
    choices = []
    for fs in _simultaneous(cond, space, by_name):
        if work.stop():
            return [], False
        fs.sort(key=lambda f: first_order(f, space.x0, space))
        choices.append(fs[:top])
    cands: List[Nearest] = []
    done = True
    for k, combo in enumerate(itertools.islice(itertools.product(*choices), max_combos)):
        if k and work.stop():
            done = False
            break
        x = nearest_on(list(combo), space, work)
        if x is None:
            continue
        text = "; ".join(ordered_sstr(f.expr, space.names) for f in combo)
        cands.append(Nearest(cond.id, text, space.distance(x), space.as_dict(x)))
    cands.sort(key=lambda c: c.distance)
    return cands, done


# ----------------------------------------------------------------------- verification


class Verifier:
    """`numeric.realise` on candidate designs, the numeric KCM made once (on first use)."""

    def __init__(self, mech: Mechanism, space: Space, work: Work, kcm=None):
        self.mech, self.space, self.work = mech, space, work
        self._kcm, self._num = kcm, None

    @property
    def num(self):
        if self._num is None:
            from kcm_cli.kinematics.kcm import compile_kcm
            from kcm_cli.numeric.lambdified import NumericKCM

            self._num = NumericKCM(self._kcm or compile_kcm(self.mech))
        return self._num

    def pose_names(self) -> Tuple[str, ...]:
        from kcm_cli.io.model import pose_names

        return tuple(n for link in self.mech.mobile_links for n in pose_names(link))

    def probe(self, cond: Condition, design: Dict[str, float]):
        """`realise` at a design given as {name: value}."""
        return self.realise(cond, Nearest(cond.id, "", 0.0, design))

    def realise(self, cond: Condition, cand: Nearest, hints=()):
        from kcm_cli.numeric.realise import realise

        delta = np.array([cand.design[n] for n in self.space.names])
        support = cond.support or tuple(sorted({j for loop in cond.loops for j in loop}))
        return realise(self.num, delta, support, self.space.L, work=self.work,
                       hints=[h for h in hints if h], angles=angle_relations(cond, cand.design))


def angle_relations(cond: Condition, design: Dict[str, float]):
    """The condition's angle relations at `design`: (link, other, offset, period) floats."""
    from kcm_cli.singular.conditions import AngleRelation

    subs = {sympy.Symbol(k, real=True): v for k, v in design.items()}
    out = []
    for rel in cond.pose_relations:
        if not isinstance(rel, AngleRelation):
            continue
        try:
            e = sympy.sympify(rel.offset)
            e = e.xreplace({s: sympy.Symbol(s.name, real=True) for s in e.free_symbols})
            off = complex(sympy.N(e.xreplace(subs)))
            per = float(sympy.N(rel.period))
        except (TypeError, ValueError):
            continue
        if abs(off.imag) < 1e-12 and math.isfinite(off.real):
            out.append((rel.link, rel.other, off.real, per))
    return out


def _verified(cand: Nearest, rz) -> Nearest:
    return replace(cand, realised=rz.found, residual=float(rz.residual),
                   sigma_min=None if math.isnan(rz.sigma) else float(rz.sigma),
                   pose=dict(rz.pose) if rz.found else {})


def _shorter(text: str, limit: int = 100) -> str:
    return text if len(text) <= limit else text[:limit - 1] + "…"


def _unrealised_note(cand: Nearest, rz, space: Space, region: str = "") -> str:
    """Why a candidate design is not singular: its region fails (`region` says how), or
    the numerical search `rz` found no singular configuration with the support's stress."""
    where = (f"at distance {cand.distance:.6g}" if cand.distance > space.tol
             else "at this design")
    base = (f"{_shorter(cand.factor)} = 0 holds {where}, but no configuration there has a "
            "self-stress on its support")
    if rz is None:
        return base + f": outside its region, the rest cannot close there ({region})"
    if region:
        base += f" (its region is undecided: {region}; the numerical search found none either)"
    if rz.rest_gap is not None and rz.rest_gap > 1e-6:
        return (base + f": in the support's singular configuration the rest cannot close "
                f"(joint {rz.gap_joint} misses by {rz.rest_gap * space.L:.3g}, "
                f"{rz.rest_gap:.3g} L)")
    if not rz.support_found:
        return base + " (no singular configuration of the support was reached)"
    return base + f" (best residual {rz.residual:.2g} L)"


# ------------------------------------------------------------------------------ check


def compact_parts(cond: Condition) -> Tuple[str, ...]:
    """The texts of the condition's compact parts (which hold together), then of its
    qualifiers."""
    form = cond.compact_form
    if form is None:
        return ()
    return (tuple(p.text() for p in form.parts)
            + tuple(w.text() for w in getattr(form, "where", ())))


@dataclass
class _Row:
    """One condition's candidates (nearest first) and what is known about them."""

    cond: Condition
    kind: str
    cands: List[Nearest]
    done: bool
    note: str
    hints: List[Dict[str, float]]
    fns: List = field(default_factory=list)  # the function each factor candidate is on
    regions: Optional[ConditionRegions] = None


def _candidates(cond: Condition, space: Space, by_name, work: Work, verifier: "Verifier",
                verify: bool) -> _Row:
    """Step 1 of the module docstring for one condition."""
    hints = []
    if cond.witness is not None and cond.witness.found:
        hints.append(dict(cond.witness.pose))
    if work.stop():
        return _Row(cond, "none", [], False, "not checked: the time budget ran out", hints)
    if double_root_of(cond) is not None:
        cands, done = double_root_candidates(cond, space, by_name, work, verifier.mech)
        note = search_note(done, cands[0] if cands else None,
                           "no real design with a double root was reached")
        return _Row(cond, "double_root", cands, done, note, hints)
    if cond.factors or signed_sum_of(cond, space) is not None:
        cands, fns, done = _factor_candidates(cond, space, by_name, work)
        note = search_note(done, cands[0] if cands else None,
                           "no real design on any factor was reached")
        regions = (ConditionRegions(cond, space, by_name, verifier.pose_names())
                   if verify and cond.regions else None)
        return _Row(cond, "factors", cands, done, note, hints, fns, regions)
    if cond.all_of:
        # corank ≥ 2 lies inside its loops' conditions: one combination is enough
        top = 2 if cond.corank == 1 or not verify else 1
        cands, done = _all_of_candidates(cond, space, by_name, work, top=top)
        note = search_note(done, cands[0] if cands else None,
                           "no real design on the simultaneous set was reached")
        return _Row(cond, "all_of", cands, done, note, hints)
    if cond.system is not None:
        cc, hint = check_system(cond, space, by_name, work,
                                pose_names=verifier.pose_names(), probe=verifier.probe)
        hints.insert(0, pose_hint(hint, verifier.pose_names()))
        cands = [cc.nearest] if cc.nearest is not None else []
        return _Row(cond, "system", cands, cc.complete, cc.note, hints)
    return _Row(cond, "none", [], True, "the condition has no equations to evaluate", hints)


class _Verification:
    """Step 2 of the module docstring: candidates verified nearest first (a heap), until
    the nearest realised corank-1 design is known. A factor candidate with regions is
    decided by them (no search); one outside them brings in the nearest design on its
    factor inside them. Others are searched numerically, `VERIFY` per condition."""

    def __init__(self, rows: List[_Row], space: Space, work: Work, verifier: "Verifier"):
        self.rows, self.space, self.work, self.verifier = rows, space, work, verifier
        self.realised: Dict[int, Nearest] = {}
        self.unrealised: Dict[int, Tuple[Nearest, str]] = {}
        self.tries: Dict[int, int] = {}
        self.inside = set()  # conditions whose best is a design moved inside its region
        self.complete = True
        self.margin = math.inf
        self.heap = []
        self.items = {}
        for n, row in enumerate(rows):
            for k, c in enumerate(row.cands):
                fn = row.fns[k] if k < len(row.fns) else None
                self._push(n, k, c, fn, inside=False)

    def _push(self, n, k, cand, fn, inside):
        heapq.heappush(self.heap, (cand.distance, n, k))
        self.items[(n, k)] = (cand, fn, inside)

    def _accept(self, n: int, cand: Nearest) -> None:
        self.realised[n] = cand
        if self.rows[n].cond.corank == 1:
            self.margin = min(self.margin, cand.distance)

    def _reject(self, n: int, cand: Nearest, note: str) -> None:
        if n not in self.unrealised:
            self.unrealised[n] = (cand, note)

    def run(self) -> "_Verification":
        while self.heap:
            dist, n, k = self.heap[0]
            row = self.rows[n]
            if n in self.realised or (row.cond.corank >= 2 and dist > self.space.tol):
                heapq.heappop(self.heap)  # corank ≥ 2: inside its loops' conditions,
                continue  # never nearer than they are
            if dist > self.margin and row.cond.corank == 1:
                break  # (left in the heap: `pending`)
            if self.work.stop():
                self.complete = False
                break
            heapq.heappop(self.heap)
            cand, fn, inside = self.items[(n, k)]
            if inside:
                self.inside.add(n)
            if cand.realised and not inside:
                self._accept(n, cand)
                continue
            regions = row.regions.at(fn, cand_x(self.space, cand)) if (
                row.regions and fn is not None) else []
            if regions:
                self._by_regions(n, k, cand, fn, inside, regions)
            else:
                self._by_search(n, cand, row)
        return self

    def _by_regions(self, n, k, cand, fn, inside, regions) -> None:
        row = self.rows[n]
        ok, why = (True, "") if inside else decide(regions, cand_x(self.space, cand),
                                                   self.work)
        if ok:
            rz = self.verifier.realise(row.cond, cand, row.hints)  # the configuration
            self._accept(n, _verified(cand, rz) if rz.found else replace(cand, realised=True))
            return
        if ok is None:  # an implicit part undecided: the numerical search decides
            self._by_search(n, cand, row, why)
        else:
            self._reject(n, replace(cand, realised=False),
                         _unrealised_note(cand, None, self.space, why))
        if inside or n in self.realised:
            return
        x = nearest_inside(fn, row.regions.of(fn), self.space, self.work,
                           at=cand_x(self.space, cand))
        if x is not None:
            y = x[0]
            # inside its region by construction: realised (its configuration not yet known)
            near = Nearest(cand.id, cand.factor, self.space.distance(y), self.space.as_dict(y),
                           realised=True)
            self._push(n, len(row.cands) + k, near, fn, inside=True)

    def settle(self) -> "_Verification":
        """After the margin is known: for a condition not reached, its nearest candidate on
        a factor with explicit regions is decided by them too (cheap, no search): inside,
        it is realised; outside, the nearest design on that factor inside its region
        replaces it. Candidates whose region needs an implicit solve stay unverified."""
        for n, row in enumerate(self.rows):
            if n in self.realised or not row.regions or self.pending(n, mark=False):
                continue
            left = sorted((d, k) for d, m, k in self.heap
                          if m == n and not self.items[(m, k)][2])
            if not left or self.work.stop():
                continue
            cand, fn, _ = self.items[(n, left[0][1])]
            regions = row.regions.at(fn, cand_x(self.space, cand)) if fn is not None else []
            if not regions or any(isinstance(p, SystemPart) for r in regions for p in r.parts):
                continue
            ok, why = decide(regions, cand_x(self.space, cand), self.work)
            if ok:
                self.realised[n] = replace(cand, realised=True)
                continue
            self._reject(n, replace(cand, realised=False),
                         _unrealised_note(cand, None, self.space, why))
            x = nearest_inside(fn, row.regions.of(fn), self.space, self.work,
                               at=cand_x(self.space, cand))
            if x is not None:
                y = x[0]
                self.realised[n] = Nearest(cand.id, cand.factor, self.space.distance(y),
                                           self.space.as_dict(y), realised=True)
                self.inside.add(n)
        return self

    def pending(self, n: int, mark: bool = True) -> Optional[Nearest]:
        """The nearest candidate of condition n left in the heap that its region verified
        (farther than the margin: its configuration not searched)."""
        left = [self.items[(m, k)][0] for _, m, k in self.heap
                if m == n and self.items[(m, k)][2]]
        if not left:
            return None
        if mark:
            self.inside.add(n)
        return min(left, key=lambda c: c.distance)

    def _by_search(self, n, cand, row, region: str = "") -> None:
        if self.tries.get(n, 0) >= VERIFY:
            return
        self.tries[n] = self.tries.get(n, 0) + 1
        rz = self.verifier.realise(row.cond, cand, ([cand.pose] if cand.pose else []) + row.hints)
        if rz.found:
            self._accept(n, _verified(cand, rz))
        else:
            self._reject(n, _verified(cand, rz), _unrealised_note(cand, rz, self.space, region))


def cand_x(space: Space, cand: Nearest) -> np.ndarray:
    """A candidate's design as a vector."""
    return np.array([cand.design[nm] for nm in space.names], float)


def _condition_check(row: _Row, best: Optional[Nearest], un, verify: bool, space: Space,
                     inside: bool = False) -> ConditionCheck:
    """Step 3: one condition's result from its verified (or unverified) nearest design
    (`inside`: a design moved inside its factor's region)."""
    cond = row.cond
    on = (best is not None and best.realised is not False and (best.realised or not verify)
          and best.distance <= space.tol)
    parts = [row.note] if row.note else []
    if un is not None:
        parts.append(un[1])
        if inside and best is not None:
            parts.append(f"the nearest design on {_shorter(best.factor)} = 0 inside its "
                         f"region is at distance {best.distance:.6g}")
        if best is None:
            parts.append("no verified singular design on it was reached"
                         + (f" within the first {VERIFY} candidates" if len(row.cands) > 1
                            else ""))
    return ConditionCheck(cond.id, cond.corank, row.kind, on, best, "; ".join(parts),
                          row.done, un[0] if un else None, compact_parts(cond))


def check_design(mech: Mechanism, analysis: Analysis, design: Optional[Dict] = None,
                 deadline: Optional[Deadline] = None, kcm=None, verify: bool = True
                 ) -> CheckResult:
    """Check the design (file values overridden by `design`, a {name: value} mapping)
    against every condition of `analysis`: the verdict, the margin to the nearest verified
    singular design, and each condition's nearest design (module docstring).

    `verify=False` skips the verification (every candidate counts, `realised` None, the
    regions are not read): the distance machinery alone, for conditions that are not a
    mechanism's.

    >>> from pathlib import Path
    >>> import kcm_cli
    >>> from kcm_cli.io.loader import load_mechanism
    >>> from kcm_cli.singular.analyse import analyse
    >>> mech = load_mechanism(Path(kcm_cli.__file__).parents[1] / "mechanisms" / "rrrp.yaml")
    >>> r = check_design(mech, analyse(mech), {"d0": 0.5, "l1": 2, "l2": 1.5, "d3": 1})
    >>> r.regular, r.nearest.factor, r.nearest.realised
    (False, 'd0 + l1 - l2 - d3', True)
    """
    x0 = resolve_design(mech, design).vector
    space = Space(mech, x0)
    by_name = {p.name: p.symbol for p in mech.parameters}
    work = Work(deadline)
    verifier = Verifier(mech, space, work, kcm)
    rows = [_candidates(cond, space, by_name, work, verifier, verify)
            for cond in analysis.conditions]
    ver = _Verification(rows, space, work, verifier)
    if verify:
        ver.run().settle()
    checks: List[ConditionCheck] = []
    for n, row in enumerate(rows):
        un = ver.unrealised.get(n)
        if n in ver.realised:
            best = ver.realised[n]
        elif ver.pending(n) is not None:
            best = ver.pending(n)
        elif row.cands and n not in ver.unrealised:
            best = row.cands[0]  # not verified: farther than the margin (or corank ≥ 2)
        else:
            best = None
        checks.append(_condition_check(row, best, un, verify, space, n in ver.inside))
    return _result(analysis, space, checks, x0, analysis.complete and ver.complete, verify)


def _result(analysis: Analysis, space: Space, checks: List[ConditionCheck], x0,
            complete: bool, verify: bool) -> CheckResult:
    """The verdict and margin from the per-condition checks."""
    notes: List[str] = list(analysis.notes)
    complete = complete and all(c.complete for c in checks)
    verified = [c for c in checks if c.nearest is not None
                and ((c.nearest.realised and c.corank == 1) or not verify)]
    verified.sort(key=lambda c: (c.nearest.distance, c.corank, c.id))
    nearest = verified[0].nearest if verified else None
    margin = nearest.distance if nearest else None
    regular = not any(c.on for c in checks)
    if margin is not None and margin <= space.tol:
        margin = 0.0
    if any(c.unrealised is not None and c.unrealised.distance <= space.tol for c in checks):
        notes.append("a condition's equations hold at this design, but it has no singular "
                     "configuration there (see the condition's note): regular")
    return CheckResult(analysis.mechanism, space.as_dict(x0), regular, margin, nearest,
                       tuple(checks), space.tol, complete, tuple(notes), space.L)
