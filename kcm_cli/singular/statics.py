"""The geometry of a self-stress on a loop or a chain: the elimination, done by statics.

Every link of a loaded loop has two loaded joints, so one wrench w passes round the loop
unchanged. An R joint transmits no moment about its centre, so w is a force whose line ℓ
passes through every R centre of the loop; a P joint transmits no force along its slide, so
ℓ is perpendicular to every slide (Eq. 13 for the RRRP: the R joints collinear, the line
perpendicular to the slide). Each link then lies along ℓ up to a half turn: its angle is fixed
up to n·π, and the loop closure along ℓ becomes linear in signed *arms* ρ_L (distance between
two R centres, from an R centre to a slide line, or between two parallel slide lines):

    ρ_0 ± ρ_1 ± … ± ρ_m = 0                                   (Eqs. 14 and 19)

while the closure across ℓ is taken up by the slides. This replaces the Gröbner-basis
elimination of the paper's Sec. 3 by one sum per loop.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import sympy

from kcm_cli.io.model import Joint, Mechanism
from kcm_cli.kinematics.joints import kind_of
from kcm_cli.kinematics.pose import Frames, Pose, cross, trig_normal
from kcm_cli.singular.conditions import AngleRelation, SignedSum, SlideAtExtreme
from kcm_cli.singular.factors import has_root, positive_form, sign_family
from kcm_cli.singular.supports import Chain


def length(v) -> sympy.Expr:
    """|v| as an expression; any sign will do, since arms enter with ± (Abs dropped)."""
    s2 = sympy.factor(trig_normal(v[0] ** 2 + v[1] ** 2))
    r = sympy.sqrt(s2)
    return r.replace(lambda e: isinstance(e, sympy.Abs), lambda e: e.args[0])


def perp(v):
    return (-v[1], v[0])


@dataclass(frozen=True)
class Arm:
    """What one link of a loaded loop or chain contributes (module docstring)."""

    link: str
    joints: Tuple[str, str]
    length: sympy.Expr  # ρ, up to sign
    direction: Optional[Tuple[sympy.Expr, sympy.Expr]]  # of ℓ in the link's frame
    parallel: Optional[sympy.Expr] = None  # P–P link: cross(r1, r2), must vanish


def arm(mech: Mechanism, link: str, a: Joint, b: Joint) -> Arm:
    """The arm of `link` between its loaded joints a and b: the distance, along the force
    line ℓ, between what each joint presents to the link (`joints.Element`): two centres
    (ℓ through both), a centre and a slide (ℓ normal to the slide), or two slides (which
    must be parallel; ℓ normal to both)."""
    ea, eb = kind_of(a).element(a, link), kind_of(b).element(b, link)
    names = (a.name, b.name)
    if ea.is_centre and eb.is_centre:
        pa, pb = ea.point, eb.point
        v = (sympy.expand(pb[0] - pa[0]), sympy.expand(pb[1] - pa[1]))
        zero = v[0] == 0 and v[1] == 0
        return Arm(link, names, sympy.Integer(0) if zero else positive_form(length(v)),
                   None if zero else v)
    if not ea.is_centre and not eb.is_centre:
        r1, r2 = ea.direction, eb.direction
        rho = _across(ea.point, eb.point, r1)
        return Arm(link, names, _signless(rho), perp(r1), parallel=sympy.expand(cross(r1, r2)))
    centre, slide = (ea, eb) if ea.is_centre else (eb, ea)
    # Distance from the centre to the slide line; ℓ runs along the slide's normal.
    return Arm(link, names, _signless(_across(slide.point, centre.point, slide.direction)),
               perp(slide.direction))


def _across(q, c, r) -> sympy.Expr:
    """Signed distance of point c from the line through q along r."""
    return sympy.expand(cross((c[0] - q[0], c[1] - q[1]), r)) / length(r)


def _signless(rho: sympy.Expr) -> sympy.Expr:
    """A distance divided by |r|: cancel the root when there is one, sign dropped."""
    return positive_form(sympy.cancel(rho) if has_root(rho) else rho)


def arms_along(mech: Mechanism, walk: Chain, closed: bool) -> List[Arm]:
    """The arms of the links of a walk: interior links, and for a closed walk its start."""
    joints = [mech.joint(j) for j in walk.joints]
    out = []
    for i in range(1, len(walk.links) - 1):
        out.append(arm(mech, walk.links[i], joints[i - 1], joints[i]))
    if closed:
        out.insert(0, arm(mech, walk.links[0], joints[-1], joints[0]))
    return out


def declared_order(mech: Mechanism, lengths: Sequence[sympy.Expr]) -> List[sympy.Expr]:
    """Arms sorted by the declaration order of their parameters, so that conditions read as
    the user wrote the design (d0 ± l1 ± l2 ± d3 for the RRRP, l1 ± l2 ± l3 ± l4)."""
    rank = {p.symbol: i for i, p in enumerate(mech.parameters)}

    def key(e):
        ids = sorted(rank[s] for s in e.free_symbols if s in rank)
        return ids or [len(rank)]

    return sorted(lengths, key=key)


def angle_of(v) -> sympy.Expr:
    """arg v, simplified: a positive common factor dropped, k(cos t, sin t) read as t."""
    x, y = sympy.factor(v[0]), sympy.factor(v[1])
    g = sympy.gcd(x, y)
    if g != 0 and g.is_positive:
        x, y = sympy.cancel(x / g), sympy.cancel(y / g)
    for sgn, shift in ((1, 0), (-1, sympy.pi)):
        if isinstance(sgn * x, sympy.cos) and isinstance(sgn * y, sympy.sin) and \
                (sgn * x).args[0] == (sgn * y).args[0]:
            return (sgn * x).args[0] + shift
    return sympy.atan2(y, x)


def mod_pi(e: sympy.Expr) -> sympy.Expr:
    q = sympy.nsimplify(e / sympy.pi) if e.is_number else e / sympy.pi
    if q.is_Rational:
        return sympy.pi * (q - sympy.floor(q))
    return e


def is_centre(j: Joint) -> bool:
    """Whether the joint presents a centre to its links (an R joint), not a slide."""
    return kind_of(j).element(j, j.plus).is_centre


@dataclass(frozen=True)
class LoopStatics:
    """The line-stress of one loop: its arms, Grashof-type factors and pose relations."""

    walk: Chain
    arms: Tuple[Arm, ...]
    factors: Tuple[sympy.Expr, ...]
    sum: Optional[SignedSum]  # ρ_0 ± ρ_1 ± … = 0; None for an all-P loop
    relations: Tuple[AngleRelation, ...]  # link angles, Eq. 13
    positions: Tuple[SlideAtExtreme, ...]  # slides at their extremes, Eq. 18
    parallel: Tuple[Tuple[str, sympy.Expr], ...]  # P–P links: slides must be parallel
    reading: str
    couple: bool  # an all-P loop: the self-stress is a pure couple
    closure: sympy.Expr = sympy.Integer(0)  # all-P loop: Im Π r_out r̄_in, zero when it closes


def loop_statics(mech: Mechanism, walk: Chain, pose: Pose, deadline=None,
                 expand: bool = False) -> LoopStatics:
    """What a self-stress along one loop forces: its factors, pose relations, reading
    (`expand`: square-root arms multiplied out whatever the size, `sign_family`)."""
    joints = [mech.joint(j) for j in walk.joints]
    rj = [j.name for j in joints if is_centre(j)]
    pj = [j.name for j in joints if not is_centre(j)]
    arms = arms_along(mech, walk, closed=True)
    if not rj:
        return LoopStatics(walk, tuple(arms), (), None, (), (), (),
                           f"an all-P loop ({', '.join(pj)}): its angle equations are "
                           "dependent, a couple loads it in every configuration", True,
                           _angle_closure(mech, walk))
    lengths = declared_order(mech, [a.length for a in arms])
    factors = tuple(sign_family(lengths, deadline, expand))
    relations = _relations(mech, arms, joints)
    positions = _slide_positions(mech, joints, pose)
    parallel = tuple((a.link, a.parallel) for a in arms
                     if a.parallel is not None and sympy.simplify(a.parallel) != 0)
    if pj:
        slides = "the slide" + ("s of " if len(pj) > 1 else " of ") + ", ".join(pj)
        reading = (f"the R joints {', '.join(rj)} are collinear, on a line perpendicular to "
                   f"{slides}")
    else:
        reading = f"the R joints {', '.join(rj)} are collinear: the loop is flattened"
    return LoopStatics(walk, tuple(arms), factors, SignedSum(tuple(l for l in lengths if l != 0)),
                       relations, positions, parallel, reading, False)


def _angle_closure(mech: Mechanism, walk: Chain) -> sympy.Expr:
    """Each P joint makes its two slides parallel, so going round an all-P loop the turns
    from each link's incoming slide to its outgoing one must add up to 0 mod π:
    Im Π (r_out · conj r_in) = 0 (as complex numbers)."""
    joints = [mech.joint(j) for j in walk.joints]
    z = sympy.Integer(1)
    n = len(joints)
    for i in range(n):
        link = walk.links[i]
        r_in = joints[i - 1].direction_on(link)
        r_out = joints[i].direction_on(link)
        z = sympy.expand(z * (r_out[0] + sympy.I * r_out[1]) * (r_in[0] - sympy.I * r_in[1]))
    return trig_normal(sympy.im(z))


def _relations(mech: Mechanism, arms: Sequence[Arm],
               joints: Sequence[Joint]) -> Tuple[AngleRelation, ...]:
    """θ_A + a_A ≡ θ_B + a_B (mod π) for consecutive links A, B along ℓ, as Eq. 13."""
    m = len(arms)
    pairs = []
    for i in range(m):
        a, b, j = arms[i], arms[(i + 1) % m], joints[i]
        if kind_of(j).fixes_angle or a.direction is None or b.direction is None:
            continue  # the joint fixes this relative angle already on the C-space
        pairs.append((a, b))
    needed = max(0, sum(1 for x in arms if x.direction is not None) - 1
                 - sum(1 for j in joints if kind_of(j).fixes_angle))
    while len(pairs) > needed:
        # Drop the relation through the start (the base): it follows from the others.
        pairs.pop(0)
    out = []
    for n, (a, b) in enumerate(pairs, 1):
        ga, gb = angle_of(a.direction), angle_of(b.direction)
        if a.link == mech.base:
            out.append(AngleRelation(b.link, None, mod_pi(ga - gb), n))
        elif b.link == mech.base:
            out.append(AngleRelation(a.link, None, mod_pi(gb - ga), n))
        else:
            out.append(AngleRelation(a.link, b.link, mod_pi(gb - ga), n))
    return tuple(out)


def _slide_positions(mech: Mechanism, joints: Sequence[Joint],
                     pose: Pose) -> Tuple[SlideAtExtreme, ...]:
    """R centres on both sides of a run of P joints face each other across the slide.

    With one run, the closure across ℓ implies it; with two or more, each is a condition
    (Eq. 18: x_{1,4} c_1 + y_{1,4} s_1 = 0)."""
    frames = Frames(mech, pose)
    n = len(joints)
    r_idx = [i for i, j in enumerate(joints) if is_centre(j)]
    runs = []
    for k, i in enumerate(r_idx):
        nxt = r_idx[(k + 1) % len(r_idx)]
        between = [joints[t % n] for t in range(i + 1, nxt + (n if nxt <= i else 0))]
        if between:
            runs.append((joints[i], joints[nxt], between[0]))
    if len(runs) < 2:
        return ()
    out = []
    for ra, rb, p in runs:
        ca = frames.place(ra.plus, ra.points[0])
        cb = frames.place(rb.plus, rb.points[0])
        slide = frames.rotate(p.minus, p.directions[1])
        e = _modulo_slide(trig_normal((cb - ca).dot(slide)), p, frames)
        out.append(SlideAtExtreme(p.name, (ra.name, rb.name), e))
    return tuple(out)


def _modulo_slide(e: sympy.Expr, p: Joint, frames: Frames) -> sympy.Expr:
    """Drop what the P joint's own parallelism equation (Eq. 4, first row) makes zero on the
    C-space and group by the slide's direction: (x_link4 - x_link1)*cos(theta_link1) + …
    = 0, as in Eq. 18."""
    f = kind_of(p).equations(p, frames)[0]
    gens = sorted(f.atoms(sympy.sin, sympy.cos), key=lambda g: (
        g.args[0] != frames.pose.theta(p.plus) if p.plus != frames.base else True, sympy.sstr(g)))
    if f != 0 and gens:
        try:
            others = sorted(e.free_symbols | (e.atoms(sympy.sin, sympy.cos) - set(gens)),
                            key=sympy.sstr)
            _, e = sympy.reduced(e, [f], *gens, *others, order="lex")
        except (sympy.PolynomialError, sympy.CoercionFailed):
            pass
    trig = sorted(frames.rotate(p.minus, p.directions[1]).atoms(sympy.sin, sympy.cos),
                  key=sympy.sstr)
    return sympy.collect(sympy.expand(e), trig) if trig else e
