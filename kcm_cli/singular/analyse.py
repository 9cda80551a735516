"""The singular set Σ of the KCM on the C-space and its Grashof-type conditions (Secs. 3–5).

Pipeline stage 3: `Mechanism` → `Analysis`. The cokernel of JF at a singular point is a
self-stress (λᵀ JF = 0: joint reactions in equilibrium on every mobile link). We enumerate
where one can live (`supports.py`), derive for each support its pose conditions and its
condition on the design parameters by statics (`statics.py`) — one ± sum per loop, an implicit
system where several loops meet — and combine loops loaded at once into corank-2 conditions
(Eq. 20). Purely symbolic: numeric witnesses are attached by `kcm_cli.numeric.witness`.
"""
from __future__ import annotations

from dataclasses import replace
from itertools import combinations
from typing import Dict, List, Optional, Sequence, Tuple

import sympy

from kcm_cli.deadline import Deadline, OutOfTime, as_deadline
from kcm_cli.singular.conditions import Analysis, Condition, System
from kcm_cli.kinematics.kcm import KCM, compile_kcm
from kcm_cli.kinematics.pose import cross, trig_normal
from kcm_cli.io.model import Mechanism
from kcm_cli.singular.statics import (LoopStatics, chain_system, loop_statics, raw_system)
from kcm_cli.singular.supports import Support, supports, walk_loop


class PartialAnalysis(OutOfTime):
    """The budget ran out; `analysis` holds what was finished (exit status 3)."""

    def __init__(self, analysis: Analysis, where: str):
        super().__init__(where)
        self.analysis = analysis


def unfinished(analysis: Analysis, where: str) -> PartialAnalysis:
    """`analysis` marked as cut short while working on `where`."""
    return PartialAnalysis(replace(analysis, notes=analysis.notes + (f"unfinished: {where}",),
                                   complete=False), where)


# ---------------------------------------------------------------------------------------
# Factors the assumptions rule out


def screen(factors: Sequence[sympy.Expr]) -> Tuple[List[sympy.Expr], List[Tuple[sympy.Expr, str]]]:
    """Split factors into those that can vanish and those the declared assumptions rule out
    (`positive: true` makes l1 = 0 and d0 + l1 + l2 + d3 = 0 impossible)."""
    kept, dropped = [], []
    for f in factors:
        if isinstance(f, sympy.Add) and len(f.args) > 2:
            # A sum is ruled out when all its terms have one known sign; asking each term
            # is far cheaper than the assumption system on the whole sum (2^(n-1) factors).
            signs = {_sign(t) for t in f.args}
            if signs == {1}:
                dropped.append((f, "positive by the declared assumptions"))
                continue
            if signs == {-1}:
                dropped.append((f, "negative by the declared assumptions"))
                continue
            if 1 in signs and -1 in signs:
                kept.append(f)
                continue
        if f.is_number and f != 0:
            dropped.append((f, "a non-zero constant"))
        elif f.is_positive:
            dropped.append((f, "positive by the declared assumptions"))
        elif f.is_negative:
            dropped.append((f, "negative by the declared assumptions"))
        elif f.is_zero is False:
            dropped.append((f, "non-zero by the declared assumptions"))
        else:
            kept.append(f)
    return kept, dropped


def _tidy(factors: Sequence[sympy.Expr]) -> List[sympy.Expr]:
    """Integer contents divided out (2*a - 2*b → a - b), each factor once up to sign."""
    out, seen = [], set()
    for f in factors:
        if not f.is_number:
            content, rest = f.as_content_primitive()
            if content.is_Integer and content > 1:
                f = sympy.expand(rest)
        key = frozenset({f, sympy.expand(-f)})
        if key not in seen:
            seen.add(key)
            out.append(f)
    return out


def _sign(term: sympy.Expr) -> int:
    """+1 / −1 when the assumptions fix the sign of a term, else 0."""
    coeff, rest = term.as_coeff_Mul()
    if rest.is_positive or rest == 1:
        return 1 if coeff > 0 else -1
    if rest.is_negative:
        return -1 if coeff > 0 else 1
    return 0


def design_factors(expr: sympy.Expr) -> Tuple[List[sympy.Expr], List[Tuple[sympy.Expr, str]]]:
    """Irreducible factors of a design condition, screened by the assumptions."""
    expr = trig_normal(expr)
    if expr == 0:
        return [], []
    _, fl = sympy.factor_list(expr)
    return screen([sympy.expand(f) for f, _ in fl])


# ---------------------------------------------------------------------------------------
# Corank 1: one component per support


def _joint_order(mech: Mechanism, joints) -> Tuple[str, ...]:
    order = {j.name: i for i, j in enumerate(mech.joints)}
    return tuple(sorted(set(joints), key=order.get))


def _fiber(mech: Mechanism, support_links: Sequence[str], support_joints: Sequence[str],
           free_turns: int = 0) -> int:
    """Dimension left in a singular configuration once the loaded part is fixed: the rest of
    the mechanism's count 3k − 2t, plus what the loaded part keeps itself (3 when it does
    not reach the base; a turn for each link whose loaded joints coincide)."""
    k_rest = sum(1 for l in mech.mobile_links if l not in support_links)
    t_rest = sum(1 for j in mech.joints if j.name not in support_joints)
    floating = 0 if mech.base in support_links else 3
    return 3 * k_rest - 2 * t_rest + floating + free_turns


def _rest_note(mech, support_links) -> Tuple[str, ...]:
    rest = [l for l in mech.mobile_links if l not in support_links]
    if not rest:
        return ()
    return (f"and the rest of the mechanism ({', '.join(rest)}) assembles in that "
            "configuration (an open condition on the design)",)


def loop_condition(mech: Mechanism, kcm: KCM, support: Support,
                   ls: LoopStatics) -> Tuple[Optional[Condition], Optional[str]]:
    """The component of one loaded loop, or (None, why it has none)."""
    joints = _joint_order(mech, support.joints)
    links = support.links
    # A link whose loaded joints coincide can turn about them; with the base, so can the
    # whole straightened loop.
    turns = sum(1 for a in ls.arms if a.direction is None)
    fiber = _fiber(mech, links, joints, turns)
    mu = kcm.p - kcm.c
    notes = list(_rest_note(mech, links))
    cid = "loop-" + "-".join(ls.walk.joints)
    loops = (ls.walk.joints,)
    if ls.couple:
        return _couple_condition(mech, kcm, cid, joints, ls, fiber)
    if any(e.is_number for _, e in ls.parallel):
        return None, f"loop {'-'.join(ls.walk.joints)} carries no self-stress: a link's two " \
                     "slides are not parallel"
    kept, dropped = screen(_tidy(ls.factors))
    if not kept:
        return None, (f"loop {'-'.join(ls.walk.joints)} is never loaded: no factor of "
                      f"{ls.compact} can vanish ({dropped[0][1] if dropped else 'none'})")
    all_of = None
    if ls.parallel:
        # A link with two loaded slides: they must be parallel as well (codimension 2).
        extra = [sympy.expand(e) for _, e in ls.parallel]
        all_of = tuple(extra) + (sympy.Mul(*kept),)
        notes.append("the slides on " + ", ".join(l for l, _ in ls.parallel) + " must be parallel")
    if any(f == 0 for f in kept):
        notes.append("a factor vanishes identically: every design of this family is singular")
    pose = list(ls.relations) + [f"{sympy.sstr(e)} = 0   ({label})" for label, e in ls.positions]
    if fiber < 0:
        # The rest over-constrains the straightened loop: it must still assemble, which is a
        # further equation on the design. Kept implicit: every joint's equations, the stress
        # on the loop's joints only.
        rs = raw_system(mech, kcm, joints, [l.name for l in mech.links],
                        constrained=[j.name for j in mech.joints])
        rest = [l for l in mech.mobile_links if l not in links]
        sys_ = System(rs.equations, rs.unknowns,
                      f"the rest of the mechanism ({', '.join(rest)}) over-constrains the "
                      "straightened loop: it must assemble as well")
        return Condition(cid, 1, joints, loops, (), tuple(dropped),
                         f"{ls.compact}, and the rest assembles (implicit)", None, sys_,
                         tuple(pose), mu + 1 - fiber, ls.reading,
                         tuple(n for n in notes if not n.startswith("and the rest"))), None
    return Condition(cid, 1, joints, loops, () if all_of else tuple(kept),
                     tuple(dropped), ls.compact, all_of, None, tuple(pose),
                     mu + (1 if all_of is None else len(all_of)) - fiber, ls.reading,
                     tuple(notes)), None


def _couple_condition(mech, kcm, cid, joints, ls: LoopStatics,
                      fiber: int) -> Tuple[Optional[Condition], Optional[str]]:
    """An all-P loop: its relative angles must close round the loop (Π r_out r̄_in real),
    and then its angle equations are dependent: a couple loads it in every configuration."""
    closure = ls.closure
    mu = kcm.p - kcm.c
    loops = (ls.walk.joints,)
    if closure.is_number and closure != 0:
        return None, (f"loop {'-'.join(ls.walk.joints)}: its slides' directions never close "
                      "round the loop, so the mechanism cannot be assembled (empty C-space)")
    if closure == 0:
        # The factor 0 vanishes for every design: FORMAT.md's "any factor vanishes" holds.
        return Condition(cid, 1, joints, loops, (sympy.Integer(0),), (), "every design", None,
                         None, (), 0, ls.reading,
                         ("every configuration of every design is singular",)), None
    kept, dropped = design_factors(closure)
    return Condition(cid, 1, joints, loops, tuple(kept), tuple(dropped),
                     f"{sympy.sstr(closure)} = 0", None, None, (), max(0, mu + 1 - max(fiber, 0)),
                     ls.reading + "; it assembles only when its slides' directions close",
                     ("where it assembles, every configuration is singular",)), None


def multi_condition(mech: Mechanism, kcm: KCM, support: Support) -> Condition:
    """A self-stress loading several loops at once (the 3-RPR's fourth component)."""
    joints = _joint_order(mech, support.joints)
    cs = chain_system(mech, support.chains, kcm.pose)
    if cs is None:
        cs = raw_system(mech, kcm, joints, support.links)
    fiber = _fiber(mech, support.links, joints)
    branch = support.branch_links(mech.base)
    reading = ("a self-stress loads the chains " +
               "; ".join("-".join(c.joints) for c in support.chains) +
               f" together: each chain straight along its line, the lines balancing "
               f"{', '.join(branch)}")
    summary = "implicit: " + "; ".join(cs.descriptions)
    return Condition("support-" + "-".join(joints), 1, joints,
                     tuple(c.joints for c in support.chains), (), (), summary, None,
                     System(cs.equations, cs.unknowns, cs.reason), cs.descriptions,
                     kcm.p - kcm.c + 1 - max(fiber, 0), reading,
                     _rest_note(mech, support.links))


# ---------------------------------------------------------------------------------------
# Corank 2: loops loaded at the same configuration (Eq. 20)


def _arm_map(ls: LoopStatics) -> Dict[str, object]:
    return {a.link: a for a in ls.arms}


def _compatibility(a: LoopStatics, b: LoopStatics) -> Optional[List[sympy.Expr]]:
    """Both lines ℓ_a, ℓ_b fix every shared link's angle up to π: the differences of the
    two prescribed directions must agree on all shared links (β = α = 0 mod π, Eq. 20).
    None when the assumptions say they never can."""
    ma, mb = _arm_map(a), _arm_map(b)
    shared = [l for l in ma if l in mb and ma[l].direction is not None
              and mb[l].direction is not None]
    same = [l for l in shared if set(ma[l].joints) == set(mb[l].joints)]
    out = []
    if same:
        for l in shared:
            if l not in same:
                out.append(cross(ma[l].direction, mb[l].direction))
    elif len(shared) >= 2:
        ref = shared[0]
        za = complex_of(ma[ref].direction)
        zb = complex_of(mb[ref].direction)
        for l in shared[1:]:
            w = (complex_of(ma[l].direction) * sympy.conjugate(complex_of(mb[l].direction))
                 * sympy.conjugate(za) * zb)
            out.append(sympy.im(sympy.expand(w)))
    eqs = []
    for e in out:
        if trig_normal(e) == 0:
            continue
        kept, _ = design_factors(e)
        if not kept:
            return None  # the directions can never agree: never loaded together
        eqs.extend(kept)
    return eqs


def complex_of(v):
    return v[0] + sympy.I * v[1]


def corank2_conditions(mech: Mechanism, kcm: KCM, loops: Sequence[Tuple[Support, LoopStatics, Condition]],
                       budget: Deadline) -> List[Condition]:
    groups = set()
    by_chains = {frozenset(s.chains): i for i, (s, _, _) in enumerate(loops)}
    for i, k in combinations(range(len(loops)), 2):
        budget.check(f"corank 2: {loops[i][2].id} with {loops[k][2].id}")
        si, sk = loops[i][0], loops[k][0]
        shared = set(si.chains) & set(sk.chains)
        members = {i, k}
        if len(shared) == 1:
            # λ_i − c λ_k cancels on the shared chain: the remaining loop is loaded too.
            rest = frozenset(set(si.chains) ^ set(sk.chains))
            if rest in by_chains:
                members.add(by_chains[rest])
        groups.add(frozenset(members))
    out = []
    for members in sorted(groups, key=lambda g: sorted(g)):
        idx = sorted(members)
        conds = [loops[i][2] for i in idx]
        if any(c.all_of is not None or c.system is not None or not c.factors for c in conds):
            continue
        compat: List[sympy.Expr] = []
        pairs = [_compatibility(loops[i][1], loops[k][1]) for i, k in combinations(idx, 2)]
        if any(p is None for p in pairs):
            continue
        for e in (e for p in pairs for e in p):
            if not any(sympy.expand(e - f) == 0 or sympy.expand(e + f) == 0 for f in compat):
                compat.append(e)
        all_of = tuple(sympy.Mul(*c.factors) for c in conds) + tuple(compat)
        joints = _joint_order(mech, [j for c in conds for j in c.support])
        links = [l for i in idx for l in loops[i][0].links]
        pose = []
        for c in conds:
            for p in c.pose_conditions:
                if p not in pose:
                    pose.append(p)
        arms = [{a.link: a.joints for a in loops[i][1].arms} for i in idx]
        common = sorted({l for x, y in combinations(arms, 2) for l in x
                         if l != mech.base and l in y and set(x[l]) == set(y[l])},
                        key=lambda l: [m.name for m in mech.links].index(l))
        notes = [f"only for compatible signs: each link shared by two of the loops "
                 f"({', '.join(common)}) lies the same way along the common line in both"] \
            if common else []
        notes += list(_rest_note(mech, links))
        reading = ("the loops " + "; ".join("-".join(c.loops[0]) for c in conds) +
                   " are loaded at once: a two-dimensional space of self-stresses")
        fiber = max(0, _fiber(mech, links, joints))
        out.append(Condition("corank2-" + "+".join(c.id for c in conds), 2, joints,
                             tuple(c.loops[0] for c in conds), (), (),
                             " and ".join(c.compact for c in conds)
                             + "".join(f" and {sympy.sstr(e)} = 0" for e in compat),
                             all_of, None, tuple(pose),
                             # A loaded pair's difference loop follows from the pair.
                             kcm.p - kcm.c + min(len(conds), 2) + len(compat) - fiber,
                             reading, tuple(notes)))
    return out


# ---------------------------------------------------------------------------------------


def _crosscheck(kcm: KCM, conditions: Sequence[Condition], budget: Deadline) -> str:
    """Compare the corank-1 factors with a Gröbner elimination of the reduced system."""
    from kcm_cli.singular.crosscheck import agrees, eliminate
    from kcm_cli.kinematics.reduction import reduce_kcm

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


def _without_repeats(conditions: List[Condition], notes: List[str]) -> List[Condition]:
    """A component whose design condition repeats an earlier one (smaller support) adds
    nothing to the union of corank-1 conditions. Same arms in the same order give the same
    compact form, so that is the key."""
    seen: Dict[str, str] = {}
    out = []
    for c in conditions:
        if c.factors and c.compact in seen:
            notes.append(f"{c.id} has the same condition as {seen[c.compact]}: listed once")
            continue
        if c.factors:
            seen[c.compact] = c.id
        out.append(c)
    return out


def analyse(mech: Mechanism, kcm: Optional[KCM] = None, deadline: Optional[Deadline] = None,
            crosscheck: bool = False) -> Analysis:
    """Every component of Σ with its Grashof-type condition; raises `PartialAnalysis` with
    what was finished when the `deadline` passes."""
    budget = as_deadline(deadline)
    kcm = kcm or compile_kcm(mech)
    sups, complete = supports(mech)
    notes = [] if complete else [
        "more chains than the support enumeration takes: conditions may be missing"]
    conditions: List[Condition] = []
    loops: List[Tuple[Support, LoopStatics, Condition]] = []

    def partial(where):
        return unfinished(Analysis(mech.name, tuple(p.name for p in mech.parameters),
                                   tuple(conditions), tuple(notes)), where)

    try:
        for s in sups:
            walk = walk_loop(s, mech.base)
            label = "loop " + "-".join(walk.joints) if walk else "support " + "-".join(s.joints)
            budget.check(label)
            if walk is not None:
                ls = loop_statics(mech, walk, kcm.pose)
                cond, why = loop_condition(mech, kcm, s, ls)
                if cond is None:
                    notes.append(why)
                    continue
                loops.append((s, ls, cond))
            else:
                cond = multi_condition(mech, kcm, s)
            conditions.append(cond)
        conditions = _without_repeats(conditions, notes)
        conditions.extend(corank2_conditions(mech, kcm, loops, budget))
        if crosscheck:
            budget.check("Gröbner cross-check")
            notes.append(_crosscheck(kcm, conditions, budget))
    except OutOfTime as e:
        raise partial(e.where) from None
    if not sups:
        notes.append("no loop can carry a self-stress: the C-space is never singular")
    if kcm.c == kcm.p:
        notes.append("a structure (μ = 0): its configurations are isolated points, singular "
                     "where a listed condition holds")
    if kcm.c > kcm.p:
        notes.append(f"over-constrained: c = {kcm.c} > p = {kcm.p}, so JF has corank at least "
                     f"{kcm.c - kcm.p} everywhere: every configuration, where the mechanism "
                     "assembles, is singular")
    elif sups and not conditions:
        notes.append("no design of this family has a singular C-space")
    return Analysis(mech.name, tuple(p.name for p in mech.parameters), tuple(conditions),
                    tuple(notes))
