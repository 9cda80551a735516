"""An independent symbolic check: eliminate the pose parameters by a Gröbner basis.

On the reduced system G of `reduction.reduce_kcm` (unit pivots and P-joint branches gone, θ through
c = cos θ, s = sin θ with c² + s² = 1), the singular set is G = 0 together with every maximal
minor of JG; a lex Gröbner basis with the pose variables first gives the elimination ideal in
the design parameters (Eqs. 14, 19 by brute force). This is what the paper did by hand and
what statics (`statics.py`) replaces; it is kept as a cross-check, because it derives the
same conditions by a different road. It is fast only for small systems (the RRRP in 0.1 s,
the four-bar in 1 s; the 5R does not finish in minutes), so it runs in a child process under
a time budget.
"""
from __future__ import annotations

import itertools
import multiprocessing as mp
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import sympy

from kcm_cli.kinematics.reduction import Reduction
from kcm_cli.singular.factors import sign_key


@dataclass(frozen=True)
class Elimination:
    factors: Tuple[sympy.Expr, ...]  # irreducible factors of the design-only basis elements
    seconds: float


def singular_systems(red: Reduction) -> List[Tuple[List[sympy.Expr], List[sympy.Symbol]]]:
    """For every choice of the P-joint branch signs: polynomial equations of the singular
    set (G = 0, maximal minors of JG = 0, c² + s² = 1) and the pose unknowns."""
    trig, circle, unknowns = {}, [], []
    pose = red.kcm.pose
    for v in red.variables:
        if pose.is_angle(v):
            link = pose.link_of(v)
            c, s = sympy.symbols(f"c_{link} s_{link}", real=True)
            trig[sympy.cos(v)], trig[sympy.sin(v)] = c, s
            circle.append(c ** 2 + s ** 2 - 1)
            unknowns += [c, s]
        else:
            unknowns.append(v)
    G = list(red.equations)
    J = red.jacobian()
    n = len(G)
    minors = [J.extract(list(range(n)), list(cols)).det(method="berkowitz")
              for cols in itertools.combinations(range(J.shape[1]), n)] if n else []
    out = []
    for signs in itertools.product((1, -1), repeat=len(red.signs)):
        sg = dict(zip(red.signs, signs))
        eqs = [sympy.expand(e.xreplace(sg).xreplace(trig)) for e in G + minors]
        out.append(([e for e in eqs if e != 0] + circle, unknowns))
    return out


def _eliminate(red: Reduction, design: Sequence[sympy.Symbol]) -> List[sympy.Expr]:
    """The irreducible factors, each once up to sign, of the basis elements free of the
    pose unknowns, over every branch."""
    found, seen = [], set()
    for eqs, unknowns in singular_systems(red):
        gb = sympy.groebner(eqs, *unknowns, *design, order="lex")
        for g in gb.exprs:
            if not g.free_symbols & set(unknowns):
                for f, _ in sympy.factor_list(g)[1]:
                    f = sympy.expand(f)
                    if not f.is_number and sign_key(f) not in seen:
                        seen.add(sign_key(f))
                        found.append(f)
    return found


def _child(red, design, queue):
    queue.put(_eliminate(red, design))  # sympy expressions pickle as they are


def eliminate(red: Reduction, timeout: float = 30.0) -> Optional[Elimination]:
    """The Gröbner elimination of the reduced singular system, or None past `timeout`."""
    import time

    design = red.kcm.mechanism.design_symbols
    start = time.monotonic()
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_child, args=(red, design, queue), daemon=True)
    proc.start()
    try:
        result = queue.get(timeout=timeout)
    except Exception:  # queue.Empty: out of time (or the child died)
        result = None
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join(1)
    if result is None:
        return None
    return Elimination(tuple(result), time.monotonic() - start)


def agrees(elimination: Elimination, factors: Sequence[sympy.Expr]) -> Tuple[List, List]:
    """(missing, extra): factors of the elimination the analysis lacks, and the reverse,
    compared up to sign."""
    a = {sign_key(f): f for f in elimination.factors}
    b = {sign_key(f): f for f in factors}
    return [a[k] for k in a if k not in b], [b[k] for k in b if k not in a]
