"""Barker's classification of the four-bar, typed from the literature (not from kcm).

F. E. Barker, "A complete classification of planar four-bar linkages", Mech. Mach.
Theory 20 (1985) 535–554; J. M. McCarthy, G. S. Soh, "Geometric Design of Linkages",
2nd ed., Springer 2010, §3.3. Frame d, input a, coupler b, output c;
T1 = b + d − a − c, T2 = c + d − a − b, T3 = b + c − a − d. The input's and the output's
angles are measured from the frame line directed from the input's ground pivot to the
output's; a 0-rocker's range contains 0, a π-rocker's contains π.
"""
from __future__ import annotations

import numpy as np

# (sign T1, sign T2, sign T3) → Barker's type (issue 10's table, Barker's Table 1).
BARKER = {
    (-1, -1, +1): "crank-crank",
    (+1, +1, +1): "crank-rocker",
    (+1, -1, -1): "rocker-crank",
    (-1, +1, -1): "Grashof double rocker",
    (-1, -1, -1): "0-0 double rocker",
    (-1, +1, +1): "π-π double rocker",
    (+1, -1, +1): "π-0 double rocker",
    (+1, +1, -1): "0-π double rocker",
}
GRASHOF = {k: v for k, v in BARKER.items() if k.count(-1) % 2 == 0}


def t_values(a, b, c, d):
    return (b + d - a - c, c + d - a - b, b + c - a - d)


def assembles(a, b, c, d) -> bool:
    """A four-bar closes iff its longest link is shorter than the sum of the other three."""
    links = (a, b, c, d)
    return 2 * max(links) < sum(links)


def barker_class(a, b, c, d) -> str:
    """Barker's type of the four-bar (a, b, c, d). On a wall T_i = 0 (one T zero, the
    others not) the linkage is a change-point linkage (s + l = p + q, the Grashof limit):
    it moves as the Grashof type on the wall's Grashof side (the neighbouring sign class
    with an even number of minus signs) and is named after it, "change-point
    crank-rocker" and so on. (This naming of the walls follows that rule, typed here; it
    was not checked word for word against Barker's table, whose change-point classes
    are distinguished the same way by which links turn.)"""
    if not assembles(a, b, c, d):
        return "does not assemble"
    t = t_values(a, b, c, d)
    s = tuple(int(np.sign(x)) if abs(x) > 1e-9 else 0 for x in t)
    if 0 not in s:
        return BARKER[s]
    if s.count(0) != 1:
        raise ValueError("two or three walls at once: not one of the cases drawn")
    i = s.index(0)
    for v in (+1, -1):
        n = s[:i] + (v,) + s[i + 1:]
        if n in GRASHOF:
            return "change-point " + GRASHOF[n]
    raise AssertionError


def draw(sign, rng, margin=0.15, wall=None, tries=100000):
    """A design (a, b, c, d) with signs `sign` of (T1, T2, T3), each |T| ≥ margin and the
    assembly inequality kept by margin; with `wall` = i, T_i = 0 exactly instead."""
    for _ in range(tries):
        a, b, c, d = rng.uniform(0.5, 5.0, 4)
        if wall is not None:
            # T1 = 0: b = a + c − d; T2 = 0: c = a + b − d; T3 = 0: b = a + d − c.
            if wall == 0:
                b = a + c - d
            elif wall == 1:
                c = a + b - d
            else:
                b = a + d - c
            if min(a, b, c, d) < 0.5:
                continue
        t = t_values(a, b, c, d)
        ok = all((k == wall) or (np.sign(x) == s and abs(x) >= margin)
                 for k, (x, s) in enumerate(zip(t, sign)))
        links = (a, b, c, d)
        if ok and sum(links) - 2 * max(links) >= margin:
            return float(a), float(b), float(c), float(d)
    raise RuntimeError(f"no design drawn for {sign}")
