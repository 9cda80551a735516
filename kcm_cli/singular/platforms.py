"""The all-legs component of a three-legged platform (3-RRR, 3-RPR, 3-PRR, …): a closed
form from the platform's forward kinematics (issue 9, item 2).

A support whose one branching link B (the platform) is joined to the base by three chains
(the legs), every joint loaded, is singular where each leg is at its extreme and the three
legs' force lines meet in one point on B. Each leg at its extreme is one constraint on B's
pose (φ, X, Y), by the kinds of its end joints (the statics of `statics.py` along it):

- *distance* (R at both ends: R-R-R straight or folded, R-P-R with B_i A_i perpendicular to
  its slide): |X + R(φ) p_i − a_i| = s_i, s_i = ρ_1 ± ρ_2 ± … its arms;
- *line* (P on the base, R at the platform: P-R-R with its rod perpendicular to the guide):
  n_i · (X + R(φ) p_i − g_i) = s_i, n_i the guide's unit normal, s_i = ± its arms (the
  R centre's offset from the slide and the rod).

The three constraints, with the lengths s_i fixed, hold the platform in finitely many poses
(its assembly modes); the force lines meet exactly where two of them merge (the Jacobian of
the three constraints in (φ, X, Y) is singular there). X and Y enter linearly once one
distance constraint is subtracted from the others, so they are eliminated by Cramer's rule;
what is left is one equation in cos φ, sin φ, with t = tan(φ/2) a polynomial P(t) (the
forward-kinematics polynomial, degree ≤ 6 once the factors 1 + t² are removed). The
condition is that P has a double real root (discriminant_t P = 0 at a real root; φ = π is
t = ∞: P's degree drops). With three line legs the equation is A cos φ + B sin φ = C and the
condition is explicit: A² + B² − C² = 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import List, Optional, Sequence, Tuple

import sympy

from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.kinematics.pose import trig_normal
from kcm_cli.singular.conditions import (Compact, Condition, DoubleRoot, LegAtExtreme, Let,
                                         LinesMeet, PlatformLeg, SignedSum, Vanishes)
from kcm_cli.singular.factors import EXPAND_BUDGET, screen, sign_family, tidy
from kcm_cli.singular.statics import arms_along, is_centre, length
from kcm_cli.singular.supports import Chain, Support

T = sympy.Symbol("t", real=True)  # tan(φ/2)


@dataclass(frozen=True)
class Leg:
    """One leg at its extreme, in the base frame: `kind` "distance" (|q − anchor| = s) or
    "line" (normal · (q − anchor) = s), q = X + R(φ) `point` the platform joint; `length`
    the signed sum s stands for; `joints` base joint first."""

    chain: Chain
    kind: str
    anchor: Tuple[sympy.Expr, sympy.Expr]
    normal: Optional[Tuple[sympy.Expr, sympy.Expr]]
    point: Tuple[sympy.Expr, sympy.Expr]
    length: SignedSum


def _leg(mech: Mechanism, c: Chain, platform: str) -> Optional[Leg]:
    """The leg of chain `c` (from the base to the platform), or None when its kind is not
    one of the two above (a slide at the platform end, a P–P link, no arm)."""
    if c.ends == (platform, mech.base):
        c = c.reversed()
    if c.ends != (mech.base, platform) or len(c.joints) < 2:
        return None
    first, last = mech.joint(c.joints[0]), mech.joint(c.joints[-1])
    if not is_centre(last):
        return None
    if not is_centre(first) and not all(is_centre(mech.joint(j)) for j in c.joints[1:]):
        return None  # a slide on the base and another: the force line is over-determined
    arms = arms_along(mech, c, closed=False)
    if any(a.parallel is not None for a in arms):
        return None
    terms = tuple(a.length for a in arms if a.length != 0)
    if not terms:
        return None
    point = tuple(sympy.expand(v) for v in last.point_on(platform))
    anchor = tuple(sympy.expand(v) for v in first.point_on(mech.base))
    if is_centre(first):
        return Leg(c, "distance", anchor, None, point, SignedSum(terms))
    u = first.direction_on(mech.base)
    norm = length(u)
    normal = (sympy.expand(-u[1] / norm), sympy.expand(u[0] / norm))
    return Leg(c, "line", anchor, normal, point, SignedSum(terms))


def platform_legs(mech: Mechanism, support: Support) -> Optional[Tuple[str, Tuple[Leg, ...]]]:
    """(the platform, its three legs) when the support is an all-legs support of a
    three-legged platform: one branching link, three chains from it to the base, every
    joint of the mechanism loaded; else None."""
    branch = support.branch_links(mech.base)
    if len(branch) != 1 or len(support.chains) != 3:
        return None
    if set(support.joints) != {j.name for j in mech.joints}:
        return None
    legs = [_leg(mech, c, branch[0]) for c in support.chains]
    if any(l is None for l in legs):
        return None
    return branch[0], tuple(legs)


class _Algebra:
    """Polynomial arithmetic over the design, fast: the design's non-polynomial atoms
    (cos β, sin β, square roots) become generators of a sparse polynomial ring over QQ,
    with sin² = 1 − cos² as the one reduction (the normal form of `trig_normal`)."""

    def __init__(self, exprs: Sequence[sympy.Expr], lead: Sequence[sympy.Symbol]):
        atoms = set()
        for e in exprs:
            e = sympy.sympify(e)
            atoms |= {a for a in e.atoms(sympy.Function, sympy.Pow)
                      if not (isinstance(a, sympy.Pow) and a.exp.is_Integer)}
        for a in list(atoms):
            if isinstance(a, sympy.sin):
                atoms.add(sympy.cos(a.args[0]))
        atoms = sorted(atoms, key=sympy.default_sort_key)
        self.sub = {a: sympy.Dummy(f"g{k}") for k, a in enumerate(atoms)}
        self.back = {v: k for k, v in self.sub.items()}
        symbols = set()
        for e in exprs:
            symbols |= sympy.sympify(e).free_symbols
        sins = [self.sub[a] for a in atoms if isinstance(a, sympy.sin)]
        rest = [self.sub[a] for a in atoms if not isinstance(a, sympy.sin)]
        design = sorted(symbols - set(lead), key=sympy.default_sort_key)
        self.ring, *_ = sympy.ring(sins + list(lead) + rest + design, sympy.QQ)
        self.ideal = [self.ring(self.sub[a] ** 2 + self.sub[sympy.cos(a.args[0])] ** 2 - 1)
                      for a in atoms if isinstance(a, sympy.sin)]

    def __call__(self, e) -> "sympy.polys.rings.PolyElement":
        return self.ring.from_expr(sympy.expand(sympy.sympify(e).xreplace(self.sub)))

    def gen(self, sym: sympy.Symbol):
        return self.ring.gens[self.ring.symbols.index(sym)]

    def nf(self, p):
        return p.rem(self.ideal) if self.ideal else p

    def expr(self, p) -> sympy.Expr:
        return p.as_expr().xreplace(self.back)


def _rot(c, s, p):
    return (c * p[0] - s * p[1], s * p[0] + c * p[1])


C_PHI, S_PHI = sympy.symbols("c_phi s_phi", real=True)


def fk_equation(legs: Sequence[Leg], lengths: Sequence[sympy.Expr], alg: _Algebra):
    """The platform's forward-kinematics equation in c = cos φ, s = sin φ (X, Y
    eliminated by Cramer's rule), an element of `alg`'s ring, with the legs' lengths
    `lengths` (symbols or values); and the platform's position (x_num, y_num, den) by
    Cramer's rule (None for three line legs)."""
    c, s = alg.gen(C_PHI), alg.gen(S_PHI)
    lin = []  # (a, b, k): a X + b Y + k = 0
    circles = []
    for leg, e in zip(legs, lengths):
        p = (alg(leg.point[0]), alg(leg.point[1]))
        v = _rot(c, s, p)
        w = (v[0] - alg(leg.anchor[0]), v[1] - alg(leg.anchor[1]))  # R p − anchor
        e = alg(e)
        if leg.kind == "line":
            n = (alg(leg.normal[0]), alg(leg.normal[1]))
            lin.append((n[0], n[1], n[0] * w[0] + n[1] * w[1] - e))
        else:
            circles.append((w, w[0] ** 2 + w[1] ** 2 - e ** 2))
    # |X + w|² − e² = X·X + 2 X·w + |w|² − e²: two circles' difference is linear in X
    for w, k in circles[1:]:
        w0, k0 = circles[0]
        lin.append((2 * (w[0] - w0[0]), 2 * (w[1] - w0[1]), k - k0))
    if not circles:
        (a1, b1, k1), (a2, b2, k2), (a3, b3, k3) = lin
        det = (a1 * (b2 * k3 - b3 * k2) - b1 * (a2 * k3 - a3 * k2) + k1 * (a2 * b3 - a3 * b2))
        return alg.nf(det), None
    (a1, b1, k1), (a2, b2, k2) = lin[:2]
    det = a1 * b2 - a2 * b1
    xn = -(k1 * b2 - k2 * b1)  # X = xn / det
    yn = -(a1 * k2 - a2 * k1)
    w0, k0 = circles[0]
    position = (alg.nf(xn), alg.nf(yn), alg.nf(det))
    return alg.nf(xn ** 2 + yn ** 2 + 2 * det * (xn * w0[0] + yn * w0[1]) + det ** 2 * k0), \
        position


def in_t(eq, alg: _Algebra, deadline=None) -> Tuple[sympy.Expr, ...]:
    """eq(c, s) on the circle as a polynomial in t = tan(φ/2): (1 + t²)^m eq with the
    factors 1 + t² that the circle brings removed; its coefficients, constant first, and
    its number of terms."""
    c, s, t = alg.gen(C_PHI), alg.gen(S_PHI), alg.gen(T)
    ic, is_ = alg.ring.symbols.index(C_PHI), alg.ring.symbols.index(S_PHI)
    m = max((mon[ic] + mon[is_] for mon in eq.monoms()), default=0)
    one = 1 + t ** 2
    cos_t, sin_t = 1 - t ** 2, 2 * t
    out = alg.ring.zero
    powers = {}
    for mon, coeff in eq.terms():
        i, j = mon[ic], mon[is_]
        rest = list(mon)
        rest[ic] = rest[is_] = 0
        key = (i, j)
        if key not in powers:
            powers[key] = cos_t ** i * sin_t ** j * one ** (m - i - j)
        out += alg.ring({tuple(rest): coeff}) * powers[key]
    out = alg.nf(out)
    while out:
        if deadline is not None:
            deadline.check("the forward-kinematics polynomial of a platform")
        (q,), r = out.div([one])
        if r:
            break
        out = q
    it = alg.ring.symbols.index(T)
    by_k = {}
    for mon, coeff in out.terms():
        k = mon[it]
        rest = list(mon)
        rest[it] = 0
        by_k[k] = by_k.get(k, alg.ring.zero) + alg.ring({tuple(rest): coeff})
    deg = max(by_k, default=0)
    return tuple(alg.expr(by_k.get(k, alg.ring.zero)) for k in range(deg + 1)), len(out)


def _fresh(mech: Mechanism, stem: str, n: int) -> Tuple[sympy.Symbol, ...]:
    """n symbols stem1, stem2, … (or one named `stem`), none a parameter's name."""
    taken = {p.name for p in mech.parameters}
    for s in (stem, stem + "_", stem + "_leg"):
        names = [s] if n == 0 else [f"{s}{i}" for i in range(1, n + 1)]
        if not taken.intersection(names):
            break
    return tuple(sympy.Symbol(x, real=True) for x in names)


def _leg_relation(mech: Mechanism, leg: Leg) -> LegAtExtreme:
    return LegAtExtreme(leg.chain.joints, (leg.chain.joints[0], leg.chain.joints[-1]),
                        leg.kind, leg.length)


def _sign_choices(leg: Leg) -> List[sympy.Expr]:
    """The values of a leg's length: ρ_1 ± ρ_2 ± … (a distance enters squared), and for a
    line leg both signs of each of them (the anchor on either side of the guide)."""
    fam = sign_family(list(leg.length.terms))
    if leg.kind == "distance":
        return fam
    return fam + [sympy.expand(-f) for f in fam]


def platform_condition(mech: Mechanism, kcm: KCM, support: Support,
                       deadline=None) -> Optional[Condition]:
    """The all-legs condition of a three-legged platform (module docstring), or None when
    the support is not one (the caller then builds the implicit system)."""
    from kcm_cli.singular.components import fiber, joint_order, rest_note

    found = platform_legs(mech, support)
    if found is None:
        return None
    platform, legs = found
    joints = joint_order(mech, support.joints)
    lets_sym = _fresh(mech, "s", 3)
    t = _fresh(mech, "t", 0)[0]
    angle = kcm.pose.theta(platform).name
    exprs = [x for l in legs for x in l.anchor + l.point + (l.normal or ())] + list(lets_sym)
    alg = _Algebra(exprs, [T, C_PHI, S_PHI])
    eq, position = fk_equation(legs, lets_sym, alg)
    if not eq:
        return None
    lets = tuple(Let(sym, leg.length, leg.kind == "line") for sym, leg in zip(lets_sym, legs))
    fib = fiber(mech, support.links, joints)
    common = dict(
        id="support-" + "-".join(joints), corank=1, support=joints,
        loops=tuple(l.chain.joints for l in legs),
        pose_relations=tuple(_leg_relation(mech, l) for l in legs)
        + (LinesMeet(tuple(l.chain.joints for l in legs)),),
        codimension=kcm.p - kcm.c + 1 - max(fib, 0))
    kinds = "; ".join(_leg_reading(mech, l) for l in legs)
    line_note = ("a line leg's length s_i takes either sign, its first term's too (the "
                 "platform joint on either side of the guide)"
                 if any(l.kind == "line" for l in legs) else None)
    if all(l.kind == "line" for l in legs):
        # A cos φ + B sin φ + K = 0: a double root iff A² + B² − K² = 0.
        ic, is_ = alg.ring.symbols.index(C_PHI), alg.ring.symbols.index(S_PHI)
        parts = {"c": alg.ring.zero, "s": alg.ring.zero, "1": alg.ring.zero}
        for mon, coeff in eq.terms():
            key = "c" if mon[ic] else ("s" if mon[is_] else "1")
            rest = list(mon)
            rest[ic] = rest[is_] = 0
            parts[key] += alg.ring({tuple(rest): coeff})
        if mon_degree(eq, ic, is_) > 1:
            return None
        a, b, k = (sympy.factor_terms(alg.expr(parts[x])) for x in "cs1")
        poly = a ** 2 + b ** 2 - k ** 2  # kept as the three squares: the compact form
        factors = []
        families = [_sign_choices(l) for l in legs]
        for choice in product(*families):
            if deadline is not None:
                deadline.check("the closed form of a platform")
            factors.append(trig_normal(poly.xreplace(dict(zip(lets_sym, choice)))))
        kept, dropped = screen(tidy(factors))
        return Condition(
            **common, factors=tuple(kept), dropped=tuple(dropped),
            compact_form=Compact((Vanishes(poly),), let=lets),
            reading=(f"each leg at its extreme ({kinds}) and the three force lines meet in "
                     f"one point on {platform}: the platform held on the three lines has a "
                     f"double assembly, A cos {angle} + B sin {angle} = C with A² + B² = C²"),
            notes=rest_note(mech, support.links) + tuple(x for x in (line_note,) if x)
            + ("the factors are the sign choices of the legs' lengths (one per choice)",))
    coeffs, terms = in_t(eq, alg, deadline)
    coeffs = tuple(c.xreplace({T: t}) for c in coeffs)
    disc = _discriminant(coeffs, t, terms, deadline)
    th = kcm.pose.theta(platform)
    trig = {C_PHI: sympy.cos(th), S_PHI: sympy.sin(th)}
    part = DoubleRoot(coeffs, t, angle, disc,
                      tuple(alg.expr(p).xreplace(trig) for p in position),
                      tuple(PlatformLeg(l.kind, l.anchor, l.point, l.normal, sym)
                            for l, sym in zip(legs, lets_sym)))
    deg = len(coeffs) - 1
    return Condition(
        **common, compact_form=Compact((part,), let=lets),
        reading=(f"each leg at its extreme ({kinds}) and the three force lines meet in one "
                 f"point on {platform}: the platform held by its legs at these lengths has a "
                 f"double assembly, its forward-kinematics polynomial P({t}) (degree {deg}, "
                 f"{t} = tan({angle}/2)) a double real root"),
        notes=rest_note(mech, support.links) + tuple(x for x in (line_note,) if x) + (
            "X and Y eliminated by Cramer's rule (they enter linearly once one leg's "
            "equation is subtracted from the others); the condition holds for some sign "
            "choice of the legs' lengths s_i (each sign choice is one branch)",
            "discriminant_t P " + ("given explicitly" if disc is not None else
                                   f"not multiplied out (over the size budget of "
                                   f"{EXPAND_BUDGET} characters): `kcm check` decides the "
                                   "condition from P's real roots")))


def mon_degree(eq, ic: int, is_: int) -> int:
    return max((m[ic] + m[is_] for m in eq.monoms()), default=0)


def _leg_reading(mech: Mechanism, leg: Leg) -> str:
    a, b = leg.chain.joints[0], leg.chain.joints[-1]
    arms = leg.length.lhs_text()
    if leg.kind == "line":
        return (f"{b} at distance {arms} from the guide of {a}, the leg's R centres on a line "
                f"perpendicular to it")
    inner = [mech.joint(j) for j in leg.chain.joints[1:-1]]
    if all(is_centre(j) for j in inner):
        return f"{'–'.join(leg.chain.joints)} straight or folded, |{a} {b}| = {arms}"
    return (f"{a}, {b} on a line perpendicular to the slide of "
            f"{', '.join(j.name for j in inner if not is_centre(j))}, |{a} {b}| = {arms}")


def _discriminant(coeffs: Sequence[sympy.Expr], t: sympy.Symbol, terms: int, deadline=None
                  ) -> Optional[sympy.Expr]:
    """discriminant_t P when P is small enough that it fits the budget (estimated before
    computing: a form of degree 2n − 2 in the n + 1 coefficients, so about
    (terms / (n + 1))^(2n − 2) terms of at least ~10 characters each), else None. (A
    linear bound let a quartic of 51 terms through: 47 s in sympy's discriminant.)"""
    n = len(coeffs) - 1
    if n < 1:
        return None
    if 10 * max(1.0, terms / (n + 1)) ** (2 * n - 2) > EXPAND_BUDGET:
        return None
    d = sympy.discriminant(sympy.Add(*[c * t ** k for k, c in enumerate(coeffs)]), t)
    d = trig_normal(d)
    return d if len(sympy.sstr(d)) <= EXPAND_BUDGET else None


# ------------------------------------- the same shape after the two-force steps (six-bars)


def pair_equation(bars: Sequence[Tuple], lengths: Sequence[sympy.Expr], alg: _Algebra):
    """Two bodies pinned to one reference body and held by two bars (Stephenson I): the
    forward-kinematics equation in c = cos θ, s = sin θ of body 1 (body 2's angle θ2
    eliminated). `bars` are (a1 − a2, P − q1, Q − q2) per bar (see `PlatformLeg`, kind
    "pair"). With d = a1 − a2 + R(θ) (P − q1), w = Q − q2 each bar is
    A c2 + B s2 = K, A = 2 d·w, B = 2 (d_y w_x − d_x w_y), K = |d|² + |w|² − s² (linear in
    c, s: |d|² is written out without c² + s²); Cramer and c2² + s2² = 1 give
    (K1 B2 − K2 B1)² + (A1 K2 − A2 K1)² − (A1 B2 − A2 B1)² = 0, degree 4 in (c, s)."""
    c, s = alg.gen(C_PHI), alg.gen(S_PHI)
    rows = []
    for (off, v, w), e in zip(bars, lengths):
        off, v, w = ([alg(x) for x in vec] for vec in (off, v, w))
        rv = _rot(c, s, v)
        d = (off[0] + rv[0], off[1] + rv[1])
        d2 = off[0] ** 2 + off[1] ** 2 + v[0] ** 2 + v[1] ** 2 + 2 * (off[0] * rv[0]
                                                                    + off[1] * rv[1])
        k = d2 + w[0] ** 2 + w[1] ** 2 - alg(e) ** 2
        rows.append((2 * (d[0] * w[0] + d[1] * w[1]), 2 * (d[1] * w[0] - d[0] * w[1]), k))
    (a1, b1, k1), (a2, b2, k2) = rows
    return alg.nf((k1 * b2 - k2 * b1) ** 2 + (a1 * k2 - a2 * k1) ** 2 - (a1 * b2 - a2 * b1) ** 2)


def framework_condition(mech: Mechanism, kcm: KCM, support: Support,
                        deadline=None) -> Optional[Condition]:
    """The all-joints condition of a support of pins and struts that the two-force steps
    of `singular/elimination.py` leave as one of two forward kinematics with finitely many
    assemblies: one body on three bars to the reference body (a platform on a moving
    reference: Stephenson II) or two bodies each pinned to the reference and held by two
    bars (Stephenson I). Singular where the assembly is double: P(t) a double real root.
    None for any other shape (the caller then builds the implicit system)."""
    from kcm_cli.singular.components import fiber, joint_order, rest_note
    from kcm_cli.singular.elimination import framework, reduce_step, reduced_system

    if set(support.joints) != {j.name for j in mech.joints}:
        return None
    fw = framework(mech, support.chains)
    if fw is None:
        return None
    pins, bars = fw
    reference, steps, through = mech.base, [], None
    while True:
        red = reduce_step(reference, pins, bars)
        if red is None:
            break
        if red[0] != reference:  # the base's two-force step: the strut's line through the pin
            through = (red[0], red[4][0][1], [b for b in red[2] if b not in bars][0])
        reference, pins, bars, step, _ = red
        steps.append(step)
    order = {l: i for i, l in enumerate(kcm.pose.links)}
    bodies = sorted(({l for p in pins for l in (p.a, p.b)}
                     | {l for b in bars for l in (b.a, b.b)}) - {reference}, key=order.get)
    th = {l: kcm.pose.theta(l).name for l in bodies}
    relative = None if reference == mech.base else kcm.pose.theta(reference).name
    if len(bodies) == 1 and len(bars) == 3 and not pins and steps:
        (body,) = bodies
        legs = [Leg(None, "distance", b.on(reference), None, b.on(body), b.length)
                for b in bars]
        angle = th[body] if relative is None else f"({th[body]} - {relative})"
        lets_sym = _fresh(mech, "s", 3)
        kind = "platform"
    elif (len(bodies) == 2 and len(pins) == 2 and len(bars) == 2
          and all(reference in (p.a, p.b) for p in pins)
          and {p.other(reference) for p in pins} == set(bodies)
          and all({b.a, b.b} == set(bodies) for b in bars)):
        b1, b2 = bodies
        p1 = next(p for p in pins if b1 in (p.a, p.b))
        p2 = next(p for p in pins if b2 in (p.a, p.b))
        off = tuple(sympy.expand(x - y) for x, y in zip(p1.on(reference), p2.on(reference)))
        geo = [(off, tuple(sympy.expand(x - y) for x, y in zip(b.on(b1), p1.on(b1))),
                tuple(sympy.expand(x - y) for x, y in zip(b.on(b2), p2.on(b2))), b.length)
               for b in bars]
        angle = th[b1] if relative is None else f"({th[b1]} - {relative})"
        lets_sym = _fresh(mech, "s", 2)
        kind = "pair"
    else:
        return None
    t = _fresh(mech, "t", 0)[0]
    if kind == "platform":
        exprs = [x for l in legs for x in l.anchor + l.point] + list(lets_sym)
        alg = _Algebra(exprs, [T, C_PHI, S_PHI])
        eq, position = fk_equation(legs, lets_sym, alg)
        position = tuple(alg.expr(p) for p in position)
        lengths = [l.length for l in legs]
        pivot = None
        if through is not None and through[0] == reference:
            virtual = through[2]
            k = next(i for i, b in enumerate(bars) if b is virtual)
            pin = mech.joint(virtual.end_joints[1])
            pivot = (tuple(pin.point_on(mech.base)), tuple(pin.point_on(reference)),
                     tuple(through[1]), k)
        parts = tuple(PlatformLeg("distance", l.anchor, l.point, None, sym)
                      for l, sym in zip(legs, lets_sym))
    else:
        exprs = [x for g in geo for v in g[:3] for x in v] + list(lets_sym)
        alg = _Algebra(exprs, [T, C_PHI, S_PHI])
        eq = pair_equation([g[:3] for g in geo], lets_sym, alg)
        lengths = [g[3] for g in geo]
        parts = tuple(PlatformLeg("pair", g[0], g[1], None, sym, g[2])
                      for g, sym in zip(geo, lets_sym))
        position, pivot = None, None
    if not eq:
        return None
    coeffs, terms = in_t(eq, alg, deadline)
    coeffs = tuple(c.xreplace({T: t}) for c in coeffs)
    if all(c == 0 for c in coeffs):
        return None
    disc = _discriminant(coeffs, t, terms, deadline)
    if relative is None and position is not None:
        trig = {C_PHI: sympy.cos(kcm.pose.theta(bodies[0])),
                S_PHI: sympy.sin(kcm.pose.theta(bodies[0]))}
        position = tuple(p.xreplace(trig) for p in position)
    part = DoubleRoot(coeffs, t, angle, disc, position, parts, relative, pivot)
    lets = tuple(Let(sym, length) for sym, length in zip(lets_sym, lengths))
    joints = joint_order(mech, support.joints)
    fib = fiber(mech, support.links, joints)
    cs = reduced_system(mech, support.chains, kcm.pose, deadline)
    relations = cs.relations if cs is not None else ()
    said = cs.reading if cs is not None else "; ".join(steps)
    deg = len(coeffs) - 1
    frame = "" if relative is None else f" (relative to {reference})"
    if kind == "platform":
        how = (f"{bodies[0]} held by three bars{frame} at these lengths has a double "
               f"assembly")
        elim = ("its position eliminated by Cramer's rule (linear once one bar's equation "
                "is subtracted from the others)")
    else:
        how = (f"{bodies[0]} and {bodies[1]}, each turning about its pin{frame} and held by "
               f"the two bars at these lengths, have a double assembly")
        elim = (f"{bodies[1]}'s angle eliminated by Cramer's rule (each bar's equation is "
                f"linear in its cosine and sine) and cos² + sin² = 1")
    return Condition(
        id="support-" + "-".join(joints), corank=1, support=joints,
        loops=tuple(c.joints for c in support.chains),
        compact_form=Compact((part,), let=lets), pose_relations=tuple(relations),
        codimension=kcm.p - kcm.c + 1 - max(fib, 0),
        reading=(f"{said}: {how}, the forward-kinematics polynomial P({t}) (degree {deg}, "
                 f"{t} = tan({angle}/2)) a double real root"),
        notes=rest_note(mech, support.links) + tuple(steps) + (
            elim + "; the condition holds for some sign choice of the bars' lengths s_i "
            "(each sign choice is one branch)",
            "discriminant_t P " + ("given explicitly" if disc is not None else
                                   f"not multiplied out (over the size budget of "
                                   f"{EXPAND_BUDGET} characters): `kcm check` decides the "
                                   "condition from P's real roots")))
