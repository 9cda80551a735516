"""Corank 2: loops loaded at the same configuration (Eq. 20).

Two loops sharing a chain can carry independent self-stresses at once when both are in
their singular configuration and the lines they prescribe on shared links agree (for the
3-RPR, β = α = 0 mod π). Then λ_i − c λ_k cancels on the shared chain, so the loop they
enclose is loaded too: the three conditions of Eq. 19 hold together.
"""
from __future__ import annotations

from itertools import combinations
from typing import Dict, FrozenSet, List, Optional, Sequence, Set, Tuple

import sympy

from kcm_cli.deadline import Deadline
from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.kinematics.pose import cross, trig_normal
from kcm_cli.singular.components import fiber, joint_order, rest_note
from kcm_cli.singular.conditions import Compact, Condition, Vanishes
from kcm_cli.singular.factors import design_factors, sign_key
from kcm_cli.singular.statics import Arm, LoopStatics
from kcm_cli.singular.supports import Support

Loaded = Tuple[Support, LoopStatics, Condition]


def _arm_map(ls: LoopStatics) -> Dict[str, Arm]:
    return {a.link: a for a in ls.arms}


def complex_of(v):
    return v[0] + sympy.I * v[1]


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


def _groups(loops: Sequence[Loaded], budget: Deadline) -> List[List[int]]:
    """Each pair of loaded loops, with the loop their difference loads when they share one
    chain, as sorted index lists."""
    groups: Set[FrozenSet[int]] = set()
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
    return [sorted(g) for g in sorted(groups, key=lambda g: sorted(g))]


def _compatibilities(loops: Sequence[Loaded], idx: Sequence[int]) -> Optional[List[sympy.Expr]]:
    """The compatibility equations of every pair in the group, each once up to sign; None
    when some pair can never be loaded together."""
    pairs = [_compatibility(loops[i][1], loops[k][1]) for i, k in combinations(idx, 2)]
    if any(p is None for p in pairs):
        return None
    out: List[sympy.Expr] = []
    seen = set()
    for e in (e for p in pairs for e in p):
        if sign_key(e) not in seen:
            seen.add(sign_key(e))
            out.append(e)
    return out


def _sign_note(mech: Mechanism, loops: Sequence[Loaded], idx: Sequence[int]) -> List[str]:
    """Links that two of the loops load through the same joints must lie the same way
    along the common line in both."""
    arms = [{a.link: a.joints for a in loops[i][1].arms} for i in idx]
    order = [m.name for m in mech.links]
    common = sorted({l for x, y in combinations(arms, 2) for l in x
                     if l != mech.base and l in y and set(x[l]) == set(y[l])},
                    key=order.index)
    if not common:
        return []
    return [f"only for compatible signs: each link shared by two of the loops "
            f"({', '.join(common)}) lies the same way along the common line in both"]


def _condition(mech: Mechanism, kcm: KCM, loops: Sequence[Loaded], idx: Sequence[int],
               compat: Sequence[sympy.Expr]) -> Condition:
    conds = [loops[i][2] for i in idx]
    joints = joint_order(mech, [j for c in conds for j in c.support])
    links = [l for i in idx for l in loops[i][0].links]
    pose, texts = [], set()
    for r in (r for c in conds for r in c.pose_relations):
        if r.text() not in texts:
            texts.add(r.text())
            pose.append(r)
    reading = ("the loops " + "; ".join("-".join(c.loops[0]) for c in conds) +
               " are loaded at once: a two-dimensional space of self-stresses")
    fib = max(0, fiber(mech, links, joints))
    compact = Compact(tuple(p for c in conds for p in c.compact_form.parts)
                      + tuple(Vanishes(e) for e in compat),
                      tuple(w for c in conds for w in c.compact_form.where))
    return Condition(
        id="corank2-" + "+".join(c.id for c in conds), corank=2, support=joints,
        loops=tuple(c.loops[0] for c in conds), compact_form=compact,
        all_of=tuple(sympy.Mul(*c.factors) for c in conds) + tuple(compat),
        pose_relations=tuple(pose),
        # A loaded pair's difference loop follows from the pair.
        codimension=kcm.p - kcm.c + min(len(conds), 2) + len(compat) - fib,
        reading=reading, notes=tuple(_sign_note(mech, loops, idx)) + rest_note(mech, links))


def corank2_conditions(mech: Mechanism, kcm: KCM, loops: Sequence[Loaded],
                       budget: Deadline) -> List[Condition]:
    """Every group of loaded loops that can carry two independent self-stresses at once."""
    out = []
    for idx in _groups(loops, budget):
        conds = [loops[i][2] for i in idx]
        if any(c.all_of is not None or c.system is not None or not c.factors for c in conds):
            continue
        compat = _compatibilities(loops, idx)
        if compat is None:
            continue
        out.append(_condition(mech, kcm, loops, idx, compat))
    return out
