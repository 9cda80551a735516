"""The kinematic constraint map F of a mechanism, its Jacobian JF and the reduced system.

Pipeline stage 2: `Mechanism` → `KCM` (equations on the pose parameters, Eqs. 4, 10, 11, 16)
→ `Reduction` (unit pivots and P-joint angle branches eliminated, Eqs. 12, 17).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import sympy

from kcm_cli.io.model import Joint, JointType, Mechanism, pose_names


def rotation(theta) -> sympy.Matrix:
    """A(θ): the rotation part of the absolute displacement (Eq. 1)."""
    c, s = sympy.cos(theta), sympy.sin(theta)
    return sympy.Matrix([[c, -s], [s, c]])


def cross(u, v):
    """(u × v)_z of two plane vectors."""
    return u[0] * v[1] - u[1] * v[0]


@dataclass(frozen=True)
class Pose:
    """The pose parameters of the mobile links, in file order (the KCM's columns)."""

    links: Tuple[str, ...]
    symbols: Tuple[sympy.Symbol, ...]  # theta_L, x_L, y_L for each mobile link L

    @classmethod
    def of(cls, mech: Mechanism) -> "Pose":
        syms = []
        for link in mech.mobile_links:
            syms.extend(sympy.Symbol(n, real=True) for n in pose_names(link))
        return cls(mech.mobile_links, tuple(syms))

    def theta(self, link: str):
        return self.symbols[3 * self.links.index(link)]

    def xy(self, link: str):
        i = 3 * self.links.index(link)
        return self.symbols[i + 1], self.symbols[i + 2]

    @property
    def names(self) -> Tuple[str, ...]:
        return tuple(s.name for s in self.symbols)

    @property
    def angle_mask(self) -> Tuple[bool, ...]:
        """True for the θ columns (periodic, 2π), False for the translations x, y."""
        return tuple(i % 3 == 0 for i in range(len(self.symbols)))

    @property
    def angles(self) -> Tuple[sympy.Symbol, ...]:
        """The θ of every mobile link, in file order."""
        return self.symbols[0::3]

    def is_angle(self, name) -> bool:
        """Whether the pose parameter `name` (a name or a symbol) is an angle θ."""
        name = getattr(name, "name", name)
        return any(s.name == name for s in self.angles)


class Frames:
    """Absolute displacements (A, a) of every link; the base carries R (A = I, a = 0)."""

    def __init__(self, mech: Mechanism, pose: Pose):
        self.base = mech.base
        self.pose = pose

    def rotate(self, link: str, v) -> sympy.Matrix:
        v = sympy.Matrix(v)
        if link == self.base:
            return v
        return rotation(self.pose.theta(link)) * v

    def place(self, link: str, p) -> sympy.Matrix:
        """Q = A q + a (Eq. 1)."""
        if link == self.base:
            return sympy.Matrix(p)
        return self.rotate(link, p) + sympy.Matrix(self.pose.xy(link))


def r_joint_equations(j: Joint, frames: Frames) -> List[sympy.Expr]:
    """Eq. (10): A+ p+ + a+ − (A− p− + a−) = 0, x then y."""
    d = frames.place(j.plus, j.points[0]) - frames.place(j.minus, j.points[1])
    return [trig_normal(d[0]), trig_normal(d[1])]


def p_joint_equations(j: Joint, frames: Frames) -> List[sympy.Expr]:
    """Eq. (4): (A+ r+ × A− r−)_z = 0 and ([P+ − P−] × A− r−)_z = 0."""
    rp = frames.rotate(j.plus, j.directions[0])
    rm = frames.rotate(j.minus, j.directions[1])
    gap = frames.place(j.plus, j.points[0]) - frames.place(j.minus, j.points[1])
    return [trig_normal(cross(rp, rm)), trig_normal(cross(gap, rm))]


JOINT_EQUATIONS = {JointType.R: r_joint_equations, JointType.P: p_joint_equations}


@dataclass(frozen=True)
class KCM:
    """The compiled kinematic constraint map F (Eq. 5): c equations in p pose parameters."""

    mechanism: Mechanism
    pose: Pose
    equations: sympy.ImmutableMatrix  # c × 1, joints' equation pairs in file order
    rows: Tuple[Tuple[str, int], ...]  # (joint name, 0 or 1) for each row

    @property
    def c(self) -> int:
        return self.equations.shape[0]

    @property
    def p(self) -> int:
        return len(self.pose.symbols)

    def jacobian(self) -> sympy.ImmutableMatrix:
        """JF (Eq. 8): the c × p matrix of partial derivatives."""
        if not self.c or not self.p:  # no joints, or no mobile links: sympy refuses these
            return sympy.ImmutableMatrix(sympy.zeros(self.c, self.p))
        return sympy.ImmutableMatrix(self.equations.jacobian(self.pose.symbols))

    def joint_rows(self, name: str) -> Tuple[int, int]:
        i = [k for k, (jn, _) in enumerate(self.rows) if jn == name]
        return i[0], i[1]


def compile_kcm(mech: Mechanism) -> KCM:
    """Stack every joint's two constraint equations in file order (FORMAT.md)."""
    pose = Pose.of(mech)
    frames = Frames(mech, pose)
    eqs, rows = [], []
    for j in mech.joints:
        for k, e in enumerate(JOINT_EQUATIONS[j.type](j, frames)):
            eqs.append(e)
            rows.append((j.name, k))
    return KCM(mech, pose, sympy.ImmutableMatrix(eqs), tuple(rows))


# ---------------------------------------------------------------------------------------
# Reduction: the paper's "deleting rows and columns consisting of leading 1s" (Eqs. 12, 17)


@dataclass(frozen=True)
class Pivot:
    """A pose parameter solved from one equation in which it has a unit coefficient."""

    variable: sympy.Symbol
    value: sympy.Expr  # in the variables that remain
    row: int  # the KCM row it was solved from
    joint: str


@dataclass(frozen=True)
class Branch:
    """A P joint fixes the relative angle of its links up to π (Eq. 4, first equation).

    theta_link = theta_other + offset + n·π; `sign` is the symbol ε = (−1)^n = ±1.
    """

    joint: str
    link: str  # whose angle was eliminated
    other: Optional[str]  # None when the other link is the base
    offset: sympy.Expr
    sign: sympy.Symbol
    row: int
    cos_value: sympy.Expr  # cos(theta_link) in the remaining variables
    sin_value: sympy.Expr


@dataclass(frozen=True)
class Reduction:
    """The reduced system G(v) = 0, whose Jacobian has the corank of JF on the C-space."""

    kcm: KCM
    equations: sympy.ImmutableMatrix
    rows: Tuple[int, ...]  # which KCM rows remain
    variables: Tuple[sympy.Symbol, ...]
    pivots: Tuple[Pivot, ...]
    branches: Tuple[Branch, ...]

    def jacobian(self) -> sympy.ImmutableMatrix:
        if not self.variables or not len(self.equations):  # sympy refuses empty jacobians
            return sympy.ImmutableMatrix(sympy.zeros(len(self.equations), len(self.variables)))
        return sympy.ImmutableMatrix(self.equations.jacobian(self.variables))

    @property
    def signs(self) -> Tuple[sympy.Symbol, ...]:
        return tuple(b.sign for b in self.branches)

    def full_point(self, values: Dict) -> Dict:
        """Extend values of the remaining variables (and signs) to every pose parameter."""
        out = dict(values)
        for b in reversed(self.branches):
            out[self.kcm.pose.theta(b.link)] = sympy.atan2(
                b.sin_value.xreplace(out), b.cos_value.xreplace(out))
        for pv in reversed(self.pivots):
            out[pv.variable] = pv.value.xreplace(out)
        return out


def _unit_pivot(eq: sympy.Expr, candidates, units) -> Optional[Tuple[sympy.Symbol, sympy.Expr]]:
    """A candidate entering `eq` linearly with coefficient in `units` (±1, ±ε)."""
    free = eq.free_symbols
    for v in candidates:
        if v not in free:
            continue
        coeff = sympy.expand(eq).coeff(v, 1)
        if coeff in units and v not in sympy.expand(eq - coeff * v).free_symbols:
            return v, sympy.expand(-(eq - coeff * v) / coeff)
    return None


def trig_normal(expr: sympy.Expr) -> sympy.Expr:
    """Expand and use sin² = 1 − cos², so equal trigonometric polynomials print alike."""
    expr = sympy.expand(expr)
    if not expr.has(sympy.sin):
        return expr
    expr = expr.replace(
        lambda e: e.is_Pow and isinstance(e.base, sympy.sin) and e.exp.is_Integer and e.exp >= 2,
        lambda e: (1 - sympy.cos(e.base.args[0]) ** 2) ** (e.exp // 2)
        * sympy.sin(e.base.args[0]) ** (e.exp % 2))
    return sympy.expand(expr)


def reduce_kcm(kcm: KCM) -> Reduction:
    """Eliminate unit pivots (translations) and P-joint angle branches; corank is kept.

    A row ±v + h(w) = 0 is solved for v and substituted: the reduced Jacobian is the Schur
    complement of the ±1 pivot, so the rank drops by exactly one row and one column. A P
    joint's first equation |r+||r−| sin(θ− + arg r− − θ+ − arg r+) = 0 has derivative ±|r+||r−|
    ≠ 0 in θ on its zero set, so on the C-space it too is a pivot (two branches, ε = ±1).
    """
    mech = kcm.mechanism
    eqs: Dict[int, sympy.Expr] = {i: e for i, e in enumerate(kcm.equations)}
    pose = kcm.pose
    degree = {l: 0 for l in pose.links}
    for j in mech.joints:
        for l in j.links:
            if l in degree:
                degree[l] += 1
    # Prefer eliminating translations of links with few joints (leg links before the
    # platform), so that what remains is the paper's choice of variables (Eq. 17).
    trans = []
    for l in sorted(pose.links, key=lambda l: (degree[l], -pose.links.index(l))):
        trans.extend(pose.xy(l))
    remaining = [s for s in pose.symbols]
    pivots: List[Pivot] = []
    branches: List[Branch] = []
    units = {sympy.Integer(1), sympy.Integer(-1)}

    def substitute(sub: Dict):
        # Only expressions holding the variable change (trig_normal is idempotent), so the
        # others are left alone: this keeps the reduction near-linear on long chains.
        for i in list(eqs):
            if any(v in eqs[i].free_symbols for v in sub):
                eqs[i] = trig_normal(eqs[i].xreplace(sub))
        for k, pv in enumerate(pivots):
            if any(v in pv.value.free_symbols for v in sub):
                pivots[k] = Pivot(pv.variable, trig_normal(pv.value.xreplace(sub)), pv.row,
                                  pv.joint)

    def pivot_all():
        progress = True
        while progress:
            progress = False
            live = set(remaining)  # a set: `in` on the list of symbols was O(p) each time
            candidates = [v for v in trans if v in live]
            for i in sorted(eqs):
                found = _unit_pivot(eqs[i], candidates, units)
                if found is None:
                    continue
                v, val = found
                del eqs[i]
                remaining.remove(v)
                substitute({v: val})
                pivots.append(Pivot(v, val, i, kcm.rows[i][0]))
                progress = True
                break

    pivot_all()
    for j in mech.joints:
        if j.type is not JointType.P:
            continue
        row = kcm.joint_rows(j.name)[0]
        if row not in eqs:
            continue
        choice = [l for l in (j.plus, j.minus) if l != mech.base and pose.theta(l) in remaining]
        if not choice:
            continue
        link = choice[0]
        other = j.other(link)
        rv, ro = sympy.Matrix(j.direction_on(link)), sympy.Matrix(j.direction_on(other))
        eps = sympy.Symbol(f"eps_{j.name}", nonzero=True, integer=True)
        # A_link r_link = ε (|r_link|/|r_other|) A_other r_other, solved for cos, sin θ_link.
        w = rotation(pose.theta(other)) * ro if other != mech.base else ro
        norm = sympy.sqrt(sympy.expand(rv.dot(rv) * ro.dot(ro)))
        cos_v = sympy.expand(eps * rv.dot(w) / norm)
        sin_v = sympy.expand(eps * cross(rv, w) / norm)
        offset = sympy.simplify(sympy.atan2(cross(rv, ro), rv.dot(ro)))
        th = pose.theta(link)
        sub = {sympy.cos(th): cos_v, sympy.sin(th): sin_v}
        del eqs[row]
        remaining.remove(th)
        for i in list(eqs):
            eqs[i] = _reduce_signs(trig_normal(eqs[i].xreplace(sub)), eps)
        for k, pv in enumerate(pivots):
            pivots[k] = Pivot(pv.variable, _reduce_signs(trig_normal(pv.value.xreplace(sub)), eps),
                              pv.row, pv.joint)
        branches.append(Branch(j.name, link, None if other == mech.base else other,
                               offset, eps, row, cos_v, sin_v))
        units |= {eps, -eps}
    pivot_all()
    # Rows that became identically zero (a constraint repeated by another joint, such as a
    # second P joint in parallel) stay, as zero rows: each is a dependent row of JF on the
    # C-space, so dropping it would lose one from the corank.
    order = sorted(eqs)
    return Reduction(kcm, sympy.ImmutableMatrix([eqs[i] for i in order]), tuple(order),
                     tuple(v for v in pose.symbols if v in remaining), tuple(pivots),
                     tuple(branches))


def _reduce_signs(expr: sympy.Expr, eps: sympy.Symbol) -> sympy.Expr:
    """Use ε² = 1."""
    if not expr.has(eps):
        return expr
    p = sympy.Poly(expr, eps)
    out = sympy.Integer(0)
    for (k,), c in p.terms():
        out += c * (eps if k % 2 else 1)
    return sympy.expand(out)
