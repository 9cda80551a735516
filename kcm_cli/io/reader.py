"""Typed reads of composed YAML nodes, each bad node one located problem.

`NodeReader` is what the loader's sections read the file with: a mapping with its allowed
keys, a list of a given length, a string, a boolean, a name, an exact number, a coordinate
(a number or a safe expression over the parameters, `expressions.py`). Every read that
fails records ``FILE:LINE:COL: path: message`` and returns None, so a whole file is
checked before anything is raised (STYLE.md §5).
"""
from __future__ import annotations

import json
import math
import re
from typing import Dict, List, Optional, Tuple, Union

import sympy

from kcm_cli.io.expressions import (ExpressionError, UndeclaredSymbolError, expanded_terms,
                                    parse_expression, parse_number, shorten)
from kcm_cli.io.model import Where
from kcm_cli.io.yamlcompose import (KNOWN_TAGS, Node, ScalarNode, is_merge_key, kind,
                                    short_tag, yaml_bool, yaml_float, yaml_int)

# sympy needs up to ~0.3 ms per character of an adversarial expression: bound the total.
MAX_EXPRESSION_CHARS = 10_000
# What the later stages multiply out: the terms of every coordinate, summed over uses.
MAX_EXPRESSION_TERMS = 2_000

IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

MAX_TEXT = 10_000  # characters of a name or description

Problem = Tuple[int, int, int, str]  # line, column, order found, the text


def escape_char(c: str) -> str:
    """One character as an escape a terminal shows literally: ``\\x1b``, ``\\ud800``."""
    n = ord(c)
    if 0xDC80 <= n <= 0xDCFF:  # a byte that was not UTF-8 (surrogateescape): the byte
        return f"\\x{n - 0xDC00:02x}"
    return f"\\x{n:02x}" if n < 0x100 else f"\\u{n:04x}" if n < 0x10000 else f"\\U{n:08x}"


def printable(text: str) -> str:
    """`text` with every unprintable character escaped (`escape_char`): safe to echo on a
    terminal, in a file, or through a strict UTF-8 encoder."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() or c == " " else escape_char(c) for c in text)


def join(path: str, key: str) -> str:
    """`path.key`, or `path["key"]` for a key that is not an identifier.

    The quoted form is a JSON string with spaces escaped too, so that a path never holds
    whitespace or ": " and a problem line stays easy to split.
    """
    if IDENTIFIER.fullmatch(key):
        return f"{path}.{key}" if path else key
    quoted = json.dumps(key if len(key) <= 40 else key[:37] + "...").replace(" ", "\\u0020")
    return f"{path}[{quoted}]"


class NodeReader:
    """Reads nodes of one file and collects the problems found, in file order.

    `placed` lists the coordinates that depend on parameters (node, path, expression),
    for the check at the file's values once every section has been read.
    """

    def __init__(self, filename: str):
        self.filename = filename
        self.problems: List[Problem] = []
        self.placed: List[Tuple[Node, str, sympy.Expr]] = []
        self._coordinates: Dict[int, Union[sympy.Expr, str]] = {}  # aliases parse once
        self._expression_chars = 0
        self._expression_terms = 0
        self._over_budget = False

    # -- problems ------------------------------------------------------------------------

    def add(self, node_or_mark, path: str, message: str) -> None:
        mark = getattr(node_or_mark, "start_mark", node_or_mark)
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        # One line each, whatever the file holds (CLI and CI read them line by line).
        path, message = " ".join((path or "$").split()), " ".join(message.split())
        text = printable(f"{self.filename}:{line}:{col}: {path}: {message}")
        self.problems.append((line, col, len(self.problems), text))

    def sorted_problems(self) -> List[str]:
        return [p[3] for p in sorted(self.problems)]

    def where(self, node: Node) -> Where:
        return Where(self.filename, node.start_mark.line + 1, node.start_mark.column + 1)

    def expected(self, node: Node, path: str, what: str) -> None:
        """Report that `node` is not `what`; an unknown YAML tag is named as the cause."""
        if node.tag in KNOWN_TAGS:
            self.add(node, path, f"expected {what}")
        else:
            self.add(node, path, f"unsupported tag '{short_tag(node.tag)}'")

    # -- shapes --------------------------------------------------------------------------

    def mapping(self, node: Node, path: str, allowed: Tuple[str, ...],
                duplicate: str = "duplicate key") -> Optional[Dict[str, Tuple[Node, Node]]]:
        """The items of a mapping node by key text; unknown and repeated keys reported."""
        if kind(node) != "map":
            self.expected(node, path, "a mapping")
            return None
        items: Dict[str, Tuple[Node, Node]] = {}
        for key, value in node.value:
            if not isinstance(key, ScalarNode):
                self.add(key, path, "expected a string key")
                continue
            name = key.value
            if is_merge_key(key):
                self.add(key, path, "merge keys ('<<') are not supported")
                continue
            if name in items:
                self.add(key, join(path, name), f"{duplicate} {name!r}")
                continue
            items[name] = (key, value)
            if allowed and name not in allowed:
                self.add(key, join(path, name), f"unknown key {shorten(name, 40)!r}")
        return items

    def require(self, items, key: str, node: Node, path: str) -> Optional[Node]:
        if key not in items:
            self.add(node, join(path, key), f"missing key {key!r}")
            return None
        return items[key][1]

    def sequence(self, node: Node, path: str, length: Optional[int] = None
                 ) -> Optional[List[Node]]:
        if kind(node) != "seq":
            self.expected(node, path, "a list")
            return None
        if length is not None and len(node.value) != length:
            self.add(node, path, f"expected {length} items, got {len(node.value)}")
            return None
        return list(node.value)

    # -- scalars -------------------------------------------------------------------------

    def string(self, node: Node, path: str) -> Optional[str]:
        if kind(node) != "str":
            self.expected(node, path, "a string")
            return None
        return node.value

    def text(self, node: Node, path: str, multiline: bool = False) -> Optional[str]:
        """A string that kcm echoes (a name, a description): printable characters only, so
        nothing from the file can drive a terminal (escape sequences), break an SVG or
        HTML page (control characters) or an encoder (lone surrogates). Line breaks and
        tabs are allowed where `multiline`; at most MAX_TEXT characters."""
        value = self.string(node, path)
        if value is None:
            return None
        allowed = "\n\t" if multiline else ""
        bad = next((c for c in value if not (c.isprintable() or c in allowed)), None)
        if bad is not None:
            self.add(node, path, f"unprintable character {escape_char(bad)} "
                                 f"(control, format or surrogate characters are refused)")
            return None
        if len(value) > MAX_TEXT:
            self.add(node, path, f"longer than {MAX_TEXT} characters")
            return None
        return value

    def boolean(self, node: Node, path: str) -> Optional[bool]:
        if kind(node) != "bool":
            self.expected(node, path, "a boolean (true or false)")
            return None
        return yaml_bool(node)

    def name(self, node: Node, path: str) -> Optional[str]:
        """An identifier (a YAML string: `true` or `1` are not names)."""
        if not isinstance(node, ScalarNode):
            self.expected(node, path, "a name")
            return None
        if kind(node) != "str" or not IDENTIFIER.fullmatch(node.value):
            self.add(node, path, f"not an identifier: '{shorten(node.value, 40)}'")
            return None
        return node.value

    def number(self, node: Node, path: str) -> Optional[sympy.Rational]:
        """An exact YAML int or float (bool, NaN and infinities are not numbers here)."""
        k = kind(node)
        if k not in ("int", "float"):
            if isinstance(node, ScalarNode) and k in ("str", "bool", "null", "timestamp"):
                self.add(node, path, f"non-numeric value '{shorten(node.value, 40)}'")
            else:
                self.expected(node, path, "a number")
            return None
        try:
            return _exact(node)
        except ExpressionError as err:
            self.add(node, path, err.message)
            return None

    # -- coordinates ---------------------------------------------------------------------

    def coordinate(self, node: Node, path: str, symbols) -> Optional[sympy.Expr]:
        """A number or an expression over the declared parameters (expressions.py).

        The budgets count every use: an expression reused through a YAML alias is parsed
        once but charged its characters and terms each time (what later stages work on
        is the file with its aliases expanded)."""
        if kind(node) == "str" and not self._charge(node, path, len(node.value), 0):
            return None
        if id(node) not in self._coordinates:
            self._coordinates[id(node)] = self._parse_coordinate(node, symbols)
        result = self._coordinates[id(node)]
        if isinstance(result, str):
            if result:
                self.add(node, path, result)
            return None
        if kind(node) == "str" and not self._charge(node, path, 0, expanded_terms(result)):
            return None
        if result.free_symbols:
            self.placed.append((node, path, result))
        return result

    def _charge(self, node: Node, path: str, chars: int, terms: int) -> bool:
        """Spend `chars` and `terms` of the file's expression budgets; False (reported at
        the first node over a budget only) when a budget is spent."""
        if self._over_budget:
            return False
        self._expression_chars += chars
        self._expression_terms += terms
        if self._expression_chars > MAX_EXPRESSION_CHARS:
            why = f"the expressions total more than {MAX_EXPRESSION_CHARS} characters"
        elif self._expression_terms > MAX_EXPRESSION_TERMS:
            why = (f"the expressions total more than {MAX_EXPRESSION_TERMS} terms once "
                   "multiplied out")
        else:
            return True
        self._over_budget = True
        self.add(node, path, f"refused: {why} (YAML aliases counted each time used)")
        return False

    def _parse_coordinate(self, node: Node, symbols) -> Union[sympy.Expr, str]:
        """The coordinate, or the problem with it as text."""
        k = kind(node)
        try:
            if k in ("int", "float"):
                return _exact(node)
            if k == "str":
                return parse_expression(node.value, symbols)
        except UndeclaredSymbolError as err:
            return err.message
        except ExpressionError as err:
            if k != "str":
                return err.message
            return f"invalid expression '{shorten(node.value, 40)}': {err.message}"
        if node.tag in KNOWN_TAGS:
            return "expected a number or an expression"
        return f"unsupported tag '{short_tag(node.tag)}'"

    def vector(self, node: Node, path: str, symbols) -> Optional[Tuple[sympy.Expr, sympy.Expr]]:
        """`[x, y]` in a link's frame."""
        items = self.sequence(node, path, 2)
        if items is None:
            return None
        x, y = (self.coordinate(c, f"{path}[{i}]", symbols) for i, c in enumerate(items))
        return None if x is None or y is None else (x, y)

    def pair(self, node: Node, path: str, symbols):
        """`[v+, v-]`: a vector in each link's frame (points or directions)."""
        items = self.sequence(node, path, 2)
        if items is None:
            return None
        vectors = [self.vector(v, f"{path}[{i}]", symbols) for i, v in enumerate(items)]
        return None if None in vectors else (vectors[0], vectors[1])


def _exact(node: ScalarNode) -> sympy.Rational:
    """A YAML int or float as an exact rational (0.1 is 1/10, as written)."""
    if len(node.value) > 64:  # before int(): Python refuses >4300 digits, slowly
        raise ExpressionError(f"number '{shorten(node.value, 40)}' is too long")
    if kind(node) == "int":
        return parse_number(yaml_int(node))
    value = yaml_float(node)
    if not math.isfinite(value):
        raise ExpressionError(f"not a finite number: '{node.value}'")
    return parse_number(value, node.value)
