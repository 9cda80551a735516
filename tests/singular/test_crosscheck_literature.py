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
# Cases over 10 s each on the shared 2-core machine (issue-9-crosscheck note): slow-marked.
# Most of it is the module fixture (kcm's analysis + witnesses, 10-17 s for these files;
# 3prr 9 s here, 22 s after the platforms' DoubleRoot merge), paid by whichever of the
# file's two tests runs first, so both are marked.
SLOW = {(kind, name) for kind in ("missed", "witness")
        for name in ("watt1", "3rrr_general", "3rpr_general", "3prr")} | {("missed", "3prp")}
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


def test_a_design_on_a_factor_outside_its_region_is_not_on_the_condition():
    """The inside-region rule can fail: Watt I at generate.WATT1_REST_CANNOT_CLOSE (typed
    from the geometry, not from kcm: g + l1 = b + c, and the dyad J4–J5–J6 cannot reach at
    the only flattened configuration) is on the loop-1 factor but outside its region, so a
    singular design claimed there would be missed by `locate`; the loop's own witness
    (solved on F alone) is inside."""
    import sys

    import numpy as np

    import linesearch

    sys.path.insert(0, str(LITERATURE))
    import generate

    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.numeric.lambdified import NumericKCM
    from kcm_cli.numeric.witness import witness_for
    from kcm_cli.singular.analyse import analyse

    mech = load_mechanism(LITERATURE / "watt1.yaml")  # not the module fixture: no witnesses
    kcm = compile_kcm(mech)  # for every condition (slow for this file)
    cond = next(c for c in analyse(mech).conditions if c.id == "loop-J0-J1-J2-J3")
    design = {p.name: float(p.value) for p in mech.parameters}
    design.update(generate.WATT1_REST_CANNOT_CLOSE)
    on = linesearch.vanishing_factors(cond, mech, design)
    assert len(on) == 1, on
    ok, why = linesearch.region_verdict(cond, mech, design, on[0])
    assert ok is False and "cannot close" in why, why
    fake = linesearch.Singular(0.0, design, {n: 0.0 for n in kcm.pose.names},
                               np.zeros(kcm.c), 0.0, 0.0)
    d, why = linesearch.locate(cond, kcm, mech, fake, np.random.default_rng(0))
    assert d > linesearch.FACTOR_TOL and "outside every region" in why, (d, why)
    w, _ = witness_for(cond, mech, kcm, NumericKCM(kcm))
    assert w.found
    assert linesearch.region_verdict(cond, mech, w.design,
                                     linesearch.vanishing_factors(cond, mech, w.design)[0])[0]


def evaluate_for_test(cond, mech, delta):
    """A stand-in numeric evaluator (module-level so that `linesearch.numeric_value` can
    import it by name): |l1 - 2 l2| (0 on the condition), None for other conditions."""
    if cond.id != "kind-unknown":
        return None
    names = [p.name for p in mech.parameters]
    return abs(delta[names.index("l1")] - 2 * delta[names.index("l2")])


def test_a_condition_kind_without_equations_is_decided_by_a_numeric_evaluator(monkeypatch):
    """A condition that is neither factors, all_of nor a system (e.g. a platform's double
    root) is decided by kcm's own numeric evaluation of its kind when one is registered
    (`linesearch.EVALUATORS`), and is never silently 'on' when none is."""
    from dataclasses import replace

    import numpy as np

    import linesearch

    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.singular.analyse import analyse

    mech = load_mechanism(LITERATURE / "watt2.yaml")
    kcm = compile_kcm(mech)
    cond = replace(analyse(mech).conditions[0], id="kind-unknown", factors=(), all_of=None,
                   system=None, regions=())
    found = linesearch.Singular(0.0, {p.name: float(p.value) for p in mech.parameters},
                                {}, np.zeros(kcm.c), 0.0, 0.0)
    monkeypatch.setattr(linesearch, "EVALUATORS", (lambda cond, mech, x: None,))
    d, why = linesearch.locate(cond, kcm, mech, found, np.random.default_rng(0))
    assert d == np.inf and "without a numeric evaluation" in why
    monkeypatch.setattr(linesearch, "EVALUATORS",
                        (lambda cond, mech, x: None, evaluate_for_test))
    d, why = linesearch.locate(cond, kcm, mech, found, np.random.default_rng(0))
    assert d > linesearch.FACTOR_TOL and why == ""  # the file's design is off it
    on = dict(found.design, l1=2 * found.design["l2"])
    d, why = linesearch.locate(cond, kcm, mech, replace(found, design=on),
                               np.random.default_rng(0))
    assert d <= linesearch.FACTOR_TOL and why == "", d
