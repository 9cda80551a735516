"""Corank 2: supports loaded at the same configuration (Eq. 20).

Two loops sharing a chain can carry independent self-stresses at once when both are in
their singular configuration and the lines they prescribe on shared links agree (for the
3-RPR, β = α = 0 mod π). Then λ_i − c λ_k cancels on the shared chain, so the loop they
enclose is loaded too: the three conditions of Eq. 19 hold together.

Two supports of any kind (loops, several loops with their chains' system or closed form)
that share no mobile link sit in their singular configurations independently: both
conditions hold together (`disjoint_pairs`), explicit when both are, else one system in
the union of their unknowns. Two stresses on distinct supports are independent, so the
cokernel is two-dimensional there. Pairs that share a mobile link and are not both loops
are not derived (a note counts them); the pairs are capped at `MAX_PAIRS`.
"""
from __future__ import annotations

from itertools import combinations
from typing import Dict, FrozenSet, List, Optional, Sequence, Set, Tuple

import sympy

from kcm_cli.deadline import Deadline
from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.kinematics.pose import cross, trig_normal
from kcm_cli.singular.components import fiber, free_turns, joint_order, rest_note
from kcm_cli.singular.conditions import Compact, Condition, SignedSum, System, Vanishes
from kcm_cli.singular.factors import (EXPAND_BUDGET, design_factors, explicit_family, has_root,
                                      screen, sign_key)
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
               compat: Sequence[sympy.Expr], expand: bool = False) -> Condition:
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
    all_of, size_notes = _design_sides(conds, expand)
    return Condition(
        id="corank2-" + "+".join(c.id for c in conds), corank=2, support=joints,
        loops=tuple(c.loops[0] for c in conds), compact_form=compact,
        all_of=all_of + tuple(compat),
        pose_relations=tuple(pose),
        # A loaded pair's difference loop follows from the pair.
        codimension=kcm.p - kcm.c + min(len(conds), 2) + len(compat) - fib,
        reading=reading, notes=tuple(_sign_note(mech, loops, idx)) + rest_note(mech, links)
        + size_notes)


def _product(c: Condition, expand: bool) -> Tuple[sympy.Expr, Optional[str]]:
    """One condition's design side as one expression (any of its factors vanishes): the
    product of its factors. Factors multiplied out from square-root arms are multiplied
    together only when that stays within `EXPAND_BUDGET` characters and is no longer than
    the product of the ± sign choices (each root positive), which is kept otherwise (the
    corank-1 rule, for the whole product); `expand` always multiplies out."""
    prod = sympy.Mul(*c.factors)
    part = c.compact_form.parts[0] if c.compact_form.parts else None
    if expand or not isinstance(part, SignedSum) or part.rhs != 0 or \
            not any(has_root(t) for t in part.terms) or any(has_root(f) for f in c.factors):
        return prod, None
    pm = sympy.Mul(*[f for f in explicit_family(part.terms) if not _ruled_out_sum(f)])
    size = len(sympy.sstr(prod))
    if size <= EXPAND_BUDGET and size <= len(sympy.sstr(pm)):
        return prod, None
    return pm, (f"{c.id}: its part of 'all of' is the product of its ± sign choices, each "
                f"root positive (multiplied out, as --expand gives it, it has {size} "
                "characters)")


def _ruled_out_sum(f: sympy.Expr) -> bool:
    """The assumptions make this sign choice non-zero (as `screen` drops it at corank 1)."""
    return not screen([f])[0]


def _design_sides(conds: Sequence[Condition], expand: bool):
    sides, notes = [], []
    for c in conds:
        e, note = _product(c, expand)
        sides.append(e)
        if note:
            notes.append(note)
    return tuple(sides), tuple(notes)


def over_constrained(mech: Mechanism, sups: Sequence[Support],
                     cache: Optional[dict] = None) -> int:
    """How many equations beyond its freedom the unloaded rest puts on the supports loaded
    together (0 when none): by counting, as for one support (`components.excess`).
    `cache` (a dict kept by the caller) shares the counts between pairs and triples."""
    chains = tuple(dict.fromkeys(c for s in sups for c in s.chains))
    key = frozenset(chains)
    if cache is not None and key in cache:
        return cache[key]
    union = Support(chains)
    n = max(0, -fiber(mech, union.links, joint_order(mech, union.joints),
                      free_turns(mech, union)))
    if cache is not None:
        cache[key] = n
    return n


MAX_PAIRS = 50_000  # pairs of supports looked at, at most (beyond: the analysis is incomplete)


def _mobile(mech: Mechanism, c: Condition, supports: Dict[str, Support]) -> FrozenSet[str]:
    return frozenset(l for l in supports[c.id].links if l != mech.base)


def _renamed(system: System, tag: str, keep) -> System:
    """The system with every unknown not in `keep` (the pose) renamed apart."""
    subs = {u: sympy.Symbol(f"{u.name}_{tag}", real=True) for u in system.unknowns
            if u not in keep}
    return System(tuple(e.xreplace(subs) for e in system.equations),
                  tuple(subs.get(u, u) for u in system.unknowns), system.reason)


def _pair(mech: Mechanism, kcm: KCM, a: Condition, b: Condition, sa: Support, sb: Support,
          expand: bool) -> Condition:
    """Two supports that share no mobile link, both in their singular configurations."""
    return _together(mech, kcm, (a, b), (sa, sb), expand)


_WORDS = {2: "two", 3: "three", 4: "four"}


def _together(mech: Mechanism, kcm: KCM, conds: Sequence[Condition], sups: Sequence[Support],
              expand: bool) -> Condition:
    """Supports that pairwise share no mobile link, each in its singular configuration:
    corank len(conds) (stresses on distinct supports are independent)."""
    k = len(conds)
    joints = joint_order(mech, [j for c in conds for j in c.support])
    links = list(dict.fromkeys(l for s in sups for l in s.links))
    fib = max(0, fiber(mech, links, joints))
    compact = Compact(tuple(p for c in conds for p in c.compact_form.parts),
                      tuple(w for c in conds for w in c.compact_form.where),
                      tuple(x for c in conds for x in c.compact_form.let))
    pose = set(kcm.pose.symbols)
    implicit = [c for c in conds if c.system is not None]
    notes: List[str] = []
    all_of = None
    system = None
    if not implicit:
        all_of = []
        for c in conds:
            if c.all_of is not None:
                all_of.extend(c.all_of)
            else:
                e, note = _product(c, expand)
                all_of.append(e)
                notes += [note] if note else []
        all_of = tuple(all_of)
    else:
        eqs, unknowns = [], []
        for n, c in enumerate(conds):
            if c.system is not None:
                sysm = _renamed(c.system, f"s{n + 1}", pose)
                eqs += sysm.equations
                unknowns += sysm.unknowns
            elif c.all_of is not None:
                eqs += c.all_of
            else:
                eqs.append(_product(c, expand)[0])
        system = System(tuple(eqs), tuple(dict.fromkeys(unknowns)),
                        f"the {_WORDS.get(k, k)} supports' conditions together (they share no "
                        "mobile link, so their singular configurations are independent): "
                        + "; ".join(c.system.reason for c in implicit))
    rest = rest_note(mech, links)
    names = ", ".join("-".join(c.support) for c in conds[:-1]) + " and " + \
        "-".join(conds[-1].support)
    return Condition(
        id=f"corank{k}-" + "+".join(c.id for c in conds), corank=k, support=joints,
        loops=tuple(c.support for c in conds), compact_form=compact, all_of=all_of,
        system=system, pose_relations=tuple(r for c in conds for r in c.pose_relations),
        codimension=kcm.p - kcm.c + k - fib,
        reading=(f"the supports {names} share no mobile link and are loaded at once, each "
                 f"in its singular configuration: a {_WORDS.get(k, k)}-dimensional space of "
                 "self-stresses"),
        notes=tuple(notes) + rest
        + tuple(dict.fromkeys(n for c in conds for n in c.notes
                              if "assembles" in n and n not in rest)))


MAX_TRIPLES = 20_000  # triples of pairwise combinable supports looked at, at most


def disjoint_triples(mech: Mechanism, kcm: KCM, firsts: Sequence[Condition],
                     supports: Dict[str, Support], budget: Deadline, expand: bool = False,
                     max_triples: int = MAX_TRIPLES,
                     cache: Optional[dict] = None) -> Tuple[List[Condition], List[str], bool]:
    """Corank 3 from three corank-1 conditions of any kind whose supports pairwise share no
    mobile link and which the unloaded rest does not over-constrain together."""
    mobile = {c.id: _mobile(mech, c, supports) for c in firsts}
    ok = {}
    for a, b in combinations(range(len(firsts)), 2):
        x, y = firsts[a], firsts[b]
        ok[a, b] = not (mobile[x.id] & mobile[y.id]) and not over_constrained(
            mech, [supports[x.id], supports[y.id]], cache)
    out: List[Condition] = []
    looked, overloaded, complete = 0, 0, True
    for a, b, c in combinations(range(len(firsts)), 3):
        if not (ok[a, b] and ok[a, c] and ok[b, c]):
            continue
        looked += 1
        if looked > max_triples:
            complete = False
            break
        if looked % 64 == 0:
            budget.check("corank 3")
        group = [firsts[a], firsts[b], firsts[c]]
        if over_constrained(mech, [supports[g.id] for g in group], cache):
            overloaded += 1
            continue
        out.append(_together(mech, kcm, group, [supports[g.id] for g in group], expand))
    notes = []
    if overloaded:
        notes.append(f"{overloaded} triple(s) of supports over-constrained together by the "
                     "unloaded rest (by counting) not combined into corank-3 conditions")
    if not complete:
        notes.append(f"corank 3: only the first {max_triples} triples were looked at: "
                     "corank-3 conditions may be missing")
    return out, notes, complete


def _is_loop_pair(a: Condition, b: Condition) -> bool:
    return all(c.id.startswith("loop-") and c.system is None and c.all_of is None
               for c in (a, b))


def _one_wrench(mech: Mechanism, chain) -> bool:
    """A chain of two joints or more with an R centre passes a wrench on one line (through
    its centres, normal to its slides): two stresses are proportional on it."""
    from kcm_cli.singular.statics import is_centre

    return len(chain.joints) >= 2 and any(is_centre(mech.joint(j)) for j in chain.joints)


def _covered(a: Condition, b: Condition, d: Optional[Condition], mobile) -> bool:
    """Whether {a, d} or {b, d} is a pair this module combines (two loops, or two supports
    sharing no mobile link)."""
    if d is None or d.id in (a.id, b.id):
        return False
    return any(_is_loop_pair(x, d) or not (mobile[x.id] & mobile[d.id]) for x in (a, b))


def disjoint_pairs(mech: Mechanism, kcm: KCM, firsts: Sequence[Condition],
                   supports: Dict[str, Support], budget: Deadline, expand: bool = False,
                   max_pairs: int = MAX_PAIRS,
                   cache: Optional[dict] = None) -> Tuple[List[Condition], List[str], bool]:
    """Corank 2 from pairs of corank-1 conditions of any kind whose supports share no
    mobile link, at least one of them not a plain loop (loop pairs are `_groups`'): the
    conditions, notes, and whether every pair was looked at."""
    out: List[Condition] = []
    shared = 0
    overloaded = 0
    looked = 0
    mobile = {c.id: _mobile(mech, c, supports) for c in firsts}
    by_chains = {frozenset(supports[c.id].chains): c for c in firsts}
    covered = 0
    complete = True
    for a, b in combinations(firsts, 2):
        if a.id.startswith("loop-") and b.id.startswith("loop-") and \
                a.system is None and b.system is None and a.all_of is None and \
                b.all_of is None:
            continue  # `_groups` combines two loops (with their compatibility)
        looked += 1
        if looked > max_pairs:
            complete = False
            break
        if looked % 64 == 0:
            budget.check(f"corank 2: {a.id} with {b.id}")
        if mobile[a.id] & mobile[b.id]:
            ca, cb = frozenset(supports[a.id].chains), frozenset(supports[b.id].chains)
            if any(_covered(a, b, by_chains.get((ca | cb) - {x}), mobile)
                   for x in ca & cb if _one_wrench(mech, x)):
                # λ_b − c λ_a cancels on the shared chain x (its wrench is one line, so
                # the two are proportional there) and is a stress on the rest of
                # the union, a listed support d: the stresses of {a, b} are those of
                # {a, d} or {b, d}, a pair of loops or of disjoint supports (listed above
                # when they can be loaded together).
                covered += 1
                continue
            shared += 1
            continue
        if over_constrained(mech, [supports[a.id], supports[b.id]], cache):
            overloaded += 1
            continue
        out.append(_pair(mech, kcm, a, b, supports[a.id], supports[b.id], expand))
    notes = []
    if covered:
        notes.append(f"{covered} pair(s) of supports sharing a chain carry the stresses of a "
                     "pair combined above (a combination of their stresses cancels on the "
                     "shared chain and loads a smaller listed support): not listed again")
    if shared:
        notes.append(f"{shared} pair(s) of supports sharing a mobile link, not both loops, "
                     "not combined into corank-2 conditions (their compatibility is not "
                     "derived)")
    if overloaded:
        notes.append(f"{overloaded} pair(s) of supports sharing no mobile link over-constrained "
                     "by the unloaded rest (by counting: the rest must close as well, a "
                     "further equation on the design) not combined into corank-2 conditions")
    if not complete:
        notes.append(f"corank 2: only the first {max_pairs} pairs of supports were looked "
                     "at: corank-2 conditions may be missing")
    return out, notes, complete


def corank2_conditions(mech: Mechanism, kcm: KCM, loops: Sequence[Loaded],
                       budget: Deadline, expand: bool = False,
                       notes: Optional[List[str]] = None) -> List[Condition]:
    """Every group of loaded loops that can carry two independent self-stresses at once
    (groups the unloaded rest over-constrains, by counting, are counted in `notes`)."""
    out = []
    overloaded = 0
    for idx in _groups(loops, budget):
        conds = [loops[i][2] for i in idx]
        if any(c.all_of is not None or c.system is not None or not c.factors for c in conds):
            continue
        if over_constrained(mech, [loops[i][0] for i in idx]):
            overloaded += 1
            continue
        compat = _compatibilities(loops, idx)
        if compat is None:
            continue
        out.append(_condition(mech, kcm, loops, idx, compat, expand))
    if overloaded and notes is not None:
        notes.append(f"{overloaded} group(s) of loops over-constrained by the unloaded rest (by "
                     "counting: the rest must close as well, a further equation on the "
                     "design) not combined into corank-2 conditions")
    return out
