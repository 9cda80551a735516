"""What `kcm check` found: per condition, whether the design is on it and the nearest
singular design; overall, the verdict and the margin. Read by the reporters."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple


@dataclass(frozen=True)
class Nearest:
    """The nearest singular design for one condition (or overall)."""

    id: str
    factor: str  # the factor (or the simultaneous equations, joined by "; ")
    distance: float
    design: Dict[str, float]
    first_order: Optional[float] = None  # |g|/|∇g| at the design, when there is one g
    value: Optional[float] = None  # g at the design
    # The numerical verification at `design` (numeric.realise): True, a configuration with
    # F = 0 and a self-stress on the condition's support was found there (`residual`,
    # `sigma_min` of the scaled JF); False, none was (the rest cannot close: `gap`);
    # None, not verified (farther than the margin, or corank ≥ 2).
    realised: Optional[bool] = None
    residual: Optional[float] = None
    sigma_min: Optional[float] = None
    pose: Dict[str, float] = field(default_factory=dict, compare=False)


@dataclass(frozen=True)
class ConditionCheck:
    """The check of one condition."""

    id: str
    corank: int
    kind: str  # "factors", "all_of" or "system"
    on: bool
    nearest: Optional[Nearest]  # None when no real singular design was found for it
    note: str = ""
    complete: bool = True  # False when the deadline cut its search short
    # The nearest design on its equations that has NO singular configuration with this
    # support (a loop factor whose rest cannot close), when one was met first.
    unrealised: Optional[Nearest] = None
    # The condition's compact form, part by part (they hold together), then its qualifiers.
    parts: Tuple[str, ...] = ()


@dataclass(frozen=True)
class CheckResult:
    """The check of one design against every condition of its analysis."""

    mechanism: str
    design: Dict[str, float]
    regular: bool
    margin: Optional[float]  # None when there is no reachable condition at all
    nearest: Optional[Nearest]
    conditions: Tuple[ConditionCheck, ...]
    tolerance: float
    complete: bool = True  # False when the analysis ran out of time
    notes: Tuple[str, ...] = field(default=())
    scale: float = 1.0  # L, the RMS of the design's lengths (the metric's angle weight)
    cell: Optional[object] = None  # numeric.cell.Cell: what the design can do (kcm check)

    @property
    def relative_margin(self) -> Optional[float]:
        """margin / L: the same number in every unit of length."""
        return None if self.margin is None else self.margin / self.scale

    def passes(self, min_margin: Optional[float] = None) -> bool:
        """Exit status 0 of `kcm check`: regular, and (with `min_margin`) at least
        `min_margin` from the nearest verified singular design — a margin that could not be
        computed does not pass a `--min-margin`."""
        if not self.regular:
            return False
        if min_margin is None:
            return True
        return self.margin is not None and self.margin >= min_margin

    def failure(self, min_margin: Optional[float] = None) -> Optional[str]:
        """Why `passes` is False, in words (None when it passes)."""
        if self.passes(min_margin):
            return None
        if not self.regular:
            return "the design is singular"
        if self.margin is None:
            return ("no margin could be computed (no verified singular design was reached), "
                    f"so --min-margin {min_margin:g} cannot be confirmed")
        return f"margin {self.margin:.6g} below --min-margin {min_margin:g}"

    def _repr_html_(self) -> str:
        """The verdict and each condition's distance, in a notebook (drawn by the reporters)."""
        from kcm_cli.report.notebook import check_html

        return check_html(self)


def search_note(done: bool, best: Optional[Nearest], unreached: str) -> str:
    """What a search-based check says about itself: cut short, nothing reached, or nothing."""
    if not done:
        return "partly checked: the time budget ran out"
    return "" if best else unreached
