"""Issue 9, scale: conditions found by structure (supports, counting, statics), growing like
the answer; radical arms kept in their ± form.

- Chains of m four-bar loops (tests/literature/generate.py `fourbar_chain`, a generalised
  Watt II): the codimension-1 conditions are exactly the m + m(m−1)/2 supports the literature
  facts list (`fourbar_chain_components`, verified by the oracle), no more.
- tests/strategies.py `chained_fourbars(m)`: m + m(m−1)/2 corank-1 conditions as well.
- The 6R loop with bent arms: the ± form with square roots, never a multiplied-out factor
  beyond the budget; its factors vanish at a design the independent oracle constructs with a
  self-stress on the loop, and not at the file's (regular) design.
- A 7R loop with links off the x axis honours the time budget (exit as PartialAnalysis).
- `kcm grashof --expand` multiplies the bent 6R's ± form out (slow): the product of its
  polynomials is the product of every sign choice at random designs.
"""
from __future__ import annotations

import sys

import numpy as np
import pytest
import sympy

from kcm_cli.deadline import Deadline
from kcm_cli.io.loader import load_mechanism_text
from kcm_cli.singular.analyse import PartialAnalysis, analyse
from kcm_cli.singular.factors import EXPAND_BUDGET, has_root

from paths import LITERATURE

sys.path.insert(0, str(LITERATURE))
sys.path.insert(0, str(LITERATURE.parent / "oracle"))
sys.path.insert(0, str(LITERATURE.parent))

import generate  # noqa: E402
from strategies import chained_fourbars  # noqa: E402


def codim1(mech, a):
    mu = len(mech.mobile_links) * 3 - 2 * len(mech.joints)
    return [c for c in a.conditions if c.corank == 1 and c.codimension == mu + 1]


@pytest.mark.parametrize("m", [1, 2, 3])
def test_fourbar_chain_supports_are_the_facts(m):
    mech = load_mechanism_text(generate.fourbar_chain(m))
    a = analyse(mech)
    got = {frozenset(c.support) for c in codim1(mech, a)}
    expected = {frozenset(s) for s in generate.fourbar_chain_components(m)}
    assert got == expected
    assert len(got) == m + m * (m - 1) // 2


@pytest.mark.parametrize("m", [3, 5])
def test_chained_fourbars_count(m):
    mech = load_mechanism_text(chained_fourbars(m))
    a = analyse(mech)
    assert len([c for c in a.conditions if c.corank == 1]) == m + m * (m - 1) // 2
    assert len(codim1(mech, a)) == m + m * (m - 1) // 2


@pytest.mark.parametrize("r", [4, 6])
def test_bent_6r_compact_radicals(r):
    import cases

    name = f"gen:bent:{r}"
    mech = load_mechanism_text(generate.bent_6r(r))
    (c,) = analyse(mech).conditions
    assert c.compact.count("sqrt(") == r
    assert all(has_root(f) for f in c.factors)
    assert max(len(sympy.sstr(f)) for f in c.factors) <= EXPAND_BUDGET
    k = cases.construction_support(name, tuple(f"J{i}" for i in range(6)))
    assert k is not None
    on = {p.symbol: k.design[p.name] for p in mech.parameters}
    assert min(abs(float(f.subs(on))) for f in c.factors) < 1e-9
    off = {p.symbol: cases.file_design(name)[p.name] for p in mech.parameters}
    assert min(abs(float(f.subs(off))) for f in c.factors) > 1e-3


def test_seven_r_off_axis_honours_the_deadline():
    joints = "\n".join(f"  - {{name: J{i}, type: R, links: [b{i % 7}, b{i - 1}], "
                       f"points: [[0, 0], [{i}, 1]]}}" for i in range(1, 8))
    mech = load_mechanism_text("name: 7R\nlinks: [b0, b1, b2, b3, b4, b5, b6]\nbase: b0\n"
                               "joints:\n" + joints + "\n")
    with pytest.raises(PartialAnalysis) as e:
        analyse(mech, deadline=Deadline(1e-9))  # already out of time: the first check
    assert not e.value.analysis.complete
    # With time, every sign choice is a non-zero number: no singular design.
    a = analyse(mech)
    assert not a.conditions and any("never loaded" in n for n in a.notes)


def _kcm_json(capsys, tmp_path, text, *args):
    import json

    from kcm_cli import cli

    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(SystemExit) as e:
        cli.main(["grashof", str(path), "--format", "json", *args])
    out, err = capsys.readouterr()
    assert e.value.code == 0, err
    return json.loads(out)["conditions"]


def _values(mech, factors, at):
    """The JSON factors (Python syntax) at a design, as floats: evaluated as written."""
    import math

    env = {"__builtins__": {}, "sqrt": math.sqrt, "cos": math.cos, "sin": math.sin,
           **{p.name: at[p.symbol] for p in mech.parameters}}
    return [float(eval(f, env)) for f in factors]  # noqa: S307 (kcm's own output)


@pytest.mark.slow
def test_expand_multiplies_out_the_bent_6r(capsys, tmp_path):
    """Three bent arms: the factors are over the budget, so kept in the ± form (31 sign
    choices, each root positive, the all-plus one dropped); `--expand` gives polynomials
    (no root), and their product equals the product of every sign choice (the ± factors and
    the dropped one) at random designs, up to one constant."""
    import random

    text = generate.bent_6r(3)
    mech = load_mechanism_text(text)
    (pm,) = _kcm_json(capsys, tmp_path, text)
    (ex,) = _kcm_json(capsys, tmp_path, text, "--expand")
    assert all("sqrt" in f for f in pm["factors"]) and len(pm["factors"]) == 31
    assert not any("sqrt" in f for f in ex["factors"])
    assert max(len(f) for f in ex["factors"]) > EXPAND_BUDGET  # beyond the budget: on request
    every = pm["factors"] + [d["factor"] for d in pm["dropped"]]
    assert len(every) == 32 and len(ex["factors"]) == 4
    rng = random.Random(7)
    ratios = []
    for _ in range(3):
        at = {p.symbol: rng.uniform(0.5, 2.0) for p in mech.parameters}
        a = np.prod(_values(mech, every, at))
        b = np.prod(_values(mech, ex["factors"], at))
        ratios.append(b / a)
    assert max(abs(r - ratios[0]) for r in ratios) < 1e-8 * abs(ratios[0])
    assert abs(abs(ratios[0]) - 1) < 1e-8  # no content divided out: the same product


def test_expand_is_accepted_and_changes_nothing_without_roots(capsys, tmp_path):
    """On a loop without square-root arms `--expand` gives the same factors."""
    text = generate.bent_6r(0)
    assert _kcm_json(capsys, tmp_path, text, "--expand") == _kcm_json(capsys, tmp_path, text)


def test_chain_work_is_shared_between_supports_and_changes_nothing():
    """Issue 9 item 6 (share work between supports): with one `ChainCache` for all supports
    of a chain of four loops, every multi-loop condition equals the one built with a fresh
    cache per support, and each chain's piece is made once (not once per support)."""
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.singular.chains import ChainCache
    from kcm_cli.singular.components import multi_condition
    from kcm_cli.singular.supports import search_supports, walk_loop

    mech = load_mechanism_text(chained_fourbars(4))
    kcm = compile_kcm(mech)
    multi = [s for s in search_supports(mech).candidates if walk_loop(s, mech.base) is None]
    assert len(multi) >= 3
    shared = ChainCache()
    for s in multi:
        alone, _ = multi_condition(mech, kcm, s, None, ChainCache())
        together, _ = multi_condition(mech, kcm, s, None, shared)
        assert together == alone
    pieces = [k for k in shared._values if k[0] == "piece"]
    chains = {c for s in multi for c in s.chains}
    assert len(pieces) == len(chains) < sum(len(s.chains) for s in multi)
    worlds = [k for k in shared._values if k[0] == "world"]
    assert worlds, "the chains' world points were not cached"


def test_chain_cache_does_not_store_a_failed_value():
    from kcm_cli.singular.chains import ChainCache

    cache = ChainCache()

    def boom():
        raise RuntimeError("out of time")

    with pytest.raises(RuntimeError):
        cache.get("k", boom)
    assert cache.get("k", lambda: 1) == 1
    assert cache.get("k", lambda: 2) == 1
