"""The safe expression parser for coordinates of the mechanism file (docs/format.md).

A coordinate is a YAML number or a string such as ``"b2*cos(beta)"``. Strings are parsed
with Python's ``ast`` into a tree that is *checked* against a tiny grammar and then *built*
into sympy by hand: nothing is ever evaluated as code (no ``eval``, no ``sympify`` of user
text), so ``__import__('os').system(...)`` is just a call that the grammar refuses.

The grammar: numbers, ``+ - * / ^ **``, unary ``-``/``+``, parentheses, ``pi``, the
one-argument calls ``sin cos tan sqrt``, and names that are declared parameters.

The work is bounded so that no input can make sympy hang or eat memory: the text length,
the tree depth, the digits of a number and the exponents of powers are all limited.
Numbers are exact (``0.5`` becomes ``1/2``), so results are deterministic.

>>> a = sympy.Symbol("a", positive=True)
>>> parse_expression("a^2/2 + 0.25", {"a": a})
a**2/2 + 1/4
"""
from __future__ import annotations

import ast
import math
import re
from typing import Dict, List, Optional, Tuple, Union

import sympy

MAX_LENGTH = 1000  # characters of an expression string
MAX_DEPTH = 50  # nesting of the syntax tree
MAX_DIGITS = 30  # digits of an integer literal, and of a decimal's numerator/denominator
MAX_EXPONENT = 16  # |exponent| of a power as written, and the largest denominator
MAX_DEGREE = 64  # |exponent| of any power in the result, after sympy combines powers
MAX_BITS = 512  # size of an exact number produced while building (about 154 digits)
MAX_TERMS = 200  # terms of the expression once multiplied out (`expanded_terms`); files
# of the catalogue and the literature have at most 2

FUNCTIONS = {"sin": sympy.sin, "cos": sympy.cos, "tan": sympy.tan, "sqrt": sympy.sqrt}
CONSTANTS = {"pi": sympy.pi}

_OPERATORS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**",
              ast.Mod: "%", ast.FloorDiv: "//", ast.MatMult: "@", ast.BitAnd: "&",
              ast.BitOr: "|", ast.BitXor: "^", ast.LShift: "<<", ast.RShift: ">>"}
_ALLOWED_BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)

# What to say about a node kind that the grammar has no place for.
_REFUSALS = {
    ast.Attribute: "attribute access is not allowed",
    ast.Subscript: "subscripts are not allowed",
    ast.Lambda: "lambdas are not allowed",
    ast.Compare: "comparisons are not allowed",
    ast.BoolOp: "'and'/'or' are not allowed",
    ast.IfExp: "conditional expressions are not allowed",
    ast.NamedExpr: "assignments are not allowed",
    ast.Starred: "starred expressions are not allowed",
    ast.JoinedStr: "strings are not allowed",
    ast.Tuple: "tuples are not allowed",
    ast.List: "lists are not allowed",
    ast.Set: "sets are not allowed",
    ast.Dict: "dicts are not allowed",
    ast.ListComp: "comprehensions are not allowed",
    ast.SetComp: "comprehensions are not allowed",
    ast.DictComp: "comprehensions are not allowed",
    ast.GeneratorExp: "comprehensions are not allowed",
}

_DECIMAL = re.compile(r"[-+]?(\d[\d_]*)?(\.[\d_]*)?([eE][-+]?\d+)?")

Number = Union[int, float]


class ExpressionError(ValueError):
    """A coordinate that is not an expression of the grammar.

    `col_offset` is the 0-based character offset of the offending part in the text, or
    None when the whole input is at fault (or it was not a string).
    """

    def __init__(self, message: str, col_offset: Optional[int] = None):
        super().__init__(message)
        self.message = message
        self.col_offset = col_offset


class UndeclaredSymbolError(ExpressionError):
    """A name that is neither a declared parameter nor one of the built-in names."""

    def __init__(self, name: str, col_offset: Optional[int] = None):
        super().__init__(f"undeclared symbol {name!r}", col_offset)
        self.name = name


def parse_expression(text: Union[str, Number], symbols: Dict[str, sympy.Symbol]) -> sympy.Expr:
    """The sympy expression of a coordinate: a number, or a string of the grammar above.

    `symbols` maps the declared parameter names to their sympy symbols; any other name is
    an `UndeclaredSymbolError`. Raises `ExpressionError` for anything outside the grammar.

    >>> parse_expression("2^-1 * sqrt(4)", {})
    1
    >>> parse_expression(0.1, {})
    1/10
    """
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise ExpressionError("expected a number or an expression")
    if not isinstance(text, str):
        return parse_number(text)
    return _Parser(text, symbols).parse()


def parse_number(value: Number, text: Optional[str] = None) -> sympy.Rational:
    """An exact sympy number for a YAML int or float (bool, NaN and infinities refused).

    A float becomes the exact rational of its decimal spelling: `text` as written in the
    file when given (``"0.10"``), else the shortest repr (``0.1`` gives 1/10, not the binary
    double), so the results do not depend on floating point.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ExpressionError("expected a number")
    if isinstance(value, int):
        if len(str(abs(value))) > MAX_DIGITS:
            raise ExpressionError(f"number has more than {MAX_DIGITS} digits")
        return sympy.Integer(value)
    if not math.isfinite(value):
        raise ExpressionError(f"not a finite number: {value!r}")
    spelled = text.strip() if text is not None else ""
    if not (spelled and _DECIMAL.fullmatch(spelled) and any(c.isdigit() for c in spelled)):
        spelled = repr(value)
    exact = sympy.Rational(spelled.replace("_", ""))
    if max(len(str(abs(exact.p))), len(str(exact.q))) > MAX_DIGITS:
        raise ExpressionError(f"number {spelled!r} has more than {MAX_DIGITS} digits")
    return exact


class _Parser:
    """One parse: source preparation, a grammar check, then the sympy build."""

    def __init__(self, text: str, symbols: Dict[str, sympy.Symbol]):
        self.original = text
        self.symbols = symbols

    def parse(self) -> sympy.Expr:
        tree = self._syntax_tree()
        self._check(tree)
        result = self._build(tree.body)
        self._check_result(result)
        return result

    # -- source to tree ---------------------------------------------------------------

    def _syntax_tree(self) -> ast.Expression:
        text = self.original
        if len(text) > MAX_LENGTH:
            raise ExpressionError(f"expression longer than {MAX_LENGTH} characters")
        for i, ch in enumerate(text):
            # ASCII only: then ast's byte offsets are character offsets, and no exotic
            # Unicode identifier can masquerade as a declared name.
            if not (" " <= ch <= "~" or ch in "\t\n\r"):
                raise ExpressionError(f"unexpected character {ch!r}", i)
        if not text.strip():
            raise ExpressionError("empty expression", 0)
        # A YAML block scalar may carry line breaks; they mean nothing in an expression,
        # and spaces keep every offset where it was.
        text = re.sub(r"[\t\n\r]", " ", text)
        lead = len(text) - len(text.lstrip())  # ast refuses leading blanks ("indent")
        # `^` means power: swap in `**` and remember where each new character came from,
        # so that offsets reported by ast point into the user's text.
        source: List[str] = []
        self._origin: List[int] = []
        for i, ch in enumerate(text[lead:], start=lead):
            piece = "**" if ch == "^" else ch
            source.append(piece)
            self._origin.extend([i] * len(piece))
        self._origin.append(len(text))
        self.source = "".join(source)
        try:
            tree = ast.parse(self.source, mode="eval")
        except SyntaxError as err:
            col = self._col((err.offset or 1) - 1) if err.lineno == 1 else None
            raise ExpressionError(f"syntax error: {err.msg}", col) from None
        except (ValueError, RecursionError, MemoryError):
            raise ExpressionError("expression too complex to parse") from None
        return tree

    def _col(self, offset: int) -> int:
        """The offset in the user's text of `offset` in the prepared source."""
        return self._origin[max(0, min(offset, len(self._origin) - 1))]

    def _at(self, node: ast.AST) -> int:
        return self._col(getattr(node, "col_offset", 0))

    # -- the grammar check --------------------------------------------------------------

    def _check(self, tree: ast.Expression) -> None:
        """Refuse the leftmost offending node, the innermost one where several start there.

        The walk is iterative and stops at MAX_DEPTH, so no tree can exhaust the stack.
        Leftmost-innermost names what a reader sees first: for
        ``__import__('os').system(...)`` that is the call to ``__import__``.
        """
        refusals: List[Tuple[int, int, int, ExpressionError]] = []
        stack = [(tree.body, 1)]
        while stack:
            node, depth = stack.pop()
            if depth > MAX_DEPTH:
                raise ExpressionError(f"expression nested deeper than {MAX_DEPTH}",
                                      self._at(node))
            col = self._at(node)
            refusal = self._refusal(node, col)
            if refusal is not None:
                refusals.append((col, -depth, len(refusals), refusal))
            for child in ast.iter_child_nodes(node):
                # A called name is judged by its Call; only expressions carry offsets.
                if isinstance(child, ast.expr) and not (
                        isinstance(node, ast.Call) and child is node.func
                        and isinstance(child, ast.Name)):
                    stack.append((child, depth + 1))
        if refusals:
            raise min(refusals, key=lambda r: r[:3])[3]

    def _refusal(self, node: ast.expr, col: int) -> Optional[ExpressionError]:
        """Why `node` has no place in the grammar, or None when it has one."""
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, _ALLOWED_BINOPS):
                return None
            why = f"operator {_OPERATORS.get(type(node.op), '?')!r} is not allowed"
        elif isinstance(node, ast.UnaryOp):
            if isinstance(node.op, (ast.USub, ast.UAdd)):
                return None
            why = f"operator {'not' if isinstance(node.op, ast.Not) else '~'!r} is not allowed"
        elif isinstance(node, ast.Constant):
            if isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
                return None
            if isinstance(node.value, complex):
                why = "complex numbers are not allowed"
            elif isinstance(node.value, (str, bytes)):
                why = "strings are not allowed"
            else:
                why = f"{node.value!r} is not allowed"
        elif isinstance(node, ast.Name):
            if node.id in FUNCTIONS:
                why = f"{node.id!r} is a function: call it with one argument"
            elif node.id in CONSTANTS or node.id in self.symbols:
                return None
            else:
                return UndeclaredSymbolError(node.id, col)
        elif isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name):
                why = f"calls to {shorten(ast.unparse(node.func), 30)!r} are not allowed"
            elif node.func.id not in FUNCTIONS:
                why = f"calls to {node.func.id!r} are not allowed"
            elif node.keywords or len(node.args) != 1 or isinstance(node.args[0], ast.Starred):
                why = f"{node.func.id}() takes exactly one argument"
            else:
                return None
        else:
            why = next((text for kind, text in _REFUSALS.items() if isinstance(node, kind)),
                       f"{type(node).__name__} is not allowed")
        return ExpressionError(why, col)

    # -- the build ------------------------------------------------------------------------

    def _build(self, node: ast.expr) -> sympy.Expr:
        """The sympy value of a checked tree (recursion bounded by MAX_DEPTH)."""
        if isinstance(node, ast.Constant):
            return self._literal(node)
        if isinstance(node, ast.Name):
            return CONSTANTS[node.id] if node.id in CONSTANTS else self.symbols[node.id]
        if isinstance(node, ast.UnaryOp):
            operand = self._build(node.operand)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.Call):
            return FUNCTIONS[node.func.id](self._build(node.args[0]))
        assert isinstance(node, ast.BinOp)
        left = self._build(node.left)
        if isinstance(node.op, ast.Pow):
            return self._power(left, node)
        right = self._build(node.right)
        if isinstance(node.op, ast.Add):
            result = left + right
        elif isinstance(node.op, ast.Sub):
            result = left - right
        elif isinstance(node.op, ast.Mult):
            result = left * right
        else:
            result = left / right
        self._check_size(result, node)
        return result

    def _literal(self, node: ast.Constant) -> sympy.Rational:
        # The literal as spelled, so "0.10000000000000000001" stays exact.
        spelled = ast.get_source_segment(self.source, node) or repr(node.value)
        if isinstance(node.value, int):
            if len(spelled.replace("_", "")) > MAX_DIGITS:
                raise ExpressionError(f"integer literal has more than {MAX_DIGITS} digits",
                                      self._at(node))
        try:
            return parse_number(node.value, spelled)
        except ExpressionError as err:
            raise ExpressionError(err.message, self._at(node)) from None

    def _power(self, base: sympy.Expr, node: ast.BinOp) -> sympy.Expr:
        """``base ** exponent`` for a small rational exponent, refused before sympy works."""
        exponent = self._build(node.right)
        where = self._at(node.right)
        if not exponent.is_Rational:
            raise ExpressionError("exponent must be an integer or a simple fraction", where)
        if abs(exponent) > MAX_EXPONENT or exponent.q > MAX_EXPONENT:
            raise ExpressionError(f"exponent {exponent} is too large "
                                  f"(at most {MAX_EXPONENT} and simple fractions)", where)
        # sympy multiplies exponents of nested powers and raises numbers exactly, so
        # ((9^16)^16)^16... would be astronomically large: estimate before asking it.
        degree = max([abs(e) for e in _exponents(base)] + [1])
        if degree * abs(exponent) > MAX_DEGREE:
            raise ExpressionError(f"power too large: degree {degree * abs(exponent)} "
                                  f"(at most {MAX_DEGREE})", self._at(node))
        bits = max([_bits(n) for n in base.atoms(sympy.Rational)] + [1])
        if bits * abs(exponent.p) > MAX_BITS:
            raise ExpressionError("power too large: the number would be too big",
                                  self._at(node))
        result = base ** exponent
        self._check_size(result, node)
        return result

    def _check_size(self, result: sympy.Expr, node: ast.AST) -> None:
        for n in result.atoms(sympy.Rational):
            if _bits(n) > MAX_BITS:
                raise ExpressionError("number too big", self._at(node))

    def _check_result(self, result: sympy.Expr) -> None:
        if result.has(sympy.zoo, sympy.oo, -sympy.oo, sympy.nan):
            raise ExpressionError("expression is not finite (division by zero?)", 0)
        # (-8)^(1/3) is sympy's principal root 2*(-1)^(1/3), complex without an explicit I.
        if result.has(sympy.I) or any(p.base.is_negative and not p.exp.is_integer
                                      for p in result.atoms(sympy.Pow)):
            raise ExpressionError("expression is not real (square root of a negative?)", 0)
        for e in _exponents(result):
            if abs(e) > MAX_DEGREE:
                raise ExpressionError(f"power too large: degree {abs(e)} "
                                      f"(at most {MAX_DEGREE})", 0)
        terms = expanded_terms(result)
        if terms > MAX_TERMS:
            raise ExpressionError(f"too large once multiplied out: about {_round(terms)} "
                                  f"terms (at most {MAX_TERMS})", 0)


def expanded_terms(expr: sympy.Expr, cap: int = 10 ** 12) -> int:
    """An upper bound on the number of terms of `expr` multiplied out (sympy's `expand`),
    found without expanding: a sum adds its terms' counts, a product multiplies them, a
    power (b)^k of a sum of n terms has at most C(n + k − 1, k). The arguments of sin, cos,
    sqrt and of negative or fractional powers stay one term here but are bounded too (the
    largest count anywhere in the tree is returned). Capped at `cap`.

    >>> a, b, c = sympy.symbols("a b c")
    >>> expanded_terms((a + b + c) ** 2), expanded_terms((a + b) * (a + c) + sympy.sin(a + b))
    (6, 5)
    """
    worst = [1]

    def count(e) -> int:
        if e.is_Atom:
            n = 1
        elif e.is_Add:
            n = min(cap, sum(count(a) for a in e.args))
        elif e.is_Mul:
            n = 1
            for a in e.args:
                n = min(cap, n * count(a))
        elif e.is_Pow and e.exp.is_Integer and e.exp > 0:
            base = count(e.base)
            n = min(cap, math.comb(base + int(e.exp) - 1, int(e.exp)) if base > 1 else 1)
        else:  # a function, or a power that expand leaves alone: its inside still counts
            for a in e.args:
                count(a)
            n = 1
        worst[0] = max(worst[0], n)
        return n

    count(sympy.sympify(expr))
    return worst[0]


def _round(n: int) -> str:
    return str(n) if n < 10 ** 6 else f"{n:.1e}"


def _exponents(expr: sympy.Expr) -> List[sympy.Rational]:
    return [p.exp for p in expr.atoms(sympy.Pow) if p.exp.is_Rational]


def _bits(n: sympy.Rational) -> int:
    return max(int(n.p).bit_length(), int(n.q).bit_length())


def shorten(text: str, limit: int) -> str:
    """`text` on one line, at most `limit` characters (an ellipsis marks a cut)."""
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."
