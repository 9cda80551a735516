"""How expressions are written back in the file's own grammar (the inverse of
`expressions`), for people and programs.

It lives in the first stage because two later ones need it: `numeric` labels the factor a
result refers to (`CheckResult.nearest.factor`, a witness's factor) and `report` prints
factors; neither may import the other.
"""
from __future__ import annotations

import contextlib
import contextvars
from typing import Dict, Iterator, Sequence, Tuple

import sympy

# The strings printed during one `shared()` block, by the identity of the object printed (an
# expression is immutable: the same object always prints the same; identity, not equality,
# so that no two objects sympy calls equal but prints differently, e.g. 1 and 1.0, share a
# string). The object is kept with its string, so that its id is not reused in the block.
_MEMO: contextvars.ContextVar = contextvars.ContextVar("kcm_printing_memo", default=None)


@contextlib.contextmanager
def shared() -> Iterator[None]:
    """Within the block, `sstr` and `ordered_sstr` print each object once (a report prints
    the same sub-results many times: the rest's system under every condition on it). The
    memo lives for the block only (nested blocks share the outer one)."""
    if _MEMO.get() is not None:
        yield
        return
    token = _MEMO.set({})
    try:
        yield
    finally:
        _MEMO.reset(token)


def sstr(e) -> str:
    """`sympy.sstr(e)` (`str(e)` for a non-sympy object), printed once per `shared()` block."""
    if not isinstance(e, sympy.Basic):
        return str(e)
    memo: Dict[Tuple, Tuple[object, str]] = _MEMO.get()
    if memo is None:
        return sympy.sstr(e)
    hit = memo.get((id(e), None))
    if hit is None:
        hit = memo[(id(e), None)] = (e, sympy.sstr(e))
    return hit[1]


def ordered_terms(e: sympy.Add, order: Sequence[str]) -> list:
    """The terms of a sum, sorted by the declared order of the parameters they hold."""
    rank = {n: i for i, n in enumerate(order)}

    def key(t):
        ids = sorted(rank.get(s.name, len(rank)) for s in t.free_symbols)
        return (ids or [len(rank) + 1], sstr(t))

    return sorted(e.args, key=key)


def ordered_sstr(e, order: Sequence[str] = ()) -> str:
    """A sum printed with its terms in the declared order of the parameters
    (`d0 + l1 + l2 - d3` rather than sympy's `d0 - d3 + l1 + l2`); still sympify-readable."""
    if not isinstance(e, sympy.Add) or not order:
        return sstr(e)
    memo = _MEMO.get()
    key = (id(e), tuple(order))
    if memo is not None and key in memo:
        return memo[key][1]
    out = ""
    for k, t in enumerate(ordered_terms(e, order)):
        neg = t.could_extract_minus_sign()
        s = sstr(-t if neg else t)
        if isinstance(-t if neg else t, sympy.Add):
            s = f"({s})"
        out += ("-" if neg else "") + s if k == 0 else (" - " if neg else " + ") + s
    if memo is not None:
        memo[key] = (e, out)
    return out

