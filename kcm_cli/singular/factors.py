"""Factors of design conditions: sign families, tidying, screening by the assumptions, and
the one key that says when two expressions are equal up to sign.

A Grashof-type condition ρ_0 ± ρ_1 ± … ± ρ_m = 0 (Eqs. 14, 19) is the union of the zero sets
of its 2^m sign choices with the first sign fixed (`sign_family`); a factor and its negative
are the same condition (`sign_key`); factors that the declared assumptions make non-zero
are dropped with the reason (`screen`).
"""
from __future__ import annotations

from itertools import product
from typing import FrozenSet, List, Sequence, Tuple

import sympy

from kcm_cli.kinematics.pose import trig_normal


def sign_key(e: sympy.Expr) -> FrozenSet[sympy.Expr]:
    """The same for e and −e (both expanded): THE "equal up to sign" test of kcm."""
    return frozenset({sympy.expand(e), sympy.expand(-e)})


def has_root(e: sympy.Expr) -> bool:
    """Whether e contains a fractional power (a square root of a non-square)."""
    return any(p.exp.is_Rational and not p.exp.is_Integer for p in e.atoms(sympy.Pow))


def positive_form(e: sympy.Expr) -> sympy.Expr:
    """A sign-free representative for display: −d0 → d0."""
    e = sympy.expand(e) if not has_root(e) else e
    return -e if e.could_extract_minus_sign() else e


def _sign(term: sympy.Expr) -> int:
    """+1 / −1 when the assumptions fix the sign of a term, else 0."""
    coeff, rest = term.as_coeff_Mul()
    if rest.is_positive or rest == 1:
        return 1 if coeff > 0 else -1
    if rest.is_negative:
        return -1 if coeff > 0 else 1
    return 0


def _ruled_out(f: sympy.Expr):
    """Why the declared assumptions say `f` cannot vanish, or None."""
    if f.is_number:
        # Decided numerically (50 digits): a sum of roots may be zero without sympy seeing it.
        return None if abs(sympy.N(f, 50)) < sympy.Float("1e-40") else "a non-zero constant"
    if f.is_positive:
        return "positive by the declared assumptions"
    if f.is_negative:
        return "negative by the declared assumptions"
    if f.is_zero is False:
        return "non-zero by the declared assumptions"
    return None


def screen(factors: Sequence[sympy.Expr]) -> Tuple[List[sympy.Expr], List[Tuple[sympy.Expr, str]]]:
    """Split factors into those that can vanish and those the declared assumptions rule out
    (`positive: true` makes l1 = 0 and d0 + l1 + l2 + d3 = 0 impossible)."""
    kept, dropped = [], []
    known: dict = {}  # the sign of each term, asked once (sign choices share their terms)
    for f in factors:
        if isinstance(f, sympy.Add) and len(f.args) > 2 and not f.is_number:
            # A sum is ruled out when all its terms have one known sign; asking each term
            # is far cheaper than the assumption system on the whole sum (2^(n-1) factors).
            # Once both signs are seen the sum is kept whatever the other terms are.
            signs = set()
            for t in f.args:
                if t not in known:
                    known[t] = _sign(t)
                signs.add(known[t])
                if 1 in signs and -1 in signs:
                    break
            if signs == {1}:
                dropped.append((f, "positive by the declared assumptions"))
                continue
            if signs == {-1}:
                dropped.append((f, "negative by the declared assumptions"))
                continue
            if 1 in signs and -1 in signs:
                kept.append(f)
                continue
        why = _ruled_out(f)
        if why is None:
            kept.append(f)
        else:
            dropped.append((f, why))
    return kept, dropped


def tidy(factors: Sequence[sympy.Expr]) -> List[sympy.Expr]:
    """Integer contents divided out (2*a - 2*b → a - b), each factor once up to sign."""
    out, seen = [], set()
    for f in factors:
        if not f.is_number:
            content, rest = f.as_content_primitive()
            if content.is_Integer and content > 1:
                f = sympy.expand(rest)
        key = sign_key(f)
        if key not in seen:
            seen.add(key)
            out.append(f)
    return out


def design_factors(expr: sympy.Expr) -> Tuple[List[sympy.Expr], List[Tuple[sympy.Expr, str]]]:
    """Irreducible factors of a design condition, screened by the assumptions."""
    expr = trig_normal(expr)
    if expr == 0:
        return [], []
    _, fl = sympy.factor_list(expr)
    return screen([sympy.expand(f) for f, _ in fl])


EXPAND_BUDGET = 20_000  # characters of one multiplied-out factor (issue 9, item 5)
EXPAND_ROOTS = 3  # square-root arms multiplied out at most (2^3 sign choices per factor)


def sign_family(lengths: Sequence[sympy.Expr], deadline=None,
                expand: bool = False) -> List[sympy.Expr]:
    """ρ_0 ± ρ_1 ± … as factors, first sign fixed, in binary sign order.

    Arms that are square roots (the distance of two general points, like anchors 2 and 3 of
    the 3-RPR) are multiplied out over their signs, Π_ε (A + Σ ε_j √R_j), which is even in
    every √R_j and so a polynomial in the design (docs/json.md) — when there are at most
    `EXPAND_ROOTS` of them and each product stays within `EXPAND_BUDGET` characters (or
    `expand` asks for it). Otherwise the factors keep their roots, one per sign choice
    (each root its positive value): the ± form, evaluated as it stands. `deadline` is
    checked inside the loops (a 7R loop with bent links has 2^6 sign choices)."""
    nz = [sympy.expand(l) for l in lengths if l != 0]
    if not nz:
        return [sympy.Integer(0)]
    rational = [l for l in nz if not has_root(l)]
    radical = [l for l in nz if has_root(l)]
    if not rational:
        rational, radical = radical[:1], radical[1:]
    if radical and not expand and (len(radical) > EXPAND_ROOTS
                                   or all(l.is_number for l in nz)):
        # Kept in the ± form: multiplying out 2^r sign choices would be huge (or, for
        # numbers, pointless: each sign choice is a number, decided as it is).
        return _explicit_family(nz, deadline)
    linear = _explicit_family(rational, deadline)
    if not radical:
        return linear
    a = sympy.Dummy("a")
    roots = [sympy.Dummy(f"r{j}") for j in range(len(radical))]
    prod = sympy.expand(sympy.Mul(*[a + sum(e * r for e, r in zip(signs, roots))
                                    for signs in product((1, -1), repeat=len(roots))]))
    # Only even powers of each root remain: replace r_j² by R_j = ρ_j².
    squares = {r: sympy.expand(l ** 2) for r, l in zip(roots, radical)}
    poly = sympy.Poly(prod, *roots)
    reduced = sympy.Integer(0)
    for powers, coeff in poly.terms():
        if deadline is not None:
            deadline.check("multiplying out a condition's square-root arms")
        if any(k % 2 for k in powers):
            return _explicit_family(nz)  # not even (cannot happen): keep the roots
        term = coeff
        for r, k in zip(roots, powers):
            term *= squares[r] ** (k // 2)
        reduced += term
    out = []
    for f in linear:
        if deadline is not None:
            deadline.check("multiplying out a condition's square-root arms")
        e = trig_normal(reduced.subs(a, f))
        if not expand and len(sympy.sstr(e)) > EXPAND_BUDGET:
            return _explicit_family(nz, deadline)
        out.append(e)
    return out


def explicit_family(lengths: Sequence[sympy.Expr], deadline=None) -> List[sympy.Expr]:
    """ρ_0 ± ρ_1 ± … with the roots kept (the ± form), first sign fixed, binary order."""
    return _explicit_family([sympy.expand(l) for l in lengths if l != 0], deadline)


def _explicit_family(nz, deadline=None):
    """nz[0] ± nz[1] ± …, first sign fixed, in binary sign order (each −l expanded once)."""
    pairs = [(l, sympy.expand(-l)) for l in nz[1:]]
    out = []
    for signs in product((1, -1), repeat=len(pairs)):
        if deadline is not None:
            deadline.check("the sign choices of a condition")
        out.append(sympy.Add(nz[0], *[p if s > 0 else m for s, (p, m) in zip(signs, pairs)]))
    return out
