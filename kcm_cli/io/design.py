"""Designs: numeric values for the design parameters, and whether the mechanism can be
evaluated there.

The loader refuses coordinates that are not finite or not real at the file's own values;
a design given on the command line (`--set`) can still reach such a point (1/(l1 − l2) at
l1 = l2), and `design_problems` says so, joint by joint, before any numeric work.
"""
from __future__ import annotations

from typing import Dict, List, Sequence

import numpy as np

_COORDS: Dict[int, tuple] = {}  # id(mechanism): (mechanism, items, lambdified coordinates)


def _coordinates(mech):
    import sympy

    hit = _COORDS.get(id(mech))
    if hit is not None and hit[0] is mech:
        return hit[1], hit[2]
    items = []  # (joint, what (its path in the file), expr, is a direction)
    for n, j in enumerate(mech.joints):
        for side, pt in enumerate(j.points):
            for axis, e in enumerate(pt):
                items.append((j, f"joints[{n}].points[{side}][{axis}]", e, False))
        for side, r in enumerate(j.directions or ()):
            if any(getattr(e, "free_symbols", None) for e in r):  # both, to see r = 0
                for axis, e in enumerate(r):
                    items.append((j, f"joints[{n}].directions[{side}][{axis}]", e, True))
    items = [it for it in items if it[3] or getattr(it[2], "free_symbols", None)]
    fn = None
    if items:
        fn = sympy.lambdify([list(mech.design_symbols)], [it[2] for it in items],
                            modules="numpy")
    if len(_COORDS) > 16:
        _COORDS.clear()
    _COORDS[id(mech)] = (mech, items, fn)
    return items, fn


def design_problems(mech, delta: Sequence[float]) -> List[str]:
    """Why the design δ cannot be evaluated: joint coordinates that are not finite real
    numbers there (1/(l1 − l2) at l1 = l2, sqrt(l3 − 2) at l3 = 1), slide directions that
    vanish. The loader refuses these at the file's own values; `--set` can still reach them.
    [] when the design is fine."""
    items, fn = _coordinates(mech)
    if fn is None:
        return []
    delta = np.asarray(delta, float)
    with np.errstate(all="ignore"):
        values = fn(delta)
    names = [p.name for p in mech.parameters]
    out: List[str] = []
    zero: Dict[str, List[float]] = {}  # 'joints[n].directions[s]': its two components
    for (j, what, e, is_dir), v in zip(items, values):
        x = np.asarray(v)
        real = x.dtype.kind in "biuf" or (x.dtype.kind == "c" and np.all(x.imag == 0))
        fin = bool(np.all(np.isfinite(x)))
        used = ", ".join(f"{n} = {d:g}" for n, d in zip(names, delta)
                         if n in {s.name for s in e.free_symbols})
        where = f", {j.where}" if j.where is not None else ""
        if not fin or not real:
            kind = "not finite" if not fin and real and not np.any(np.isnan(x)) else \
                "not a real number"
            out.append(f"{what} = {e} is {kind} at {used} (joint {j.name}{where})")
        elif is_dir:
            zero.setdefault(what[:what.rindex("[")], []).append(float(np.real(x)))
    for n, j in enumerate(mech.joints):
        for side in range(2 if j.directions else 0):
            key = f"joints[{n}].directions[{side}]"
            comps = zero.get(key)
            if comps is not None and len(comps) == 2 and comps[0] == 0 and comps[1] == 0:
                where = f", {j.where}" if j.where is not None else ""
                out.append(f"{key}: zero slide direction at this design (joint {j.name}"
                           f"{where})")
    return out
