"""Closed forms of multi-loop supports: the branching links' poses eliminated by the structure.

A support whose chains are all pins (single R joints) and struts (straight chains between R
centres) is, in its singular configurations, a framework of bodies (the branching links and
the base) joined by pins and by bars of length s = ± the strut's arms. Two facts of statics
eliminate the bodies' poses without a general elimination engine:

1. **Two forces on a sub-assembly.** When the base holds the rest of the support by one pin
   (centre O, on body X) and one strut only (anchor A on the base, end P on body Y ≠ X), the
   bodies together carry two external forces, which balance only on one line: the strut's
   line runs through O. A, P, O are collinear and |P O| = |A O| ± s: the strut is replaced by
   a *virtual bar* P–O between Y and X, and X becomes the reference body (its own angle is
   then fixed by the strut, with no further condition).
2. **A pinned body and two bars.** A body B turning about a pin (centre q on B, a on the
   reference body G) held by two bars (P_i on B, A_i on G, lengths s_i): with w_i = P_i − q,
   d_i = a − A_i, z_i = w_i·conj(d_i) (complex numbers) and u = e^{iθ}, each bar's
   |d_i + u w_i|² = s_i² is k_i + 2 Re(u z_i) = 0, k_i = |d_i|² + |w_i|² − s_i², linear in
   (cos θ, sin θ). Cramer and cos² + sin² = 1 (the resultant of the two lines and the
   circle) give

       k_1² |z_2|² + k_2² |z_1|² − 2 k_1 k_2 Re(z_1 z̄_2) − 4 Im(z_1 z̄_2)² = 0,

   issue 9's both-dyads shape (|z_i| = |w_i| |d_i|; the angle between z_1 and z_2 is the
   offset of the two triangles). The pin takes any force, so B balances for every θ.

`explicit_form` applies 1 as long as it can, then 2; where the support is left as another
framework (two bodies each pinned to the base, or one body on three bars: a degree-6
forward kinematics), `reduced_system` states it in the poses only.

(Over 400 lines: the framework model — pins, bars, the two-force steps — is shared by the
closed form and by the implicit remainder, which must make the same steps.)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import sympy

from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.pose import Frames, cross, trig_normal
from kcm_cli.singular.chains import ChainCache, ChainSystem
from kcm_cli.singular.conditions import (LinesMeet, MomentsBalance, PoseRelation, SignedSum,
                                         StraightChain, ThroughPin)
from kcm_cli.singular.factors import sign_family
from kcm_cli.singular.trig import pair_trig
from kcm_cli.singular.statics import arms_along, declared_order, is_centre
from kcm_cli.singular.supports import Chain


@dataclass(frozen=True)
class Pin:
    """A single R joint between bodies `a` and `b`: its centre `pa` on a, `pb` on b."""

    joint: str
    a: str
    pa: Tuple[sympy.Expr, sympy.Expr]
    b: str
    pb: Tuple[sympy.Expr, sympy.Expr]

    def on(self, body: str) -> Tuple[sympy.Expr, sympy.Expr]:
        return self.pa if body == self.a else self.pb

    def other(self, body: str) -> str:
        return self.b if body == self.a else self.a


@dataclass(frozen=True)
class Bar:
    """A straight chain (or a virtual bar) between bodies `a` and `b`: end `pa` on a, `pb`
    on b (each in its body's frame), length ± `length`'s terms; `relation` says it."""

    a: str
    pa: Tuple[sympy.Expr, sympy.Expr]
    b: str
    pb: Tuple[sympy.Expr, sympy.Expr]
    length: SignedSum
    relation: StraightChain
    end_joints: Tuple[str, str]  # the joints at pa and pb
    virtual: bool = False  # a two-force step's bar: the chain's joints and a pin collinear

    def on(self, body: str):
        return self.pa if body == self.a else self.pb

    def other(self, body: str) -> str:
        return self.b if body == self.a else self.a

    def joint_on(self, body: str) -> str:
        return self.end_joints[0] if body == self.a else self.end_joints[1]


def _xy(p) -> Tuple[sympy.Expr, sympy.Expr]:
    return (sympy.sympify(p[0]), sympy.sympify(p[1]))


def framework(mech: Mechanism, chains: Sequence[Chain], cache: Optional[ChainCache] = None
              ) -> Optional[Tuple[List[Pin], List[Bar]]]:
    """The support's pins and bars, or None when a chain is neither (a slide, no arm)."""
    cache = cache or ChainCache()
    pins: List[Pin] = []
    bars: List[Bar] = []
    for c in chains:
        piece = cache.get(("piece", c), lambda: _piece(mech, c))
        if piece is None:
            return None
        (pins if isinstance(piece, Pin) else bars).append(piece)
    return pins, bars


def _piece(mech: Mechanism, c: Chain):
    """One chain as a pin or a bar, or None (a slide at an end, no arm)."""
    x, y = c.ends
    first, last = mech.joint(c.joints[0]), mech.joint(c.joints[-1])
    if not is_centre(first) or not is_centre(last):
        return None
    if len(c.joints) == 1:
        return Pin(first.name, x, _xy(first.point_on(x)), y, _xy(first.point_on(y)))
    arms = arms_along(mech, c, closed=False)
    lengths = tuple(declared_order(mech, [a.length for a in arms if a.length != 0]))
    if not lengths or any(a.parallel is not None and sympy.simplify(a.parallel) != 0
                          for a in arms):
        return None
    length = SignedSum(lengths)
    return Bar(x, _xy(first.point_on(x)), y, _xy(last.point_on(y)), length,
               StraightChain(c.joints, (first.name, last.name), length),
               (first.name, last.name))


@dataclass(frozen=True)
class ExplicitForm:
    """A multi-loop support's closed form: `poly` = 0 in the design and the bar lengths
    `lets` (s_i = ± their terms); `factors` are its sign choices (each s_i replaced by one
    signed sum, kept in that form: not multiplied out); `relations` the straight chains
    (a virtual bar reads "chain J0-J1-J3 straight: |J1 J3| = g ± l1": J0, J1, J3 collinear);
    `steps` the eliminations made, in words."""

    poly: sympy.Expr
    lets: Tuple[Tuple[sympy.Symbol, SignedSum], ...]
    factors: Tuple[sympy.Expr, ...]
    relations: Tuple[PoseRelation, ...]
    branch: str
    reference: str
    pin: str
    steps: Tuple[str, ...]
    reading: str


def _sub(p, q):
    return (p[0] - q[0], p[1] - q[1])


def _norm2(v) -> sympy.Expr:
    return trig_normal(v[0] ** 2 + v[1] ** 2)


def _distance(v) -> sympy.Expr:
    """|v| for a vector of the design: sqrt of its squared length, simplified by the
    assumptions when that is a perfect square (|(g, 0)| = g)."""
    d2 = sympy.factor_terms(_norm2(v))
    return sympy.sqrt(d2)


def two_force(base: str, pins: List[Pin], bars: List[Bar]):
    """Statics fact 1 (module docstring): (new reference body, pins, bars, step) with the
    base's pin removed and its strut replaced by the virtual bar, or None."""
    bpins = [p for p in pins if base in (p.a, p.b)]
    bbars = [b for b in bars if base in (b.a, b.b)]
    if len(bpins) != 1 or len(bbars) != 1:
        return None
    pin, bar = bpins[0], bbars[0]
    x, y = pin.other(base), bar.other(base)
    if x == y or x == base or y == base:
        return None
    dist = _distance(_sub(bar.on(base), pin.on(base)))
    terms = tuple(t for t in (dist,) + bar.length.terms if t != 0)
    length = SignedSum(terms)
    jy, jb = bar.joint_on(y), bar.joint_on(base)
    joints = tuple(bar.relation.joints) + (pin.joint,)
    virtual = Bar(y, bar.on(y), x, pin.on(x), length,
                  ThroughPin(joints, (jy, pin.joint), length), (jy, pin.joint), True)
    new_bars = [virtual if b is bar else b for b in bars]
    new_pins = [p for p in pins if p is not pin]
    step = (f"the two forces on the bodies held by {pin.joint} and the chain "
            f"{'-'.join(bar.relation.joints)} balance on one line: {jb}, {jy} and "
            f"{pin.joint} collinear")
    line = ((base, bar.on(base)), (y, bar.on(y)), (x, pin.on(x)))
    return x, new_pins, new_bars, step, line


def two_force_body(reference: str, pins: List[Pin], bars: List[Bar]):
    """Statics fact 1 for one body: a body X (not the reference) joined to the rest by one
    pin (to U) and one bar (to V) only carries two forces, so the bar's line runs through
    the pin: X and its bar become a virtual bar V–U of length |P_X O_X| ± s (P_X the bar's
    end on X, O_X the pin's centre). (reference, pins, bars, step, line) or None."""
    for x in dict.fromkeys(l for b in bars for l in (b.a, b.b)):
        if x == reference:
            continue
        xp = [p for p in pins if x in (p.a, p.b)]
        xb = [b for b in bars if x in (b.a, b.b)]
        if len(xp) != 1 or len(xb) != 1:
            continue
        pin, bar = xp[0], xb[0]
        u, v = pin.other(x), bar.other(x)
        if x in (u, v):
            continue
        arm = _distance(_sub(bar.on(x), pin.on(x)))
        terms = tuple(t for t in (arm,) + bar.length.terms if t != 0)
        length = SignedSum(terms)
        jv = bar.joint_on(v)
        joints = tuple(bar.relation.joints) + (pin.joint,)
        virtual = Bar(v, bar.on(v), u, pin.on(u), length,
                      ThroughPin(joints, (jv, pin.joint), length), (jv, pin.joint), True)
        step = (f"{x} carries two forces only ({pin.joint} and the chain "
                f"{'-'.join(bar.relation.joints)}): {', '.join(joints)} collinear")
        line = ((x, bar.on(x)), (v, bar.on(v)), (x, pin.on(x)))
        return (reference, [p for p in pins if p is not pin],
                [virtual if b is bar else b for b in bars], step, line)
    return None


def reduce_step(reference: str, pins: List[Pin], bars: List[Bar]):
    """One two-force step (a body first, then the reference's), or None."""
    return two_force_body(reference, pins, bars) or two_force(reference, pins, bars)


def pinned_polynomial(q, a, bars: Sequence[Tuple[Tuple, Tuple]],
                      s: Sequence[sympy.Symbol]) -> sympy.Expr:
    """Statics fact 2 (module docstring): the resultant of two bars (P_i on B, A_i on G) on a
    body B pinned at q (on B) = a (on G), in the issue's compact shape (not expanded)."""
    ks, zs = [], []
    for (p, anchor), si in zip(bars, s):
        w, d = _sub(p, q), _sub(a, anchor)
        w2, d2 = _norm2(w), _norm2(d)
        ks.append(sympy.Add(d2, w2, -si ** 2))
        # z = w conj(d) = (w0 d0 + w1 d1) + i (w1 d0 − w0 d1)
        zs.append((sympy.expand(w[0] * d[0] + w[1] * d[1]),
                   sympy.expand(w[1] * d[0] - w[0] * d[1]), w2, d2))
    (r1, i1, w1, d1), (r2, i2, w2, d2) = zs
    # z1 conj(z2) = (r1 r2 + i1 i2) + i (i1 r2 − r1 i2)
    # cos a cos b + sin a sin b → cos(a − b): the offset of the two triangles, as one reads it
    re = sympy.factor_terms(pair_trig(trig_normal(r1 * r2 + i1 * i2)))
    im = sympy.factor_terms(pair_trig(trig_normal(i1 * r2 - r1 * i2)))
    z1 = sympy.factor_terms(w1) * sympy.factor_terms(d1)
    z2 = sympy.factor_terms(w2) * sympy.factor_terms(d2)
    k1, k2 = ks
    return sympy.Add(z2 * k1 ** 2, z1 * k2 ** 2, -2 * re * k1 * k2, -4 * im ** 2)


def let_symbols(mech: Mechanism, n: int) -> Tuple[sympy.Symbol, ...]:
    """n abbreviation symbols s1, s2, … — or, when the design already has such a parameter
    name (a generated chain's s1), the first free family of t1, …, u1, …, s_1, …."""
    taken = {p.name for p in mech.parameters} | {str(x) for p in mech.parameters
                                                for x in getattr(p.symbol, "free_symbols", ())}
    for fmt in ("s{}", "t{}", "u{}", "s_{}", "ell{}"):
        names = [fmt.format(i) for i in range(1, n + 1)]
        if not taken.intersection(names):
            return tuple(sympy.Symbol(x, positive=True) for x in names)
    k = 0
    while True:
        k += 1
        names = [f"s{i}_{k}" for i in range(1, n + 1)]
        if not taken.intersection(names):
            return tuple(sympy.Symbol(x, positive=True) for x in names)


def bar_reading(b: Bar, sym: str = "") -> str:
    """What one bar says: a virtual bar's collinearity, a chain straight or folded, a
    single link's force along it."""
    j = b.relation.joints
    (x, y) = b.relation.ends
    dist = f"|{x} {y}| = {sym}" if sym else f"|{x} {y}| = {b.length.lhs_text()}"
    if b.virtual:  # the chain's joints and a pin on one line
        return f"the line of {'–'.join(j[:-1])} runs through {j[-1]} ({', '.join(j)} collinear, {dist})"
    if len(j) == 2:
        return f"the link {x}–{y} carries its force along {x} {y} ({dist})"
    return f"{'–'.join(j)} is straight or folded ({dist})"


def _vanishes_identically(e: sympy.Expr) -> bool:
    """Whether e is 0 for every value of its symbols: evaluated at two fixed generic points
    (40 digits; a non-zero polynomial vanishes at both only on a measure-zero set)."""
    syms = sorted(e.free_symbols, key=sympy.default_sort_key)
    for k in (0, 1):
        at = {x: sympy.Rational(37 + 11 * i + 5 * k, 29 + 3 * i) for i, x in enumerate(syms)}
        if abs(sympy.N(e.xreplace(at), 40)) > sympy.Float("1e-25"):
            return False
    return True


def explicit_form(mech: Mechanism, chains: Sequence[Chain], deadline=None,
                  cache: Optional[ChainCache] = None) -> Optional[ExplicitForm]:
    """The closed form of a support of pins and struts, by facts 1 and 2; None when they
    do not reduce it to one pinned body and two bars."""
    fw = framework(mech, chains, cache)
    if fw is None:
        return None
    pins, bars = fw
    reference, steps = mech.base, []
    while True:
        red = reduce_step(reference, pins, bars)
        if red is None:
            break
        reference, pins, bars, step, _ = red
        steps.append(step)
    bodies = {l for p in pins for l in (p.a, p.b)} | {l for b in bars for l in (b.a, b.b)}
    bodies.discard(reference)
    if len(bodies) != 1 or len(pins) != 1 or len(bars) != 2:
        return None
    (body,) = bodies
    pin = pins[0]
    if reference not in (pin.a, pin.b) or any(reference not in (b.a, b.b) for b in bars):
        return None
    syms = let_symbols(mech, 2)
    poly = pinned_polynomial(pin.on(body), pin.on(reference),
                             [(b.on(body), b.on(reference)) for b in bars], syms)
    if _vanishes_identically(poly):
        return None  # degenerate geometry (a bar through the pin): no condition
    lets = tuple((sym, b.length) for sym, b in zip(syms, bars))
    families = [sign_family(list(b.length.terms)) for b in bars]
    factors = []
    for f1 in families[0]:
        for f2 in families[1]:
            if deadline is not None:
                deadline.check("the closed form of a pinned branching link")
            factors.append(poly.subs({syms[0]: f1, syms[1]: f2}))
    parts = [bar_reading(b, str(sym)) for sym, b in zip(syms, bars)]
    frame = "" if reference == mech.base else f" relative to {reference}"
    reading = (f"{parts[0]} and {parts[1]}, {body} turning about {pin.joint}{frame}: "
               "eliminating its angle (the resultant of the two distance conditions, linear "
               "in its cosine and sine) gives the polynomial")
    return ExplicitForm(poly, lets, tuple(factors), tuple(b.relation for b in bars), body,
                        reference, pin.joint, tuple(steps), reading)


# ------------------------------------------------------------ what stays implicit


def _world(frames: Frames, pose, base: str, body: str, point, pin: Optional[Pin]
           ) -> sympy.Matrix:
    """`point` of `body` in the base's frame; when `pin` holds the body to the base, the
    body's x, y are the pin's (A q + a = the pin's centre on the base)."""
    subs = {}
    if pin is not None:
        spot = frames.rotate(body, pin.on(body))
        bx, by = pin.on(base)
        xs, ys = pose.xy(body)
        subs = {xs: sympy.expand(bx - spot[0]), ys: sympy.expand(by - spot[1])}
    return sympy.Matrix([sympy.expand(e.subs(subs)) for e in frames.place(body, point)])


def reduced_system(mech: Mechanism, chains: Sequence[Chain], pose, deadline=None,
                   cache: Optional[ChainCache] = None):
    """The singular configurations of a support of pins and struts that `explicit_form`
    cannot close, as a system in the bodies' poses only (no force unknowns), after fact 1:

    - every bar straight (|P_a P_b|² = s², the sign choices multiplied), every pin holding
      (bodies pinned to the base are placed by their pin: their x, y are not unknowns), and
      for each two-force step, the strut's line through the pin (one cross product);
    - the balance, by what is left: one body on three bars (their lines meet in a point, or
      are parallel: a 3 × 3 determinant — a three-legged platform, whose elimination is a
      degree-6 forward kinematics; only after a two-force step: a platform on the base as it
      stands is `chains.chain_system`'s) or k bodies each pinned once to the reference body and k
      bars (the bars' moments about the pins: a k × k determinant).

    A `chains.ChainSystem`, or None when the framework has another shape. `cache` shares
    the work on each chain (its ends' world positions, its straightness equation) between
    the supports of one analysis: it depends only on the chain and on the pins that place
    its end bodies."""

    cache = cache or ChainCache()
    fw = framework(mech, chains, cache)
    if fw is None:
        return None
    pins0, bars0 = fw
    frames = Frames(mech, pose)
    base = mech.base
    # Bodies pinned to the base: their position follows from the pin (the last such pin).
    placed = {}
    for p in pins0:
        if base in (p.a, p.b):
            placed[p.other(base)] = p
    fixed = {u for x in placed for u in pose.xy(x)}  # their x, y: not unknowns

    def world(body, point):
        pin = placed.get(body)
        return cache.get(("world", body, tuple(point), pin),
                         lambda: _world(frames, pose, base, body, point, pin))

    def bar_equation(b):
        d = world(b.b, b.pb) - world(b.a, b.pa)
        d2 = trig_normal(d.dot(d))
        fam = sign_family(list(b.length.terms), deadline)
        return (sympy.Mul(*[sympy.Add(d2, -sympy.expand(f ** 2)) for f in fam], evaluate=False)
                if len(fam) > 1 else sympy.expand(d2 - fam[0] ** 2))

    def pin_equations(p):
        return [e for e in (trig_normal(u) for u in world(p.a, p.pa) - world(p.b, p.pb))
                if e != 0]

    eqs: List[sympy.Expr] = []
    for b in bars0:
        eqs.append(cache.get(("bar", b, placed.get(b.a), placed.get(b.b)),
                             lambda: bar_equation(b)))
    for p in pins0:
        if base not in (p.a, p.b):
            eqs += cache.get(("pin", p, placed.get(p.a), placed.get(p.b)),
                             lambda: pin_equations(p))
    relations: List[PoseRelation] = []
    reference, pins, bars, steps = base, list(pins0), list(bars0), []
    while True:
        red = reduce_step(reference, pins, bars)
        if red is None:
            break
        new = [b for b in red[2] if b not in bars][0]
        # The strut's line through the pin: its two ends and the pin's centre collinear.
        a_, p_, o_ = (world(body, point) for body, point in red[4])
        eqs.append(trig_normal(cross(p_ - a_, o_ - a_)))
        reference, pins, bars, step, _ = red
        steps.append(step)
        relations.append(new.relation)
    relations = [b.relation for b in bars0] + relations
    bodies = sorted(({l for p in pins for l in (p.a, p.b)}
                     | {l for b in bars for l in (b.a, b.b)}) - {reference})
    order = {l: i for i, l in enumerate(pose.links)}
    bodies.sort(key=order.get)
    dirs = [(world(b.a, b.pa), world(b.b, b.pb)) for b in bars]
    if len(bodies) == 1 and len(bars) == 3 and not pins:
        if not steps:
            return None  # a three-legged platform as it stands: chains.chain_system's form
        (body,) = bodies
        # Forces along the three lines balance iff det [w_i, cross(a_i − a_0, w_i)] = 0
        # (moments about a point a_0 of the first line: its moment entry is 0). Left as the
        # products it is (multiplying it out costs more than it helps a numerical solve).
        a0 = dirs[0][0]
        (w0, _), (w1, m1), (w2, m2) = [
            (pb - pa, sympy.expand(cross(pa - a0, pb - pa))) for pa, pb in dirs]
        eqs.append(sympy.Add(w0[0] * (w1[1] * m2 - w2[1] * m1),
                             -w0[1] * (w1[0] * m2 - w2[0] * m1)))
        relations.append(LinesMeet(tuple(b.relation.joints for b in bars)))
        shape = (f"{body} held by three straight chains (a three-legged platform: eliminating "
                 "its pose needs the discriminant of a degree-6 forward kinematics)")
        balance = f"the three lines meet in one point (or are parallel): {body} balanced"
    elif (len(bars) >= len(bodies) and len(pins) == len(bodies)
          and all(sum(body in (p.a, p.b) for p in pins) == 1 for body in bodies)
          and all(reference in (p.a, p.b) for p in pins)):
        mat = []
        for body in bodies:
            (pin,) = [p for p in pins if body in (p.a, p.b)]
            c = world(body, pin.on(body))
            row = []
            for b, (pa, pb) in zip(bars, dirs):
                w = pb - pa
                m = 0
                if b.a == body:
                    m += cross(pa - c, w)
                if b.b == body:
                    m -= cross(pb - c, w)
                row.append(m)
            mat.append(row)
        if len(bars) == len(bodies):
            eqs.append(sympy.Matrix(mat).det(method="berkowitz"))
            relations.append(MomentsBalance(tuple(p.joint for p in pins)))
        shape = (f"{', '.join(bodies)} each turning about a pin and held by straight chains "
                 + ("(eliminating their angles leaves the discriminant of a forward "
                    "kinematics of degree 8 or more)" if len(bars) == len(bodies) else
                    "(more chains than angles: eliminating the angles leaves a resultant of "
                    "several trigonometric equations)"))
        pj = [p.joint for p in pins]
        if len(bars) > len(bodies):
            balance = ("more chains than bodies: non-zero forces balance them in every such "
                       "configuration")
        elif len(bodies) == 2 and all(set((b.a, b.b)) == set(bodies) for b in bars):
            # The pair carries only its two pins' forces: along the line of the pins; each
            # body's three forces then meet in one point, on that line.
            balance = (f"the two lines meet on the line {pj[0]} {pj[1]} (or are parallel to "
                       f"it): {' and '.join(bodies)} balanced")
        else:
            balance = f"their moments about {', '.join(pj)} balance"
    else:
        return None
    unknowns = [u for l in dict.fromkeys(l for b in bars0 for l in (b.a, b.b))
                if l != base for u in pose.of_link(l) if u not in fixed]
    for p in pins0:
        for l in (p.a, p.b):
            if l != base:
                unknowns += [u for u in pose.of_link(l) if u not in fixed and u not in unknowns]
    unknowns = sorted(dict.fromkeys(unknowns), key=lambda u: pose.symbols.index(u))
    reason = ("; ".join(steps + [shape]) if steps else shape) + \
        f": left implicit, {len(eqs)} equations in {len(unknowns)} unknowns (the poses only)"
    reading = "; ".join(bar_reading(b) for b in bars) + "; " + balance
    return ChainSystem(tuple(eqs), tuple(unknowns), tuple(relations), reason, reading)
