"""Part 4 (issue 5, items 2 and 3): degenerate mechanisms get honest answers, hard ones a budget.

Each file of tests/corpus/degenerate_*.yaml is run through `kcm graph`, `equations`,
`jacobian --reduced` and `grashof` (JSON), and what kcm says is checked against what the
mechanism is: structures (μ = 0) and over-constrained linkages (μ < 0, c > p) are reported
as such, families singular for every design say so, never-singular ones say so, files that
are not mechanisms are refused with the loader's located message. The reduction's claim that
corank is preserved is checked numerically at a configuration of each file.

Budgets (item 3): `--timeout` ends a long analysis with exit 3, what finished on stdout and a
message on stderr, within a small factor of the budget; a mechanism over the size budget is
refused at once.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import sympy

import linesearch
import strategies as S
from clirun import CORPUS, LOCATED, problems, run_inprocess, run_subprocess
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.kinematics.reduction import reduce_kcm
from kcm_cli.io.loader import load_mechanism
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.singular.analyse import analyse
from kcm_cli.numeric.witness import attach_witnesses
from kcm_cli.deadline import Deadline


def corpus(stem: str) -> str:
    return str(CORPUS / f"{stem}.yaml")


def kcm_json(*argv, status=0):
    run = run_inprocess([*argv, "--format", "json"])
    assert not problems(run), run
    assert run.status == status, run
    return json.loads(run.stdout) if run.stdout.strip() else None


def factor_set(exprs):
    """Factors up to sign, as a set of frozensets {e, −e} (strings or sympy)."""
    out = set()
    for e in exprs:
        e = sympy.expand(sympy.sympify(e))
        out.add(frozenset({e, sympy.expand(-e)}))
    return out


def says_every_design(doc) -> bool:
    """A grashof JSON that says every design (and configuration) is singular."""
    for c in doc["conditions"]:
        if c["corank"] == 1 and (c["compact"] == "every design" or "0" in c["factors"]):
            return True
    return False


def all_notes(doc):
    return " ".join(doc["notes"] + [n for c in doc["conditions"] for n in c["notes"]])


# ------------------------------------------------------------------ what each file is

# stem: (μ, independent loops)
COUNTS = {
    "degenerate_triangle": (0, 1),
    "degenerate_fourbar_diagonal": (0, 2),
    "degenerate_fourbar_two_diagonals": (-1, 3),
    "degenerate_two_pins_same_links": (-1, 1),
    "degenerate_parallel_slides": (-1, 1),
    "degenerate_coincident_slides": (-1, 1),
    "degenerate_crossed_slides": (-1, 1),
    "degenerate_pp_loop": (-1, 1),
    "degenerate_ppp_loop": (0, 1),
    "degenerate_parallelogram_numeric": (1, 1),
    "degenerate_parallelogram_symbolic": (1, 1),
    "degenerate_zero_length_crank": (1, 1),
    "degenerate_zero_length_parameter": (1, 1),
    "degenerate_single_pin": (1, 0),
    "degenerate_base_only": (0, 0),
    "degenerate_open_chain": (4, 0),
    "degenerate_no_values": (1, 1),
    "degenerate_rigid_at_values": (1, 1),
    "degenerate_unassemblable": (1, 1),
    "degenerate_mobile_base": (1, 1),
}
REFUSED = {  # stem: what every command must say (exit 2, located)
    "degenerate_disconnected": ["link 'floating' is not connected to the base"],
    "degenerate_disconnected_pair": ["link 'b' is not connected to the base",
                                     "link 'c' is not connected to the base"],
    "degenerate_singular_expression": ["joints[1].points[1][0]: not finite at the file's "
                                       "values (l1 = 1, l2 = 1)",
                                       "joints[2].points[0][0]: not real at the file's "
                                       "values (l3 = 1)"],
}


def test_every_degenerate_file_is_covered():
    stems = {p.stem for p in CORPUS.glob("degenerate_*.yaml")}
    assert stems == set(COUNTS) | set(REFUSED)


@pytest.mark.parametrize("stem", sorted(COUNTS))
def test_counts_equations_and_reduction(stem):
    mu, loops = COUNTS[stem]
    g = kcm_json("graph", corpus(stem))
    assert g["mobility"] == mu and len(g["loops"]) == loops
    assert g["mobility"] == g["p"] - g["c"]
    eq = kcm_json("equations", corpus(stem))
    assert len(eq["equations"]) == g["c"] and len(eq["pose"]) == g["p"]
    red = kcm_json("jacobian", "--reduced", corpus(stem))
    removed = len(red["eliminated"]) + len(red["branches"])
    assert (red["rows"], red["cols"]) == (g["c"] - removed, g["p"] - removed)
    assert red["corank_preserved"] is True
    for fmt in ("text", "latex"):
        for cmd in (["graph"], ["equations"], ["jacobian"], ["jacobian", "--reduced"],
                    ["grashof", "--timeout", "20"]):
            run = run_inprocess([*cmd, corpus(stem), "--format", fmt])
            assert run.status == 0 and not problems(run), run


@pytest.mark.parametrize("stem", sorted(REFUSED))
def test_not_a_mechanism_is_refused_with_the_loaders_message(stem):
    for cmd in (["graph"], ["equations"], ["jacobian", "--reduced"], ["grashof"],
                ["check"], ["analyze"]):
        run = run_inprocess([*cmd, corpus(stem), "--format", "json"])
        assert run.status == 2 and run.stdout == "", run
        assert not problems(run), run
        lines = run.stderr.strip().splitlines()
        assert len(lines) == len(REFUSED[stem])
        for line, expected in zip(lines, REFUSED[stem]):
            assert LOCATED.match(line) and line.endswith(expected), (line, expected)


# ------------------------------------------------- corank is preserved by the reduction


def _cspace_point(nk: NumericKCM, rng, tries=30):
    """A configuration on the C-space of the file's design (least squares on F), or None."""
    from scipy.optimize import least_squares

    delta = nk.design_vector()
    for _ in range(tries):
        u0 = rng.uniform(-2, 2, nk.p)
        sol = least_squares(lambda u: nk.F(u, delta), u0, jac=lambda u: nk.J(u, delta),
                            method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.max(np.abs(nk.F(sol.x, delta))) < 1e-11:
            return sol.x, delta
    return None


def _corank(M, tol=1e-7):
    M = np.atleast_2d(np.asarray(M, dtype=float))
    if M.shape[0] == 0:
        return 0
    if M.shape[1] == 0:
        return M.shape[0]
    s = np.linalg.svd(M, compute_uv=False)
    return M.shape[0] - int(np.sum(s > tol * max(s[0], 1.0)))


@pytest.mark.parametrize("stem", sorted(s for s in COUNTS if s not in (
    "degenerate_no_values", "degenerate_unassemblable", "degenerate_crossed_slides")))
def test_reduced_jacobian_keeps_the_corank(stem):
    """At a C-space point, corank of the reduced matrix (its ε signs read off the pose) is
    the corank of the full JF: what `jacobian --reduced` promises."""
    mech = load_mechanism(corpus(stem))
    kcm = compile_kcm(mech)
    red = reduce_kcm(kcm)
    nk = NumericKCM(kcm)
    if kcm.p == 0:  # nothing moves: an empty matrix, corank 0 both ways
        assert red.jacobian().shape == (0, 0) and kcm.c == 0
        return
    found = _cspace_point(nk, np.random.default_rng(7))
    assert found is not None, "no configuration found: the file should assemble"
    u, delta = found
    values = {s: float(v) for s, v in zip(kcm.pose.symbols, u)}
    values.update({p.symbol: float(v) for p, v in zip(mech.parameters, delta)})
    for b in red.branches:  # ε = ±1: which branch this configuration is on
        th = values[kcm.pose.theta(b.link)]
        c = float(b.cos_value.subs(values).subs(b.sign, 1))
        s = float(b.sin_value.subs(values).subs(b.sign, 1))
        values[b.sign] = 1.0 if abs(np.cos(th) - c) + abs(np.sin(th) - s) < 1e-6 else -1.0
    reduced = np.array(red.jacobian().subs(values).evalf(), dtype=float) \
        if red.jacobian().shape[0] and red.jacobian().shape[1] \
        else np.zeros(red.jacobian().shape)
    assert _corank(reduced) == _corank(nk.J(u, delta)), (stem, u)


# -------------------------------------------------------------- what grashof says


def grashof(stem, *extra):
    return kcm_json("grashof", corpus(stem), "--timeout", "30", *extra)


def test_triangle_is_a_structure_singular_only_when_flat():
    doc = grashof("degenerate_triangle")
    (c,) = doc["conditions"]
    assert factor_set(c["factors"]) == factor_set(["a + b - 1", "a - b + 1", "a - b - 1"])
    assert [d["factor"] for d in doc["conditions"][0]["dropped"]] == ["a + b + 1"]
    assert c["codimension"] == 1  # μ + 1: isolated configurations of a structure


def test_fourbar_with_a_diagonal_gives_both_triangles():
    doc = grashof("degenerate_fourbar_diagonal")
    explicit = set()
    for c in doc["conditions"]:
        explicit |= factor_set(c["factors"])
    # The braced four-bar is two triangles sharing the diagonal l5: each flat is singular.
    assert factor_set(["l1 + l2 - l5", "l1 - l2 + l5", "l1 - l2 - l5",
                       "l3 + l4 - l5", "l3 - l4 + l5", "l3 - l4 - l5"]) <= explicit


@pytest.mark.parametrize("stem", ["degenerate_fourbar_two_diagonals",
                                  "degenerate_two_pins_same_links",
                                  "degenerate_parallel_slides", "degenerate_coincident_slides",
                                  "degenerate_pp_loop"])
def test_over_constrained_is_singular_everywhere(stem):
    """c > p: JF has corank ≥ c − p at every configuration; kcm must say so."""
    doc = grashof(stem)
    notes = all_notes(doc)
    assert "over-constrained" in notes and "everywhere" in notes, notes


@pytest.mark.parametrize("stem", ["degenerate_two_pins_same_links",
                                  "degenerate_parallel_slides", "degenerate_coincident_slides",
                                  "degenerate_pp_loop", "degenerate_ppp_loop",
                                  "degenerate_parallelogram_numeric",
                                  "degenerate_parallelogram_symbolic"])
def test_every_design_singular_is_said(stem):
    doc = grashof(stem)
    assert says_every_design(doc), doc["conditions"]
    assert "every" in all_notes(doc)


def test_crossed_slides_cannot_assemble_and_claim_no_singularity():
    doc = grashof("degenerate_crossed_slides")
    assert not says_every_design(doc)
    assert "cannot be assembled" in all_notes(doc) and "empty C-space" in all_notes(doc)


@pytest.mark.parametrize("stem", ["degenerate_single_pin", "degenerate_open_chain",
                                  "degenerate_base_only", "degenerate_zero_length_crank"])
def test_never_singular_is_said(stem):
    doc = grashof(stem)
    assert doc["conditions"] == []
    assert "never singular" in all_notes(doc) or "no design" in all_notes(doc), doc["notes"]


def test_parameter_with_value_zero_keeps_its_factors():
    """l4 has the value 0 but no assumption: the factor l1 + l2 + l3 + l4 can vanish (l4 < 0)
    and must be kept, and the design itself (coincident ground pivots) is regular."""
    doc = grashof("degenerate_zero_length_parameter")
    (c,) = doc["conditions"]
    assert len(c["factors"]) == 8 and not c["dropped"]


def test_mobile_base_and_base_listed_last():
    doc = grashof("degenerate_mobile_base")
    (c,) = doc["conditions"]
    assert factor_set(c["factors"]) == factor_set(["r - 5/2", "r - 7/2"])


@pytest.mark.parametrize("stem", ["degenerate_triangle", "degenerate_parallelogram_numeric",
                                  "degenerate_parallel_slides", "degenerate_ppp_loop",
                                  "degenerate_fourbar_diagonal",
                                  "degenerate_mobile_base", "degenerate_rigid_at_values"])
def test_degenerate_conditions_have_witnesses(stem):
    mech = load_mechanism(corpus(stem))
    for c in attach_witnesses(analyse(mech, deadline=Deadline(60)), mech, deadline=Deadline(60)).conditions:
        if c.corank == 1:
            assert c.witness is not None and c.witness.found, c.id
            assert c.witness.sigma_min <= 1e-9, (c.id, c.witness.sigma_min)


def test_fourbar_diagonal_no_singular_design_missed():
    """The line search of test_crosscheck on a structure (μ = 0) with implicit systems."""
    from linesearch import FACTOR_TOL, on_condition

    mech = load_mechanism(corpus("degenerate_fourbar_diagonal"))
    kcm = compile_kcm(mech)
    analysis = analyse(mech)
    found = linesearch.search(kcm, lines=2, starts=8, seed=11)
    assert found
    rng = np.random.default_rng(11)
    for s in found:
        best = min(on_condition(c, kcm, mech, s, rng) for c in analysis.conditions
                   if c.corank == 1)
        assert best <= FACTOR_TOL, (s.design, best)


# -------------------------------------------------------------- kcm check on them


@pytest.mark.parametrize("stem, status", [
    ("degenerate_parallelogram_numeric", 1), ("degenerate_parallelogram_symbolic", 1),
    ("degenerate_rigid_at_values", 1), ("degenerate_two_pins_same_links", 1),
    ("degenerate_parallel_slides", 1), ("degenerate_ppp_loop", 1),
    ("degenerate_fourbar_two_diagonals", 1),  # c > p: singular everywhere
    ("degenerate_triangle", 0), ("degenerate_zero_length_crank", 0),
    ("degenerate_mobile_base", 0), ("degenerate_single_pin", 0),
])
def test_check_says_singular_or_regular(stem, status):
    run = run_inprocess(["check", corpus(stem), "--format", "json"])
    assert not problems(run, located=False), run
    assert run.status == status, run
    assert json.loads(run.stdout)["regular"] is (status == 0)


def test_check_without_values_is_refused():
    run = run_inprocess(["check", corpus("degenerate_no_values")])
    assert run.status == 2 and not problems(run, located=False), run
    assert "no value" in run.stderr


# ------------------------------------------------------------------- budgets (item 3)


@pytest.fixture(scope="module")
def big(tmp_path_factory):
    """Twelve four-bar loops chained (25 mobile links, 37 joints, μ = 1): the full analysis
    (78 + 11 conditions) takes several seconds, more than the budgets below (eight loops
    finish in about one second since the supports are searched by structure)."""
    path = tmp_path_factory.mktemp("big") / "chained12.yaml"
    path.write_text(S.chained_fourbars(12))
    return str(path)


def test_tiny_budget_exits_3_with_what_finished(big):
    run = run_inprocess(["grashof", big, "--timeout", "0.1", "--format", "json"])
    assert run.status == 3 and not problems(run), run
    doc = json.loads(run.stdout)
    assert doc["complete"] is False
    assert any(n.startswith("unfinished") for n in doc["notes"])
    err = run.stderr.strip().splitlines()
    assert err and "time budget" in err[-1] and "--timeout" in err[-1], run.stderr
    # Text too: the partial result is printed, and the message says what to do.
    run = run_inprocess(["grashof", big, "--timeout", "0.1"])
    assert run.status == 3 and run.stdout.strip() and "time budget" in run.stderr


@pytest.mark.parametrize("cmd", ["grashof", "singular", "analyze", "check"])
def test_budget_is_honoured_in_a_subprocess(big, cmd, tmp_path):
    """A fresh `kcm` ends on its budget with status 3 and what it finished (the 120 s kill
    is a hang detector: wall time is measured in bench/, never asserted)."""
    budget = 1.0
    run = run_subprocess([cmd, big, "--timeout", str(budget), "--format", "json"],
                         timeout=120, cwd=str(tmp_path))
    assert not problems(run, located=False), run
    assert run.status == 3, run
    json.loads(run.stdout)  # what finished, as one JSON object


def test_budget_partial_results_grow_with_the_budget(big):
    counts = []
    for budget in ("0.3", "1"):
        run = run_inprocess(["grashof", big, "--timeout", budget, "--format", "json"])
        assert run.status == 3, run
        counts.append(len(json.loads(run.stdout)["conditions"]))
    assert counts[0] <= counts[1] and counts[1] > 0


def test_size_budget_refuses_at_once():
    run = run_inprocess(["grashof", corpus("budget_250_joints"), "--format", "json"])
    assert run.status == 2 and not problems(run), run
    assert run.stderr.strip().endswith("joints: refused: 250 joints (the size budget is 200)")


def test_just_under_the_size_budget_is_accepted_and_quick(tmp_path):
    """66 chained loops: 133 mobile links, 199 joints: accepted, and the non-budgeted
    commands (graph, equations, reduced Jacobian) finish in seconds."""
    path = tmp_path / "chain66.yaml"
    path.write_text(S.chained_fourbars(66, symbolic=False))
    for cmd in (["graph"], ["equations"], ["jacobian", "--reduced"]):
        run = run_inprocess([*cmd, str(path), "--format", "json"])
        assert run.status == 0 and not problems(run), run
