"""Reading a mechanism file (FORMAT.md) into a validated `Mechanism`.

This is the only module that imports yaml. The file is *composed* into YAML nodes with
PyYAML's safe machinery, never constructed into Python objects, so every node keeps its
line and column and nothing in the file can run code. Hostile input is refused early and
with bounded memory: the file size is checked before reading, and while composing, the
nesting depth, the number of nodes and the size that aliases expand to are all limited
(a "billion laughs" is a few dozen nodes until something walks it).

Validation collects every problem and then raises one `MechanismError`, each problem one
line ``FILE:LINE:COL: path: message``. The path names the offending node
(``joints[2].links``, ``parameters.d0.value``); for a missing key it is the key's path,
at the position of the mapping that lacks it; ``$`` is the whole document.
"""
from __future__ import annotations

import json
import keyword
import math
import os
import re
from pathlib import Path
from typing import Dict, List, Optional, Tuple, Union

import sympy
import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from kcm_cli.io.expressions import (ExpressionError, UndeclaredSymbolError, parse_expression,
                          parse_number, shorten)
from kcm_cli.io.model import Joint, JointType, Link, Mechanism, MechanismError, Parameter, Where

# A mechanism file is a few kilobytes; PyYAML's pure-Python scanner needs about 0.5 s for
# 256 KiB of anything, so that is the limit (generous, and still quick to refuse).
MAX_BYTES = 256 * 1024
MAX_DEPTH = 20  # nesting of collections; the format needs 6
MAX_NODES = 20_000  # nodes composed (a 3-RPR file has about 200)
MAX_EXPANDED = 50_000  # nodes reachable from the root, aliases counted each time used
MAX_ALIASES = 1_000
# sympy needs up to ~0.3 ms per character of an adversarial expression: bound the total.
MAX_EXPRESSION_CHARS = 10_000
# The size budget of a mechanism (the catalogue's largest has 9 joints): beyond it the
# symbolic commands could not finish in any reasonable budget, so the file is refused at once.
MAX_LINKS = 200
MAX_JOINTS = 200

TOP_KEYS = ("name", "description", "parameters", "links", "base", "joints")
REQUIRED_TOP_KEYS = ("links", "base", "joints")
PARAMETER_KEYS = ("value", "positive", "nonzero", "angle")
LINK_KEYS = ("name", "description")
JOINT_KEYS = ("name", "type", "links", "points", "directions")

IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
# Names that would clash with the expression grammar, sympy's reading of the JSON output
# (FORMAT.md) or the pose and multiplier symbols the compiler creates.
RESERVED_NAMES = frozenset({"pi", "sin", "cos", "tan", "sqrt", "E", "I", "oo", "zoo", "nan"})
RESERVED_PREFIXES = ("theta_", "x_", "y_", "eps_", "lambda_")

_TAG = "tag:yaml.org,2002:"
_SEQ, _MAP = _TAG + "seq", _TAG + "map"
_KNOWN_TAGS = frozenset(_TAG + t for t in (
    "str", "int", "float", "bool", "null", "seq", "map", "timestamp", "binary", "merge",
    "set", "omap", "pairs"))

Problem = Tuple[int, int, int, str]  # line, column, order found, the text


def load_mechanism(path: Union[str, os.PathLike]) -> Mechanism:
    """The mechanism of the YAML file at `path`; raises `MechanismError` on bad input.

    The size is checked before reading and at most MAX_BYTES + 1 bytes are read, so a huge
    file (or a device that never ends) is refused at once.
    """
    filename = os.fspath(path)
    try:
        if os.stat(filename).st_size > MAX_BYTES:
            _fail(filename, f"file too large (the limit is {MAX_BYTES} bytes)")
        with open(filename, "rb") as stream:
            data = stream.read(MAX_BYTES + 1)
    except OSError as err:
        _fail(filename, f"cannot read file: {err.strerror or err}")
    return load_mechanism_text(data, filename)


def load_mechanism_text(text: Union[str, bytes], filename: str = "<string>") -> Mechanism:
    """The mechanism of YAML `text` (str, or UTF-8 bytes), `filename` used in messages.

    >>> m = load_mechanism_text("links: [ground, bar]\\nbase: ground\\njoints:\\n"
    ...     "  - {type: R, links: [bar, ground], points: [[0, 0], [0, 0]]}\\n", "pin.yaml")
    >>> m.name, m.mobile_links, m.joints[0].name
    ('pin', ('bar',), 'J0')
    """
    if len(text) > MAX_BYTES:
        _fail(filename, f"file too large (the limit is {MAX_BYTES} bytes)")
    if isinstance(text, bytes):
        text = _decode(text, filename)
    elif len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        _fail(filename, f"file too large (the limit is {MAX_BYTES} bytes)")
    checker = _Checker(filename)
    root = checker.compose(text)
    mechanism = checker.mechanism(root, Path(filename).stem) if root is not None else None
    if checker.problems or mechanism is None:
        raise MechanismError(checker.sorted_problems())
    return mechanism


def format_problems(err: MechanismError) -> str:
    """Every problem of `err`, one line each, as the CLI prints them (then exits 2)."""
    return "\n".join(err.problems)


def _fail(filename: str, message: str, line: int = 1, col: int = 1):
    raise MechanismError([f"{filename}:{line}:{col}: $: {message}"])


def _decode(data: bytes, filename: str) -> str:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        col = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        _fail(filename, f"not UTF-8 text (byte 0x{data[err.start]:02x})", line, col)
    return text[1:] if text.startswith("\ufeff") else text


class _Refused(Exception):
    """Raised while composing when the input exceeds a limit: stops the parse at once."""

    def __init__(self, mark, message: str):
        super().__init__(message)
        self.mark = mark
        self.message = message


class _BoundedLoader(yaml.SafeLoader):
    """PyYAML's safe composer, counting as it goes (only `compose_node` is extended).

    Every node's expanded size (itself plus everything reachable under it, an aliased
    subtree counted each time it is used) is known once it is composed, so an alias bomb
    is refused before anything walks it, and a recursive alias (``&a [*a]``) is refused
    because its size is asked for before it is known.
    """

    def __init__(self, text: str):
        super().__init__(text)
        self._depth = 0
        self._nodes = 0
        self._aliases = 0
        self._sizes: Dict[int, int] = {}

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise _Refused(event.start_mark, f"more than {MAX_ALIASES} aliases")
            node = super().compose_node(parent, index)
            if id(node) not in self._sizes:
                raise _Refused(event.start_mark, f"recursive alias '*{event.anchor}'")
            return node
        event = self.peek_event()
        self._nodes += 1
        if self._nodes > MAX_NODES:
            raise _Refused(event.start_mark, f"more than {MAX_NODES} YAML nodes")
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise _Refused(event.start_mark, f"nested deeper than {MAX_DEPTH} levels")
        node = super().compose_node(parent, index)
        self._depth -= 1
        size = 1
        if isinstance(node, SequenceNode):
            size += sum(self._sizes[id(child)] for child in node.value)
        elif isinstance(node, MappingNode):
            size += sum(self._sizes[id(k)] + self._sizes[id(v)] for k, v in node.value)
        if size > MAX_EXPANDED:
            raise _Refused(node.start_mark,
                           f"aliases expand to more than {MAX_EXPANDED} nodes")
        self._sizes[id(node)] = size
        return node


def _kind(node: Node) -> str:
    """What a node holds: 'map', 'seq', 'str', 'int', 'float', 'bool', 'null' or a tag."""
    if isinstance(node, MappingNode):
        return "map" if node.tag == _MAP else node.tag
    if isinstance(node, SequenceNode):
        return "seq" if node.tag == _SEQ else node.tag
    return node.tag[len(_TAG):] if node.tag.startswith(_TAG) else node.tag


def _short_tag(tag: str) -> str:
    """A tag as written in YAML: ``!!python/object`` rather than its full URI."""
    return "!!" + tag[len(_TAG):] if tag.startswith(_TAG) else tag


def _join(path: str, key: str) -> str:
    """`path.key`, or `path["key"]` for a key that is not an identifier.

    The quoted form is a JSON string with spaces escaped too, so that a path never holds
    whitespace or ": " and a problem line stays easy to split.
    """
    if IDENTIFIER.fullmatch(key):
        return f"{path}.{key}" if path else key
    quoted = json.dumps(key if len(key) <= 40 else key[:37] + "...").replace(" ", "\\u0020")
    return f"{path}[{quoted}]"


class _Checker:
    """One validation: walks the nodes, collects problems, builds the Mechanism if none."""

    def __init__(self, filename: str):
        self.filename = filename
        self.problems: List[Problem] = []
        self._constructor = yaml.constructor.SafeConstructor()
        self._coordinates: Dict[int, Union[sympy.Expr, str]] = {}  # aliases parse once
        self._expression_chars = 0
        self._link_nodes: Dict[str, Tuple[int, Node]] = {}  # name: (index in links, node)
        self._edges: List[Tuple[str, str]] = []  # the links of every joint, valid or not
        self._edges_complete = True  # False when some joint's links were unreadable
        self._exact_values: Dict[sympy.Symbol, sympy.Rational] = {}  # the file's values
        self._placed: List[Tuple[Node, str, sympy.Expr]] = []  # coordinates over parameters
        self._slides: List[Tuple[Node, str, Tuple[sympy.Expr, sympy.Expr]]] = []

    # -- problems ------------------------------------------------------------------------

    def add(self, node_or_mark, path: str, message: str) -> None:
        mark = getattr(node_or_mark, "start_mark", node_or_mark)
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        # One line each, whatever the file holds (CLI and CI read them line by line).
        path, message = " ".join((path or "$").split()), " ".join(message.split())
        text = f"{self.filename}:{line}:{col}: {path}: {message}"
        self.problems.append((line, col, len(self.problems), text))

    def sorted_problems(self) -> List[str]:
        return [p[3] for p in sorted(self.problems)]

    def where(self, node: Node) -> Where:
        return Where(self.filename, node.start_mark.line + 1, node.start_mark.column + 1)

    def expected(self, node: Node, path: str, what: str) -> None:
        """Report that `node` is not `what`; an unknown YAML tag is named as the cause."""
        if node.tag in _KNOWN_TAGS:
            self.add(node, path, f"expected {what}")
        else:
            self.add(node, path, f"unsupported tag '{_short_tag(node.tag)}'")

    # -- composing -------------------------------------------------------------------------

    def compose(self, text: str) -> Optional[Node]:
        """The root node of `text`, or None after recording why there is none."""
        loader = None
        try:
            loader = _BoundedLoader(text)
            root = loader.get_single_node()
        except _Refused as err:
            self.add(err.mark, "$", f"refused: {err.message}")
            return None
        except yaml.MarkedYAMLError as err:
            mark = err.problem_mark or err.context_mark
            what = err.problem or err.context or "unreadable"
            if err.context and err.problem == "second occurrence":  # a duplicate anchor
                what = err.context.split(";")[0]
            elif err.context and what.startswith("but "):  # the context says what was due
                what = f"{err.context}, {what}"
            self.add(mark, "$", f"not valid YAML: {what}")
            return None
        except yaml.reader.ReaderError as err:
            before = text[: err.position]
            line, col = before.count("\n"), err.position - (before.rfind("\n") + 1)
            char = err.character if isinstance(err.character, int) else ord(err.character)
            self.add(yaml.Mark("", 0, line, col, None, None), "$",
                     f"not valid YAML: unacceptable character #x{char:04x}: {err.reason}")
            return None
        except RecursionError:
            self.add(None, "$", "refused: nested too deeply")
            return None
        except yaml.YAMLError as err:
            self.add(None, "$", f"not valid YAML: {err}")
            return None
        finally:
            if loader is not None:
                loader.dispose()
        if root is None:
            self.add(None, "$", "empty file")
        return root

    # -- generic shapes ---------------------------------------------------------------------

    def mapping(self, node: Node, path: str, allowed: Tuple[str, ...],
                duplicate: str = "duplicate key") -> Optional[Dict[str, Tuple[Node, Node]]]:
        """The items of a mapping node by key text; unknown and repeated keys reported."""
        if _kind(node) != "map":
            self.expected(node, path, "a mapping")
            return None
        items: Dict[str, Tuple[Node, Node]] = {}
        for key, value in node.value:
            if not isinstance(key, ScalarNode):
                self.add(key, path, "expected a string key")
                continue
            name = key.value
            if key.tag == _TAG + "merge":
                self.add(key, path, "merge keys ('<<') are not supported")
                continue
            if name in items:
                self.add(key, _join(path, name), f"{duplicate} {name!r}")
                continue
            items[name] = (key, value)
            if allowed and name not in allowed:
                self.add(key, _join(path, name), f"unknown key {shorten(name, 40)!r}")
        return items

    def require(self, items, key: str, node: Node, path: str) -> Optional[Node]:
        if key not in items:
            self.add(node, _join(path, key), f"missing key {key!r}")
            return None
        return items[key][1]

    def sequence(self, node: Node, path: str, length: Optional[int] = None
                 ) -> Optional[List[Node]]:
        if _kind(node) != "seq":
            self.expected(node, path, "a list")
            return None
        if length is not None and len(node.value) != length:
            self.add(node, path, f"expected {length} items, got {len(node.value)}")
            return None
        return list(node.value)

    def string(self, node: Node, path: str) -> Optional[str]:
        if _kind(node) != "str":
            self.expected(node, path, "a string")
            return None
        return node.value

    def boolean(self, node: Node, path: str) -> Optional[bool]:
        if _kind(node) != "bool":
            self.expected(node, path, "a boolean (true or false)")
            return None
        return bool(self._constructor.construct_yaml_bool(node))

    def name(self, node: Node, path: str) -> Optional[str]:
        """An identifier (a YAML string: `true` or `1` are not names)."""
        if not isinstance(node, ScalarNode):
            self.expected(node, path, "a name")
            return None
        if _kind(node) != "str" or not IDENTIFIER.fullmatch(node.value):
            self.add(node, path, f"not an identifier: '{shorten(node.value, 40)}'")
            return None
        return node.value

    def number(self, node: Node, path: str) -> Optional[sympy.Rational]:
        """An exact YAML int or float (bool, NaN and infinities are not numbers here)."""
        kind = _kind(node)
        if kind not in ("int", "float"):
            if isinstance(node, ScalarNode) and kind in ("str", "bool", "null", "timestamp"):
                self.add(node, path, f"non-numeric value '{shorten(node.value, 40)}'")
            else:
                self.expected(node, path, "a number")
            return None
        try:
            return self._exact(node)
        except ExpressionError as err:
            self.add(node, path, err.message)
            return None

    def _exact(self, node: ScalarNode) -> sympy.Rational:
        if len(node.value) > 64:  # before int(): Python refuses >4300 digits, slowly
            raise ExpressionError(f"number '{shorten(node.value, 40)}' is too long")
        if _kind(node) == "int":
            return parse_number(self._constructor.construct_yaml_int(node))
        value = self._constructor.construct_yaml_float(node)
        if not math.isfinite(value):
            raise ExpressionError(f"not a finite number: '{node.value}'")
        return parse_number(value, node.value)

    def coordinate(self, node: Node, path: str, symbols) -> Optional[sympy.Expr]:
        """A number or an expression over the declared parameters (expressions.py)."""
        if id(node) not in self._coordinates:
            self._coordinates[id(node)] = self._parse_coordinate(node, symbols)
        result = self._coordinates[id(node)]
        if isinstance(result, str):
            if result:  # "" when over the budget, reported once already
                self.add(node, path, result)
            return None
        if result.free_symbols:
            self._placed.append((node, path, result))
        return result

    def _parse_coordinate(self, node: Node, symbols) -> Union[sympy.Expr, str]:
        kind = _kind(node)
        try:
            if kind in ("int", "float"):
                return self._exact(node)
            if kind == "str":
                if self._expression_chars > MAX_EXPRESSION_CHARS:
                    return ""
                self._expression_chars += len(node.value)
                if self._expression_chars > MAX_EXPRESSION_CHARS:
                    return (f"refused: the expressions total more than "
                            f"{MAX_EXPRESSION_CHARS} characters")
                return parse_expression(node.value, symbols)
        except UndeclaredSymbolError as err:
            return err.message
        except ExpressionError as err:
            if kind != "str":
                return err.message
            return f"invalid expression '{shorten(node.value, 40)}': {err.message}"
        if node.tag in _KNOWN_TAGS:
            return "expected a number or an expression"
        return f"unsupported tag '{_short_tag(node.tag)}'"

    def vector(self, node: Node, path: str, symbols) -> Optional[Tuple[sympy.Expr, sympy.Expr]]:
        items = self.sequence(node, path, 2)
        if items is None:
            return None
        x, y = (self.coordinate(c, f"{path}[{i}]", symbols) for i, c in enumerate(items))
        return None if x is None or y is None else (x, y)

    # -- the sections of FORMAT.md -------------------------------------------------------

    def mechanism(self, root: Node, default_name: str) -> Optional[Mechanism]:
        top = self.mapping(root, "", TOP_KEYS)
        if top is None:
            return None
        for key in REQUIRED_TOP_KEYS:
            self.require(top, key, root, "")
        name = self.string(top["name"][1], "name") if "name" in top else default_name
        description = ""
        if "description" in top:
            description = self.string(top["description"][1], "description") or ""
        parameters = self.parameters(top["parameters"][1]) if "parameters" in top else []
        symbols = {p.name: p.symbol for p in parameters}
        links = self.links(top["links"][1]) if "links" in top else None
        known = {link.name for link in links or ()}
        base = None
        if "base" in top:
            base = self.name(top["base"][1], "base")
            if base is not None and links is not None and base not in known:
                self.add(top["base"][1], "base", f"unknown link {base!r}")
                base = None
        joints = None
        if "joints" in top:
            joints = self.joints(top["joints"][1], known if links is not None else None,
                                 symbols)
        if links is not None and base is not None and joints is not None:
            self.connected(base)
        if not self.problems:
            self.at_values(parameters)
        if self.problems or name is None or links is None or base is None or joints is None:
            return None
        return Mechanism(name=name, description=description,
                         parameters=tuple(parameters),
                         links=tuple(links), base=base, joints=tuple(joints),
                         source=self.filename)

    def parameters(self, node: Node) -> List[Parameter]:
        """The design parameters in declared order, each symbol with its assumptions.

        A parameter with a bad value still gets its symbol, so that the expressions using
        it are not reported as well.
        """
        if _kind(node) == "null":  # `parameters:` with nothing under it
            return []
        items = self.mapping(node, "parameters", (), duplicate="duplicate name")
        result = []
        for key, value in (items or {}).values():
            name = self.name(key, _join("parameters", key.value))
            if name is None:
                continue
            path = _join("parameters", name)
            if name in RESERVED_NAMES or name.startswith(RESERVED_PREFIXES) \
                    or keyword.iskeyword(name):
                self.add(key, path, f"reserved name {name!r}")
                continue
            result.append(self.parameter(name, key, value, path))
        return result

    def parameter(self, name: str, key: Node, node: Node, path: str) -> Parameter:
        flags = {"positive": False, "nonzero": False, "angle": False}
        value_node: Optional[Node] = None
        if _kind(node) == "map":
            items = self.mapping(node, path, PARAMETER_KEYS) or {}
            for flag in flags:
                if flag in items:
                    flags[flag] = bool(self.boolean(items[flag][1], _join(path, flag)))
            if "value" in items:
                value_node = items["value"][1]
                path = _join(path, "value")
        elif _kind(node) in ("int", "float", "str", "bool"):
            value_node = node
        elif _kind(node) != "null":
            self.expected(node, path, "a number or a mapping")
        value = None
        if value_node is not None and _kind(value_node) != "null":
            exact = self.number(value_node, path)
            if exact is not None:
                value = float(exact)
                if flags["positive"] and not exact > 0:
                    self.add(value_node, path, f"value {value_node.value} violates positive: true")
                elif flags["nonzero"] and exact == 0:
                    self.add(value_node, path, f"value {value_node.value} violates nonzero: true")
        if flags["positive"]:
            symbol = sympy.Symbol(name, positive=True)
        elif flags["nonzero"]:
            symbol = sympy.Symbol(name, nonzero=True, real=True)
        else:  # angles too: they are real, and enter through sin and cos
            symbol = sympy.Symbol(name, real=True)
        if value is not None:
            self._exact_values[symbol] = exact
        return Parameter(name=name, symbol=symbol, value=value, where=self.where(key), **flags)

    def links(self, node: Node) -> Optional[List[Link]]:
        items = self.sequence(node, "links")
        if items is None:
            return None
        if len(items) > MAX_LINKS:
            self.add(node, "links", f"refused: {len(items)} links (the size budget is "
                                    f"{MAX_LINKS})")
            return None
        result: List[Link] = []
        seen = set()
        for i, item in enumerate(items):
            path = f"links[{i}]"
            description = ""
            if _kind(item) == "map":
                fields = self.mapping(item, path, LINK_KEYS)
                if fields is None:
                    continue
                name_node = self.require(fields, "name", item, path)
                if "description" in fields:
                    description = self.string(fields["description"][1],
                                              _join(path, "description")) or ""
                name = self.name(name_node, _join(path, "name")) if name_node else None
            else:
                name_node = item
                name = self.name(item, path)
            if name is None:
                continue
            if name in seen:
                self.add(name_node, path, f"duplicate name {name!r}")
                continue
            seen.add(name)
            self._link_nodes[name] = (i, item)
            result.append(Link(name=name, description=description, where=self.where(item)))
        return result

    def joints(self, node: Node, known: Optional[set], symbols) -> Optional[List[Joint]]:
        """The joints in file order; `known` is None when the links were unreadable."""
        items = self.sequence(node, "joints")
        if items is None:
            return None
        if len(items) > MAX_JOINTS:
            self.add(node, "joints", f"refused: {len(items)} joints (the size budget is "
                                     f"{MAX_JOINTS})")
            self._edges_complete = False
            return None
        result: List[Joint] = []
        names: set = set()
        for i, item in enumerate(items):
            joint = self.joint(item, f"joints[{i}]", i, known, symbols, names)
            if joint is not None:
                result.append(joint)
        return result

    def joint(self, node: Node, path: str, index: int, known, symbols, names: set
              ) -> Optional[Joint]:
        items = self.mapping(node, path, JOINT_KEYS)
        if items is None:
            self._edges_complete = False
            return None
        ok = True
        name = f"J{index}"
        name_node = node
        if "name" in items:
            name_node = items["name"][1]
            name = self.name(name_node, _join(path, "name"))
            ok = name is not None
        if name is not None:
            if name in names:
                self.add(name_node, _join(path, "name") if name_node is not node else path,
                         f"duplicate name {name!r}")
                ok = False
            names.add(name)
        kind = None
        type_node = self.require(items, "type", node, path)
        if type_node is not None:
            if _kind(type_node) == "str" and type_node.value in ("R", "P"):
                kind = JointType(type_node.value)
            elif isinstance(type_node, ScalarNode):
                self.add(type_node, _join(path, "type"),
                         f"unknown joint type '{shorten(type_node.value, 40)}'")
            else:
                self.expected(type_node, _join(path, "type"), "a joint type (R or P)")
        plus_minus = self.joint_links(items, node, path, known)
        points = None
        points_node = self.require(items, "points", node, path)
        if points_node is not None:
            points = self.pair(points_node, _join(path, "points"), symbols)
        directions = None
        if "directions" in items and kind is JointType.R:
            self.add(items["directions"][0], _join(path, "directions"),
                     "unexpected key 'directions' for an R joint")
        elif kind is JointType.P and "directions" not in items:
            self.require(items, "directions", node, path)
        elif "directions" in items:
            dpath = _join(path, "directions")
            directions = self.pair(items["directions"][1], dpath, symbols)
            if directions is not None:
                for i, (x, y) in enumerate(directions):
                    if x.is_zero and y.is_zero:
                        self.add(items["directions"][1].value[i], f"{dpath}[{i}]",
                                 "zero slide direction")
                        ok = False
                    else:
                        self._slides.append((items["directions"][1].value[i],
                                             f"{dpath}[{i}]", (x, y)))
        if not ok or kind is None or plus_minus is None or points is None or (
                kind is JointType.P and directions is None):
            return None
        return Joint(name=name, type=kind, plus=plus_minus[0], minus=plus_minus[1],
                     points=points, directions=directions, where=self.where(node))

    def joint_links(self, items, node: Node, path: str, known) -> Optional[Tuple[str, str]]:
        """`links: [plus, minus]`: two different known links."""
        links_node = self.require(items, "links", node, path)
        lpath = _join(path, "links")
        pair = self.sequence(links_node, lpath, 2) if links_node is not None else None
        if pair is None:
            self._edges_complete = False
            return None
        names = []
        for item in pair:
            if not isinstance(item, ScalarNode) or _kind(item) in ("map", "seq"):
                self.expected(item, lpath, "a link name")
            elif known is not None and (_kind(item) != "str" or item.value not in known):
                self.add(item, lpath, f"unknown link '{shorten(item.value, 40)}'")
            else:
                names.append(item.value)
        if len(names) != 2:
            self._edges_complete = False
            return None
        if names[0] == names[1]:
            self.add(links_node, lpath, f"joint on one link {names[0]!r}")
            self._edges_complete = False
            return None
        self._edges.append((names[0], names[1]))
        return (names[0], names[1])

    def pair(self, node: Node, path: str, symbols):
        """`[v+, v-]`: a vector in each link's frame (points or directions)."""
        items = self.sequence(node, path, 2)
        if items is None:
            return None
        vectors = [self.vector(v, f"{path}[{i}]", symbols) for i, v in enumerate(items)]
        return None if None in vectors else (vectors[0], vectors[1])

    def at_values(self, parameters: List[Parameter]) -> None:
        """Coordinates must be finite and real, and slide directions non-zero, at the file's
        parameter values (the design that numeric commands use): 1/(l1 - l2) with l1 = l2,
        or sqrt(l3 - 2) with l3 = 1, are refused here, where they are written, rather than
        as NaN deep inside a numerical solver."""
        values = self._exact_values
        order = [p.symbol for p in parameters]

        def at(expr):
            free = expr.free_symbols
            if not free or not free <= set(values):
                return None, ""
            used = ", ".join(f"{s.name} = {values[s]}" for s in order if s in free)
            return expr.xreplace(values), f"at the file's values ({used})"

        for node, path, expr in self._placed:
            v, where = at(expr)
            if v is None:
                continue
            if v.has(sympy.zoo, sympy.oo, -sympy.oo, sympy.nan) or v.is_finite is False:
                self.add(node, path, f"not finite {where}")
            elif v.has(sympy.I) or v.is_real is False:
                self.add(node, path, f"not real {where}")
        for node, path, (x, y) in self._slides:
            v, where = at(sympy.Matrix([x, y]))
            if v is not None and v[0].is_zero and v[1].is_zero:
                self.add(node, path, f"zero slide direction {where}")

    def connected(self, base: str) -> None:
        """Every link reachable from the base through joints.

        Skipped when some joint's links could not be read: its links would look
        disconnected when they may not be.
        """
        if not self._edges_complete:
            return
        reached, frontier = {base}, [base]
        while frontier:
            link = frontier.pop()
            for plus, minus in self._edges:
                for a, b in ((plus, minus), (minus, plus)):
                    if a == link and b not in reached:
                        reached.add(b)
                        frontier.append(b)
        for name, (index, node) in self._link_nodes.items():
            if name not in reached:
                self.add(node, f"links[{index}]", f"link {name!r} is not connected to the base")
