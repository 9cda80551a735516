"""The safe expression parser: the grammar, exact numbers, and the bounds on its work."""

import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from kcm_cli.io.expressions import (MAX_LENGTH, ExpressionError, UndeclaredSymbolError,
                                 parse_expression, parse_number)

a = sympy.Symbol("a", positive=True)
b = sympy.Symbol("b", real=True)
beta = sympy.Symbol("beta", real=True)
SYMBOLS = {"a": a, "b": b, "beta": beta}


def parse(text):
    return parse_expression(text, SYMBOLS)


@pytest.mark.parametrize("text, expected", [
    ("a + b", a + b),
    ("a^2", a**2),
    ("a**2", a**2),
    ("a + b^2", a + b**2),  # ^ binds tighter than +, as power should
    ("-a^2", -a**2),  # and tighter than unary minus
    ("2^-1", sympy.Rational(1, 2)),
    ("a ^ 2 ^ 2", a**4),  # right-associative
    ("(a + b) * (a - b)", (a + b) * (a - b)),
    ("+a", a),
    ("b*cos(beta)", b * sympy.cos(beta)),
    ("sin(a) + cos(b) + tan(beta) + sqrt(a)",
     sympy.sin(a) + sympy.cos(b) + sympy.tan(beta) + sympy.sqrt(a)),
    ("pi/2", sympy.pi / 2),
    ("  a  ", a),  # surrounding blanks are fine
    ("a\n+ b", a + b),  # so are the line breaks of a YAML block scalar
    ("a^(1/2)", sympy.sqrt(a)),
    ("a^0.5", sympy.sqrt(a)),
])
def test_grammar(text, expected):
    assert sympy.simplify(parse(text) - expected) == 0


@pytest.mark.parametrize("text, expected", [
    ("0.5", sympy.Rational(1, 2)),
    ("0.1 + 0.2", sympy.Rational(3, 10)),
    ("1.5e3", sympy.Integer(1500)),
    ("1e-3", sympy.Rational(1, 1000)),
    ("1_000", sympy.Integer(1000)),
    ("0.10000000000000000001", sympy.Rational(10**19 + 1, 10**20)),  # exact, as written
    ("3", sympy.Integer(3)),
])
def test_numbers_are_exact(text, expected):
    result = parse(text)
    assert result == expected
    assert isinstance(result, sympy.Rational)


def test_yaml_numbers():
    assert parse_expression(3, {}) == 3 and isinstance(parse_expression(3, {}), sympy.Integer)
    assert parse_expression(0.1, {}) == sympy.Rational(1, 10)  # not the binary double
    assert parse_number(0.1, "0.10") == sympy.Rational(1, 10)
    for bad in (True, False, float("nan"), float("inf"), -float("inf"), None, [1]):
        with pytest.raises(ExpressionError):
            parse_expression(bad, {})


def test_results_are_deterministic_and_exact():
    first = parse("0.3*a + 1/3")
    assert first == parse("0.3*a + 1/3")
    assert not first.atoms(sympy.Float)
    assert first == sympy.Rational(3, 10) * a + sympy.Rational(1, 3)


def test_declared_symbols_keep_their_assumptions():
    assert parse("a").is_positive
    assert parse("b").is_real


@pytest.mark.parametrize("text, message, col", [
    ("q + 1", "undeclared symbol 'q'", 0),
    ("a + q", "undeclared symbol 'q'", 4),
    ("E", "undeclared symbol 'E'", 0),  # no sympy constants by accident
    ("I", "undeclared symbol 'I'", 0),
])
def test_undeclared_symbols(text, message, col):
    with pytest.raises(UndeclaredSymbolError) as err:
        parse(text)
    assert err.value.message == message
    assert err.value.col_offset == col
    assert err.value.name == message.split("'")[1]


@pytest.mark.parametrize("text, message", [
    ("__import__('os').system('touch x')", "calls to '__import__' are not allowed"),
    ("a.real", "attribute access is not allowed"),
    ("a[0]", "subscripts are not allowed"),
    ("lambda: 1", "lambdas are not allowed"),
    ("(lambda: 1)()", "calls to 'lambda: 1' are not allowed"),
    ("'x'", "strings are not allowed"),
    ("a < b", "comparisons are not allowed"),
    ("a and b", "'and'/'or' are not allowed"),
    ("a if b else 1", "conditional expressions are not allowed"),
    ("[a]", "lists are not allowed"),
    ("(a, b)", "tuples are not allowed"),
    ("{a: 1}", "dicts are not allowed"),
    ("[x for x in a]", "comprehensions are not allowed"),
    ("exp(a)", "calls to 'exp' are not allowed"),
    ("eval('1')", "calls to 'eval' are not allowed"),
    ("sin(a, b)", "sin() takes exactly one argument"),
    ("sin()", "sin() takes exactly one argument"),
    ("sqrt(x=1)", "sqrt() takes exactly one argument"),
    ("sin", "'sin' is a function: call it with one argument"),
    ("a % b", "operator '%' is not allowed"),
    ("a // b", "operator '//' is not allowed"),
    ("a @ b", "operator '@' is not allowed"),
    ("a << 1", "operator '<<' is not allowed"),
    ("~a", "operator '~' is not allowed"),
    ("not a", "operator 'not' is not allowed"),
    ("1j", "complex numbers are not allowed"),
    ("True", "True is not allowed"),
    ("None", "None is not allowed"),
    ("(a := 1)", "assignments are not allowed"),
    ("1 +", "syntax error: invalid syntax"),
    ("", "empty expression"),
    ("   ", "empty expression"),
    ("α", "unexpected character 'α'"),
    ("1/0", "expression is not finite (division by zero?)"),
    ("a/(a - a)", "expression is not finite (division by zero?)"),
    ("tan(pi/2)", "expression is not finite (division by zero?)"),
    ("sqrt(-1)", "expression is not real (square root of a negative?)"),
    ("1e999", "not a finite number: inf"),
])
def test_refused(text, message):
    with pytest.raises(ExpressionError) as err:
        parse(text)
    assert err.value.message == message
    assert "\n" not in err.value.message


def test_error_offsets_point_into_the_text():
    with pytest.raises(ExpressionError) as err:
        parse("a^2 + b^2 + c")  # the ^ -> ** rewrite must not shift offsets
    assert err.value.col_offset == 12
    with pytest.raises(ExpressionError) as err:
        parse("a + b.real")
    assert err.value.col_offset == 4


def test_code_is_never_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for text in ("__import__('os').system('touch x')",
                 "(lambda: __import__('os').system('touch x'))()",
                 "[c for c in ().__class__.__bases__[0].__subclasses__()]",
                 "open('x', 'w')"):
        with pytest.raises(ExpressionError):
            parse(text)
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("text, message", [
    ("a" * (MAX_LENGTH + 1), "expression longer than 1000 characters"),
    ("-" * 60 + "1", "expression nested deeper than 50"),
    ("sin(" * 60 + "a" + ")" * 60, "expression nested deeper than 50"),
    ("+".join(["a"] * 60), "expression nested deeper than 50"),  # sums nest to the left
    ("(" * 300 + "a" + ")" * 300, "syntax error: too many nested parentheses"),
    ("1" * 31, "integer literal has more than 30 digits"),
    ("0." + "1" * 31, "number '0.1111111111111111111111111111111' has more than 30 digits"),
    ("a^17", "exponent 17 is too large (at most 16 and simple fractions)"),
    ("a^-17", "exponent -17 is too large (at most 16 and simple fractions)"),
    ("a^(1/17)", "exponent 1/17 is too large (at most 16 and simple fractions)"),
    ("a^b", "exponent must be an integer or a simple fraction"),
    ("a^sqrt(2)", "exponent must be an integer or a simple fraction"),
    ("a^pi", "exponent must be an integer or a simple fraction"),
    ("(a^16)^16", "power too large: degree 256 (at most 64)"),
    ("((9^16)^16)^16", "power too large: the number would be too big"),
    ("*".join(["a^16"] * 5), "power too large: degree 80 (at most 64)"),
])
def test_work_is_bounded(text, message):
    with pytest.raises(ExpressionError) as err:
        parse(text)
    assert err.value.message == message


def test_exponent_tower_is_refused_quickly():
    tower = "(" * 40 + "9" + "^16)" * 40  # 9^(16^40) if anyone computed it
    with pytest.raises(ExpressionError):
        parse(tower)


_ATOMS = st.sampled_from(["a", "b", "beta", "pi", "2", "0.5", "3"])
_TREES = st.recursive(
    _ATOMS,
    lambda inner: st.one_of(
        st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "^"]), inner).map(
            lambda t: f"({t[0]}){t[1]}({t[2]})" if t[1] != "^" else f"({t[0]})^2"),
        st.tuples(st.sampled_from(["sin", "cos", "sqrt", "-"]), inner).map(
            lambda t: f"{t[0]}({t[1]})")),
    max_leaves=8)


@settings(max_examples=60, deadline=None)
@given(_TREES)
def test_agrees_with_sympy_on_the_grammar(text):
    """On texts of the grammar, the result is what sympy itself would build."""
    try:
        ours = parse(text)
    except ExpressionError:
        return  # e.g. a division by zero: refused, not mis-parsed
    theirs = sympy.sympify(text, locals=dict(SYMBOLS), rational=True)  # trusted text
    assert sympy.simplify(ours - theirs) == 0


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=60))
def test_never_crashes(text):
    """Any text is an expression or an ExpressionError, never another exception."""
    try:
        parse(text)
    except ExpressionError:
        pass
