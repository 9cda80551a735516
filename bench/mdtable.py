"""Markdown tables and the time formats shared by the results files."""
from __future__ import annotations

from typing import Optional, Sequence


def table(headers: Sequence[str], rows: Sequence[Sequence]) -> str:
    """A Markdown table with padded columns (readable as plain text too)."""
    w = [max(len(str(x)) for x in col) for col in zip(headers, *rows)]
    line = lambda r: "| " + " | ".join(str(x).ljust(k) for x, k in zip(r, w)) + " |"
    return "\n".join([line(headers), "|" + "|".join("-" * (k + 2) for k in w) + "|"]
                     + [line(r) for r in rows])


def seconds(s: Optional[float]) -> str:
    """0.012 s, 1.234 s, 12.3 s; an empty cell for None."""
    if s is None:
        return ""
    return f"{s:.3f} s" if s < 10 else f"{s:.1f} s"


def ratio(r: Optional[float], baseline: Optional[float] = None) -> str:
    """1.23× (0.91 s): a ratio to the baseline, with the baseline's median in seconds."""
    if r is None:
        return ""
    return f"{r:.2f}×" + (f" ({baseline:.2f} s)" if baseline else "")
