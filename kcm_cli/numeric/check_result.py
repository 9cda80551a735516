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
    cell: Optional[object] = None  # numeric.cell.Cell: what the design can do (kcm check)

    def passes(self, min_margin: float = 0.0) -> bool:
        """Exit status 0 of `kcm check`: regular, and at least `min_margin` from singular."""
        if not self.regular:
            return False
        return self.margin is None or self.margin >= min_margin

    def _repr_html_(self) -> str:
        """The verdict and each condition's distance, in a notebook (drawn by the reporters)."""
        from kcm_cli.report.notebook import check_html

        return check_html(self)


def search_note(done: bool, best: Optional[Nearest], unreached: str) -> str:
    """What a search-based check says about itself: cut short, nothing reached, or nothing."""
    if not done:
        return "partly checked: the time budget ran out"
    return "" if best else unreached
