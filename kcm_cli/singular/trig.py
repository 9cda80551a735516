"""Reading trigonometric sums as one reads them: cos a cos b + sin a sin b → cos(a − b).

The cheap, exact part of sympy's TR10i (which costs a third of a second per call on the
six-bars' spans): term pairs C·f(a)·g(b) that an angle-sum identity joins.
"""
from __future__ import annotations

import sympy


def _trig_split(t: sympy.Expr):
    """A term C·f(a)·g(b) (f, g ∈ {sin, cos}, a ≠ b, each to the first power) as
    (C, {a: f, b: g}); None otherwise."""
    trig = [f for f in sympy.Mul.make_args(t) if isinstance(f, (sympy.sin, sympy.cos))]
    if len(trig) != 2 or trig[0].args[0] == trig[1].args[0]:
        return None
    rest = sympy.Mul(*[f for f in sympy.Mul.make_args(t) if f not in trig])
    return rest, {f.args[0]: type(f) for f in trig}


def pair_trig(e: sympy.Expr) -> sympy.Expr:
    """The angle-sum identities read backwards, term pair by term pair (the cheap part of
    sympy's TR10i): C cos a cos b ± C sin a sin b → C cos(a ∓ b), C sin a cos b ± C cos a
    sin b → C sin(a ± b). Exact; terms that pair with nothing stay as they are."""
    terms = list(sympy.Add.make_args(e))
    split = [_trig_split(t) for t in terms]
    used, out = set(), []
    for i, si in enumerate(split):
        if i in used or si is None:
            continue
        ci, fi = si
        a, b = sorted(fi, key=sympy.default_sort_key)
        for j in range(i + 1, len(terms)):
            sj = split[j]
            if j in used or sj is None or set(sj[1]) != {a, b}:
                continue
            cj, fj = sj
            kinds = (fi[a], fi[b], fj[a], fj[b])
            if cj not in (ci, -ci):
                continue
            sgn = 1 if cj == ci else -1
            cos, sin = sympy.cos, sympy.sin
            if kinds in ((cos, cos, sin, sin), (sin, sin, cos, cos)):
                lead = ci if fi[a] is cos else cj  # C cos a cos b + s C sin a sin b
                out.append(lead * cos(a - sgn * b))
            elif kinds in ((sin, cos, cos, sin), (cos, sin, sin, cos)):
                lead = ci if fi[a] is sin else cj  # C sin a cos b + s C cos a sin b
                out.append(lead * sin(a + sgn * b))
            else:
                continue
            used |= {i, j}
            break
    if not used:
        return e
    return sympy.Add(*out, *[t for k, t in enumerate(terms) if k not in used])
