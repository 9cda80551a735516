"""Design check: is a numeric design singular, and how far is it from a singular one?

`Mechanism` + `Analysis` (its Grashof-type conditions) + a design δ0 → `CheckResult`.
(One module over 400 lines on purpose: the candidate, verification and margin steps below
share one per-condition loop; the pieces that stand alone live in distance.py,
check_system.py and realise.py.)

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
   condition's support (`numeric.realise`; an explicit `region` of the condition, when the
   analysis gives one, is evaluated instead). Candidates are verified nearest first, up to
   `VERIFY` per condition, until the nearest realised one is known; a condition farther than
   that is not verified (`realised` None).

The margin is the distance to the nearest *verified* singular design (corank 1: the
corank-2 sets lie inside them); the design is singular when a realised candidate is within
the tolerance (1e-9 of the design's size in the metric). Every length ×1000 gives the same
verdicts and nearest conditions and the margin ×1000 (the metric, the residuals and every
solver tolerance are relative to L).
"""
from __future__ import annotations

import itertools
import math
from typing import Dict, List, Optional, Tuple

import numpy as np
import sympy

from kcm_cli.deadline import Deadline
from kcm_cli.singular.conditions import Analysis, Condition, SignedSum, Vanishes
from kcm_cli.io.design import resolve_design
from kcm_cli.io.model import Mechanism
from kcm_cli.io.printing import ordered_sstr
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
                       ) -> Tuple[List[Nearest], bool]:
    """The nearest design on each of the condition's most promising factors, nearest
    first; and whether every factor was looked at."""
    fns = _equations(cond, space, by_name)
    fos = [first_order(f, space.x0, space) for f in fns]
    order = sorted(range(len(fns)), key=lambda k: fos[k])
    lead = fos[order[0]] if order else math.inf
    chosen = [k for n, k in enumerate(order)
              if n < EXACT or (math.isfinite(lead) and fos[k] <= WITHIN * lead
                               and not is_linear(fns[k]))][:2 * EXACT]
    cands: List[Nearest] = []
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
        cands.append(Nearest(cond.id, ordered_sstr(f.expr, space.names), space.distance(x),
                             space.as_dict(x), fos[k], val))
    cands.sort(key=lambda c: c.distance)
    return cands, done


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


def region_holds(cond: Condition, design: Dict[str, float]) -> Optional[bool]:
    """The condition's explicit `region` (when the analysis states one) at `design`: True
    inside, False outside, None when there is none or its form is not one evaluated here
    (a sequence of sympy relations in the design, or objects with `holds(design)`)."""
    region = getattr(cond, "region", None)
    if not region:
        return None
    items = region if isinstance(region, (list, tuple)) else (region,)
    subs = {sympy.Symbol(k, real=True): v for k, v in design.items()}
    for item in items:
        if hasattr(item, "holds"):
            ok = item.holds(design)
        elif isinstance(item, sympy.Basic) and getattr(item, "is_Relational", False):
            named = item.xreplace({s: sympy.Symbol(s.name, real=True) for s in item.free_symbols})
            value = named.xreplace(subs)
            if value.free_symbols:
                return None
            lhs, rhs = (float(sympy.N(value.lhs)), float(sympy.N(value.rhs)))
            tol = 1e-9 * max(1.0, abs(lhs), abs(rhs))
            ok = bool(sympy.Rel(lhs, rhs, value.rel_op)) or abs(lhs - rhs) <= tol
        else:
            return None
        if ok is None:
            return None
        if not ok:
            return False
    return True


def _verified(cand: Nearest, rz) -> Nearest:
    from dataclasses import replace

    return replace(cand, realised=rz.found, residual=float(rz.residual),
                   sigma_min=None if math.isnan(rz.sigma) else float(rz.sigma),
                   pose=dict(rz.pose) if rz.found else {})


def _shorter(text: str, limit: int = 100) -> str:
    return text if len(text) <= limit else text[:limit - 1] + "…"


def _unrealised_note(cand: Nearest, rz, space: Space) -> str:
    where = (f"at distance {cand.distance:.6g}" if cand.distance > space.tol
             else "at this design")
    base = (f"{_shorter(cand.factor)} = 0 holds {where}, but no configuration there has a "
            "self-stress on its support")
    if rz is None:
        return base + " (outside the condition's region)"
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



def check_design(mech: Mechanism, analysis: Analysis, design: Optional[Dict] = None,
                 deadline: Optional[Deadline] = None, kcm=None, verify: bool = True
                 ) -> CheckResult:
    """Check the design (file values overridden by `design`, a {name: value} mapping)
    against every condition of `analysis`: the verdict, the margin to the nearest verified
    singular design, and each condition's nearest design (module docstring).

    `verify=False` skips the numerical verification (every candidate counts, `realised`
    None): the distance machinery alone, for conditions that are not a mechanism's.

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
    notes: List[str] = list(analysis.notes)
    complete = analysis.complete
    work = Work(deadline)
    verifier = Verifier(mech, space, work, kcm)

    # 1. Candidates, per condition.
    rows = []  # (cond, kind, candidates, done, note, hints)
    for cond in analysis.conditions:
        hints = []
        if cond.witness is not None and cond.witness.found:
            hints.append(dict(cond.witness.pose))
        if work.stop():
            rows.append((cond, "none", [], False, "not checked: the time budget ran out", hints))
        elif double_root_of(cond) is not None:
            cands, done = double_root_candidates(cond, space, by_name, work, mech)
            note = search_note(done, cands[0] if cands else None,
                               "no real design with a double root was reached")
            rows.append((cond, "double_root", cands, done, note, hints))
        elif cond.factors or signed_sum_of(cond, space) is not None:
            cands, done = _factor_candidates(cond, space, by_name, work)
            note = search_note(done, cands[0] if cands else None,
                               "no real design on any factor was reached")
            rows.append((cond, "factors", cands, done, note, hints))
        elif cond.all_of:
            # corank ≥ 2 lies inside its loops' conditions: one combination is enough
            top = 2 if cond.corank == 1 or not verify else 1
            cands, done = _all_of_candidates(cond, space, by_name, work, top=top)
            note = search_note(done, cands[0] if cands else None,
                               "no real design on the simultaneous set was reached")
            rows.append((cond, "all_of", cands, done, note, hints))
        elif cond.system is not None:
            cc, hint = check_system(cond, space, by_name, work,
                                    pose_names=verifier.pose_names(), probe=verifier.probe)
            hints.insert(0, pose_hint(hint, verifier.pose_names()))
            cands = [cc.nearest] if cc.nearest is not None else []
            rows.append((cond, "system", cands, cc.complete, cc.note, hints))
        else:
            rows.append((cond, "none", [], True, "the condition has no equations to evaluate",
                         hints))

    # 2. Verification, nearest candidates first, until the nearest realised one is known.
    realised: Dict[int, Nearest] = {}
    unrealised: Dict[int, Tuple[Nearest, str]] = {}
    queue = sorted(((c.distance, n, k) for n, (cond, _, cands, _, _, _) in enumerate(rows)
                    for k, c in enumerate(cands[:VERIFY])), key=lambda t: (t[0], t[1], t[2]))
    margin = math.inf
    for dist, n, k in (queue if verify else ()):
        cond, _, cands, _, _, hints = rows[n]
        if n in realised:
            continue
        if cond.corank >= 2 and dist > space.tol:
            continue  # inside its loops' conditions: never nearer than they are
        if dist > margin and cond.corank == 1:
            break
        if work.stop():
            complete = False
            break
        cand = cands[k]
        if cand.realised:
            realised[n] = cand
            if cond.corank == 1:
                margin = min(margin, dist)
            continue
        inside = region_holds(cond, cand.design)
        if inside is False:
            if n not in unrealised:
                unrealised[n] = (cand, _unrealised_note(cand, None, space))
            continue
        if inside:
            from dataclasses import replace

            realised[n] = replace(cand, realised=True)
            if cond.corank == 1:
                margin = min(margin, dist)
            continue
        rz = verifier.realise(cond, cand, ([cand.pose] if cand.pose else []) + hints)
        if rz.found:
            realised[n] = _verified(cand, rz)
            if cond.corank == 1:
                margin = min(margin, dist)
        elif n not in unrealised:
            unrealised[n] = (_verified(cand, rz), _unrealised_note(cand, rz, space))

    # 3. The per-condition results.
    checks: List[ConditionCheck] = []
    for n, (cond, kind, cands, done, note, _) in enumerate(rows):
        un = unrealised.get(n)
        if n in realised:
            best = realised[n]
        elif cands and n not in unrealised:
            best = cands[0]  # not verified: farther than the margin (or corank ≥ 2)
        else:
            best = None
        on = (best is not None and best.realised is not False and (best.realised or not verify)
              and best.distance <= space.tol)
        parts = [note] if note else []
        if un is not None:
            parts.append(un[1])
            if best is None:
                parts.append("no verified singular design on it was reached"
                             + (f" within the first {VERIFY} candidates" if len(cands) > 1
                                else ""))
        checks.append(ConditionCheck(cond.id, cond.corank, kind, on, best, "; ".join(parts),
                                     done, un[0] if un else None, compact_parts(cond)))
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
