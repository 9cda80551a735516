"""Factor sets: what an elimination found, and whether it is what kcm found.

Worker side (imports sympy and kcm). Factors travel between processes as strings.
"""
from __future__ import annotations

import re
from typing import List, Optional

import sympy

import kcmapi


def ideal_factors(polys, design, relations) -> Optional[List[str]]:
    """Distinct irreducible non-constant factors of the gcd of `polys` (the codimension-1
    part of the elimination ideal), after dropping the generators that the angle relations
    alone imply. None when nothing is left: the ideal holds for every design."""
    if relations:
        R = sympy.groebner(relations, *design, order="lex")
        polys = [p for p in polys if R.reduce(p)[1] != 0]
    polys = [sympy.Poly(p, *design) for p in polys]
    if not polys:
        return None
    g = polys[0]
    for p in polys[1:]:
        g = g.gcd(p)
    if g.total_degree() == 0:
        return []
    return [str(f.as_expr()) for f, _ in g.factor_list()[1] if f.total_degree() > 0]


def _expr(text):
    """Parse a factor with every identifier a plain symbol (so `beta` is not beta())."""
    names = set(re.findall(r"[A-Za-z_]\w*", text))
    return sympy.sympify(text, locals={n: sympy.Symbol(n) for n in names})


def union(per_chart) -> List[str]:
    """The union of the charts' factor lists (None entries: no list), up to sign."""
    out = []
    for factors in per_chart:
        for f in factors or []:
            e = _expr(f)
            if not any(sympy.expand(e + h) == 0 or sympy.expand(e - h) == 0 for h in out):
                out.append(e)
    return [str(e) for e in out]


def _normaliser(mech):
    """factor strings → set of primitive polynomials with positive leading coefficient,
    angle parameters as cos_α, sin_α, monomials in positive parameters left out."""
    loc = {p.name: p.symbol for p in mech.parameters}
    sub = {}
    for p in mech.parameters:
        if p.angle:
            c, s = sympy.Symbol(f"cos_{p.name}"), sympy.Symbol(f"sin_{p.name}")
            loc[c.name], loc[s.name] = c, s
            sub[sympy.cos(p.symbol)], sub[sympy.sin(p.symbol)] = c, s
    positive = {p.symbol for p in mech.parameters if p.positive}

    def normal(strings):
        out = set()
        for text in strings:
            e = sympy.expand(sympy.sympify(text, locals=loc).xreplace(sub))
            if not e.free_symbols:
                continue
            if (e.is_Mul or e.is_Symbol or e.is_Pow) and e.free_symbols <= positive:
                continue  # a monomial in positive parameters never vanishes
            p = sympy.Poly(e, *sorted(e.free_symbols, key=str)).primitive()[1]
            out.add(str((-p if p.LC() < 0 else p).as_expr()))
        return out
    return normal


def same_as_kcm(path, kcm_factors, found) -> Optional[bool]:
    """Are the factors found those kcm listed (with those it dropped), up to constants and
    monomials in positive parameters? None when there is nothing to compare."""
    if not kcm_factors or found is None:
        return None
    normal = _normaliser(kcmapi.load_mechanism(path))
    return normal(kcm_factors) == normal(found)
