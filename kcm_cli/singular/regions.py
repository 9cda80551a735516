"""Where a loop's condition is realised: the unloaded rest must close in the loop's singular
configuration.

A loaded loop of R joints is flattened along its force line ℓ: with one choice of signs ε_i,
its links lie along ℓ, the joint centres at signed distances ρ_0 + ε_1ρ_1 + … from the first
(`place_loop`), and that branch's factor ρ_0 + Σ ε_iρ_i vanishes. The loaded links then form
one rigid body (fixed when the loop runs through the base); a link whose loaded joints
coincide (no arm) still turns about that point. What is left — the unloaded links and
joints — must assemble against that body. When the rest is a set of chains of R joints,
each with its two ends on the fixed body (one cycle through the floating body and the base
when the loop floats), each chain closes iff its polygon of sides exists (`Closes`): the
chain's arms and the distance of its ends in that configuration, an explicit expression in
the design. Anything else (a P joint in the rest, a link of the rest with three joints)
stays implicit: a `System` of the rest's closure equations.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from itertools import product
from typing import Dict, List, Optional, Sequence, Tuple

import sympy

from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.joints import kind_of
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.kinematics.pose import cross, trig_normal
from kcm_cli.singular.conditions import Closes, Region, System
from kcm_cli.singular.factors import has_root, sign_key
from kcm_cli.singular.trig import pair_trig
from kcm_cli.singular.statics import length
from kcm_cli.singular.supports import Chain

Vec = Tuple[sympy.Expr, sympy.Expr]


def _norm(v) -> sympy.Expr:
    """|v|, exactly (a positive square root, Abs of a positive symbol dropped)."""
    return sympy.sqrt(sympy.factor(trig_normal(v[0] ** 2 + v[1] ** 2)))


def _span(a: Vec, b: Vec) -> sympy.Expr:
    """The distance of two points, as short as sympy makes it."""
    return _root(trig_normal((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2))


@functools.lru_cache(maxsize=4096)
def _root(d2: sympy.Expr) -> sympy.Expr:
    """√d2; a polynomial perfect square (no trigonometric terms) as |its root|."""
    if d2.is_Add and len(d2.args) <= 40 and not d2.has(sympy.sin, sympy.cos):
        d2 = sympy.factor(d2)  # a perfect square reads as a difference: |a0 - b1 + 6|
    elif d2.is_Add and len(d2.args) <= 40:
        # cos a cos b + sin a sin b → cos(a − b): the law of cosines as one reads it.
        d2 = pair_trig(d2)
    return sympy.sqrt(d2)


@dataclass(frozen=True)
class Placement:
    """One branch of a flattened loop: each placed link's (cos θ, sin θ, origin) in the frame
    of the walk's first link; `free` links turn about `pins` (their coincident joints)."""

    branch: sympy.Expr
    poses: Dict[str, Tuple[sympy.Expr, sympy.Expr, Vec]]
    free: Dict[str, Vec]

    def world(self, link: str, p) -> Vec:
        c, s, (x, y) = self.poses[link]
        return (sympy.expand(x + c * p[0] - s * p[1]), sympy.expand(y + s * p[0] + c * p[1]))


def place_loop(mech: Mechanism, walk: Chain) -> Optional[List[Placement]]:
    """Every branch (sign choice, ε_0 = +1) of the all-R loop `walk` flattened along ℓ; None
    when the loop has a P joint or its first link no arm (ℓ is then not fixed by it)."""
    joints = [mech.joint(j) for j in walk.joints]
    if any(not kind_of(j).element(j, j.plus).is_centre for j in joints):
        return None
    k = len(joints)
    first = walk.links[0]
    p_last, p_first = joints[-1].point_on(first), joints[0].point_on(first)
    v0 = (sympy.expand(p_first[0] - p_last[0]), sympy.expand(p_first[1] - p_last[1]))
    if v0 == (0, 0):
        return None
    rho0 = _norm(v0)
    u = (v0[0] / rho0, v0[1] / rho0)
    arms = []
    for i in range(1, k):
        link = walk.links[i]
        a, b = joints[i - 1].point_on(link), joints[i].point_on(link)
        v = (sympy.expand(b[0] - a[0]), sympy.expand(b[1] - a[1]))
        rho = None if v == (0, 0) else _norm(v)
        arms.append((link, a, v, rho))
    roots = sum(has_root(x[3]) for x in arms if x[3] is not None) + has_root(rho0)
    if roots > MAX_ROOT_ARMS:
        # Arms between general points: the placement divides by their square roots and the
        # spans would not stay short; left without a region.
        return None
    signed = [x for x in arms if x[3] is not None]
    out = []
    for signs in product((1, -1), repeat=len(signed)):
        eps = dict(zip((x[0] for x in signed), signs))
        poses = {first: (sympy.Integer(1), sympy.Integer(0), (sympy.Integer(0), sympy.Integer(0)))}
        free: Dict[str, Vec] = {}
        here = p_first
        branch = rho0
        for link, a, v, rho in arms:
            if rho is None:
                free[link] = here
                continue
            e = eps[link]
            c = trig_normal(e * (v[0] * u[0] + v[1] * u[1]) / rho)
            s = trig_normal(e * cross(v, u) / rho)
            origin = (sympy.expand(here[0] - (c * a[0] - s * a[1])),
                      sympy.expand(here[1] - (s * a[0] + c * a[1])))
            poses[link] = (c, s, origin)
            here = (sympy.expand(here[0] + e * rho * u[0]), sympy.expand(here[1] + e * rho * u[1]))
            branch = branch + e * rho
        out.append(Placement(branch, poses, free))
    return out


@dataclass(frozen=True)
class _Edge:
    joint: str
    ends: Tuple[str, str]  # bodies
    points: Tuple[Vec, Vec]  # in the bodies' frames (the fixed body: world of the placement)
    is_r: bool


MAX_ROOT_ARMS = 1  # square-root arms a loop may have and still be placed explicitly

FIXED = "<fixed>"
FLOAT = "<loop>"


def _rest_graph(mech: Mechanism, walk: Chain, support_joints: Sequence[str],
                pl: Placement) -> Tuple[List[_Edge], str]:
    """The rest as edges between bodies: the loaded loop (one body, `FIXED` when it runs
    through the base, else `FLOAT` beside a `FIXED` base), the free-turning loop links and
    the unloaded links. Returns the edges and the name of the fixed body."""
    anchored = walk.links[0] == mech.base
    loop_body = FIXED if anchored else FLOAT

    def body(link: str) -> str:
        if link in pl.poses:
            return loop_body
        if link == mech.base:
            return FIXED
        return link

    def point(link: str, p) -> Vec:
        return pl.world(link, p) if link in pl.poses else p

    edges = []
    for j in mech.joints:
        if j.name in support_joints:
            continue
        edges.append(_Edge(j.name, (body(j.plus), body(j.minus)),
                           (point(j.plus, j.points[0]), point(j.minus, j.points[1])),
                           kind_of(j).element(j, j.plus).is_centre))
    for link, at in pl.free.items():
        # A free link turns about its coincident loaded joints: a pin on the loop body.
        own = next(mech.joint(x) for x in walk.joints
                   if link in mech.joint(x).links)
        edges.append(_Edge(own.name, (link, loop_body), (own.point_on(link), at), True))
    return edges, FIXED


def _cycles(edges: Sequence[_Edge], fixed: str):
    """The rest split at the fixed body into chains from it back to it; None when some part
    is not such a chain (a body with three joints, a tree hanging off is skipped)."""
    others: Dict[str, List[int]] = {}
    for i, e in enumerate(edges):
        for b in e.ends:
            if b != fixed:
                others.setdefault(b, []).append(i)
    used = set()
    out = []
    for i, e in enumerate(edges):
        if i in used or fixed not in e.ends:
            continue
        if e.ends == (fixed, fixed):
            used.add(i)
            out.append([(i, 0)])
            continue
        path = [(i, 0 if e.ends[0] == fixed else 1)]
        used.add(i)
        cur = e.ends[1 - path[0][1]]
        while True:
            nxt = [k for k in others.get(cur, []) if k not in used]
            if len(others[cur]) == 1:
                cur = None  # a dangling body: it assembles whatever the rest does
                break
            if len(others[cur]) != 2 or not nxt:
                return None
            k = nxt[0]
            used.add(k)
            side = 0 if edges[k].ends[0] == cur else 1
            path.append((k, side))
            cur = edges[k].ends[1 - side]
            if cur == fixed:
                break
        if cur is not None:
            out.append(path)
    if any(len(v) > 2 for v in others.values()) or len(used) != len(edges):
        return None
    return out


def _closes(edges: Sequence[_Edge], path, fixed: str) -> Closes:
    """The polygon of one chain: arms of its bodies between consecutive joints, and the span
    of its two ends on the fixed body."""
    names = [edges[k].joint for k, _ in path]
    arms = []
    for (k1, s1), (k2, s2) in zip(path, path[1:]):
        # body between edge k1 (entered at side 1 - s1) and edge k2 (left at side s2)
        a = edges[k1].points[1 - s1]
        b = edges[k2].points[s2]
        arms.append(_span(a, b))
    start = edges[path[0][0]].points[path[0][1]]
    k, s = path[-1]
    return Closes(tuple(names), tuple(arms), _span(start, edges[k].points[1 - s]))


def rest_system(mech: Mechanism, kcm: KCM, walk: Chain, support_joints: Sequence[str],
                pl: Placement, rest: Sequence[str]) -> System:
    """The rest's closure, implicitly: the constraint equations of the unloaded joints (and
    of the loaded joints of free-turning links) with the loop's links placed as in `pl` —
    moved as one rigid body (φ, X, Y) when the loop floats — in the unknowns of what stays
    free."""
    anchored = walk.links[0] == mech.base
    phi, X, Y = (sympy.Symbol(n, real=True) for n in ("phi_loop", "x_loop", "y_loop"))
    subs = {}
    for link, (c, s_, (x, y)) in pl.poses.items():
        if link == mech.base:
            continue
        th, xl, yl = kcm.pose.of_link(link)
        if not anchored:
            c, s_ = (c * sympy.cos(phi) - s_ * sympy.sin(phi),
                     s_ * sympy.cos(phi) + c * sympy.sin(phi))
            x, y = (x * sympy.cos(phi) - y * sympy.sin(phi) + X,
                    x * sympy.sin(phi) + y * sympy.cos(phi) + Y)
        subs.update({sympy.cos(th): c, sympy.sin(th): s_, xl: x, yl: y})
    held = [j.name for j in mech.joints if j.name not in support_joints]
    held += [j for j in walk.joints if any(l in pl.free for l in mech.joint(j).links)]
    eqs = []
    for i, (jn, _) in enumerate(kcm.rows):
        if jn in held:
            e = trig_normal(kcm.equations[i].xreplace(subs))
            if e != 0:
                eqs.append(e)
    unknowns = [u for l in mech.mobile_links if l not in pl.poses for u in kcm.pose.of_link(l)]
    if not anchored:
        unknowns += [phi, X, Y]
    return System(tuple(eqs), tuple(unknowns),
                  "the rest of the mechanism (" + ", ".join(rest) + ") is not a set of R "
                  "chains on the flattened loop: its closure is left implicit (its joints' "
                  "equations with the loop placed)")


def loop_regions(mech: Mechanism, kcm: KCM, walk: Chain, support_joints: Sequence[str],
                 kept: Sequence[sympy.Expr], rest: Sequence[str]) -> Tuple[Region, ...]:
    """One region per branch of the loop whose factor is kept, when something of the
    mechanism is unloaded; () when nothing is (or the loop cannot be placed explicitly)."""
    unloaded = [j for j in mech.joints if j.name not in support_joints]
    if not unloaded:
        return ()
    placements = place_loop(mech, walk)
    if placements is None:
        return ()
    keys = {}
    for f in kept:
        keys[sign_key(f)] = f
    out = []
    for pl in placements:
        if _never_zero(pl.branch):
            continue  # e.g. h + l1 + l2 + √(…): no design is on this branch
        factor = keys.get(sign_key(pl.branch))
        if factor is None:
            factor = _containing(pl.branch, kept)
            if factor is None:
                continue  # a branch the assumptions rule out (its factor was dropped)
        edges, fixed = _rest_graph(mech, walk, support_joints, pl)
        parts = None
        if all(e.is_r for e in edges):
            cycles = _cycles(edges, fixed)
            if cycles is not None:
                parts = tuple(_closes(edges, c, fixed) for c in cycles)
        if parts is None:
            parts = (rest_system(mech, kcm, walk, support_joints, pl, rest),)
        out.append(Region(pl.branch, factor, parts))
    return tuple(out)


def _containing(branch: sympy.Expr, kept: Sequence[sympy.Expr]) -> Optional[sympy.Expr]:
    """The kept factor (a product over the signs of root arms) that vanishes where `branch`
    does: at a seeded rational design on the branch (solved for a parameter that enters it
    linearly), the factor that is ~0 there."""
    import random

    rng = random.Random(0)
    syms = sorted(branch.free_symbols, key=sympy.sstr)
    for s in syms:
        coeff = sympy.expand(branch).coeff(s)
        if coeff.free_symbols or coeff == 0 or sympy.expand(branch - coeff * s).has(s):
            continue
        others = {x: sympy.Rational(rng.randint(50, 150), 100) for x in syms if x != s}
        value = -(sympy.expand(branch - coeff * s)).subs(others) / coeff
        point = dict(others)
        point[s] = value
        best = None
        for f in kept:
            v = abs(sympy.N(f.subs(point), 30))
            if v < 1e-12:
                best = f
        return best
    return None


def _never_zero(e: sympy.Expr) -> bool:
    """The assumptions say e ≠ 0 (cheaply: a non-zero number, or a sum of terms of one
    known sign)."""
    e = sympy.expand(e)
    if e.is_number:
        return e != 0
    return _one_sign(e) != 0


def _term_sign(t: sympy.Expr) -> int:
    """+1 / −1 for a number or a number times positive symbols (and their powers), else 0
    (no assumption queries on roots: cheap)."""
    coeff, rest = t.as_coeff_Mul()
    if coeff == 0:
        return 0
    for f in sympy.Mul.make_args(rest):
        if f.is_Pow and f.exp == sympy.Rational(1, 2):
            continue  # a principal square root: ≥ 0 (a distance), taken as positive
        base = f.base if f.is_Pow and f.exp.is_Integer else f
        if not (base == 1 or (base.is_Symbol and base.is_positive)):
            return 0
    return 1 if coeff > 0 else -1


def _one_sign(e: sympy.Expr) -> int:
    """+1 / −1 when every term of e has that sign by the assumptions, else 0."""
    signs = {_term_sign(t) for t in sympy.Add.make_args(e)}
    return signs.pop() if len(signs) == 1 and 0 not in signs else 0


def region_empty(region: Region) -> Optional[str]:
    """Why the declared assumptions make `region` empty, or None (a cheap test: terms of
    one sign; no simplification)."""
    for p in region.parts:
        if not isinstance(p, Closes):
            continue
        eq = p.equation
        if eq is not None:
            if _never_zero(eq):
                return f"{p.text()} never holds (non-zero by the declared assumptions)"
            continue
        for ineq in p.inequalities():
            if _one_sign(sympy.expand(ineq)) < 0:
                return f"{p.text()} never holds (by the declared assumptions)"
    return None
