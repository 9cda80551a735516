"""Self-stresses over several loops: chains between branching links, and the raw system.

A loaded chain whose end joints are R centres is a straight strut (the statics of
`statics.py` along one chain): the distance of its end centres is ± its arms, and its force
acts along the line through them. Each branching link must then be in equilibrium under the
struts' forces (three forces: their lines meet in a point). What cannot be said that way is
the general self-stress system F = 0, λᵀ JF = 0, |λ| = 1 (`raw_system`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Dict, Hashable, List, Optional, Sequence, Tuple, TypeVar

import sympy

from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.kinematics.pose import Frames, Pose, cross, trig_normal
from kcm_cli.singular.conditions import (ForcesBalance, JointsHold, LinesMeet, PoseRelation,
                                         SignedSum, StraightChain, StressBalances)
from kcm_cli.singular.factors import sign_family
from kcm_cli.singular.statics import arms_along, is_centre
from kcm_cli.singular.supports import Chain


T = TypeVar("T")


class ChainCache:
    """Work on one chain (its strut, its end centres, its straightness equation after
    `trig_normal`) shared by every support of ONE analysis that contains the chain: the
    supports of a chain of m loops are O(m²) and each chain is in O(m) of them. Created by
    `analyse` and passed down (never module state: a cache outlives no analysis). Keys are
    the chains (frozen) and what else the value depends on (the pins placing a body);
    values are pure functions of the key within one mechanism and pose."""

    def __init__(self):
        self._values: Dict[Hashable, object] = {}

    def get(self, key: Hashable, make: Callable[[], T]) -> T:
        """The value stored under `key`, made (and stored) on first use; nothing is stored
        when `make` raises (e.g. out of time)."""
        try:
            return self._values[key]  # type: ignore[return-value]
        except KeyError:
            value = self._values[key] = make()
            return value


@dataclass(frozen=True)
class ChainSystem:
    """Equations in `unknowns` whose solutions are the support's singular configurations;
    `relations` say in words and formulas what the equations mean."""

    equations: Tuple[sympy.Expr, ...]
    unknowns: Tuple[sympy.Symbol, ...]
    relations: Tuple[PoseRelation, ...]
    reason: str
    reading: str = ""  # the geometry in one sentence, when the builder knows it


@dataclass(frozen=True)
class _Strut:
    chain: Chain
    start: sympy.Matrix  # the end centres in R
    end: sympy.Matrix
    equation: sympy.Expr  # |end − start|² = (± arms)² for some signs
    relation: StraightChain


def _strut(mech: Mechanism, c: Chain, frames: Frames) -> Optional[_Strut]:
    """A chain as a straight strut, or None when it ends in a slide or carries no arm."""
    first, last = mech.joint(c.joints[0]), mech.joint(c.joints[-1])
    if not is_centre(first) or not is_centre(last) or len(c.joints) < 2:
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
    eq = (sympy.Mul(*[sympy.Add(d2, -sympy.expand(f ** 2)) for f in fam], evaluate=False)
          if len(fam) > 1 else sympy.expand(d2 - fam[0] ** 2))
    return _Strut(c, cx, cy, eq,
                  StraightChain(c.joints, (first.name, last.name), SignedSum(tuple(lengths))))


def _pin(c: Chain, j, frames: Frames) -> Tuple[sympy.Matrix, List[sympy.Expr]]:
    """A pin's centre on the chain's first end, and its constraint equations."""
    point = frames.place(c.ends[0], j.point_on(c.ends[0]))
    other = frames.place(c.ends[1], j.point_on(c.ends[1]))
    return point, [trig_normal(e) for e in point - other if trig_normal(e) != 0]


def _balance(branch: Sequence[str], struts: Sequence[_Strut], mus, pose: Pose,
             pins: Sequence[Tuple[Chain, sympy.Matrix, Tuple[sympy.Symbol, sympy.Symbol]]] = ()):
    """Force and moment sums on every branching link under the struts' forces
    μ_e (C_end − C_start) and the pins' forces f (any direction, through the pin's centre):
    three linear forms in the μ and f per link."""
    balance = []
    for l in branch:
        fx = fy = m = sympy.Integer(0)
        a = sympy.Matrix(pose.xy(l))
        for mu, s in zip(mus, struts):
            w = s.end - s.start
            for end, point, sgn in ((s.chain.ends[0], s.start, 1), (s.chain.ends[1], s.end, -1)):
                if end == l:
                    fx += sgn * mu * w[0]
                    fy += sgn * mu * w[1]
                    m += sgn * mu * cross(point - a, w)
        for c, point, (px, py) in pins:
            for end, sgn in ((c.ends[0], 1), (c.ends[1], -1)):
                if end == l:
                    fx += sgn * px
                    fy += sgn * py
                    m += sgn * cross(point - a, (px, py))
        balance.extend([fx, fy, m])
    return balance


def chain_system(mech: Mechanism, chains: Sequence[Chain], pose: Pose,
                 cache: Optional[ChainCache] = None) -> Optional[ChainSystem]:
    """The singular configurations of a support of several straight chains: each chain
    straight, and every branching link balanced by the chains' forces. None when a chain
    ends in a P joint or carries no arm (the general system is used instead). `cache`
    shares each chain's strut between the supports of one analysis."""
    frames = Frames(mech, pose)
    cache = cache or ChainCache()
    struts: List[_Strut] = []
    pins = []
    pin_eqs: List[sympy.Expr] = []
    branch: List[str] = []
    for c in chains:
        j = mech.joint(c.joints[0])
        if len(c.joints) == 1 and is_centre(j):
            # A single R joint between two nodes: a pin, its force any through its centre;
            # its constraint equations hold.
            f = tuple(sympy.Symbol(f"f_{j.name}_{k}", real=True) for k in "xy")
            point, held = cache.get(("pin", c), lambda: _pin(c, j, frames))
            pins.append((c, point, f))
            pin_eqs += held
        else:
            s = cache.get(("strut", c), lambda: _strut(mech, c, frames))
            if s is None:
                return None
            struts.append(s)
        branch += [l for l in c.ends if l != mech.base and l not in branch]
    if not struts:
        return None
    eqs = [s.equation for s in struts] + pin_eqs
    relations: List[PoseRelation] = [s.relation for s in struts]
    unknowns: List[sympy.Symbol] = [u for l in branch for u in pose.of_link(l)]
    mus = [sympy.Symbol(f"mu_{i}", real=True) for i in range(len(struts))]
    balance = _balance(branch, struts, mus, pose, pins)
    if pins:
        relations.append(JointsHold(tuple(c.joints[0] for c, _, _ in pins)))
        unknowns.extend(u for _, _, f in pins for u in f)
    if len(branch) == 1 and len(struts) == 3 and not pins:
        # Three forces on one link balance iff their lines meet in a point (or are
        # parallel): the 3 × 3 determinant of their coefficients vanishes.
        mat = sympy.Matrix([[sympy.expand(b).coeff(mu) for mu in mus] for b in balance])
        eqs.append(trig_normal(mat.det(method="berkowitz")))
        relations.append(LinesMeet(tuple(s.chain.joints for s in struts)))
    else:
        eqs.extend(trig_normal(b.subs(mus[0], 1)) for b in balance)
        unknowns.extend(mus[1:])
        relations.append(ForcesBalance(tuple(mus[1:])))
    reason = ("eliminating the branching links' poses needs the discriminant of a "
              "forward-kinematics system (degree 6 for a 3-RPR platform): left implicit"
              if not pins else
              f"{len(branch)} branching links held by straight chains and pins: their poses "
              "are not eliminated (left implicit, "
              f"{len(unknowns)} unknowns)")
    return ChainSystem(tuple(eqs), tuple(unknowns), tuple(relations), reason)


def raw_system(mech: Mechanism, kcm: KCM, joints: Sequence[str], links: Sequence[str],
               constrained: Optional[Sequence[str]] = None) -> ChainSystem:
    """The general self-stress system on a support: the constraint equations of the
    `constrained` joints (default: the support's), λᵀ JF = 0 on the links, |λ| = 1, with λ on
    the support's joints (non-zero on every one of them)."""
    rows = [i for i, (jn, _) in enumerate(kcm.rows) if jn in joints]
    held = [i for i, (jn, _) in enumerate(kcm.rows) if jn in (constrained or joints)]
    lam = [sympy.Symbol(f"lambda_{kcm.rows[i][0]}_{kcm.rows[i][1]}", real=True) for i in rows]
    unknowns = [u for l in links if l != mech.base for u in kcm.pose.of_link(l)]
    eqs = [kcm.equations[i] for i in held]
    for u in unknowns:
        e = trig_normal(sum(lm * sympy.diff(kcm.equations[i], u) for lm, i in zip(lam, rows)))
        if e != 0:
            eqs.append(e)
    eqs.append(sum(lm ** 2 for lm in lam) - 1)
    held_joints = tuple(dict.fromkeys(kcm.rows[i][0] for i in held))
    return ChainSystem(tuple(eqs), tuple(unknowns) + tuple(lam),
                       (JointsHold(held_joints), StressBalances(tuple(lam))),
                       "general self-stress system: no closed form for this support")
