"""The pose parameters (θ, x, y) of the mobile links, and the frames they place (Eq. 1).

`Pose` is the one place that says which KCM column is an angle and which a translation:
nothing else reads it off a symbol's name. `Frames` maps a link's local coordinates to the
reference frame R, Q = A q + a (Eq. 1); the base carries R itself (A = I, a = 0).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import sympy

from kcm_cli.io.model import Mechanism, pose_names


def rotation(theta) -> sympy.Matrix:
    """A(θ): the rotation part of the absolute displacement (Eq. 1)."""
    c, s = sympy.cos(theta), sympy.sin(theta)
    return sympy.Matrix([[c, -s], [s, c]])


def cross(u, v):
    """(u × v)_z of two plane vectors."""
    return u[0] * v[1] - u[1] * v[0]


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


@dataclass(frozen=True)
class Pose:
    """The pose parameters of the mobile links, in file order: the KCM's columns.

    Each mobile link L has three, (θ_L, x_L, y_L), named by `model.pose_names`; θ is an
    angle (periodic, 2π), x and y are translations.
    """

    links: Tuple[str, ...]
    symbols: Tuple[sympy.Symbol, ...]  # θ, x, y of each mobile link, link by link

    @classmethod
    def of(cls, mech: Mechanism) -> "Pose":
        syms = []
        for link in mech.mobile_links:
            syms.extend(sympy.Symbol(n, real=True) for n in pose_names(link))
        return cls(mech.mobile_links, tuple(syms))

    def of_link(self, link: str) -> Tuple[sympy.Symbol, sympy.Symbol, sympy.Symbol]:
        """(θ, x, y) of a mobile link."""
        i = 3 * self.links.index(link)
        return self.symbols[i], self.symbols[i + 1], self.symbols[i + 2]

    def theta(self, link: str):
        return self.of_link(link)[0]

    def xy(self, link: str):
        return self.of_link(link)[1:]

    def link_of(self, symbol) -> str:
        """The mobile link a pose parameter (a name or a symbol) belongs to."""
        name = getattr(symbol, "name", symbol)
        return self.links[self.names.index(name) // 3]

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
