"""Part 4 (issue 5, item 5): the symbolic conditions against an independent numerical search.

For every catalogue mechanism:

- **no condition missed**: along seeded random lines in design space, `linesearch.search`
  (independent of singular.py / statics.py / witness.py) finds designs with a singular
  configuration; each must lie on a reported corank-1 condition — a factor vanishing (1e-6
  relative), all of an `all_of`, or an implicit `system` solvable at that design (solved for
  its unknowns from the found configuration and self-stress);
- **none spurious**: every reported corank-1 condition has a numerical witness
  (`attach_witnesses(analyse(mech), mech)`: found, σ_min ≤ 1e-9 relative).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import linesearch
from clirun import CATALOGUE
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.io.loader import load_mechanism
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.singular.analyse import analyse
from kcm_cli.numeric.witness import attach_witnesses

FILES = sorted(CATALOGUE.glob("*.yaml"))
# Files whose search meets a component kcm does not reach yet (a non-strict xfail each, with
# the reason). Watt I's all-joints support was one until its closed form (issue 9).
KNOWN_OPEN: dict = {}
SEARCHED = [pytest.param(p, marks=pytest.mark.xfail(reason=KNOWN_OPEN[p.stem], strict=False))
            if p.stem in KNOWN_OPEN else p for p in FILES]
LINES, STARTS, SEED = 3, 8, 2024
from linesearch import FACTOR_TOL, on_condition  # noqa: E402


@pytest.fixture(scope="module")
def analysed():
    cache = {}

    def get(path: Path):
        if path not in cache:
            mech = load_mechanism(path)
            cache[path] = (mech, compile_kcm(mech), attach_witnesses(analyse(mech), mech))
        return cache[path]

    return get


@pytest.mark.parametrize("path", SEARCHED, ids=lambda p: p.stem)
def test_no_singular_design_is_missed(path, analysed):
    mech, kcm, analysis = analysed(path)
    found = linesearch.search(kcm, lines=LINES, starts=STARTS, seed=SEED, nk=NumericKCM(kcm))
    assert found, f"the line search found no singular design for {path.stem}: widen it"
    rng = np.random.default_rng(SEED)
    corank1 = [c for c in analysis.conditions if c.corank == 1]
    seen = set()
    for s in found:
        key = round(s.t, 6)
        if key in seen:
            continue
        seen.add(key)
        # Cheap explicit conditions first; an implicit system only when none holds.
        ordered = sorted(corank1, key=lambda c: c.system is not None)
        best = np.inf
        for c in ordered:
            best = min(best, on_condition(c, kcm, mech, s, rng))
            if best <= FACTOR_TOL:
                break
        assert best <= FACTOR_TOL, (
            f"{path.stem}: singular design missed by every reported condition: "
            f"{s.design} (t = {s.t:.6f}, σ_min = {s.sigma_min:.1e}, |F| = {s.residual:.1e}, "
            f"pose {s.pose}); nearest {best:.2e}")


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_every_corank1_condition_has_a_witness(path, analysed):
    mech, kcm, analysis = analysed(path)
    corank1 = [c for c in analysis.conditions if c.corank == 1]
    assert corank1
    for c in corank1:
        w = c.witness
        assert w is not None and w.found, f"{path.stem}: {c.id} has no witness"
        assert w.sigma_min <= 1e-9, (c.id, w.sigma_min)
        assert w.residual <= 1e-8, (c.id, w.residual)
        # The witness design respects the declared assumptions.
        for p in mech.parameters:
            if p.positive:
                assert w.design[p.name] > 0, (c.id, p.name, w.design[p.name])
        # Independently of witness.py: F and σ_min at the witness, recomputed here.
        nk = NumericKCM(kcm)
        delta = nk.design_vector(w.design)
        u = [w.pose[n] for n in kcm.pose.names]
        assert np.max(np.abs(nk.F(u, delta))) <= 1e-8, c.id
        assert nk.relative_sigma_min(u, delta) <= 1e-8, c.id
