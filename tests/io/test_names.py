"""Issue 12: names that kcm echoes or compiles are safe.

- Parameter names that would shadow what kcm's generated code uses — sympy's reading of
  the JSON output back (`sympify(s, locals=names)` builds numbers with `Integer`, `Float`;
  factors print `Abs`, `atan2`), the numpy code `lambdify` writes (`array`, `sin`, ...),
  kcm's own symbols (`mu_1`, `lambda_J0_0`, `c_link`, `_lam0_1`) — are refused, located.
  Which names clash is found here by trying, not listed by hand.
- Names and descriptions hold printable characters only (no escape sequences, controls,
  bidi overrides, lone surrogates), and every message shows file content escaped.
"""
from __future__ import annotations

import builtins
import keyword
import math
import re
import warnings

import numpy
import pytest
import sympy

from clirun import LOCATED
from kcm_cli.io.loader import load_mechanism, load_mechanism_text
from kcm_cli.io.model import MechanismError
from kcm_cli.io.sections import RESERVED_NAMES, RESERVED_PREFIXES

PIN = ("parameters: {@: 1}\nlinks: [ground, bar]\nbase: ground\njoints:\n"
       "  - {type: R, links: [bar, ground], points: [[@, 0], [0, 0]]}\n")


def problems(text, filename="m.yaml"):
    try:
        load_mechanism_text(text, filename)
    except MechanismError as err:
        return err.problems
    return []


def reserved(name: str) -> bool:
    return name in RESERVED_NAMES or name.startswith(RESERVED_PREFIXES) or keyword.iskeyword(name)


@pytest.mark.parametrize("name, why", [
    ("array", "it would shadow a name of the generated numeric code"),
    ("Integer", "it would not read back from the JSON output"),
    ("Float", "it would not read back from the JSON output"),
    ("Rational", "it would not read back from the JSON output"),
    ("Abs", "it would not read back from the JSON output"),
    ("mu_1", "kcm's own symbols start with mu_"),
    ("c_bar", "kcm's own symbols start with c_"),
    ("_lam0_1", "kcm's own symbols start with _"),
])
def test_shadowing_names_are_refused_where_declared(name, why):
    found = problems(PIN.replace("@", name))
    assert found[0] == f"m.yaml:1:14: parameters.{name}: reserved name '{name}' ({why})"


def _breaks(name: str) -> bool:
    """Does a parameter called `name` break kcm's generated code or the JSON read-back?"""
    s, o = sympy.Symbol(name, real=True), sympy.Symbol("other_p", real=True)
    exprs = [sympy.sin(s) * o + sympy.Rational(1, 3), sympy.cos(s + o) ** 2 - 2.5 * s,
             sympy.sqrt(s ** 2 + 1) * sympy.Abs(o), sympy.atan2(o, s + 1),
             sympy.tan(o) / (1 + s ** 2), (s * o + 1) ** 3 - sympy.pi * s]
    ref = [complex(e.subs({s: 0.7, o: -1.3})) for e in exprs]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for cse in (False, True):
                f = sympy.lambdify([sympy.Matrix([s, o])], exprs, modules="numpy", cse=cse)
                got = numpy.asarray(f(numpy.array([0.7, -1.3])), float)
                g = sympy.lambdify([s, o], sympy.Matrix(exprs), modules="numpy", cse=cse)
                also = numpy.asarray(g(0.7, -1.3), float).ravel()  # prints array(...)
                if not (numpy.allclose(got, numpy.real(ref))
                        and numpy.allclose(also, numpy.real(ref))):
                    return True
            names = {name: s, "other_p": o}
            for e in exprs:
                if sympy.expand(sympy.sympify(str(e), locals=names) - e) != 0:
                    return True
    except Exception:  # noqa: BLE001 - any failure is a clash
        return True
    return False


IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
CANDIDATES = sorted(n for n in set(dir(numpy)) | set(dir(builtins)) | set(dir(sympy))
                    | set(dir(math)) | {f"x{i}" for i in range(5)}
                    if IDENT.fullmatch(n) and not keyword.iskeyword(n))


def test_every_clashing_name_is_reserved_sample():
    """The names known to clash, and a sample of harmless ones, tried (fast tier)."""
    for name in ["array", "Integer", "Float", "Abs", "abs", "arctan2", "atan2", "sqrt",
                 "sin", "cos", "tan", "pi"]:
        assert _breaks(name) and reserved(name), name
    for name in ["alpha", "beta", "l1", "gamma", "e", "x0", "mu1"]:
        assert not _breaks(name) and not reserved(name), name


@pytest.mark.slow
def test_every_clashing_name_is_reserved():
    """Every name of numpy, sympy, math and the builtins that breaks the generated code
    or the JSON read-back is refused by the loader."""
    clashing = [n for n in CANDIDATES if not n.startswith("_") and _breaks(n)]
    assert clashing and all(reserved(n) for n in clashing), [n for n in clashing if not reserved(n)]


@pytest.mark.parametrize("value, shown", [
    (r'"bad\ud800name"', r"\ud800"),
    (r'"X\e]52;c;cHduZWQ=\aY\e[8mZ"', r"\x1b"),
    (r'"a\x01b"', r"\x01"),
    (r'"left\u202eright"', r"\u202e"),
    (r'"two\nlines"', r"\x0a"),
])
def test_unprintable_names_are_refused_and_shown_escaped(value, shown):
    found = problems(f"name: {value}\n" + PIN.replace("@", "l"))
    assert len(found) == 1 and LOCATED.match(found[0]), found
    assert found[0].startswith("m.yaml:1:7: name: unprintable character " + shown)
    assert found[0].isprintable()


def test_descriptions_may_break_lines_but_not_hold_controls():
    ok = "description: \"one\\ntwo\\tthree\"\n" + PIN.replace("@", "l")
    assert load_mechanism_text(ok, "m.yaml").description == "one\ntwo\tthree"
    found = problems("description: \"a\\x1b[2Jb\"\n" + PIN.replace("@", "l"))
    assert found and "unprintable character \\x1b" in found[0] and found[0].isprintable()


def test_messages_escape_what_they_echo():
    found = problems("links: [ground, bar]\nbase: ground\njoints: []\nx\u0007y: 1\n")
    assert found and all(p.isprintable() for p in found), found


def test_a_file_name_that_is_not_utf8_is_shown_escaped(tmp_path):
    import os

    raw = os.fsencode(str(tmp_path)) + b"/m\xff.yaml"
    with open(raw, "w") as f:
        f.write("links: [ground, bar]\nbase: ground\njoints:\n"
                "  - {type: R, links: [bar, ground], points: [[1, 0], [0, 0]]}\n")
    mech = load_mechanism(os.fsdecode(raw))
    assert mech.name == "m\\xff" and mech.name.isprintable()
    assert mech.source.endswith("/m\\xff.yaml") and mech.source.isprintable()  # pages, JSON
    with open(raw, "a") as f:
        f.write("bad: 1\n")
    with pytest.raises(MechanismError) as err:
        load_mechanism(os.fsdecode(raw))
    assert "m\\xff.yaml:5:1: bad: unknown key 'bad'" in err.value.problems[0]
    err.value.problems[0].encode("utf-8")  # no lone surrogate left
