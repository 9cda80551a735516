"""Part 2: singular sets and Grashof-type conditions, derived from the catalogue files.

Expected conditions are the paper's (Eqs. 13, 14, 19, 20) and the classical ones (four-bar,
5R, nR chains), typed here as reference data; the program derives its own from the YAML and
each reported factor is checked against a numerical witness."""
from __future__ import annotations

import itertools
import pathlib

import numpy as np
import pytest
import sympy

from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.io.loader import load_mechanism, load_mechanism_text
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.singular.analyse import PartialAnalysis, analyse
from kcm_cli.numeric.witness import attach_witnesses
from kcm_cli.deadline import Deadline
from kcm_cli.numeric.witness import witness_for

from paths import CATALOGUE


def load(name):
    return load_mechanism(CATALOGUE / f"{name}.yaml")


def family(*terms):
    """Every t0 ± t1 ± … (first sign fixed), as expanded expressions."""
    out = set()
    for signs in itertools.product((1, -1), repeat=len(terms) - 1):
        out.add(sympy.expand(terms[0] + sum(s * t for s, t in zip(signs, terms[1:]))))
    return out


def same_up_to_sign(got, expected):
    """Two sets of factors equal up to the sign of each factor."""
    norm = lambda e: frozenset({sympy.expand(e), sympy.expand(-e)})
    return {norm(e) for e in got} == {norm(e) for e in expected}


def syms(mech, names):
    return [mech.parameter(n).symbol for n in names.split()]


def test_rrrp_condition_is_eq14_with_eq13_pose_conditions():
    mech = load("rrrp")
    a = analyse(mech)
    (c,) = a.conditions
    d0, l1, l2, d3 = syms(mech, "d0 l1 l2 d3")
    expected = family(d0, l1, l2, d3)
    all_plus = sympy.expand(d0 + l1 + l2 + d3)
    assert c.compact == "d0 ± l1 ± l2 ± d3 = 0"
    # All four are positive, so d0 + l1 + l2 + d3 = 0 is impossible: dropped, and said so.
    assert same_up_to_sign(c.factors, expected - {all_plus})
    assert [sympy.expand(f) for f, _ in c.dropped] == [all_plus]
    assert "positive" in c.dropped[0][1]
    assert c.support == ("J0", "J1", "J2", "J3")
    assert "theta_link1 = theta_link2 + n1*pi" in c.pose_conditions
    assert "theta_link2 = theta_link3 + pi/2 + n2*pi" in c.pose_conditions
    assert c.codimension == 2  # μ + 1 = 2 (Sec. 4)
    assert "collinear" in c.reading and "perpendicular" in c.reading


def test_fourbar_fivebar_slider_crank():
    fb = load("fourbar")
    (c,) = analyse(fb).conditions
    l1, l2, l3, l4 = syms(fb, "l1 l2 l3 l4")
    assert c.compact == "l1 ± l2 ± l3 ± l4 = 0"
    assert same_up_to_sign(c.factors, family(l1, l2, l3, l4) - {sympy.expand(l1 + l2 + l3 + l4)})

    five = load("fivebar")
    (c,) = analyse(five).conditions
    ls = syms(five, "l1 l2 l3 l4 l5")
    assert same_up_to_sign(c.factors, family(*ls) - {sympy.expand(sum(ls))})
    assert c.codimension == 3  # μ = 2

    sc = load("slider_crank")
    (c,) = analyse(sc).conditions
    r, l, e = syms(sc, "r l e")
    assert same_up_to_sign(c.factors, family(r, l, e) - {sympy.expand(r + l + e)})


def test_3rpr_three_loops_fourth_component_and_corank2():
    mech = load("3rpr")
    a = analyse(mech)
    by_corank = {1: [c for c in a.conditions if c.corank == 1],
                 2: [c for c in a.conditions if c.corank == 2]}
    loops = [c for c in by_corank[1] if c.factors]
    assert len(loops) == 3 and len(by_corank[1]) == 4
    d = dict(zip("d1 d2 d3 d4 d5 d6 b1 b2 beta a1 a2 alpha".split(),
                 syms(mech, "d1 d2 d3 d4 d5 d6 b1 b2 beta a1 a2 alpha")))
    # Eq. (19): the lower loop {1, 2}, and its siblings {1, 3} and {2, 3}; the last one
    # through the distances between anchors 2 and 3 on base and platform.
    b23 = sympy.sqrt(d["b1"] ** 2 - 2 * d["b1"] * d["b2"] * sympy.cos(d["beta"]) + d["b2"] ** 2)
    a23 = sympy.sqrt(d["a1"] ** 2 - 2 * d["a1"] * d["a2"] * sympy.cos(d["alpha"]) + d["a2"] ** 2)
    expected = [family(d["d1"], d["d4"], d["b1"], d["d2"], d["d5"], d["a1"]),
                family(d["d1"], d["d4"], d["b2"], d["d3"], d["d6"], d["a2"]),
                family(d["d2"], d["d5"], b23, d["d3"], d["d6"], a23)]
    for exp in expected[:2]:
        assert any(same_up_to_sign(c.factors, exp) for c in loops), exp
    # The {2, 3} loop's arms |A2 A3|, |B2 B3| are square roots: kcm multiplies them out over
    # their signs into 8 polynomial factors of degree 4, whose product is the product of the
    # 32 linear ones (checked at random designs).
    (c23,) = [c for c in loops if c.support == ("J2", "J3", "J5", "J6", "J8", "J9")]
    assert len(c23.factors) == 8
    assert all(sympy.Poly(f, *mech.design_symbols[:8]).total_degree() == 4 for f in c23.factors)
    assert "sqrt(b1**2 - 2*b1*b2*cos(beta) + b2**2)" in c23.compact
    rng = np.random.default_rng(3)
    for _ in range(5):
        point = {s: sympy.Float(v, 30) for s, v in zip(mech.design_symbols, rng.uniform(0.3, 2, 12))}
        lhs = sympy.Mul(*[f.subs(point) for f in expected[2]])
        rhs = sympy.Mul(*[f.subs(point) for f in c23.factors])
        assert abs(abs(lhs) - abs(rhs)) <= 1e-20 * max(1.0, abs(lhs))
    for c in loops:
        assert c.codimension == 4  # μ + 1, as in Sec. 5.1
    assert sorted(len(c.factors) for c in loops) == [8, 32, 32]
    # The fourth corank-1 component: all three legs loaded, the platform's double assembly
    # (its forward-kinematics sextic; tests/singular/test_platforms.py checks it against
    # an independent forward kinematics).
    (four,) = [c for c in by_corank[1] if c.support == tuple(f"J{i}" for i in range(1, 10))]
    assert four.system is None and not four.factors
    (part,) = four.compact_form.parts
    assert part.degree == 6 and part.angle == "theta_link7"
    # Eq. (20): the three loop conditions at once, with α = β = 0 mod π.
    (c2,) = by_corank[2]
    assert len(c2.all_of) == 5
    assert sympy.sin(d["alpha"]) in c2.all_of and sympy.sin(d["beta"]) in c2.all_of


def test_nr_chain_has_the_full_sign_family():
    n = 6
    params = "\n".join(f"  l{i}: {{positive: true, value: {1 + 0.1 * i}}}" for i in range(1, n + 1))
    links = ["ground"] + [f"b{i}" for i in range(1, n)]
    joints = []
    for i in range(n):
        a, b = links[i], links[(i + 1) % n]
        pa = "[0, 0]" if i == 0 else f"[l{i}, 0]"
        pb = f"[l{n}, 0]" if b == "ground" else "[0, 0]"
        joints.append(f"  - {{type: R, links: [{a}, {b}], points: [{pa}, {pb}]}}")
    text = (f"name: {n}R chain\nparameters:\n{params}\nlinks: [{', '.join(links)}]\n"
            f"base: ground\njoints:\n" + "\n".join(joints) + "\n")
    mech = load_mechanism_text(text, "chain.yaml")
    (c,) = analyse(mech).conditions
    ls = syms(mech, " ".join(f"l{i}" for i in range(1, n + 1)))
    assert same_up_to_sign(c.factors, family(*ls) - {sympy.expand(sum(ls))})
    assert len(c.factors) == 2 ** (n - 1) - 1


@pytest.mark.parametrize("name", ["rrrp", "fourbar", "slider_crank"])
def test_every_factor_has_a_witness(name):
    """A design on each factor (assumptions respected) and a configuration there where
    JF's smallest singular value vanishes."""
    mech = load(name)
    kcm = compile_kcm(mech)
    nk = NumericKCM(kcm)
    (c,) = analyse(mech).conditions
    for k, f in enumerate(c.factors):
        w, found = witness_for(c, mech, kcm, nk, seed=k, factor=f)
        assert w.found, f
        assert w.residual < 1e-9 and w.sigma_min < 1e-9 and w.corank == 1
        assert sympy.sympify(w.factor, locals={s.name: s for s in mech.design_symbols}) == f
        design = {mech.parameter(n).symbol: v for n, v in w.design.items()}
        assert abs(float(f.subs(design))) < 1e-9
        for p in mech.parameters:
            if p.positive:
                assert w.design[p.name] > 0


def test_3rpr_witnesses_for_every_component():
    mech = load("3rpr")
    a = attach_witnesses(analyse(mech), mech, seed=1)
    for c in a.conditions:
        w = c.witness
        assert w is not None and w.found, c.id
        assert w.residual < 1e-9 and w.sigma_min < 1e-9, c.id
        assert w.corank == c.corank, c.id
        assert not any("lies on no listed factor" in n or "misses" in n or "does not satisfy" in n
                       for n in c.notes), (c.id, c.notes)
    (c2,) = [c for c in a.conditions if c.corank == 2]
    assert c2.codimension == 7  # Eq. (20): 3 + four independent design conditions
    assert abs(np.sin(c2.witness.design["alpha"])) < 1e-7
    assert abs(np.sin(c2.witness.design["beta"])) < 1e-7


def test_budget_exhausted_gives_what_finished():
    mech = load("3rpr")
    with pytest.raises(PartialAnalysis) as err:
        analyse(mech, deadline=Deadline(1e-9))
    assert err.value.analysis.complete is False


@pytest.mark.parametrize("name", ["rrrp", "slider_crank", "fourbar"])
def test_groebner_elimination_of_the_reduced_system_agrees(name):
    """A second derivation by a different road: lex Gröbner elimination of the reduced
    singular system gives exactly the factors statics found (kept and dropped)."""
    from kcm_cli.singular.crosscheck import agrees, eliminate
    from kcm_cli.kinematics.reduction import reduce_kcm

    mech = load(name)
    e = eliminate(reduce_kcm(compile_kcm(mech)), timeout=60)
    assert e is not None
    facs = [f for c in analyse(mech).conditions if c.corank == 1
            for f in list(c.factors) + [d for d, _ in c.dropped]]
    assert agrees(e, facs) == ([], [])
    assert len(e.factors) == len(facs)


def test_pose_conditions_hold_at_the_witnesses():
    """Eqs. 13 and 18 checked numerically: at each loop's witness configuration the link
    angles satisfy the reported relations mod π, and the slides sit at their extremes."""
    from kcm_cli.singular.statics import loop_statics
    from kcm_cli.singular.supports import supports, walk_loop

    for name in ("rrrp", "3rpr"):
        mech = load(name)
        kcm = compile_kcm(mech)
        a = attach_witnesses(analyse(mech), mech, seed=2)
        walks = {"loop-" + "-".join(w.joints): w for w in
                 (walk_loop(s, mech.base) for s in supports(mech)[0]) if w is not None}
        for c in a.conditions:
            if c.id not in walks:
                continue
            w = c.witness
            env = {**{p.symbol: v for p, v in zip(mech.parameters, w.design.values())},
                   **{s: w.pose[s.name] for s in kcm.pose.symbols}}
            ls = loop_statics(mech, walks[c.id], kcm.pose)
            assert c.pose_relations == ls.relations + ls.positions
            for p in ls.positions:
                assert abs(float(p.expr.subs(env))) < 1e-8, (c.id, p)
            for rel in ls.relations:
                other = 0 if rel.other is None else kcm.pose.theta(rel.other)
                diff = float((kcm.pose.theta(rel.link) - other - rel.offset).subs(env))
                assert abs(np.sin(diff)) < 1e-8, (c.id, rel)


def test_factors_are_compared_up_to_sign_by_one_key():
    """singular/factors.py: sign_key is the same for e and −e; tidy keeps each factor once
    up to sign, with integer contents divided out."""
    from kcm_cli.singular.factors import sign_key, tidy

    a, b = sympy.symbols("a b", positive=True)
    assert sign_key(a - b) == sign_key(b - a) != sign_key(a + b)
    assert tidy([2 * a - 2 * b, b - a, a + b]) == [a - b, a + b]


def test_conditions_are_built_by_keyword_and_carry_structure():
    """A Condition refuses positional arguments; its compact line and pose conditions are
    the texts of its structured parts."""
    from kcm_cli.singular.conditions import (AngleRelation, Compact, Condition, SignedSum,
                                             SlideAtExtreme)

    d0, l1 = sympy.symbols("d0 l1", positive=True)
    x = sympy.Symbol("x_link1", real=True)
    with pytest.raises(TypeError):
        Condition("c", 1, 1, Compact(()))
    c = Condition(id="c", corank=1, codimension=1,
                  compact_form=Compact((SignedSum((d0, l1 - d0)),)),
                  pose_relations=(AngleRelation("link1", None, sympy.pi / 2, 1),
                                  SlideAtExtreme("J3", ("J1", "J2"), x)))
    assert c.compact == "d0 ± (-d0 + l1) = 0"
    assert c.pose_conditions == (
        "theta_link1 = pi/2 + n1*pi",
        "x_link1 = 0   (J3 at its extreme: J1 and J2 face each other across the slide)")
