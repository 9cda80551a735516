"""The reduced system: the paper's "deleting rows and columns consisting of leading 1s".

`reduce_kcm` eliminates unit pivots (translations with a coefficient ±1) and the angle
branches of joints that fix a relative angle (P joints, Eq. 4), keeping the corank of JF on
the C-space (Eqs. 12, 17).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import sympy

from kcm_cli.io.model import Joint
from kcm_cli.kinematics.joints import kind_of
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.kinematics.pose import Frames, trig_normal


@dataclass(frozen=True)
class Pivot:
    """A pose parameter solved from one equation in which it has a unit coefficient."""

    variable: sympy.Symbol
    value: sympy.Expr  # in the variables that remain
    row: int  # the KCM row it was solved from
    joint: str


@dataclass(frozen=True)
class Branch:
    """A joint fixes the relative angle of its links up to π (Eq. 4, first equation).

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
        """The branch signs ε = ±1, one per branch: the only non-pose symbols of G."""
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


def branch_sign(joint: Joint) -> sympy.Symbol:
    """ε_J = ±1, the branch of joint J's fixed angle (named `eps_J`, docs/json.md)."""
    return sympy.Symbol(f"eps_{joint.name}", nonzero=True, integer=True)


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


def _reduce_signs(expr: sympy.Expr, eps: sympy.Symbol) -> sympy.Expr:
    """Use ε² = 1."""
    if not expr.has(eps):
        return expr
    p = sympy.Poly(expr, eps)
    out = sympy.Integer(0)
    for (k,), c in p.terms():
        out += c * (eps if k % 2 else 1)
    return sympy.expand(out)


class _Reducer:
    """The state of one reduction: the equations left (by KCM row), the variables left,
    and what was eliminated so far."""

    def __init__(self, kcm: KCM):
        self.kcm = kcm
        self.eqs: Dict[int, sympy.Expr] = {i: e for i, e in enumerate(kcm.equations)}
        self.remaining = list(kcm.pose.symbols)
        self.pivots: List[Pivot] = []
        self.branches: List[Branch] = []
        self.units = {sympy.Integer(1), sympy.Integer(-1)}
        self.translations = self._translation_order()

    def _translation_order(self) -> List[sympy.Symbol]:
        # Prefer eliminating translations of links with few joints (leg links before the
        # platform), so that what remains is the paper's choice of variables (Eq. 17).
        pose = self.kcm.pose
        degree = {l: 0 for l in pose.links}
        for j in self.kcm.mechanism.joints:
            for l in j.links:
                if l in degree:
                    degree[l] += 1
        out: List[sympy.Symbol] = []
        for l in sorted(pose.links, key=lambda l: (degree[l], -pose.links.index(l))):
            out.extend(pose.xy(l))
        return out

    def _rewrite(self, how) -> None:
        """Apply `how` to every equation and pivot value it changes (None: unchanged)."""
        for i in list(self.eqs):
            new = how(self.eqs[i])
            if new is not None:
                self.eqs[i] = new
        for k, pv in enumerate(self.pivots):
            new = how(pv.value)
            if new is not None:
                self.pivots[k] = Pivot(pv.variable, new, pv.row, pv.joint)

    def substitute(self, sub: Dict) -> None:
        # Only expressions holding the variable change (trig_normal is idempotent), so the
        # others are left alone: this keeps the reduction near-linear on long chains.
        def how(e):
            if any(v in e.free_symbols for v in sub):
                return trig_normal(e.xreplace(sub))
            return None

        self._rewrite(how)

    def pivot_all(self) -> None:
        progress = True
        while progress:
            progress = False
            live = set(self.remaining)  # a set: `in` on the list of symbols was O(p) each time
            candidates = [v for v in self.translations if v in live]
            for i in sorted(self.eqs):
                found = _unit_pivot(self.eqs[i], candidates, self.units)
                if found is None:
                    continue
                v, val = found
                del self.eqs[i]
                self.remaining.remove(v)
                self.substitute({v: val})
                self.pivots.append(Pivot(v, val, i, self.kcm.rows[i][0]))
                progress = True
                break

    def branch(self, j: Joint) -> None:
        """Eliminate the angle joint j fixes (its first row), when both are still there."""
        kcm, mech = self.kcm, self.kcm.mechanism
        row = kcm.joint_rows(j.name)[0]
        if row not in self.eqs:
            return
        choice = [l for l in (j.plus, j.minus)
                  if l != mech.base and kcm.pose.theta(l) in self.remaining]
        if not choice:
            return
        link, eps = choice[0], branch_sign(j)
        ab = kind_of(j).angle_branch(j, link, Frames(mech, kcm.pose), eps)
        th = kcm.pose.theta(link)
        sub = {sympy.cos(th): ab.cos_value, sympy.sin(th): ab.sin_value}
        del self.eqs[row]
        self.remaining.remove(th)
        self._rewrite(lambda e: _reduce_signs(trig_normal(e.xreplace(sub)), eps))
        other = j.other(link)
        self.branches.append(Branch(j.name, link, None if other == mech.base else other,
                                    ab.offset, eps, row, ab.cos_value, ab.sin_value))
        self.units |= {eps, -eps}

    def result(self) -> Reduction:
        # Rows that became identically zero (a constraint repeated by another joint, such as
        # a second P joint in parallel) stay, as zero rows: each is a dependent row of JF on
        # the C-space, so dropping it would lose one from the corank.
        order = sorted(self.eqs)
        return Reduction(self.kcm, sympy.ImmutableMatrix([self.eqs[i] for i in order]),
                         tuple(order), tuple(v for v in self.kcm.pose.symbols
                                             if v in self.remaining),
                         tuple(self.pivots), tuple(self.branches))


def reduce_kcm(kcm: KCM) -> Reduction:
    r"""Eliminate unit pivots (translations) and angle branches; the corank is kept.

    A row ±v + h(w) = 0 is solved for v and substituted: the reduced Jacobian is the Schur
    complement of the ±1 pivot, so the rank drops by exactly one row and one column. A P
    joint's first equation |r+||r−| sin(θ− + arg r− − θ+ − arg r+) = 0 has derivative
    ±|r+||r−| ≠ 0 in θ on its zero set, so on the C-space it too is a pivot (two branches,
    ε = ±1).

    Parameters
    ----------
    kcm : KCM
        The compiled KCM (`compile_kcm`).

    Returns
    -------
    Reduction
        The reduced equations G, their variables, and what was eliminated (`pivots`,
        `branches`, whose signs are `signs`).

    Examples
    --------
    >>> from kcm_cli.io.loader import load_mechanism_text
    >>> from kcm_cli.kinematics.kcm import compile_kcm
    >>> slider = load_mechanism_text(
    ...     "name: slider\nparameters: {e: 1}\nlinks: [ground, block]\nbase: ground\n"
    ...     "joints: [{type: P, links: [block, ground], points: [[0, 0], [0, e]],"
    ...     " directions: [[1, 0], [1, 0]]}]\n")
    >>> red = reduce_kcm(compile_kcm(slider))
    >>> red.variables, red.signs
    ((x_block,), (eps_J0,))
    >>> [pv.variable for pv in red.pivots]
    [y_block]
    """
    r = _Reducer(kcm)
    r.pivot_all()
    for j in kcm.mechanism.joints:
        if kind_of(j).fixes_angle:
            r.branch(j)
    r.pivot_all()
    return r.result()
