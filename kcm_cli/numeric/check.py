"""Design check: is a numeric design on a Grashof-type condition, and how far is it from one?

`Mechanism` + `Analysis` (its Grashof-type conditions) + a design δ0 → `CheckResult`.
Every condition is evaluated at δ0, and the distance from δ0 to its zero set is computed in
the design space, in the parameters' own units (Euclidean on the raw values, angles in
radians), respecting the declared assumptions (`positive` parameters stay ≥ 0):

- a factor g (the design is on the condition when g = 0): the first-order distance
  |g(δ0)| / |∇g(δ0)|, then the exact one, min |δ − δ0| subject to g(δ) = 0, by the
  Gauss–Newton projection followed by SLSQP (`numeric.distance`);
- `all_of` (codimension ≥ 2): the same with all equations at once (least-squares projection,
  then SLSQP), each equation split into its factors;
- `system` (implicit): min over (δ, unknowns) with the system's equations as constraints,
  started from the condition's witness and from the best fit of the unknowns at δ0
  (`numeric.check_system`).

The margin is the distance to the nearest condition; a design is regular when the margin is
above a small tolerance (1e-9 of the design's size).
"""
from __future__ import annotations

import itertools
from typing import Dict, List, Optional

import numpy as np

from kcm_cli.deadline import Deadline
from kcm_cli.singular.conditions import Analysis, Condition
from kcm_cli.io.design import resolve_design
from kcm_cli.io.model import Mechanism
from kcm_cli.io.printing import ordered_sstr
from kcm_cli.numeric.check_result import CheckResult, ConditionCheck, Nearest, search_note
from kcm_cli.numeric.check_system import check_system
from kcm_cli.numeric.distance import Fn, Space, canonical, first_order, nearest_on, split_factors
from kcm_cli.numeric.work import Work


def _check_factors(cond: Condition, space: Space, by_name, work: Work) -> ConditionCheck:
    """On the condition when any factor g vanishes: the nearest design over the factors."""
    best: Optional[Nearest] = None
    done = True
    for k, g in enumerate(cond.factors):
        if k and work.stop():
            done = False
            break
        expr = canonical(g, by_name)
        f = Fn(expr, space.params)
        val = f(space.x0)
        fo = first_order(f, space.x0)
        if val == 0:
            x = space.x0.copy()
        else:
            x = nearest_on([f], space, work)
        if x is None:
            continue
        d = float(np.linalg.norm(x - space.x0))
        cand = Nearest(cond.id, ordered_sstr(expr, space.names), d, space.as_dict(x), fo, val)
        if best is None or cand.distance < best.distance:
            best = cand
    on = best is not None and best.distance <= space.tol
    if not done:
        note = (f"partly checked: the time budget ran out after {k} of {len(cond.factors)} "
                "factors")
    else:
        note = "" if best else "no real design on any factor was reached"
    return ConditionCheck(cond.id, cond.corank, "factors", on, best, note, done)


def _check_all_of(cond: Condition, space: Space, by_name, work: Work, top: int = 2,
                  max_combos: int = 64) -> ConditionCheck:
    """On the condition when all its equations vanish at once."""
    # Each simultaneous equation may be a product; the set is the union over choices of one
    # factor per equation. Try the factors nearest to first order.
    choices = []
    done = True
    for e in cond.all_of:
        if work.stop():
            done = False
            break
        fs = [Fn(canonical(a, by_name), space.params) for a in split_factors(e)]
        fs.sort(key=lambda f: first_order(f, space.x0))
        choices.append(fs[:top])
    best: Optional[Nearest] = None
    combos = itertools.islice(itertools.product(*choices), max_combos) if done else ()
    for k, combo in enumerate(combos):
        if k and work.stop():
            done = False
            break
        x = nearest_on(list(combo), space, work)
        if x is None:
            continue
        d = float(np.linalg.norm(x - space.x0))
        if best is None or d < best.distance:
            text = "; ".join(ordered_sstr(f.expr, space.names) for f in combo)
            best = Nearest(cond.id, text, d, space.as_dict(x))
    on = best is not None and best.distance <= space.tol
    note = search_note(done, best, "no real design on the simultaneous set was reached")
    return ConditionCheck(cond.id, cond.corank, "all_of", on, best, note, done)


def check_design(mech: Mechanism, analysis: Analysis, design: Optional[Dict] = None,
                 deadline: Optional[Deadline] = None) -> CheckResult:
    """Evaluate every condition of `analysis` at the design (file values overridden by
    `design`, a {name: value} mapping) and find the nearest singular design.

    >>> from pathlib import Path
    >>> import kcm_cli
    >>> from kcm_cli.io.loader import load_mechanism
    >>> from kcm_cli.singular.analyse import analyse
    >>> mech = load_mechanism(Path(kcm_cli.__file__).parents[1] / "mechanisms" / "rrrp.yaml")
    >>> r = check_design(mech, analyse(mech), {"d0": 0.5, "l1": 2, "l2": 1.5, "d3": 1})
    >>> r.regular, r.nearest.factor
    (False, 'd0 + l1 - l2 - d3')
    """
    x0 = resolve_design(mech, design).vector
    space = Space(mech, x0)
    by_name = {p.name: p.symbol for p in mech.parameters}
    checks: List[ConditionCheck] = []
    notes: List[str] = list(analysis.notes)
    complete = analysis.complete
    work = Work(deadline)
    for cond in analysis.conditions:
        if work.stop():
            # Out of time: say so instead of going on.
            checks.append(ConditionCheck(cond.id, cond.corank, "none", False, None,
                                         "not checked: the time budget ran out", False))
            complete = False
        elif cond.factors:
            checks.append(_check_factors(cond, space, by_name, work))
        elif cond.all_of:
            checks.append(_check_all_of(cond, space, by_name, work))
        elif cond.system is not None:
            checks.append(check_system(cond, space, by_name, work))
        else:
            checks.append(ConditionCheck(cond.id, cond.corank, "none", False, None,
                                         "the condition has no equations to evaluate"))
    complete = complete and all(c.complete for c in checks)
    reached = [c for c in checks if c.nearest is not None]
    # Nearest overall; on ties the lower corank (the corank-2 sets lie inside corank 1).
    reached.sort(key=lambda c: (c.nearest.distance, c.corank, c.id))
    nearest = reached[0].nearest if reached else None
    margin = nearest.distance if nearest else None
    regular = not any(c.on for c in checks)
    if margin is not None and margin <= space.tol:
        margin = 0.0
    return CheckResult(analysis.mechanism, space.as_dict(x0), regular, margin, nearest,
                       tuple(checks), space.tol, complete, tuple(notes))
