"""The sections of a mechanism file, walked in order: parameters, links, base, joints, then
the checks on the whole (connected to the base; coordinates finite and real at the file's
values).

Each section reads its nodes with the `NodeReader` (which records every bad node), so one
walk reports every problem of a file. The allowed keys of each section and the joint types
are the schema's (`schema.key_sets`).
"""
from __future__ import annotations

import keyword
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import sympy

from kcm_cli.io.expressions import MAX_TERMS, expanded_terms, shorten
from kcm_cli.io.model import Joint, JointType, Link, Mechanism, Parameter
from kcm_cli.io.reader import NodeReader, join, printable
from kcm_cli.io.schema import key_sets
from kcm_cli.io.yamlcompose import Node, ScalarNode, kind

# The size budget of a mechanism (the catalogue's largest has 9 joints): beyond it the
# symbolic commands could not finish in any reasonable budget, so the file is refused at once.
MAX_LINKS = 200
MAX_JOINTS = 200

_KEYS = key_sets()
TOP_KEYS = _KEYS.top
REQUIRED_TOP_KEYS = _KEYS.required_top
PARAMETER_KEYS = _KEYS.parameter
LINK_KEYS = _KEYS.link
JOINT_KEYS = _KEYS.joint
JOINT_TYPES = _KEYS.joint_types

# Names that would clash with the expression grammar, sympy's reading of the JSON output
# (docs/json.md: `sympify(s, locals=names)` builds numbers with `Integer`, `Float`,
# `Rational` and prints `Abs`, `atan2`, ...), the names the generated numeric code calls
# (sympy's `lambdify` to numpy writes bare `array`, `sin`, `arctan2`, ... and takes the
# parameters as local variables of the same names), or the symbols kcm creates itself
# (poses theta_/x_/y_, multipliers lambda_/mu_/eps_, the cross-check's c_/s_, and
# anything that starts with `_`). tests/io/test_names.py finds every clash by trying.
GRAMMAR_NAMES = frozenset({"pi", "sin", "cos", "tan", "sqrt", "E", "I", "oo", "zoo", "nan"})
SYMPY_NAMES = frozenset({
    "Integer", "Float", "Rational", "Symbol", "Dummy", "Function", "Lambda", "Abs", "sign",
    "atan2", "asin", "acos", "atan", "exp", "log", "Piecewise", "Max", "Min", "Matrix",
    "ImmutableMatrix", "Add", "Mul", "Pow", "S", "N", "Q", "O", "re", "im", "Eq", "Ne",
    "true", "false", "Tuple", "sympify"})
NUMPY_NAMES = frozenset({
    "array", "numpy", "np", "abs", "arctan2", "arcsin", "arccos", "arctan", "select",
    "where", "less", "greater", "equal", "logical_and", "logical_or", "logical_not",
    "amax", "amin", "maximum", "minimum", "hypot", "power", "float64", "inf", "real",
    "imag", "conjugate", "floor", "ceil", "mod", "isnan", "isinf", "builtins", "range",
    "float", "int", "complex", "sum", "min", "max", "pow", "round", "len", "math",
    "mpmath", "scipy"})
RESERVED_NAMES = GRAMMAR_NAMES | SYMPY_NAMES | NUMPY_NAMES
RESERVED_PREFIXES = ("theta_", "x_", "y_", "eps_", "lambda_", "mu_", "c_", "s_", "_")


# Values beyond this overflow double precision once squared in a Jacobian's singular values.
MAX_MAGNITUDE = 1e100
ZERO_DIGITS = 40  # a constant closer to 0 than 10^-40 (at 60 digits) counts as 0


def _vanishes(e: sympy.Expr) -> bool:
    """`e` is 0: provably, or numerically to ZERO_DIGITS digits when sympy cannot decide."""
    if e.is_zero is not None:
        return bool(e.is_zero)
    try:
        value = sympy.N(e, ZERO_DIGITS + 20)
        return bool(abs(value) < sympy.Float(10) ** -ZERO_DIGITS)
    except (TypeError, ValueError, ArithmeticError):
        return False


def _too_large(v: sympy.Expr) -> bool:
    try:
        return bool(abs(sympy.N(v, 15)) > MAX_MAGNITUDE)
    except (TypeError, ValueError, ArithmeticError):
        return False


def _why_reserved(name: str) -> str:
    """What a reserved name would clash with (a few words, after the refusal)."""
    if name in GRAMMAR_NAMES or keyword.iskeyword(name):
        return ""
    if name in SYMPY_NAMES:
        return " (it would not read back from the JSON output)"
    if name in NUMPY_NAMES:
        return " (it would shadow a name of the generated numeric code)"
    return " (kcm's own symbols start with " + next(
        p for p in RESERVED_PREFIXES if name.startswith(p)) + ")"

# The optional `latex:` name of a parameter or link: math-mode text only (schema's pattern),
# braces balanced, and none of TeX's commands that read, write or redefine.
_LATEX = re.compile(r"[A-Za-z0-9\\{}_^', .+-]{1,60}")
_LATEX_REFUSED = re.compile(r"\\(input|include|write|openout|openin|read|immediate|special|"
                            r"def|edef|gdef|xdef|let|catcode|csname|newcommand|renewcommand|"
                            r"makeatletter|usepackage|begin|end)(?![A-Za-z])")


def latex_problem(text: str) -> Optional[str]:
    """Why `text` is not a usable `latex:` name, or None."""
    if not _LATEX.fullmatch(text):
        return ("expected 1 to 60 characters of math-mode LaTeX: letters, digits, "
                "\\commands, braces, _ ^ ' , . + - and spaces")
    depth = 0
    for ch in text:
        depth += {"{": 1, "}": -1}.get(ch, 0)
        if depth < 0:
            break
    if depth != 0:
        return "unbalanced braces"
    bad = _LATEX_REFUSED.search(text)
    if bad:
        return f"refused: {bad.group(0)} (only names, no commands that read, write or define)"
    return None


@dataclass
class Sections:
    """One walk over a file's sections; what one section learns, later checks use."""

    r: NodeReader
    link_nodes: Dict[str, Tuple[int, Node]] = field(default_factory=dict)  # name: (index, node)
    edges: List[Tuple[str, str]] = field(default_factory=list)  # links of every joint read
    edges_complete: bool = True  # False when some joint's links were unreadable
    exact_values: Dict[sympy.Symbol, sympy.Rational] = field(default_factory=dict)
    slides: List[Tuple[Node, str, Tuple[sympy.Expr, sympy.Expr]]] = field(default_factory=list)

    # -- the document ----------------------------------------------------------------------

    def mechanism(self, root: Node, default_name: str) -> Optional[Mechanism]:
        r = self.r
        top = r.mapping(root, "", TOP_KEYS)
        if top is None:
            return None
        for key in REQUIRED_TOP_KEYS:
            r.require(top, key, root, "")
        name = r.text(top["name"][1], "name") if "name" in top else default_name
        description = ""
        if "description" in top:
            description = r.text(top["description"][1], "description", multiline=True) or ""
        parameters = self.parameters(top["parameters"][1]) if "parameters" in top else []
        symbols = {p.name: p.symbol for p in parameters}
        links = self.links(top["links"][1]) if "links" in top else None
        known = {link.name for link in links or ()}
        base = None
        if "base" in top:
            base = r.name(top["base"][1], "base")
            if base is not None and links is not None and base not in known:
                r.add(top["base"][1], "base", f"unknown link {base!r}")
                base = None
        joints = None
        if "joints" in top:
            joints = self.joints(top["joints"][1], known if links is not None else None,
                                 symbols)
        if links is not None and base is not None and joints is not None:
            self.connected(base)
        if not r.problems:
            self.at_values(parameters)
        if r.problems or name is None or links is None or base is None or joints is None:
            return None
        return Mechanism(name=name, description=description, parameters=tuple(parameters),
                         links=tuple(links), base=base, joints=tuple(joints),
                         source=printable(r.filename))  # shown, so escaped (not UTF-8?)

    # -- parameters ------------------------------------------------------------------------

    def parameters(self, node: Node) -> List[Parameter]:
        """The design parameters in declared order, each symbol with its assumptions.

        A parameter with a bad value still gets its symbol, so that the expressions using
        it are not reported as well.
        """
        r = self.r
        if kind(node) == "null":  # `parameters:` with nothing under it
            return []
        items = r.mapping(node, "parameters", (), duplicate="duplicate name")
        result = []
        for key, value in (items or {}).values():
            name = r.name(key, join("parameters", key.value))
            if name is None:
                continue
            path = join("parameters", name)
            if name in RESERVED_NAMES or name.startswith(RESERVED_PREFIXES) \
                    or keyword.iskeyword(name):
                r.add(key, path, f"reserved name {name!r}{_why_reserved(name)}")
                # still declared (the file is refused anyway): its uses are not reported
                # as undeclared as well
            result.append(self.parameter(name, key, value, path))
        return result

    def parameter(self, name: str, key: Node, node: Node, path: str) -> Parameter:
        """`name: N`, `name:` (no value) or `name: {value, positive, nonzero, angle}`."""
        r = self.r
        flags = {"positive": False, "nonzero": False, "angle": False}
        value_node: Optional[Node] = None
        latex = ""
        if kind(node) == "map":
            items = r.mapping(node, path, PARAMETER_KEYS) or {}
            for flag in flags:
                if flag in items:
                    flags[flag] = bool(r.boolean(items[flag][1], join(path, flag)))
            if "latex" in items:
                latex = self.latex(items["latex"][1], join(path, "latex"))
            if "value" in items:
                value_node = items["value"][1]
                path = join(path, "value")
        elif kind(node) in ("int", "float", "str", "bool"):
            value_node = node
        elif kind(node) != "null":
            r.expected(node, path, "a number or a mapping")
        value = exact = None
        if value_node is not None and kind(value_node) != "null":
            exact = r.number(value_node, path)
            if exact is not None:
                value = float(exact)
                if flags["positive"] and not exact > 0:
                    r.add(value_node, path, f"value {value_node.value} violates positive: true")
                elif flags["nonzero"] and exact == 0:
                    r.add(value_node, path, f"value {value_node.value} violates nonzero: true")
        if flags["positive"]:
            symbol = sympy.Symbol(name, positive=True)
        elif flags["nonzero"]:
            symbol = sympy.Symbol(name, nonzero=True, real=True)
        else:  # angles too: they are real, and enter through sin and cos
            symbol = sympy.Symbol(name, real=True)
        if value is not None:
            self.exact_values[symbol] = exact
        return Parameter(name=name, symbol=symbol, value=value, where=r.where(key), latex=latex,
                         **flags)

    def latex(self, node: Node, path: str) -> str:
        """An optional `latex:` name ("" when bad; the problem is recorded)."""
        text = self.r.string(node, path)
        if text is None:
            return ""
        why = latex_problem(text)
        if why:
            self.r.add(node, path, why)
            return ""
        return text

    # -- links -----------------------------------------------------------------------------

    def links(self, node: Node) -> Optional[List[Link]]:
        """The links in file order: each a name or `{name, description}`."""
        r = self.r
        items = r.sequence(node, "links")
        if items is None:
            return None
        if len(items) > MAX_LINKS:
            r.add(node, "links", f"refused: {len(items)} links (the size budget is "
                                 f"{MAX_LINKS})")
            return None
        result: List[Link] = []
        seen = set()
        for i, item in enumerate(items):
            path = f"links[{i}]"
            description = latex = ""
            if kind(item) == "map":
                fields = r.mapping(item, path, LINK_KEYS)
                if fields is None:
                    continue
                name_node = r.require(fields, "name", item, path)
                if "description" in fields:
                    description = r.text(fields["description"][1],
                                         join(path, "description"), multiline=True) or ""
                if "latex" in fields:
                    latex = self.latex(fields["latex"][1], join(path, "latex"))
                name = r.name(name_node, join(path, "name")) if name_node else None
            else:
                name_node = item
                name = r.name(item, path)
            if name is None:
                continue
            if name in seen:
                r.add(name_node, path, f"duplicate name {name!r}")
                continue
            seen.add(name)
            self.link_nodes[name] = (i, item)
            result.append(Link(name=name, description=description, where=r.where(item),
                               latex=latex))
        return result

    # -- joints ----------------------------------------------------------------------------

    def joints(self, node: Node, known: Optional[set], symbols) -> Optional[List[Joint]]:
        """The joints in file order; `known` is None when the links were unreadable."""
        r = self.r
        items = r.sequence(node, "joints")
        if items is None:
            return None
        if len(items) > MAX_JOINTS:
            r.add(node, "joints", f"refused: {len(items)} joints (the size budget is "
                                  f"{MAX_JOINTS})")
            self.edges_complete = False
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
        """One joint: `{name, type, links, points, directions}` (directions: P only)."""
        r = self.r
        items = r.mapping(node, path, JOINT_KEYS)
        if items is None:
            self.edges_complete = False
            return None
        name, ok = self.joint_name(items, node, path, index, names)
        kind_ = self.joint_type(items, node, path)
        plus_minus = self.joint_links(items, node, path, known)
        points = None
        points_node = r.require(items, "points", node, path)
        if points_node is not None:
            points = r.pair(points_node, join(path, "points"), symbols)
        directions, ok_directions = self.directions(items, node, path, kind_, symbols)
        if not ok or not ok_directions or kind_ is None or plus_minus is None \
                or points is None or (kind_ is JointType.P and directions is None):
            return None
        return Joint(name=name, type=kind_, plus=plus_minus[0], minus=plus_minus[1],
                     points=points, directions=directions, where=r.where(node))

    def joint_name(self, items, node: Node, path: str, index: int, names: set):
        """The joint's name (default J<index>) and whether it is a usable, new one."""
        r = self.r
        ok = True
        name = f"J{index}"
        name_node = node
        if "name" in items:
            name_node = items["name"][1]
            name = r.name(name_node, join(path, "name"))
            ok = name is not None
        if name is not None:
            if name in names:
                r.add(name_node, join(path, "name") if name_node is not node else path,
                      f"duplicate name {name!r}")
                ok = False
            names.add(name)
        return name, ok

    def joint_type(self, items, node: Node, path: str) -> Optional[JointType]:
        """`type:` one of the schema's joint types."""
        r = self.r
        type_node = r.require(items, "type", node, path)
        if type_node is None:
            return None
        if kind(type_node) == "str" and type_node.value in JOINT_TYPES:
            return JointType(type_node.value)
        if isinstance(type_node, ScalarNode):
            r.add(type_node, join(path, "type"),
                  f"unknown joint type '{shorten(type_node.value, 40)}'")
        else:
            r.expected(type_node, join(path, "type"),
                       f"a joint type ({' or '.join(JOINT_TYPES)})")
        return None

    def joint_links(self, items, node: Node, path: str, known) -> Optional[Tuple[str, str]]:
        """`links: [plus, minus]`: two different known links."""
        r = self.r
        links_node = r.require(items, "links", node, path)
        lpath = join(path, "links")
        pair = r.sequence(links_node, lpath, 2) if links_node is not None else None
        if pair is None:
            self.edges_complete = False
            return None
        names = []
        for item in pair:
            if not isinstance(item, ScalarNode) or kind(item) in ("map", "seq"):
                r.expected(item, lpath, "a link name")
            elif known is not None and (kind(item) != "str" or item.value not in known):
                r.add(item, lpath, f"unknown link '{shorten(item.value, 40)}'")
            else:
                names.append(item.value)
        if len(names) != 2:
            self.edges_complete = False
            return None
        if names[0] == names[1]:
            r.add(links_node, lpath, f"joint on one link {names[0]!r}")
            self.edges_complete = False
            return None
        self.edges.append((names[0], names[1]))
        return (names[0], names[1])

    def directions(self, items, node: Node, path: str, kind_: Optional[JointType], symbols):
        """`directions: [r+, r-]` of a P joint (Eq. 2), non-zero; none for an R joint.
        Returns the directions (or None) and False when a direction is zero."""
        r = self.r
        if "directions" in items and kind_ is JointType.R:
            r.add(items["directions"][0], join(path, "directions"),
                  "unexpected key 'directions' for an R joint")
            return None, True
        if kind_ is JointType.P and "directions" not in items:
            r.require(items, "directions", node, path)
            return None, True
        if "directions" not in items:
            return None, True
        dpath = join(path, "directions")
        directions = r.pair(items["directions"][1], dpath, symbols)
        ok = True
        for i, (x, y) in enumerate(directions or ()):
            node = items["directions"][1].value[i]
            if x.is_zero and y.is_zero:
                r.add(node, f"{dpath}[{i}]", "zero slide direction")
                ok = False
            elif not (x.free_symbols or y.free_symbols) and _vanishes(x) and _vanishes(y):
                # cos(pi/7) - cos(2*pi/7) + cos(3*pi/7) - 1/2: zero, but not provably so
                # for sympy; its angle would be nan.
                r.add(node, f"{dpath}[{i}]", f"zero slide direction (numerically: "
                                             f"|r| < 1e-{ZERO_DIGITS})")
                ok = False
            elif expanded_terms(x ** 2 + y ** 2) > MAX_TERMS:
                # Its length |r| = sqrt(x² + y²) is multiplied out by the kinematics.
                r.add(node, f"{dpath}[{i}]", f"direction too large once its length is "
                                             f"multiplied out (more than {MAX_TERMS} terms)")
                ok = False
            else:
                self.slides.append((node, f"{dpath}[{i}]", (x, y)))
        return directions, ok

    # -- the whole -------------------------------------------------------------------------

    def at_values(self, parameters: List[Parameter]) -> None:
        """Coordinates must be finite and real, and slide directions non-zero, at the file's
        parameter values (the design that numeric commands use): 1/(l1 - l2) with l1 = l2,
        or sqrt(l3 - 2) with l3 = 1, are refused here, where they are written, rather than
        as NaN deep inside a numerical solver."""
        values = self.exact_values
        order = [p.symbol for p in parameters]

        def at(expr):
            free = expr.free_symbols
            if not free or not free <= set(values):
                return None, ""
            used = ", ".join(f"{s.name} = {values[s]}" for s in order if s in free)
            return expr.xreplace(values), f"at the file's values ({used})"

        for node, path, expr in self.r.placed:
            v, where = at(expr)
            if v is None:
                continue
            if v.has(sympy.zoo, sympy.oo, -sympy.oo, sympy.nan) or v.is_finite is False:
                self.r.add(node, path, f"not finite {where}")
            elif v.has(sympy.I) or v.is_real is False:
                self.r.add(node, path, f"not real {where}")
            elif _too_large(v):
                self.r.add(node, path, f"too large {where}: |value| > {MAX_MAGNITUDE:g} "
                                       "(its floating-point arithmetic would overflow)")
        for node, path, (x, y) in self.slides:
            v, where = at(sympy.Matrix([x, y]))
            if v is not None and _vanishes(v[0]) and _vanishes(v[1]):
                self.r.add(node, path, f"zero slide direction {where}")

    def connected(self, base: str) -> None:
        """Every link reachable from the base through joints.

        Skipped when some joint's links could not be read: its links would look
        disconnected when they may not be.
        """
        if not self.edges_complete:
            return
        reached, frontier = {base}, [base]
        while frontier:
            link = frontier.pop()
            for plus, minus in self.edges:
                for a, b in ((plus, minus), (minus, plus)):
                    if a == link and b not in reached:
                        reached.add(b)
                        frontier.append(b)
        for name, (index, node) in self.link_nodes.items():
            if name not in reached:
                self.r.add(node, f"links[{index}]",
                           f"link {name!r} is not connected to the base")
