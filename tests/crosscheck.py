"""The two halves of the cross-check of kcm's conditions against independent numerics
(issue 5 item 5, issue 9 "What it must show"), shared by tests/singular/test_crosscheck.py
(the catalogue) and tests/singular/test_crosscheck_literature.py (tests/literature/).

- `missed`: along seeded random lines in design space, `linesearch.search` (independent of
  kcm_cli/singular/ and numeric/witness.py) finds designs with a singular configuration
  (F = 0, JFᵀλ = 0, |λ| = 1); each must lie on a reported corank-1 condition *inside its
  region*: a factor vanishing (1e-6 relative) with one of that factor's regions holding
  there (kcm's numeric region test, `numeric.check_region`), all of an `all_of`, an
  implicit `system` solvable at that design, or a condition of another kind that kcm's own
  numeric evaluation puts the design on (`linesearch.locate`).
- `witness_problems`: every reported corank-1 condition has a numerical witness
  (`attach_witnesses`: found, σ_min ≤ 1e-9 relative, F and σ_min recomputed here) whose
  design respects the assumptions and lies inside one of the regions of the factor it is
  on (when that factor has regions).
"""
from __future__ import annotations

from typing import List

import numpy as np

import linesearch
from kcm_cli.numeric.lambdified import NumericKCM


def analyser():
    """A cached path → (mechanism, KCM, analysis with witnesses) (a module fixture's body)."""
    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.numeric.witness import attach_witnesses
    from kcm_cli.singular.analyse import analyse

    cache = {}

    def get(path):
        if path not in cache:
            mech = load_mechanism(path)
            cache[path] = (mech, compile_kcm(mech), attach_witnesses(analyse(mech), mech))
        return cache[path]

    return get


def missed(name: str, mech, kcm, analysis, lines: int, starts: int, seed: int,
           expect_found: bool = True) -> List[str]:
    """The singular designs found on the lines that no reported condition covers (one
    message each); fails at once when the search finds nothing (widen it), unless
    `expect_found` is False (a mechanism without codimension-1 singular designs)."""
    found = linesearch.search(kcm, lines=lines, starts=starts, seed=seed, nk=NumericKCM(kcm))
    assert found or not expect_found, \
        f"the line search found no singular design for {name}: widen it"
    rng = np.random.default_rng(seed)
    corank1 = [c for c in analysis.conditions if c.corank == 1]
    # Cheap explicit conditions first; an implicit system only when none holds.
    ordered = sorted(corank1, key=lambda c: c.system is not None)
    seen, out = set(), []
    for s in found:
        key = round(s.t, 6)
        if key in seen:
            continue
        seen.add(key)
        best, whys = np.inf, []
        for c in ordered:
            d, why = linesearch.locate(c, kcm, mech, s, rng)
            best = min(best, d)
            if why:
                whys.append(f"{c.id}: {why}")
            if best <= linesearch.FACTOR_TOL:
                break
        if best > linesearch.FACTOR_TOL:
            out.append(f"{name}: singular design missed by every reported condition (inside "
                       f"its region): {s.design} (t = {s.t:.6f}, σ_min = {s.sigma_min:.1e}, "
                       f"|F| = {s.residual:.1e}, pose {s.pose}); nearest {best:.2e}"
                       + ("; " + "; ".join(whys) if whys else ""))
    return out


def witness_problems(name: str, mech, kcm, analysis) -> List[str]:
    """What is wrong with the corank-1 conditions' witnesses (empty: every one is found,
    singular, assembled, within the assumptions and inside its factor's region)."""
    corank1 = [c for c in analysis.conditions if c.corank == 1]
    assert corank1, f"{name}: no corank-1 condition"
    nk = NumericKCM(kcm)
    out = []
    for c in corank1:
        w = c.witness
        if w is None or not w.found:
            out.append(f"{name}: {c.id} has no witness")
            continue
        if not (w.sigma_min <= 1e-9 and w.residual <= 1e-8):
            out.append(f"{name}: {c.id}: witness σ_min {w.sigma_min:.1e}, |F| {w.residual:.1e}")
        for p in mech.parameters:
            if p.positive and not w.design[p.name] > 0:
                out.append(f"{name}: {c.id}: witness has {p.name} = {w.design[p.name]}")
        # Independently of witness.py: F and σ_min at the witness, recomputed here.
        delta = nk.design_vector(w.design)
        u = [w.pose[n] for n in kcm.pose.names]
        if not (np.max(np.abs(nk.F(u, delta))) <= 1e-8 and nk.relative_sigma_min(u, delta) <= 1e-8):
            out.append(f"{name}: {c.id}: F or σ_min recomputed at the witness do not vanish")
        if c.factors and c.regions:
            on = linesearch.vanishing_factors(c, mech, w.design)
            if not on:
                out.append(f"{name}: {c.id}: the witness design is on no factor")
                continue
            verdicts = [linesearch.region_verdict(c, mech, w.design, f, guess=w.pose)
                        for f in on]
            if not any(ok for ok, _ in verdicts):
                out.append(f"{name}: {c.id}: the witness {w.design} is on {on[0]} but outside "
                           f"its regions: {verdicts[0][1]}")
    return out
