"""Corank-1 components of Σ, one per candidate support: a loop, an all-P loop (a couple),
or several loops loaded at once.

For each, the codimension is counted from the mechanism's mobility μ = p − c and the
fibre: what the rest of the mechanism (and the loaded part itself) can still do once the
loaded part sits in its singular configuration.
"""
from __future__ import annotations

from typing import Optional, Sequence, Tuple

import sympy

from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.singular.chains import ChainCache, chain_system, raw_system
from kcm_cli.singular.conditions import (Closes, Compact, Condition, EveryDesign, Implicit, Let,
                                         RestAssembles, System, Vanishes)
from kcm_cli.singular.factors import design_factors, has_root, screen, tidy
from kcm_cli.singular.elimination import explicit_form, reduced_system
from kcm_cli.singular.regions import loop_regions, region_empty
from kcm_cli.singular.statics import LoopStatics
from kcm_cli.singular.supports import Support


def joint_order(mech: Mechanism, joints) -> Tuple[str, ...]:
    """Joint names once each, in file order."""
    order = {j.name: i for i, j in enumerate(mech.joints)}
    return tuple(sorted(set(joints), key=order.get))


def fiber(mech: Mechanism, support_links: Sequence[str], support_joints: Sequence[str],
          free_turns: int = 0) -> int:
    """Dimension left in a singular configuration once the loaded part is fixed: the rest of
    the mechanism's count 3k − 2t, plus what the loaded part keeps itself (3 when it does
    not reach the base; a turn for each link whose loaded joints coincide)."""
    k_rest = sum(1 for l in mech.mobile_links if l not in support_links)
    t_rest = sum(1 for j in mech.joints if j.name not in support_joints)
    floating = 0 if mech.base in support_links else 3
    return 3 * k_rest - 2 * t_rest + floating + free_turns


def free_turns(mech: Mechanism, support: Support) -> int:
    """Links of the support whose loaded joints all sit at one point of the link: in a
    singular configuration each still turns about that point (for the base: the loaded part
    turns about it)."""
    loaded = set(support.joints)
    n = 0
    for link in support.links:
        points = {tuple(sympy.expand(x) for x in j.point_on(link)) for j in mech.joints
                  if j.name in loaded and link in j.links}
        n += len(points) == 1
    return n


def excess(mech: Mechanism, support: Support) -> int:
    """How many equations more than unknowns the unloaded rest puts on the support in its
    singular configurations (0 when it does not over-constrain it): by counting."""
    joints = joint_order(mech, support.joints)
    return max(0, -fiber(mech, support.links, joints, free_turns(mech, support)))


def rest_note(mech: Mechanism, support_links: Sequence[str]) -> Tuple[str, ...]:
    """The open condition that the unloaded rest assembles, when there is a rest."""
    rest = [l for l in mech.mobile_links if l not in support_links]
    if not rest:
        return ()
    return (f"and the rest of the mechanism ({', '.join(rest)}) assembles in that "
            "configuration (an open condition on the design)",)


def loop_condition(mech: Mechanism, kcm: KCM, support: Support,
                   ls: LoopStatics) -> Tuple[Optional[Condition], Optional[str]]:
    """The component of one loaded loop (Eqs. 13, 14, 18, 19), or (None, why it has none)."""
    joints = joint_order(mech, support.joints)
    links = support.links
    # A link whose loaded joints coincide can turn about them; with the base, so can the
    # whole straightened loop.
    fib = fiber(mech, links, joints, sum(1 for a in ls.arms if a.direction is None))
    mu = kcm.p - kcm.c
    cid = "loop-" + "-".join(ls.walk.joints)
    if ls.couple:
        return _couple_condition(mech, kcm, cid, joints, ls, fib)
    if any(e.is_number for _, e in ls.parallel):
        return None, f"loop {'-'.join(ls.walk.joints)} carries no self-stress: a link's two " \
                     "slides are not parallel"
    kept, dropped = screen(tidy(ls.factors))
    if not kept:
        return None, (f"loop {'-'.join(ls.walk.joints)} is never loaded: no factor of "
                      f"{ls.sum.text()} can vanish ({dropped[0][1] if dropped else 'none'})")
    all_of, notes = None, []
    if any(has_root(f) for f in kept):
        notes.append("the factors keep their square roots, each the positive root (the ± "
                     "form); they are multiplied out into polynomials only within a size "
                     "budget")
    if ls.parallel:
        # A link with two loaded slides: they must be parallel as well (codimension 2).
        all_of = tuple(sympy.expand(e) for _, e in ls.parallel) + (sympy.Mul(*kept),)
        notes.append("the slides on " + ", ".join(l for l, _ in ls.parallel) + " must be parallel")
    if any(f == 0 for f in kept):
        notes.append("a factor vanishes identically: every design of this family is singular")
    rest = tuple(l for l in mech.mobile_links if l not in links)
    regions, kept, dropped = _regions(mech, kcm, ls, joints, kept, dropped, rest)
    if not kept:
        return None, (f"loop {'-'.join(ls.walk.joints)} is never realised: the rest of the "
                      f"mechanism cannot close ({dropped[-1][1]})")
    common = dict(id=cid, corank=1, support=joints, loops=(ls.walk.joints,),
                  dropped=tuple(dropped), pose_relations=ls.relations + ls.positions,
                  reading=ls.reading, regions=regions)
    if regions and all_of is None:
        names = tuple(dict.fromkeys(_chain_name(p) if isinstance(p, Closes) else
                                    f"the rest ({', '.join(rest)}, implicitly)"
                                    for r in regions for p in r.parts))
        where = (RestAssembles(rest, names),)
        notes.append("each factor holds on a singular design only where its region holds "
                     "(the rest closes in the configuration that factor's signs fix)")
        return Condition(**common, codimension=mu + 1 - fib, factors=tuple(kept),
                         compact_form=Compact((ls.sum,), where),
                         notes=tuple(notes)), None
    if fib < 0:
        # The rest over-constrains the straightened loop: it must still assemble, which is a
        # further equation on the design. Kept implicit: every joint's equations, the stress
        # on the loop's joints only.
        rs = raw_system(mech, kcm, joints, [l.name for l in mech.links],
                        constrained=[j.name for j in mech.joints])
        who = (f"the rest of the mechanism ({', '.join(rest)})" if rest
               else "the joints off the loop")
        system = System(rs.equations, rs.unknowns,
                        f"{who} over-constrain{'s' if rest else ''} the straightened loop: "
                        "it must assemble as well")
        return Condition(**common, codimension=mu + 1 - fib, system=system,
                         compact_form=Compact((ls.sum,), (RestAssembles(rest),)),
                         notes=tuple(notes)), None
    return Condition(**common, codimension=mu + (1 if all_of is None else len(all_of)) - fib,
                     factors=() if all_of else tuple(kept), all_of=all_of,
                     compact_form=Compact((ls.sum,)),
                     notes=rest_note(mech, links) + tuple(notes)), None


def _chain_name(p: Closes) -> str:
    kind = {0: "the joint", 1: "the link", 2: "the dyad"}.get(len(p.arms), "the chain")
    return f"{kind} {'–'.join(p.joints)}"


def _regions(mech: Mechanism, kcm: KCM, ls: LoopStatics, joints, kept, dropped, rest):
    """The loop's regions (regions.py), and its factors again: a factor all of whose
    regions the assumptions make empty moves to `dropped`, with the reason."""
    regions = loop_regions(mech, kcm, ls.walk, joints, kept, rest)
    if not regions:
        return (), list(kept), list(dropped)
    live, why = [], {}
    for r in regions:
        reason = region_empty(r)
        if reason is None:
            live.append(r)
        else:
            why.setdefault(r.factor, reason)
    covered = {r.factor for r in regions}
    keep = [f for f in kept if f not in covered or any(r.factor == f for r in live)]
    gone = [(f, "its rest cannot close: " + why[f]) for f in kept if f not in keep]
    return tuple(live), keep, list(dropped) + gone


def _couple_condition(mech: Mechanism, kcm: KCM, cid: str, joints: Tuple[str, ...],
                      ls: LoopStatics, fib: int) -> Tuple[Optional[Condition], Optional[str]]:
    """An all-P loop: its relative angles must close round the loop (Π r_out r̄_in real),
    and then its angle equations are dependent: a couple loads it in every configuration."""
    closure = ls.closure
    mu = kcm.p - kcm.c
    loops = (ls.walk.joints,)
    if closure.is_number and closure != 0:
        return None, (f"loop {'-'.join(ls.walk.joints)}: its slides' directions never close "
                      "round the loop, so the mechanism cannot be assembled (empty C-space)")
    if closure == 0:
        # The factor 0 vanishes for every design: "any one factor vanishes" holds (docs/json.md).
        return Condition(id=cid, corank=1, support=joints, loops=loops,
                         factors=(sympy.Integer(0),), compact_form=Compact((EveryDesign(),)),
                         codimension=0, reading=ls.reading,
                         notes=("every configuration of every design is singular",)), None
    kept, dropped = design_factors(closure)
    return Condition(id=cid, corank=1, support=joints, loops=loops, factors=tuple(kept),
                     dropped=tuple(dropped), compact_form=Compact((Vanishes(closure),)),
                     codimension=max(0, mu + 1 - max(fib, 0)),
                     reading=ls.reading + "; it assembles only when its slides' directions close",
                     notes=("where it assembles, every configuration is singular",)), None


def chain_reading(mech: Mechanism, chain) -> str:
    """What a loaded chain does, by the kinds of its joints: its force line runs through its
    R centres and perpendicular to its slides."""
    from kcm_cli.singular.statics import is_centre

    joints = [mech.joint(j) for j in chain.joints]
    rs = [j.name for j in joints if is_centre(j)]
    ps = [j.name for j in joints if not is_centre(j)]
    if len(joints) == 1:
        return f"{joints[0].name} takes a force through its centre" if rs else \
            f"{joints[0].name} takes a force normal to its slide"
    if not ps and len(joints) == 2:
        return f"the link {rs[0]}–{rs[1]} carries its force along {rs[0]} {rs[1]}"
    if not ps:
        return f"{'–'.join(rs)} straight or folded"
    slides = ("the guide" if len(ps) == 1 else "the guides") + " of " + ", ".join(ps)
    if len(rs) >= 2 and not is_centre(joints[0]) and all(is_centre(j) for j in joints[1:]):
        return f"the rod {'–'.join(rs)} perpendicular to {slides}"
    if len(rs) >= 2:
        return (f"{', '.join(rs)} on a line perpendicular to {slides}"
                + (" (at its extreme)" if len(ps) == 1 else ""))
    return f"its force line through {rs[0]} perpendicular to {slides}" if rs else \
        f"its force line perpendicular to {slides}"


def multi_condition(mech: Mechanism, kcm: KCM, support: Support, deadline=None,
                    cache: Optional[ChainCache] = None):
    """A self-stress loading several loops at once (the 3-RPR's fourth component): the
    chains' system when every chain is a strut, else the raw self-stress system. `cache`
    (one per analysis) shares each chain's work between the supports."""
    from kcm_cli.singular.platforms import (framework_condition,  # (they import this module)
                                            platform_condition)

    platform = platform_condition(mech, kcm, support, deadline)
    if platform is None:
        platform = framework_condition(mech, kcm, support, deadline)
    if platform is not None:
        return platform, None
    joints = joint_order(mech, support.joints)
    fib = fiber(mech, support.links, joints)
    ef = explicit_form(mech, support.chains, deadline, cache)
    if ef is not None:
        # Distinct by construction (one per sign choice of the abbreviations): no tidy
        # (its key multiplies every factor out).
        kept, dropped = screen(list(ef.factors))
        lets = tuple(Let(sym, val) for sym, val in ef.lets)
        return Condition(
            id="support-" + "-".join(joints), corank=1, support=joints,
            loops=tuple(c.joints for c in support.chains), factors=tuple(kept),
            dropped=tuple(dropped), compact_form=Compact((Vanishes(ef.poly),), let=lets),
            pose_relations=ef.relations,
            codimension=kcm.p - kcm.c + 1 - max(fib, 0),
            reading=ef.reading,
            notes=rest_note(mech, support.links) + (
                "the chains' forces balance about the pivot whenever neither passes "
                "through it",
                "the factors are the polynomial's sign choices of its abbreviations, "
                "kept in that form (not multiplied out)")), None
    cs = reduced_system(mech, support.chains, kcm.pose, deadline, cache)
    if cs is None:
        cs = chain_system(mech, support.chains, kcm.pose, cache)
    if cs is None:
        cs = raw_system(mech, kcm, joints, support.links)
    branch = support.branch_links(mech.base)
    lines = "meeting in one point (or parallel)" if (len(branch) == 1 and len(
        support.chains) == 3) else "balancing"
    reading = cs.reading or ("a self-stress loads the chains together: "
                             + "; ".join(chain_reading(mech, c) for c in support.chains)
                             + f"; their force lines {lines} on {', '.join(branch)}")
    return Condition(id="support-" + "-".join(joints), corank=1, support=joints,
                     loops=tuple(c.joints for c in support.chains),
                     system=System(cs.equations, cs.unknowns, cs.reason),
                     compact_form=Compact((Implicit(cs.relations),)),
                     pose_relations=cs.relations,
                     codimension=kcm.p - kcm.c + 1 - max(fib, 0), reading=reading,
                     notes=rest_note(mech, support.links)), None

