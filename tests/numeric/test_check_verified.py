"""`kcm check` states a condition only where it is realised (issue 9, items 1, 3, 4).

- a design on a loop factor whose rest cannot close is REGULAR, with a note saying why
  (the Watt I of tests/literature/generate.py: loop-1 factor g + l1 − b − c = 0, the dyad
  J4–J5–J6 cannot reach at the loop's flattened configuration);
- a design on a factor whose singular configuration is in the C-space is SINGULAR, with
  the configuration: F = 0 and σ_min/σ_max of JF ≈ 0 there (checked here with the plain,
  unscaled JF of `NumericKCM`, not with the check's own numbers);
- scale-free: every length ×1000 gives the same verdicts, the same nearest conditions and
  margins ×1000; angle parameters are compared modulo 2π;
- `--min-margin` fails when no margin could be computed; the compact text line shows every
  part of a condition.
"""
from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest
import sympy

from kcm_cli.io.loader import load_mechanism, load_mechanism_text
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.numeric.check import check_design
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.report.jsonout import check as result_json
from kcm_cli.report.lines import check as result_text
from kcm_cli.singular.analyse import analyse
from kcm_cli.singular.conditions import Analysis, Compact, Condition, SignedSum, Vanishes

from paths import CATALOGUE, LITERATURE

if str(LITERATURE) not in sys.path:
    sys.path.insert(0, str(LITERATURE))
import generate  # noqa: E402

_ANALYSES = {}


def analysis_of(mech):
    if mech.name not in _ANALYSES:
        _ANALYSES[mech.name] = analyse(mech)
    return _ANALYSES[mech.name]


def only(analysis, cid):
    """The analysis restricted to one condition (the check of that condition alone)."""
    conds = tuple(c for c in analysis.conditions if c.id == cid)
    assert conds, cid
    return Analysis(analysis.mechanism, analysis.parameters, conds, (), True, analysis.links)


def scaled(mech, design, factor):
    return {p.name: design[p.name] * (1.0 if p.angle else factor) for p in mech.parameters}


def file_design(mech):
    return {p.name: float(p.value) for p in mech.parameters}


from clirun import kcm  # noqa: E402  (the in-process runner, shared)


def really_singular(mech, nearest) -> float:
    """σ_min/σ_max of the plain JF at the configuration the check reports (and max |F|)."""
    num = NumericKCM(compile_kcm(mech))
    delta = num.design_vector(nearest.design)
    u = np.array([nearest.pose[n] for n in num.kcm.pose.names])
    assert np.max(np.abs(num.F(u, delta))) < 1e-9 * max(1.0, float(np.max(np.abs(delta))))
    return num.relative_sigma_min(u, delta)


# ------------------------------------------------------------ a factor is not a design


@pytest.fixture(scope="module")
def watt1_rcc():
    return load_mechanism_text(generate.watt1_rest_cannot_close(), "watt1_rcc.yaml")


@pytest.mark.parametrize("factor", [1.0, 1000.0])
def test_loop_factor_whose_rest_cannot_close_is_regular(watt1_rcc, factor):
    an = only(analysis_of(watt1_rcc), "loop-J0-J1-J2-J3")
    design = scaled(watt1_rcc, file_design(watt1_rcc), factor)
    r = check_design(watt1_rcc, an, design)
    assert r.regular
    c = r.conditions[0]
    assert not c.on and c.unrealised is not None
    assert c.unrealised.distance <= r.tolerance  # the factor vanishes at this very design
    assert c.unrealised.realised is False
    assert "rest cannot close" in c.note and "J6" in c.note
    assert any("no singular configuration there" in n for n in r.notes)
    text = result_text(r)
    assert "SINGULAR" not in text and "rest cannot close" in text
    assert result_json(r)["conditions"][0]["unrealised"]["realised"] is False


@pytest.mark.parametrize("factor", [1.0, 1000.0])
def test_loop_factor_that_closes_is_singular_with_its_configuration(watt1_rcc, factor):
    # The same mechanism with the dyad long enough to reach (l4 = 1.5: |P Q| = 1.961 within
    # [0.5, 2.5]): still on the factor,
    # now singular, and the configuration the check reports is singular by plain numerics.
    design = scaled(watt1_rcc, dict(file_design(watt1_rcc), l4=1.5), factor)
    r = check_design(watt1_rcc, only(analysis_of(watt1_rcc), "loop-J0-J1-J2-J3"), design)
    assert not r.regular and r.margin == 0.0
    n = r.conditions[0].nearest
    assert n.realised is True and n.pose
    assert really_singular(watt1_rcc, n) < 1e-9
    assert "SINGULAR" in result_text(r)


def test_nearest_is_verified_and_really_singular(load_catalogue):
    mech = load_catalogue("fourbar")
    r = check_design(mech, analysis_of(mech))
    assert r.regular and r.nearest.realised is True
    assert really_singular(mech, r.nearest) < 1e-9


# ------------------------------------------------------------------- units, angles


FAST = ["fourbar", "rrrp", "slider_crank", "fivebar"]


@pytest.mark.parametrize("stem", FAST)
def test_catalogue_verdicts_do_not_depend_on_units(load_catalogue, stem):
    mech = load_catalogue(stem)
    an = analysis_of(mech)
    a = check_design(mech, an)
    b = check_design(mech, an, scaled(mech, file_design(mech), 1000.0))
    assert a.regular == b.regular
    assert (a.nearest and a.nearest.id) == (b.nearest and b.nearest.id)
    assert b.scale == pytest.approx(1000 * a.scale, rel=1e-12)
    assert b.margin == pytest.approx(1000 * a.margin, rel=1e-7)
    assert b.relative_margin == pytest.approx(a.relative_margin, rel=1e-7)
    for ca, cb in zip(a.conditions, b.conditions):
        assert ca.on == cb.on and ca.id == cb.id
        if ca.nearest is not None and cb.nearest is not None:
            assert cb.nearest.distance == pytest.approx(1000 * ca.nearest.distance,
                                                        rel=1e-6, abs=1e-9)


SLOW = ["3rpr", "3rrr", "watt1", "stephenson", "3prr"]


@pytest.mark.slow
@pytest.mark.parametrize("stem", SLOW)
def test_multiloop_catalogue_regular_and_unit_free(load_catalogue, stem):
    """Every catalogue design is regular (issue 9: 3rrr.yaml was on two loop conditions),
    and ×1000 in every length keeps the verdicts and multiplies the margins by 1000."""
    mech = load_catalogue(stem)
    an = analysis_of(mech)
    a = check_design(mech, an)
    b = check_design(mech, an, scaled(mech, file_design(mech), 1000.0))
    assert a.regular and b.regular
    assert (a.nearest and a.nearest.id) == (b.nearest and b.nearest.id)
    assert a.margin is not None and a.nearest.realised
    assert b.margin == pytest.approx(1000 * a.margin, rel=1e-6)
    assert [c.on for c in a.conditions] == [c.on for c in b.conditions]


YOKE = """name: yoke
parameters:
  r: {positive: true, value: 1.0}
  h: {positive: true, value: 1.5}
  psi: {angle: true, value: 1.5707963267948966}
links: [ground, crank]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], ["h*cos(psi)", "h*sin(psi)"]]}
"""


def test_angles_are_compared_modulo_2pi_and_weighed_by_the_length_scale():
    """{r = h cos ψ and sin ψ = 0} from ψ = π/2: the nearest is ψ = 0 (mod 2π), r = h, at
    sqrt((r − h)²/2 + L² (π/2)²) with L the RMS of (r, h) — not some ψ = −4π away."""
    mech = load_mechanism_text(YOKE, "yoke.yaml")
    r_, h, psi = mech.design_symbols
    cond = Condition(id="yoke", corank=1, codimension=2,
                     compact_form=Compact((Vanishes(r_ - h * sympy.cos(psi)),
                                           Vanishes(sympy.sin(psi)))),
                     all_of=(r_ - h * sympy.cos(psi), sympy.sin(psi)))
    an = Analysis("yoke", ("r", "h", "psi"), (cond,))
    res = check_design(mech, an, verify=False)
    L = math.sqrt((1.0 + 1.5 ** 2) / 2)
    expect = math.sqrt(0.5 ** 2 / 2 + (L * math.pi / 2) ** 2)
    assert res.scale == pytest.approx(L)
    assert res.margin == pytest.approx(expect, rel=1e-7)
    assert abs(res.nearest.design["psi"]) < 1e-7
    big = check_design(mech, an, {"r": 1000.0, "h": 1500.0}, verify=False)
    assert big.margin == pytest.approx(1000 * expect, rel=1e-7)
    # Compact text: every part of the simultaneous condition is on the line.
    line = [x for x in result_text(res).splitlines() if x.startswith("  yoke")][0]
    first = sympy.sstr(r_ - h * sympy.cos(psi)) + " = 0"
    assert f"[{first} and sin(psi) = 0]" in line


def test_signed_sum_is_evaluated_in_its_plus_minus_form(load_catalogue):
    """A condition given only by its compact signed sum (no multiplied-out factors): the
    check evaluates it, and it agrees with the factors' check."""
    mech = load_catalogue("fourbar")
    an = analysis_of(mech)
    cond = an.conditions[0]
    assert isinstance(cond.compact_form.parts[0], SignedSum)
    bare = Condition(id=cond.id, corank=1, codimension=cond.codimension,
                     compact_form=cond.compact_form, support=cond.support, loops=cond.loops)
    a = check_design(mech, an)
    b = check_design(mech, Analysis(an.mechanism, an.parameters, (bare,)))
    assert b.margin == pytest.approx(a.margin, rel=1e-9)
    assert b.nearest.realised is True


# ---------------------------------------------------------------------- --min-margin


def test_min_margin_fails_when_no_margin_could_be_computed(capsys, tmp_path):
    path = tmp_path / "b.yaml"
    path.write_text("name: base only\nlinks: [ground]\nbase: ground\njoints: []\n")
    code, out, _ = kcm(capsys, "check", str(path))
    assert code == 0
    code, out, _ = kcm(capsys, "check", str(path), "--min-margin", "0.1")
    assert code == 1 and "no margin could be computed" in out
    code, out, _ = kcm(capsys, "check", str(path), "--min-margin", "0.1", "--format", "json")
    obj = json.loads(out)
    assert code == 1 and obj["margin"] is None and obj["passed"] is False
    assert "no margin" in obj["reason"]


def test_json_carries_the_scale_and_the_verification(capsys):
    code, out, _ = kcm(capsys, "check", str(CATALOGUE / "fourbar.yaml"), "--format", "json")
    obj = json.loads(out)
    assert code == 0
    assert obj["scale"] == pytest.approx(math.sqrt((1 + 3.5 ** 2 + 2.5 ** 2 + 9) / 4))
    assert obj["relative_margin"] == pytest.approx(obj["margin"] / obj["scale"])
    assert obj["nearest"]["realised"] is True and obj["nearest"]["sigma_min"] < 1e-9
