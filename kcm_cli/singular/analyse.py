"""The singular set Σ of the KCM on the C-space and its Grashof-type conditions (Secs. 3–5).

The cokernel of JF at a singular point is a self-stress (λᵀ JF = 0: joint reactions in
equilibrium on every mobile link). `analyse` enumerates where one can live (`supports`),
derives for each support its pose relations and its condition on the design by statics
(`components`: one ± sum per loop, a chain system where several loops meet), and combines
loops loaded at once into corank-2 conditions (`corank2`, Eq. 20). Purely symbolic:
numeric witnesses are attached afterwards by `kcm_cli.numeric.witness`.
"""
from __future__ import annotations

from dataclasses import replace
from typing import List, Optional, Sequence

import sympy

from kcm_cli.deadline import Deadline, OutOfTime, as_deadline
from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.kcm import KCM, compile_kcm
from kcm_cli.singular.chains import ChainCache
from kcm_cli.singular.components import loop_condition, multi_condition
from kcm_cli.singular.conditions import Analysis, Condition, SignedSum, Vanishes
from kcm_cli.singular.corank2 import (Loaded, corank2_conditions, disjoint_pairs,
                                      disjoint_triples)
from kcm_cli.singular.factors import sign_key
from kcm_cli.singular.statics import loop_statics
from kcm_cli.singular.supports import Support, search_supports, walk_loop


class PartialAnalysis(OutOfTime):
    """The budget ran out; `analysis` holds what was finished (exit status 3)."""

    def __init__(self, analysis: Analysis, where: str):
        super().__init__(where)
        self.analysis = analysis


def unfinished(analysis: Analysis, where: str) -> PartialAnalysis:
    """`analysis` marked as cut short while working on `where`."""
    return PartialAnalysis(replace(analysis, notes=analysis.notes + (f"unfinished: {where}",),
                                   complete=False), where)


def _crosscheck(kcm: KCM, conditions: Sequence[Condition], budget: Deadline) -> str:
    """Compare the corank-1 factors with a Gröbner elimination of the reduced system."""
    from kcm_cli.kinematics.reduction import reduce_kcm
    from kcm_cli.singular.crosscheck import agrees, eliminate

    first = [c for c in conditions if c.corank == 1]
    if any(not c.factors for c in first):
        return "Gröbner cross-check skipped: some conditions are implicit or simultaneous"
    seconds = max(1.0, min(60.0, budget.left()))
    e = eliminate(reduce_kcm(kcm), timeout=seconds)
    if e is None:
        return f"Gröbner cross-check: the elimination did not finish in {seconds:.0f} s"
    missing, extra = agrees(e, [f for c in first for f in list(c.factors) + [d for d, _ in c.dropped]])
    if not missing and not extra:
        return (f"Gröbner cross-check: eliminating the pose parameters from the reduced system "
                f"gives the same {len(e.factors)} factors ({e.seconds:.2f} s)")
    return ("Gröbner cross-check DISAGREES: elimination also has "
            + (", ".join(sympy.sstr(f) for f in missing) or "nothing more")
            + "; statics also has " + (", ".join(sympy.sstr(f) for f in extra) or "nothing more"))


def _design_key(c: Condition):
    """Conditions with this key have the same factors: the same parts, each term or
    expression up to sign, in the same order."""
    parts = []
    for p in c.compact_form.parts:
        if isinstance(p, SignedSum):
            parts.append(("±", tuple(sign_key(t) for t in p.terms), sign_key(p.rhs)))
        elif isinstance(p, Vanishes):
            parts.append(("=0", sign_key(p.expr)))
        else:
            parts.append(p)
    return tuple(parts), c.compact_form.where


def _without_repeats(conditions: List[Condition], notes: List[str]) -> List[Condition]:
    """A component whose design condition repeats an earlier one (smaller support) adds
    nothing to the union of corank-1 conditions."""
    seen = {}
    out = []
    for c in conditions:
        key = _design_key(c) if c.factors else None
        if key is not None and key in seen:
            notes.append(f"{c.id} has the same condition as {seen[key]}: listed once")
            continue
        if key is not None:
            seen[key] = c.id
        out.append(c)
    return out


def _corank1(mech: Mechanism, kcm: KCM, sups: Sequence[Support], budget: Deadline,
             conditions: List[Condition], loops: List[Loaded], notes: List[str],
             overconstrained: bool = False, over=frozenset(), pruned: int = 0,
             expand: bool = False, supports_of: Optional[dict] = None) -> None:
    """One condition per support, appended to `conditions` as it is found (so that a
    partial analysis keeps it); loaded loops also to `loops`, for corank 2."""
    skipped: List[str] = []
    overloaded: List[str] = []
    cache = ChainCache()  # each chain's work, shared by the supports of this analysis
    for s in sups:
        walk = walk_loop(s, mech.base)
        budget.check("loop " + "-".join(walk.joints) if walk else "support " + "-".join(s.joints))
        if s in over and (walk is None or not overconstrained):
            # Counting, before any symbolic work: the rest puts more equations on the
            # support's singular configurations than they have freedom, so its designs have
            # codimension ≥ 2 (a random line of designs misses them); derived only on request
            # (single loops, `overconstrained=True`).
            skipped.append("-".join(s.joints))
            continue
        if walk is None:
            cond, _ = multi_condition(mech, kcm, s, budget, cache)
            conditions.append(cond)
            if supports_of is not None:
                supports_of[cond.id] = s
            continue
        ls = loop_statics(mech, walk, kcm.pose, budget, expand)
        cond, why = loop_condition(mech, kcm, s, ls)
        if cond is None:
            notes.append(why)
            continue
        if cond.codimension <= kcm.p - kcm.c + 1:
            loops.append((s, ls, cond))
            if supports_of is not None:
                supports_of[cond.id] = s
        else:
            # Already of design codimension ≥ 2 (the rest over-constrains the loop): loaded
            # together with another loop it would be ≥ 3; not combined, to keep the corank-2
            # enumeration growing with the answer.
            overloaded.append(cond.id)
        conditions.append(cond)
    if overloaded:
        notes.append(f"{len(overloaded)} loop(s) over-constrained by the rest (design "
                     "codimension ≥ 2) not combined into corank-2 conditions")
    if skipped:
        notes.append(f"{len(skipped)} support(s) over-constrained by the unloaded rest (by "
                     "counting: designs of codimension 2 or more) not derived: "
                     + "; ".join(skipped[:6]) + ("; …" if len(skipped) > 6 else ""))
    if pruned:
        notes.append(f"{pruned} partial support(s) not grown further: by counting, every "
                     "support containing one is over-constrained by the unloaded rest")


def _closing_notes(kcm: KCM, sups, conditions, complete: bool = True) -> List[str]:
    notes = []
    if not sups and complete:
        notes.append("no loop can carry a self-stress: the C-space is never singular")
    if kcm.c == kcm.p:
        notes.append("a structure (μ = 0): its configurations are isolated points, singular "
                     "where a listed condition holds")
    if kcm.c > kcm.p:
        notes.append(f"over-constrained: c = {kcm.c} > p = {kcm.p}, so JF has corank at least "
                     f"{kcm.c - kcm.p} everywhere: every configuration, where the mechanism "
                     "assembles, is singular")
    elif sups and not conditions and complete:
        notes.append("no design of this family has a singular C-space")
    return notes


def analyse(mech: Mechanism, kcm: Optional[KCM] = None, deadline: Optional[Deadline] = None,
            crosscheck: bool = False, overconstrained: bool = False,
            expand: bool = False) -> Analysis:
    r"""Every component of Σ with its Grashof-type condition.

    Parameters
    ----------
    mech : Mechanism
        A loaded mechanism.
    kcm : KCM, optional
        Its compiled KCM (compiled here when not given).
    deadline : Deadline, optional
        The time budget; when it passes, `PartialAnalysis` is raised with what was
        finished.
    crosscheck : bool
        Also eliminate the pose parameters by a Gröbner basis and compare (a note).
    overconstrained : bool
        Also derive single loops that the unloaded rest over-constrains (designs of
        codimension ≥ 2, found by counting; by default listed in a note only).
    expand : bool
        Multiply out every condition with square-root arms into a polynomial, whatever
        its size (by default only within `factors.EXPAND_BUDGET` characters; beyond, the
        ± form with each root positive).

    Returns
    -------
    Analysis
        The conditions, in the order of their supports, then the corank-2 ones.

    Examples
    --------
    >>> from kcm_cli.io.loader import load_mechanism_text
    >>> fourbar = load_mechanism_text(
    ...     "name: 4R\nparameters: {a: {positive: true}, b: {positive: true},"
    ...     " c: {positive: true}, g: {positive: true}}\n"
    ...     "links: [ground, crank, coupler, rocker]\nbase: ground\njoints:\n"
    ...     "  - {type: R, links: [ground, crank], points: [[0, 0], [0, 0]]}\n"
    ...     "  - {type: R, links: [crank, coupler], points: [[a, 0], [0, 0]]}\n"
    ...     "  - {type: R, links: [coupler, rocker], points: [[b, 0], [c, 0]]}\n"
    ...     "  - {type: R, links: [rocker, ground], points: [[0, 0], [g, 0]]}\n")
    >>> [c.compact for c in analyse(fourbar).conditions]
    ['a ± b ± c ± g = 0']
    """
    budget = as_deadline(deadline)
    kcm = kcm or compile_kcm(mech)
    search = search_supports(mech, deadline=budget, count=not overconstrained)
    sups = search.candidates
    complete = search.complete
    notes = [] if complete else [
        f"the support enumeration stopped after {search.visited} partial supports "
        "(MAX_VISITS): conditions may be missing"]
    conditions: List[Condition] = []
    loops: List[Loaded] = []

    def result(conds):
        return Analysis(mech.name, tuple(p.name for p in mech.parameters), tuple(conds),
                        tuple(notes), complete, mech.mobile_links)

    try:
        supports_of: dict = {}
        _corank1(mech, kcm, sups, budget, conditions, loops, notes, overconstrained,
                 frozenset(search.overconstrained), search.pruned, expand, supports_of)
        conditions = _without_repeats(conditions, notes)
        conditions.extend(corank2_conditions(mech, kcm, loops, budget, expand, notes))
        firsts = [c for c in conditions if c.corank == 1 and c.id in supports_of]
        counts: dict = {}  # over-constraint counts of unions, shared by pairs and triples
        pairs, pair_notes, pairs_complete = disjoint_pairs(mech, kcm, firsts, supports_of,
                                                           budget, expand, cache=counts)
        conditions.extend(pairs)
        notes.extend(pair_notes)
        triples, triple_notes, triples_complete = disjoint_triples(
            mech, kcm, firsts, supports_of, budget, expand, cache=counts)
        conditions.extend(triples)
        notes.extend(triple_notes)
        if len(firsts) >= 3:
            notes.append("corank 3 from three supports two of which share a mobile link (other "
                         "than three loops two of which enclose the third), and corank 4 or "
                         "more, are not derived")
        complete = complete and pairs_complete and triples_complete
        if crosscheck:
            budget.check("Gröbner cross-check")
            notes.append(_crosscheck(kcm, conditions, budget))
    except OutOfTime as e:
        raise unfinished(result(conditions), e.where) from None
    notes.extend(_closing_notes(kcm, sups, conditions, complete))
    return result(conditions)
