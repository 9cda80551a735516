"""Part 4 (issue 5, item 5): the symbolic conditions against an independent numerical search.

For every catalogue mechanism:

- **no condition missed**: along seeded random lines in design space, `linesearch.search`
  (independent of singular/ and witness.py) finds designs with a singular configuration;
  each must lie on a reported corank-1 condition inside its region — a factor vanishing
  (1e-6 relative) with one of its regions holding there, all of an `all_of`, or an implicit
  `system` solvable at that design (solved for its unknowns from the found configuration
  and self-stress);
- **none spurious**: every reported corank-1 condition has a numerical witness
  (`attach_witnesses(analyse(mech), mech)`: found, σ_min ≤ 1e-9 relative), inside one of
  the regions of the factor it is on.

Both halves are `tests/crosscheck.py` (shared with test_crosscheck_literature.py).
"""
from __future__ import annotations

import pytest

import crosscheck
from clirun import CATALOGUE

FILES = sorted(CATALOGUE.glob("*.yaml"))
# Files whose search meets a component kcm does not reach yet (a non-strict xfail each, with
# the reason). Watt I's all-joints support was one until its closed form (issue 9).
KNOWN_OPEN: dict = {}
SEARCHED = [pytest.param(p, marks=pytest.mark.xfail(reason=KNOWN_OPEN[p.stem], strict=False))
            if p.stem in KNOWN_OPEN else p for p in FILES]
LINES, STARTS, SEED = 3, 8, 2024


@pytest.fixture(scope="module")
def analysed():
    return crosscheck.analyser()


@pytest.mark.parametrize("path", SEARCHED, ids=lambda p: p.stem)
def test_no_singular_design_is_missed(path, analysed):
    mech, kcm, analysis = analysed(path)
    problems = crosscheck.missed(path.stem, mech, kcm, analysis, LINES, STARTS, SEED)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_every_corank1_condition_has_a_witness(path, analysed):
    mech, kcm, analysis = analysed(path)
    problems = crosscheck.witness_problems(path.stem, mech, kcm, analysis)
    assert not problems, "\n".join(problems)
