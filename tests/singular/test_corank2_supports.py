"""Issue 9 items 3, 5, 6: supports found by structure and counted as they grow; corank 2 from
supports of any kind; corank-2 `all of` in the ± form; `expand`.

- The support search (`search_supports`) against a brute force written here from the
  definition (every subset of chains; every mobile link and the base with no loaded chain
  end or two or more, the base not one; connected once the base is cut; the count of
  over-constraint), on the catalogue, the literature six-bars and chains of loops.
- Its work grows like the answer on chains of four-bar loops (partial supports visited, a
  count, not a time), and a capped search is reported incomplete, never `complete: true`
  with a cap note.
- Corank 2 from a multi-loop support and a loop sharing no mobile link (Watt II or Watt I
  with an independent four-bar on the same ground): kcm's numeric search (F = 0 and two
  stresses JFᵀλ_k = 0, one on each support, not the symbolic result) finds a design where
  σ_2/σ_max < 1e-7, and that design satisfies the reported conditions (every `all of`
  equation, or the implicit system).
- The 3-RRR's corank-2 `all of` keeps the ± form of its square-root loop (within the
  budget); `expand=True` multiplies it out, and both are the same product at random designs.
"""
from __future__ import annotations

import random
import sys
from itertools import combinations

import numpy as np
import pytest
import sympy

from kcm_cli.io.loader import load_mechanism, load_mechanism_text
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.singular import supports as S
from kcm_cli.singular.analyse import analyse
from kcm_cli.singular.components import excess
from kcm_cli.singular.factors import EXPAND_BUDGET, has_root

from paths import CATALOGUE, LITERATURE

sys.path.insert(0, str(LITERATURE))
sys.path.insert(0, str(LITERATURE.parent))

import generate  # noqa: E402
from strategies import chained_fourbars  # noqa: E402


def brute_force(mech):
    """(counted, over-constrained) joint sets, by the definition, over every subset."""
    deg = {l.name: 0 for l in mech.links}
    for j in mech.joints:
        deg[j.plus] += 1
        deg[j.minus] += 1
    pool = [c for c in S.chains(mech) if all(l == mech.base or deg[l] >= 2 for l in c.ends)]
    good, over = set(), set()
    for size in range(1, len(pool) + 1):
        for group in combinations(pool, size):
            ends = {}
            for c in group:
                for l in c.ends:
                    ends[l] = ends.get(l, 0) + 1
            if any(n == 1 for l, n in ends.items()):
                continue  # a mobile link with one loaded end, or the base with one
            # connected once the base is cut
            seen, todo = {0}, [0]
            while todo:
                i = todo.pop()
                for k, c in enumerate(group):
                    if k not in seen and (set(group[i].ends) & set(c.ends)) - {mech.base}:
                        seen.add(k)
                        todo.append(k)
            if len(seen) != len(group):
                continue
            s = S.Support(group)
            (over if excess(mech, s) else good).add(frozenset(s.joints))
    return good, over


def small_mechanisms():
    out = [(p.stem, load_mechanism(p)) for p in sorted(CATALOGUE.glob("*.yaml"))]
    out += [(p.stem, load_mechanism(p)) for p in sorted(LITERATURE.glob("*.yaml"))]
    out += [(f"chained{m}", load_mechanism_text(chained_fourbars(m))) for m in range(1, 6)]
    out += [(f"fourbar_chain{m}", load_mechanism_text(generate.fourbar_chain(m)))
            for m in (3, 4)]
    return out


@pytest.mark.parametrize("name,mech", small_mechanisms(), ids=lambda x: x if isinstance(x, str) else "")
def test_search_equals_the_brute_force(name, mech):
    good, over = brute_force(mech)
    s = S.search_supports(mech)
    assert s.complete
    assert {frozenset(x.joints) for x in s.supports} == good
    # Counting prunes only over-constrained ones: those it reports are the brute force's.
    assert {frozenset(x.joints) for x in s.overconstrained} <= over
    full = S.search_supports(mech, count=False)
    assert {frozenset(x.joints) for x in full.overconstrained} == over
    assert [x.joints for x in full.candidates] == [x.joints for x in S.supports(mech)[0]]


def test_search_work_grows_like_the_answer():
    """Chains of m four-bar loops: m(m+1)/2 supports; the partial supports visited grow
    polynomially (not 2^(2m−1) subsets): recorded counts, deterministic."""
    visited = {}
    for m in (4, 8, 12):
        s = S.search_supports(load_mechanism_text(chained_fourbars(m)))
        assert len(s.supports) == m * (m + 1) // 2
        assert s.complete
        visited[m] = s.visited
    assert visited[12] < 4 * m ** 3  # 452 visited; 2^23 subsets
    assert visited[12] / visited[8] < (12 / 8) ** 3 * 1.5


def test_capped_search_is_incomplete(monkeypatch):
    mech = load_mechanism_text(chained_fourbars(4))
    s = S.search_supports(mech, max_visits=5)
    assert not s.complete
    monkeypatch.setattr(S, "MAX_VISITS", 5)
    a = analyse(mech)
    assert not a.complete
    assert any("stopped after" in n for n in a.notes)
    assert not any("no design of this family" in n or "never singular" in n for n in a.notes)


@pytest.mark.parametrize("m", [4, 5, 6])
def test_fourbar_chain_corank1_is_the_facts(m):
    mech = load_mechanism_text(generate.fourbar_chain(m))
    a = analyse(mech)
    mu = len(mech.mobile_links) * 3 - 2 * len(mech.joints)
    got = {frozenset(c.support) for c in a.conditions
           if c.corank == 1 and c.codimension == mu + 1}
    assert got == {frozenset(s) for s in generate.fourbar_chain_components(m)}
    assert a.complete


# ------------------------------------------------------------------- corank 2, supports

FOURBAR = """
  p1: {positive: true, value: 1.0}
  p2: {positive: true, value: 3.5}
  p3: {positive: true, value: 2.5}
  pg: {positive: true, value: 3.0}
"""
FOURBAR_JOINTS = """
  - {name: F0, type: R, links: [fcrank, ground], points: [[0, 0], [10, 0]]}
  - {name: F1, type: R, links: [fcoupler, fcrank], points: [[0, 0], [p1, 0]]}
  - {name: F2, type: R, links: [fcoupler, frocker], points: [[p2, 0], [p3, 0]]}
  - {name: F3, type: R, links: [frocker, ground], points: [[0, 0], ["10 + pg", 0]]}
"""


def with_fourbar(path):
    """The six-bar of `path` and an independent four-bar on the same ground."""
    text = path.read_text()
    text = text.replace("\nparameters:\n", "\nparameters:" + FOURBAR, 1)
    text = text.replace("links: [ground,", "links: [ground, fcrank, fcoupler, frocker,", 1)
    return load_mechanism_text(text.rstrip("\n") + FOURBAR_JOINTS)


def pair_witness(mech, cond, seed=0):
    from kcm_cli.numeric.lambdified import NumericKCM
    from kcm_cli.numeric.witness import witness_for

    kcm = compile_kcm(mech)
    nk = NumericKCM(kcm)
    w, found = witness_for(cond, mech, kcm, nk, seed=seed)
    assert found is not None, cond.id
    u, delta, lams = found
    s = nk.singular_values(u, delta)
    return kcm, (u, delta, lams), s / s[0]


@pytest.mark.slow
@pytest.mark.parametrize("six", ["watt2", "watt1"])
def test_corank2_of_a_multiloop_support_and_a_loop(six):
    from kcm_cli.numeric.witness import relative_residual

    mech = with_fourbar(LITERATURE / f"{six}.yaml")
    a = analyse(mech)
    pairs = [c for c in a.conditions if c.corank == 2 and "support-" in c.id
             and "F0" in c.support]
    assert len(pairs) == 1, [c.id for c in a.conditions]
    (c,) = pairs
    multi = next(x for x in a.conditions if x.corank == 1 and x.id.startswith("support-"))
    assert set(c.loops[0]) | set(c.loops[1]) == set(c.support)
    assert set(multi.support) in ({*c.loops[0]}, {*c.loops[1]})
    mu = 3 * len(mech.mobile_links) - 2 * len(mech.joints)
    assert c.codimension == mu + 2
    kcm, (u, delta, lams), rel = pair_witness(mech, c)
    assert rel[-2] < 1e-7 and rel[-1] < 1e-7  # two vanishing singular values
    assert rel[-3] > 1e-7  # and no more: corank exactly 2 there
    # both explicit (the pinned resultant of the Watt II, the two-force step and pinned
    # resultant of the Watt I: singular/elimination.py) with the four-bar's factors
    assert c.all_of is not None and c.system is None
    assert relative_residual(c.all_of, mech, delta) < 1e-6


def test_disjoint_pair_off_the_condition():
    """The symbolic pair is not satisfied by the file's (regular) design."""
    from kcm_cli.numeric.witness import relative_residual

    mech = with_fourbar(LITERATURE / "watt2.yaml")
    (c,) = [c for c in analyse(mech).conditions if c.corank == 2 and "support-" in c.id]
    design = np.array([float(p.value) for p in mech.parameters])
    assert relative_residual(c.all_of, mech, design) > 1e-3


# ------------------------------------------------------------------ corank-2 size, expand


def _corank2(mech, **kw):
    return [c for c in analyse(mech, **kw).conditions if c.corank == 2][0]


def test_corank2_all_of_keeps_the_pm_form_and_expand_multiplies_out():
    mech = load_mechanism(CATALOGUE / "3rrr.yaml")
    short = _corank2(mech)
    assert all(len(sympy.sstr(e)) <= EXPAND_BUDGET for e in short.all_of)
    rooted = [e for e in short.all_of if has_root(e)]
    assert len(rooted) == 1 and any("sign choices" in n for n in short.notes)
    long = _corank2(mech, expand=True)
    assert not any(has_root(e) for e in long.all_of)
    assert len(long.all_of) == len(short.all_of)
    k = short.all_of.index(rooted[0])
    rng = random.Random(3)
    ratios = []
    for _ in range(3):
        at = {p.symbol: (rng.uniform(0.5, 2.0) if not p.angle else rng.uniform(-3, 3))
              for p in mech.parameters}
        a, b = float(rooted[0].subs(at)), float(long.all_of[k].subs(at))
        ratios.append(b / a)
    # The same zero set: the multiplied-out product equals the product of the sign choices
    # up to one constant.
    assert max(ratios) - min(ratios) < 1e-9 * max(abs(r) for r in ratios)


def test_pairs_sharing_a_strut_reduce_to_the_loop_pair():
    """Watt II: the all-joints support shares the dyad A0-B-A with loop 1 (and C-D-C0 with
    loop 2); a combination of the two stresses cancels on the dyad and loads loop 2 (loop 1):
    both pairs are the loop pair {loop 1, loop 2}, listed once, not again."""
    mech = load_mechanism(LITERATURE / "watt2.yaml")
    a = analyse(mech)
    c2 = [c for c in a.conditions if c.corank == 2]
    assert [c.id for c in c2] == ["corank2-loop-J0-J1-J2-J3+loop-J3-J4-J5-J6"]
    assert any(n.startswith("2 pair(s) of supports sharing a chain carry") for n in a.notes)
    assert not any("not both loops" in n for n in a.notes)


def test_corank3_from_three_disjoint_supports():
    """Four independent four-bars on one ground (tests/strategies.py fourbar_grid): every
    three of the loops give a corank-3 condition (4 of them), all of their three sums; kcm's
    numeric search for three stresses (one per loop) finds a design where σ_3/σ_max < 1e-7,
    on all three conditions."""
    from strategies import fourbar_grid
    from kcm_cli.numeric.witness import relative_residual

    mech = load_mechanism_text(fourbar_grid(2, 2))
    a = analyse(mech)
    c3 = [c for c in a.conditions if c.corank == 3]
    assert len(c3) == 4
    c = c3[0]
    assert len(c.loops) == 3 and len(c.all_of) == 3
    kcm, (u, delta, lams), rel = pair_witness(mech, c, seed=1)
    assert rel[-3] < 1e-7 and rel[-4] > 1e-7  # three vanishing singular values, not four
    assert relative_residual(c.all_of, mech, delta) < 1e-6
