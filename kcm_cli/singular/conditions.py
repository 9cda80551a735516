"""Result objects of the singularity analysis (part 2), read by reporters and `kcm check`.

A `Condition` is one component of the singular set Σ of the KCM on the C-space, with its
Grashof-type condition on the design parameters (Eqs. 13, 14, 18, 19, 20).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

import sympy


@dataclass(frozen=True)
class Witness:
    """A numerical check: a design on the condition and a singular configuration of it."""

    design: Dict[str, float]
    pose: Dict[str, float]
    residual: float  # max |F| at (pose, design)
    sigma_min: float  # smallest singular value of JF, relative to the largest
    corank: int  # numerical corank of JF there
    factor: Optional[str] = None  # which factor the design lies on, if any
    found: bool = True


@dataclass(frozen=True)
class System:
    """An implicit condition: the design is on it when some values of `unknowns` solve
    every one of `equations` (FORMAT.md `system`)."""

    equations: Tuple[sympy.Expr, ...]
    unknowns: Tuple[sympy.Symbol, ...]
    reason: str


@dataclass(frozen=True)
class Condition:
    id: str
    corank: int
    support: Tuple[str, ...]  # joints carrying the self-stress
    loops: Tuple[Tuple[str, ...], ...]  # the loops (joint tuples) of the support
    factors: Tuple[sympy.Expr, ...]  # on the condition when any one vanishes
    dropped: Tuple[Tuple[sympy.Expr, str], ...]  # (factor, why it cannot vanish)
    compact: str  # e.g. "d0 ± l1 ± l2 ± d3 = 0"
    all_of: Optional[Tuple[sympy.Expr, ...]]  # simultaneous conditions (codim ≥ 2)
    system: Optional[System]
    pose_conditions: Tuple[str, ...]  # readable, like Eq. 13
    codimension: int  # of the component in the C-space of the design family
    reading: str  # one-line geometric reading
    notes: Tuple[str, ...] = ()
    witness: Optional[Witness] = field(default=None, compare=False)


@dataclass(frozen=True)
class Analysis:
    mechanism: str
    parameters: Tuple[str, ...]
    conditions: Tuple[Condition, ...]
    notes: Tuple[str, ...] = ()
    complete: bool = True  # False when the time budget ran out (exit status 3)
