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
from itertools import product
from typing import List, Optional, Sequence, Tuple

import sympy

from kcm_cli.kinematics.pose import Frames, Pose, cross, trig_normal
from kcm_cli.io.model import Joint, JointType, Mechanism
from kcm_cli.singular.supports import Chain


def length(v) -> sympy.Expr:
    """|v| as an expression; any sign will do, since arms enter with ± (Abs dropped)."""
    s2 = sympy.factor(trig_normal(v[0] ** 2 + v[1] ** 2))
    r = sympy.sqrt(s2)
    return r.replace(lambda e: isinstance(e, sympy.Abs), lambda e: e.args[0])


def has_root(e: sympy.Expr) -> bool:
    """Whether e contains a fractional power (a square root of a non-square)."""
    return any(p.exp.is_Rational and not p.exp.is_Integer for p in e.atoms(sympy.Pow))


def positive_form(e: sympy.Expr) -> sympy.Expr:
    """A sign-free representative for display: −d0 → d0."""
    e = sympy.expand(e) if not has_root(e) else e
    return -e if e.could_extract_minus_sign() else e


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
    pa, pb = a.point_on(link), b.point_on(link)
    if a.type is JointType.R and b.type is JointType.R:
        v = (sympy.expand(pb[0] - pa[0]), sympy.expand(pb[1] - pa[1]))
        zero = v[0] == 0 and v[1] == 0
        return Arm(link, (a.name, b.name), sympy.Integer(0) if zero else positive_form(length(v)),
                   None if zero else v)
    if a.type is JointType.P and b.type is JointType.P:
        r1, r2 = a.direction_on(link), b.direction_on(link)
        gap = (pb[0] - pa[0], pb[1] - pa[1])
        rho = sympy.expand(cross(gap, r1)) / length(r1)
        return Arm(link, (a.name, b.name), _signless(rho), perp(r1),
                   parallel=sympy.expand(cross(r1, r2)))
    rj, pj = (a, b) if a.type is JointType.R else (b, a)
    c, q, r = rj.point_on(link), pj.point_on(link), pj.direction_on(link)
    # Distance from the R centre to the slide line; ℓ runs along the slide's normal.
    rho = sympy.expand(cross((c[0] - q[0], c[1] - q[1]), r)) / length(r)
    return Arm(link, (a.name, b.name), _signless(rho), perp(r))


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


def sign_family(lengths: Sequence[sympy.Expr]) -> List[sympy.Expr]:
    """ρ_0 ± ρ_1 ± … as polynomial factors, first sign fixed, in binary sign order.

    Arms that are square roots (the distance of two general points, like anchors 2 and 3 of
    the 3-RPR) are multiplied out over their signs, Π_ε (A + Σ ε_j √R_j), which is even in
    every √R_j and so a polynomial: FORMAT.md's factors are polynomials in the design."""
    nz = [sympy.expand(l) for l in lengths if l != 0]
    if not nz:
        return [sympy.Integer(0)]
    rational = [l for l in nz if not has_root(l)]
    radical = [l for l in nz if has_root(l)]
    if not rational:
        rational, radical = radical[:1], radical[1:]
    linear = _explicit_family(rational)
    if not radical:
        return linear
    a = sympy.Dummy("a")
    roots = [sympy.Dummy(f"r{j}") for j in range(len(radical))]
    prod = sympy.expand(sympy.Mul(*[a + sum(e * r for e, r in zip(signs, roots))
                                    for signs in product((1, -1), repeat=len(roots))]))
    # Only even powers of each root remain: replace r_j² by R_j = ρ_j².
    squares = {r: sympy.expand(l ** 2) for r, l in zip(roots, radical)}
    poly = sympy.Poly(prod, *roots)
    reduced = sympy.Integer(0)
    for powers, coeff in poly.terms():
        if any(k % 2 for k in powers):
            return _explicit_family(nz)  # not even (cannot happen): keep the roots
        term = coeff
        for r, k in zip(roots, powers):
            term *= squares[r] ** (k // 2)
        reduced += term
    return [trig_normal(reduced.subs(a, f)) for f in linear]


def _explicit_family(nz):
    """nz[0] ± nz[1] ± …, first sign fixed, in binary sign order (each −l expanded once)."""
    pairs = [(l, sympy.expand(-l)) for l in nz[1:]]
    return [sympy.Add(nz[0], *[p if s > 0 else m for s, (p, m) in zip(signs, pairs)])
            for signs in product((1, -1), repeat=len(pairs))]


def compact(lengths: Sequence[sympy.Expr], rhs: str = "0") -> str:
    nz = [l for l in lengths if l != 0]
    if not nz:
        return f"0 = {rhs}"

    def show(e):
        s = sympy.sstr(e)
        return f"({s})" if isinstance(e, sympy.Add) else s

    return " ± ".join(show(l) for l in nz) + f" = {rhs}"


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


def _plus(e: sympy.Expr) -> str:
    if e == 0:
        return ""
    s = sympy.sstr(e)
    return f" - {s[1:]}" if s.startswith("-") else f" + {s}"


@dataclass(frozen=True)
class LoopStatics:
    """The line-stress of one loop: its arms, Grashof-type factors and pose conditions."""

    walk: Chain
    arms: Tuple[Arm, ...]
    factors: Tuple[sympy.Expr, ...]
    compact: str
    relations: Tuple[str, ...]  # link angles, like Eq. 13
    positions: Tuple[Tuple[str, sympy.Expr], ...]  # (label, expression = 0) for slides
    parallel: Tuple[Tuple[str, sympy.Expr], ...]  # P–P links: slides must be parallel
    reading: str
    couple: bool  # an all-P loop: the self-stress is a pure couple
    closure: sympy.Expr = sympy.Integer(0)  # all-P loop: Im Π r_out r̄_in, zero when it closes


def loop_statics(mech: Mechanism, walk: Chain, pose: Pose) -> LoopStatics:
    joints = [mech.joint(j) for j in walk.joints]
    rj = [j.name for j in joints if j.type is JointType.R]
    pj = [j.name for j in joints if j.type is JointType.P]
    arms = arms_along(mech, walk, closed=True)
    if not rj:
        return LoopStatics(walk, tuple(arms), (), "", (), (), (),
                           f"an all-P loop ({', '.join(pj)}): its angle equations are "
                           "dependent, a couple loads it in every configuration", True,
                           _angle_closure(mech, walk))
    lengths = declared_order(mech, [a.length for a in arms])
    factors = tuple(sign_family(lengths))
    relations = _relations(mech, walk, arms, joints, pose)
    positions = _slide_positions(mech, walk, joints, pose)
    parallel = tuple((a.link, a.parallel) for a in arms
                     if a.parallel is not None and sympy.simplify(a.parallel) != 0)
    if pj:
        slides = "the slide" + ("s of " if len(pj) > 1 else " of ") + ", ".join(pj)
        reading = (f"the R joints {', '.join(rj)} are collinear, on a line perpendicular to "
                   f"{slides}")
    else:
        reading = f"the R joints {', '.join(rj)} are collinear: the loop is flattened"
    return LoopStatics(walk, tuple(arms), factors, compact(lengths), relations, positions,
                       parallel, reading, False)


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


def _relations(mech, walk, arms, joints, pose) -> Tuple[str, ...]:
    """θ_A + a_A ≡ θ_B + a_B (mod π) for consecutive links A, B along ℓ, as Eq. 13."""
    m = len(arms)
    pairs = []
    for i in range(m):
        a, b, j = arms[i], arms[(i + 1) % m], joints[i]
        if j.type is JointType.P or a.direction is None or b.direction is None:
            continue  # a P joint fixes this relative angle already on the C-space
        pairs.append((a, b))
    needed = max(0, sum(1 for x in arms if x.direction is not None) - 1
                 - sum(1 for j in joints if j.type is JointType.P))
    while len(pairs) > needed:
        # Drop the relation through the start (the base): it follows from the others.
        pairs.pop(0)
    out = []
    for n, (a, b) in enumerate(pairs, 1):
        ga, gb = angle_of(a.direction), angle_of(b.direction)
        if a.link == mech.base:
            out.append(f"theta_{b.link} = {sympy.sstr(mod_pi(ga - gb))} + n{n}*pi")
        elif b.link == mech.base:
            out.append(f"theta_{a.link} = {sympy.sstr(mod_pi(gb - ga))} + n{n}*pi")
        else:
            out.append(f"theta_{a.link} = theta_{b.link}{_plus(mod_pi(gb - ga))} + n{n}*pi")
    return tuple(out)


def _slide_positions(mech, walk, joints, pose) -> Tuple[Tuple[str, sympy.Expr], ...]:
    """R centres on both sides of a run of P joints face each other across the slide.

    With one run, the closure across ℓ implies it; with two or more, each is a condition
    (Eq. 18: x_{1,4} c_1 + y_{1,4} s_1 = 0)."""
    frames = Frames(mech, pose)
    n = len(joints)
    r_idx = [i for i, j in enumerate(joints) if j.type is JointType.R]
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
        out.append((f"{p.name} at its extreme: {ra.name} and {rb.name} face each other "
                    f"across the slide", e))
    return tuple(out)


def _modulo_slide(e: sympy.Expr, p: Joint, frames: Frames) -> sympy.Expr:
    """Drop what the P joint's own parallelism equation makes zero on the C-space and group
    by the slide's direction: (x_link4 - x_link1)*cos(theta_link1) + … = 0, as in Eq. 18."""
    f = trig_normal(cross(frames.rotate(p.plus, p.directions[0]),
                          frames.rotate(p.minus, p.directions[1])))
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


# ---------------------------------------------------------------------------------------
# Several loops: chains between branching links, each straight along its own line.


@dataclass(frozen=True)
class ChainSystem:
    equations: Tuple[sympy.Expr, ...]
    unknowns: Tuple[sympy.Symbol, ...]
    descriptions: Tuple[str, ...]
    reason: str


def chain_system(mech: Mechanism, chains: Sequence[Chain], pose: Pose) -> Optional[ChainSystem]:
    """Each loaded chain with R joints at both ends acts as a straight strut: the distance
    of its end centres is ± its arms, and its force acts along the line through them.
    Equilibrium of each branching link then needs these lines to balance. Returns None when
    a chain ends in a P joint or carries no arm (the general system is used instead)."""
    frames = Frames(mech, pose)
    branch, lines, eqs, desc = [], [], [], []
    for c in chains:
        first, last = mech.joint(c.joints[0]), mech.joint(c.joints[-1])
        if first.type is not JointType.R or last.type is not JointType.R or len(c.joints) < 2:
            return None
        arms = arms_along(mech, c, closed=False)
        lengths = [a.length for a in arms if a.length != 0]
        if not lengths or any(a.parallel is not None and sympy.simplify(a.parallel) != 0
                              for a in arms):
            return None
        x, y = c.ends
        cx = frames.place(x, first.point_on(x))
        cy = frames.place(y, last.point_on(y))
        d2 = trig_normal((cy - cx).dot(cy - cx))
        fam = sign_family(lengths)
        eqs.append(sympy.Mul(*[sympy.Add(d2, -sympy.expand(f ** 2)) for f in fam],
                             evaluate=False) if len(fam) > 1 else sympy.expand(d2 - fam[0] ** 2))
        desc.append(f"chain {'-'.join(c.joints)} straight: |{first.name} {last.name}| = "
                    + compact(lengths).replace(" = 0", "").replace(" ± ", " ± "))
        lines.append((c, cx, cy))
        for l in c.ends:
            if l != mech.base and l not in branch:
                branch.append(l)
    unknowns: List[sympy.Symbol] = []
    for l in branch:
        unknowns.extend(pose.symbols[3 * pose.links.index(l): 3 * pose.links.index(l) + 3])
    # Equilibrium of every branching link under the struts' forces μ_e (C_y − C_x).
    mus = [sympy.Symbol(f"mu_{i}", real=True) for i in range(len(lines))]
    balance = []
    for l in branch:
        fx = fy = m = sympy.Integer(0)
        a = sympy.Matrix(pose.xy(l))
        for mu, (c, cx, cy) in zip(mus, lines):
            w = cy - cx
            for end, point, sgn in ((c.ends[0], cx, 1), (c.ends[1], cy, -1)):
                if end == l:
                    fx += sgn * mu * w[0]
                    fy += sgn * mu * w[1]
                    m += sgn * mu * cross(point - a, w)
        balance.extend([fx, fy, m])
    if len(branch) == 1 and len(lines) == 3:
        # Three forces on one link balance iff their lines meet in a point (or are
        # parallel): the 3 × 3 determinant of their coefficients vanishes.
        mat = sympy.Matrix([[sympy.expand(b).coeff(mu) for mu in mus] for b in balance])
        eqs.append(trig_normal(mat.det(method="berkowitz")))
        desc.append("the lines of the chains " + ", ".join("-".join(c.joints) for c, _, _ in lines)
                    + " meet in one point (or are parallel)")
    else:
        eqs.extend(trig_normal(b.subs(mus[0], 1)) for b in balance)
        unknowns.extend(mus[1:])
        desc.append("the chains' forces mu_i (mu_0 = 1, all non-zero) balance every branching link")
    return ChainSystem(tuple(eqs), tuple(unknowns), tuple(desc),
                       "eliminating the branching links' poses needs the discriminant of a "
                       "forward-kinematics system (degree 6 for a 3-RPR platform): left implicit")


def raw_system(mech: Mechanism, kcm, joints: Sequence[str], links: Sequence[str],
               constrained: Optional[Sequence[str]] = None):
    """The general self-stress system on a support: the constraint equations of the
    `constrained` joints (default: the support's), λᵀ JF = 0 on the links, |λ| = 1, with λ on
    the support's joints (non-zero on every one of them)."""
    rows = [i for i, (jn, _) in enumerate(kcm.rows) if jn in joints]
    held = [i for i, (jn, _) in enumerate(kcm.rows) if jn in (constrained or joints)]
    lam = [sympy.Symbol(f"lambda_{kcm.rows[i][0]}_{kcm.rows[i][1]}", real=True) for i in rows]
    pose = kcm.pose
    unknowns = []
    for l in links:
        if l != mech.base:
            unknowns.extend(pose.symbols[3 * pose.links.index(l): 3 * pose.links.index(l) + 3])
    eqs = [kcm.equations[i] for i in held]
    for u in unknowns:
        e = trig_normal(sum(lm * sympy.diff(kcm.equations[i], u) for lm, i in zip(lam, rows)))
        if e != 0:
            eqs.append(e)
    eqs.append(sum(lm ** 2 for lm in lam) - 1)
    return ChainSystem(tuple(eqs), tuple(unknowns) + tuple(lam),
                       ("constraint equations of the joints",
                        "lambda^T JF = 0 on the loaded links, |lambda| = 1"),
                       "general self-stress system: no closed form for this support")
