"""Issue 9, "What it must show": the cross-check of test_crosscheck.py on the literature
mechanisms (tests/literature/: Watt I, Watt II, Stephenson I–III, a general 3-RRR, 3-RPR,
3-PRR and the 3-PRP).

Both halves are `tests/crosscheck.py`: every corank-1 condition has a numerical witness
inside the region of the factor it is on, and along seeded random lines every design where
the independent search (`tests/linesearch.py`: F = 0, JFᵀλ = 0, |λ| = 1) finds a singular
configuration lies on a reported condition inside its region. The designs come from the
search and from kcm's witness solver (numerics on F alone), never from kcm's symbolic
results; the symbolic results are only what is checked.
"""
from __future__ import annotations

import pytest

import crosscheck
from paths import LITERATURE

NAMES = ["watt1", "watt2", "stephenson1", "stephenson2", "stephenson3", "3rrr_general",
         "3rpr_general", "3prr", "3prp"]
FILES = [LITERATURE / f"{n}.yaml" for n in NAMES]
# Cases that take more than ~10 s each (measured, see the note): slow-marked.
SLOW: set = set()
# Cases with a known kcm defect or search limit: a non-strict xfail each, with the reason.
KNOWN_OPEN: dict = {}
LINES, STARTS, SEED = 3, 8, 2024
# No codimension-1 singular designs exist (tests/literature/FINDINGS.md: a P-R-P leg carries
# a self-stress only when its platform line is parallel to its guide; every support has
# codimension ≥ 3 in the design): random lines meet none, and any the search does find must
# still lie on a reported condition.
NONE_ON_LINES = {"3prp"}


def _params(kind: str):
    out = []
    for p in FILES:
        marks = []
        if (kind, p.stem) in SLOW:
            marks.append(pytest.mark.slow)
        if (kind, p.stem) in KNOWN_OPEN:
            marks.append(pytest.mark.xfail(reason=KNOWN_OPEN[(kind, p.stem)], strict=False))
        out.append(pytest.param(p, marks=marks, id=p.stem))
    return out


@pytest.fixture(scope="module")
def analysed():
    return crosscheck.analyser()


@pytest.mark.parametrize("path", _params("missed"))
def test_no_singular_design_is_missed(path, analysed):
    mech, kcm, analysis = analysed(path)
    problems = crosscheck.missed(path.stem, mech, kcm, analysis, LINES, STARTS, SEED,
                                 expect_found=path.stem not in NONE_ON_LINES)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", _params("witness"))
def test_every_corank1_condition_has_a_witness_inside_its_region(path, analysed):
    mech, kcm, analysis = analysed(path)
    problems = crosscheck.witness_problems(path.stem, mech, kcm, analysis)
    assert not problems, "\n".join(problems)
