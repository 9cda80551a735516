"""Issue 9 item 6: reporters print each expression object once per document
(`kcm_cli.io.printing.shared`), without changing a character of what they print."""
from __future__ import annotations

import sympy

from kcm_cli.io import printing
from kcm_cli.io.printing import ordered_sstr, shared, sstr


def test_memo_prints_what_sympy_prints_and_only_inside_the_block(monkeypatch):
    x, a, b = sympy.symbols("x a b")
    e = sympy.expand((x + a - 2 * b) ** 3)
    calls = []
    real = sympy.sstr
    monkeypatch.setattr(printing.sympy, "sstr", lambda v: calls.append(v) or real(v))
    with shared():
        first = [sstr(e) for _ in range(5)]
        assert first == [real(e)] * 5
        n = len(calls)
        assert n == 1
        with shared():  # nested: the outer memo
            assert sstr(e) == real(e) and len(calls) == n
    assert printing._MEMO.get() is None
    sstr(e)
    sstr(e)
    assert len(calls) == n + 2  # outside a block: printed every time


def test_memo_is_by_identity_not_by_equality():
    # Objects sympy calls equal (or that hash alike) print as they are: 1 and 1.0.
    x = sympy.Symbol("x")
    objects = [x + 1, x + sympy.Float(1.0), sympy.Integer(1), sympy.Float(1.0),
               sympy.Float(1.0, 30), sympy.Rational(1, 1)]
    with shared():
        printed = [sstr(o) for o in objects] + [sstr(o) for o in objects[::-1]]
        assert sstr("l1") == "l1"
    assert printed == [sympy.sstr(o) for o in objects + objects[::-1]]
    assert printed[0] != printed[1] and printed[2] != printed[3] != printed[4]


def test_ordered_sstr_memo_keys_on_the_order():
    d0, d3, l1 = sympy.symbols("d0 d3 l1", positive=True)
    e = d0 - d3 + l1
    plain = [ordered_sstr(e, o) for o in (("d0", "l1", "d3"), ("d3", "l1", "d0"), ())]
    with shared():
        memo = [ordered_sstr(e, o) for o in (("d0", "l1", "d3"), ("d3", "l1", "d0"), ())] * 2
    assert memo == plain * 2
    assert plain[0] == "d0 + l1 - d3" and plain[1] == "-d3 + l1 + d0"
