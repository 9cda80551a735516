"""How expressions are written back in the file's own grammar (the inverse of
`expressions`), for people and programs.

It lives in the first stage because two later ones need it: `numeric` labels the factor a
result refers to (`CheckResult.nearest.factor`, a witness's factor) and `report` prints
factors; neither may import the other.
"""
from __future__ import annotations

from typing import Sequence

import sympy


def ordered_terms(e: sympy.Add, order: Sequence[str]) -> list:
    """The terms of a sum, sorted by the declared order of the parameters they hold."""
    rank = {n: i for i, n in enumerate(order)}

    def key(t):
        ids = sorted(rank.get(s.name, len(rank)) for s in t.free_symbols)
        return (ids or [len(rank) + 1], sympy.sstr(t))

    return sorted(e.args, key=key)


def ordered_sstr(e, order: Sequence[str] = ()) -> str:
    """A sum printed with its terms in the declared order of the parameters
    (`d0 + l1 + l2 - d3` rather than sympy's `d0 - d3 + l1 + l2`); still sympify-readable."""
    if not isinstance(e, sympy.Add) or not order:
        return sympy.sstr(e) if isinstance(e, sympy.Basic) else str(e)
    out = ""
    for k, t in enumerate(ordered_terms(e, order)):
        neg = t.could_extract_minus_sign()
        s = sympy.sstr(-t if neg else t)
        if isinstance(-t if neg else t, sympy.Add):
            s = f"({s})"
        out += ("-" if neg else "") + s if k == 0 else (" - " if neg else " + ") + s
    return out

