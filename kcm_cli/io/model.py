"""The mechanism as data: frozen dataclasses built by the loader, read by everything else.

Nothing here parses files or computes kinematics; the loader (`loader.py`) is the only code
that builds these objects, and the compiler (`kinematics/kcm.py`) the first code that reads them.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Optional, Tuple

import sympy


class JointType(enum.Enum):
    """The closed set of 1-dof planar joints of the paper (Sec. 2)."""

    R = "R"  # revolute: a common point (Eq. 10)
    P = "P"  # prismatic: a common line (Eq. 4)


@dataclass(frozen=True)
class Where:
    """A place in the source file, for error messages: 1-based line and column."""

    file: str
    line: int
    col: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass(frozen=True)
class Parameter:
    """A design parameter δ_i of the paper; `symbol` carries the declared assumptions."""

    name: str
    symbol: sympy.Symbol
    value: Optional[float] = None
    positive: bool = False
    nonzero: bool = False
    angle: bool = False  # enters only through sin/cos (α, β of the 3-RPR)
    where: Optional[Where] = field(default=None, compare=False)
    latex: str = field(default="", compare=False)  # the file's LaTeX name ("": derived)


@dataclass(frozen=True)
class Link:
    name: str
    description: str = ""
    where: Optional[Where] = field(default=None, compare=False)
    latex: str = field(default="", compare=False)  # LaTeX subscript of θ, x, y ("": derived)


Vec = Tuple[sympy.Expr, sympy.Expr]


@dataclass(frozen=True)
class Joint:
    """A joint between links `plus` (L+) and `minus` (L−) of the paper.

    `points` are p+ and p− in the frames of L+ and L−; for a P joint, `directions` are r+ and
    r− (non-zero), the slide line in each frame (Eq. 2).
    """

    name: str
    type: JointType
    plus: str
    minus: str
    points: Tuple[Vec, Vec]
    directions: Optional[Tuple[Vec, Vec]] = None
    where: Optional[Where] = field(default=None, compare=False)

    @property
    def links(self) -> Tuple[str, str]:
        return (self.plus, self.minus)

    def point_on(self, link: str) -> Vec:
        return self.points[0] if link == self.plus else self.points[1]

    def direction_on(self, link: str) -> Vec:
        assert self.directions is not None
        return self.directions[0] if link == self.plus else self.directions[1]

    def other(self, link: str) -> str:
        return self.minus if link == self.plus else self.plus


@dataclass(frozen=True)
class Mechanism:
    """A validated mechanism: what a YAML file of docs/format.md says, nothing derived."""

    name: str
    description: str
    parameters: Tuple[Parameter, ...]
    links: Tuple[Link, ...]
    base: str
    joints: Tuple[Joint, ...]
    source: str = "<memory>"

    @property
    def mobile_links(self) -> Tuple[str, ...]:
        """Every link but the base, in file order: the KCM's column blocks."""
        return tuple(l.name for l in self.links if l.name != self.base)

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(name)

    @property
    def design_symbols(self) -> Tuple[sympy.Symbol, ...]:
        return tuple(p.symbol for p in self.parameters)

    def values(self) -> dict:
        """The file's numeric design: {symbol: value} for parameters that have one."""
        return {p.symbol: p.value for p in self.parameters if p.value is not None}

    # Notebooks (docs/notebook.md): drawn by the reporters, imported only when asked for.
    def _repr_html_(self) -> str:
        from kcm_cli.report.notebook import mechanism_html

        return mechanism_html(self)

    def _repr_latex_(self) -> str:
        from kcm_cli.report.notebook import mechanism_latex

        return mechanism_latex(self)


def pose_names(link: str) -> Tuple[str, str, str]:
    """The pose parameters (θ, x, y) of a mobile link, named after it (docs/format.md)."""
    return (f"theta_{link}", f"x_{link}", f"y_{link}")


class MechanismError(Exception):
    """Bad input: `problems` lists every problem found, each ``FILE:LINE:COL: path:
    message``, in file order (the message is all of them, one per line).

    >>> from kcm_cli.io.loader import load_mechanism_text
    >>> try:
    ...     load_mechanism_text("links: [ground, bar]\\nbase: ground\\njoints:\\n"
    ...         "  - {type: R, links: [bar, grund], points: [[0, 0]]}\\n", "pin.yaml")
    ... except MechanismError as err:
    ...     print("\\n".join(err.problems))
    pin.yaml:4:28: joints[0].links: unknown link 'grund'
    pin.yaml:4:44: joints[0].points: expected 2 items, got 1
    """

    def __init__(self, problems):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))
