"""Hypothesis strategies for kcm's robustness tests: valid random mechanisms, hostile YAML,
mutated catalogue files and expression strings.

`mechanism_docs()` draws a *valid* mechanism file (FORMAT.md) as a plain dict: a random
connected graph of links (a random spanning tree from the base, plus a few chords that close
loops), R and P joints with numeric, symbolic or mixed coordinates, and parameters with
random assumptions whose values respect them. `to_yaml` writes it in the catalogue's style.
Everything is small on purpose (≤ 5 links, ≤ 2 loops) so that each example runs in well
under a second and the suite stays within its time budget.
"""
from __future__ import annotations

import math
from typing import Dict, List

import yaml
from hypothesis import strategies as st

# --------------------------------------------------------------------------- valid files

PARAM_NAMES = ("a", "b", "c", "d0", "l1", "l2", "off", "r_", "alpha")
NICE_NUMBERS = (0, 1, -1, 2, 0.5, -0.5, 1.25, 3, 0.1, 10)
DIRECTIONS = ([1, 0], [0, 1], [1, 1], [-1, 0], [2, -1], [0.5, 0.25])


def _number():
    return st.one_of(st.sampled_from(NICE_NUMBERS),
                     st.integers(-5, 5),
                     st.floats(-4, 4, allow_nan=False, allow_infinity=False).map(
                         lambda x: round(x, 3)))


@st.composite
def parameter_specs(draw):
    """{name: spec} with 0–4 parameters; each spec a number or a mapping (FORMAT.md)."""
    names = draw(st.lists(st.sampled_from(PARAM_NAMES[:-1]), unique=True, max_size=4))
    out: Dict[str, object] = {}
    for n in names:
        positive = draw(st.booleans())
        value = draw(st.one_of(st.none(), st.floats(0.2, 5).map(lambda x: round(x, 2))))
        form = draw(st.integers(0, 2))
        if form == 0 and value is not None:
            out[n] = value  # the short form: a number
        else:
            spec = {}
            if positive:
                spec["positive"] = True
            elif draw(st.booleans()):
                spec["nonzero"] = True
            if value is not None:
                spec["value"] = value
            out[n] = spec
    if draw(st.booleans()):
        out["alpha"] = {"angle": True, "value": draw(st.sampled_from([0.3, 1.0, 2.0]))}
    return out


def _coordinate(params: List[str]):
    """A coordinate: a number, a parameter, or a small expression over parameters."""
    lengths = [p for p in params if p != "alpha"]
    options = [_number()]
    if lengths:
        name = st.sampled_from(lengths)
        options += [name, name.map(lambda n: f"-{n}"), name.map(lambda n: f"{n}/2"),
                    st.tuples(name, name).map(lambda t: f"{t[0]} + {t[1]}"),
                    st.tuples(name, _number()).map(lambda t: f"{t[0]}*{t[1]}"
                                                     if t[1] != 0 else t[0])]
        if "alpha" in params:
            options.append(name.map(lambda n: f"{n}*cos(alpha)"))
            options.append(name.map(lambda n: f"{n}*sin(alpha)"))
    return st.one_of(*options)


def _direction(params: List[str]):
    options = [st.sampled_from(DIRECTIONS)]
    if "alpha" in params:
        options.append(st.just(["cos(alpha)", "sin(alpha)"]))
    return st.one_of(*options)


@st.composite
def mechanism_docs(draw, max_mobile: int = 4, max_chords: int = 2, p_joints: bool = True):
    """A valid mechanism file as a dict: connected, every joint on two different links."""
    params = draw(parameter_specs())
    names = list(params)
    k = draw(st.integers(1, max_mobile))
    links = ["ground"] + [f"link{i}" for i in range(1, k + 1)]
    base_index = draw(st.integers(0, k)) if draw(st.integers(0, 3)) == 0 else 0
    order = links[base_index:] + links[:base_index]  # the base first, then a random tree
    pairs = []
    for i in range(1, len(order)):
        pairs.append((order[i], order[draw(st.integers(0, i - 1))]))
    for _ in range(draw(st.integers(0, max_chords))):
        a, b = draw(st.lists(st.sampled_from(links), min_size=2, max_size=2, unique=True))
        pairs.append((a, b))
    pairs = draw(st.permutations(pairs))
    coord = _coordinate(names)
    joints = []
    for i, (a, b) in enumerate(pairs):
        plus, minus = (a, b) if draw(st.booleans()) else (b, a)
        kind = "P" if p_joints and draw(st.integers(0, 3)) == 0 else "R"
        joint = {}
        if draw(st.integers(0, 3)) == 0:
            joint["name"] = f"Q{i}"
        joint.update({"type": kind, "links": [plus, minus],
                      "points": [[draw(coord), draw(coord)], [draw(coord), draw(coord)]]})
        if kind == "P":
            joint["directions"] = [draw(_direction(names)), draw(_direction(names))]
        joints.append(joint)
    doc = {"name": draw(st.sampled_from(["random mechanism", "r", "Zufall ä", "x" * 30]))}
    if params or draw(st.booleans()):
        doc["parameters"] = params
    doc.update({"links": links, "base": links[base_index], "joints": joints})
    return doc


def to_yaml(doc) -> str:
    """The catalogue's style: block mappings, short lists in flow style."""
    return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, allow_unicode=True,
                          width=100)


def numeric_values(doc) -> bool:
    """Whether every parameter has a value (numeric commands need them)."""
    for spec in (doc.get("parameters") or {}).values():
        if isinstance(spec, dict) and "value" not in spec:
            return False
    return True


# ------------------------------------------------------------------------- hostile input

HOSTILE_SCALARS = (
    ".nan", ".NaN", ".inf", "-.inf", "+.INF", "1e400", "-1e400", "1e-400", "1" * 80,
    "123456789012345678901234567890123", "0x7fffffffffffffff", "0o777", "1_000", "1:30",
    "~", "null", "true", "no", "on", "''", '""', "[]", "{}", "[[]]", "!!binary aGVsbG8=",
    "!!python/object/apply:os.system ['touch pwned']", "!!python/name:os.system",
    "!!set {a, b}", "!!omap [a: 1]", "!!timestamp 2001-12-14", "!!float nan", "!!int '9'",
    "!!str 1", "\"\\u0000\"", "\"\\x07\"", "\"__import__('os').system('touch pwned')\"",
    "\"open('pwned', 'w')\"", "\"exec('import os')\"", "\"lambda: 0\"", "\"().__class__\"",
    "\"l1.__class__\"", "\"(9^9)^(9^9)\"", "\"10^10^10\"", "\"sqrt(-1)\"", "\"1/0\"",
    "\"(-8)^(1/3)\"", "\"tan(pi/2)\"", "\"sin(\" ", "\"\"", "grönd", "链接", "\"ℓ1\"",
    "\"\\U0001F600\"", "\"a\\nb\"", "&x 1", "*undefined", "- 1", "? a", "%YAML 1.1", "'",
)


def hostile_scalar():
    return st.sampled_from(HOSTILE_SCALARS)


def hostile_value():
    """A YAML flow value of a wrong or dangerous kind (as text)."""
    return st.one_of(
        hostile_scalar(),
        st.integers(1, 60).map(lambda n: "[" * n + "0" + "]" * n),  # deep nesting
        st.integers(1, 40).map(lambda n: "{a: " * n + "0" + "}" * n),
        st.lists(hostile_scalar(), max_size=3).map(lambda xs: "[" + ", ".join(xs) + "]"),
        st.text(max_size=12).map(lambda s: '"' + s.replace("\\", "\\\\").replace('"', '\\"')
                                 + '"'),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.integers().map(str),
    )


def _mutate_lines(text: str, draw) -> str:
    lines = text.splitlines()
    kind = draw(st.integers(0, 7))
    if not lines:
        return text
    i = draw(st.integers(0, len(lines) - 1))
    if kind == 0:  # truncate at a random character
        return text[: draw(st.integers(0, len(text)))]
    if kind == 1:  # duplicate a line (duplicate keys, duplicate joints)
        lines.insert(i, lines[i])
    elif kind == 2:  # delete a line
        del lines[i]
    elif kind == 3:  # replace the value after a ':' or an item with something hostile
        line = lines[i]
        cut = line.find(": ")
        value = draw(hostile_value())
        lines[i] = (line[: cut + 2] + value) if cut >= 0 else (line + " " + value)
    elif kind == 4:  # an anchor on one line, its alias used on another
        j = draw(st.integers(0, len(lines) - 1))
        if ": " in lines[i] and ": " in lines[j]:
            a, b = lines[i].split(": ", 1), lines[j].split(": ", 1)
            lines[i] = f"{a[0]}: &anchor {a[1]}"
            lines[j] = f"{b[0]}: *anchor"
    elif kind == 5:  # swap two lines
        j = draw(st.integers(0, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == 6:  # change indentation
        lines[i] = draw(st.sampled_from(["", " ", "\t", "    "])) + lines[i].lstrip()
    else:  # replace one character
        line = lines[i]
        if line:
            k = draw(st.integers(0, len(line) - 1))
            c = draw(st.sampled_from(list("{}[]:,-&*!|>'\"#%@`0a \t\x00\x7fé")))
            lines[i] = line[:k] + c + line[k + 1:]
    return "\n".join(lines) + "\n"


@st.composite
def mutated(draw, texts: List[str], max_mutations: int = 3) -> str:
    """One of `texts` (catalogue files, generated files) with 1–3 random mutations."""
    text = draw(st.sampled_from(texts))
    for _ in range(draw(st.integers(1, max_mutations))):
        text = _mutate_lines(text, draw)
    return text


# --------------------------------------------------------------------------- expressions

DANGEROUS = (
    "__import__('os').system('touch pwned')", "os.system('touch pwned')",
    "subprocess.call(['touch', 'pwned'])", "open('pwned', 'w').write('x')",
    "exec('open(\"pwned\",\"w\")')", "eval('1')", "compile('1','x','exec')",
    "globals()", "locals()", "vars()", "getattr(a, 'x')", "().__class__.__bases__",
    "[c for c in ().__class__.__base__.__subclasses__()]", "lambda: 1", "(lambda: 1)()",
    "a.__class__", "sin.__globals__", "pi.evalf()", "breakpoint()", "input()",
    "__builtins__", "import os", "a := 1", "f'{a}'", "b'x'", "'x'", "a if a else a",
    "sympy.sympify('1')", "S('1')", "Symbol('x')", "Integer(1)", "E", "I", "oo",
)


def expression_trees(names=("a", "b")):
    """Strings in the grammar of expressions.py (numbers, names, + - * / ^, calls)."""
    atoms = st.one_of(st.sampled_from(list(names) + ["pi"]),
                      st.integers(0, 20).map(str),
                      st.sampled_from(["0.5", "1.25", "2e-3", "3."]))

    def extend(inner):
        return st.one_of(
            st.tuples(inner, st.sampled_from(["+", "-", "*", "/"]), inner).map(
                lambda t: f"({t[0]} {t[1]} {t[2]})"),
            st.tuples(inner, st.sampled_from(["2", "3", "-1", "(1/2)"])).map(
                lambda t: f"{t[0]}^{t[1]}"),
            st.tuples(st.sampled_from(["sin", "cos", "sqrt", "tan"]), inner).map(
                lambda t: f"{t[0]}({t[1]})"),
            inner.map(lambda s: f"-{s}"),
        )

    return st.recursive(atoms, extend, max_leaves=8)


def expression_strings():
    """Anything a user (or an attacker) might write as a coordinate."""
    alphabet = st.sampled_from(list("ab0123456789+-*/^()._ ,'\"[]{}:=!<>%&|~@#\\") +
                               ["sin", "cos", "sqrt", "pi", "__", "import", "os", "lambda"])
    return st.one_of(
        st.sampled_from(DANGEROUS),
        expression_trees(),
        st.lists(alphabet, max_size=20).map("".join),
        st.text(max_size=30),
        st.integers(1, 200).map(lambda n: "(" * n + "a" + ")" * n),
        st.integers(1, 40).map(lambda n: "^".join(["2"] * n)),
        st.integers(1, 40).map(lambda n: "sqrt(" * n + "a" + ")" * n),
    )


def finite(x) -> bool:
    try:
        return math.isfinite(float(x))
    except (TypeError, ValueError, OverflowError):
        return False


# ------------------------------------------------------------------- big mechanisms (budgets)


def chained_fourbars(n: int, symbolic: bool = True) -> str:
    """n four-bar loops in a row, each sharing its rocker with the next one's crank.

    Rockers r0 … rn are pivoted on the ground at x = 0, 3, 6, …; coupler ci joins the tips
    of r(i-1) and ri. 2n + 1 mobile links, 3n + 1 joints, μ = 1 whatever n: a one-dof
    multi-loop linkage whose analysis grows with n (for time-budget tests).
    """
    params, links, joints = [], ["ground"], []
    for i in range(n + 1):
        links.append(f"r{i}")
        length = f"a{i}" if symbolic else f"{1 + 0.1 * i:g}"
        if symbolic:
            params.append(f"  a{i}: {{positive: true, value: {1 + 0.1 * i:g}}}")
        joints.append(f"  - {{type: R, links: [r{i}, ground], points: [[0, 0], [{3 * i}, 0]]}}")
        if i:
            links.append(f"c{i}")
            coupler = f"b{i}" if symbolic else "3.2"
            if symbolic:
                params.append(f"  b{i}: {{positive: true, value: 3.2}}")
            joints.append(f"  - {{type: R, links: [c{i}, r{i - 1}], points: [[0, 0], [{prev}, 0]]}}")
            joints.append(f"  - {{type: R, links: [c{i}, r{i}], points: [[{coupler}, 0], [{length}, 0]]}}")
        prev = length
    head = [f"# Generated by tests/strategies.py chained_fourbars({n}): {n} loops, mu = 1.",
            f"name: {n} chained four-bars"]
    if params:
        head += ["parameters:"] + params
    return "\n".join(head + [f"links: [{', '.join(links)}]", "base: ground", "joints:"]
                     + joints) + "\n"


def fourbar_grid(rows: int, cols: int) -> str:
    """rows × cols four-bars side by side on one ground, each with its own symbolic lengths
    (an l1 ± l2 ± l3 ± l4 family each, and every pair of them a corank-2 candidate)."""
    params, links, joints = [], ["ground"], []
    for r in range(rows):
        for c in range(cols):
            k = f"{r}{c}"
            x, y = 10 * c, 10 * r
            for name, v in (("p", 1.0), ("q", 3.5), ("s", 2.5), ("g", 3.0)):
                params.append(f"  {name}{k}: {{positive: true, value: {v}}}")
            links += [f"crank{k}", f"coupler{k}", f"rocker{k}"]
            joints += [
                f"  - {{type: R, links: [crank{k}, ground], points: [[0, 0], [{x}, {y}]]}}",
                f"  - {{type: R, links: [coupler{k}, crank{k}], points: [[0, 0], [p{k}, 0]]}}",
                f"  - {{type: R, links: [rocker{k}, coupler{k}], points: [[s{k}, 0], [q{k}, 0]]}}",
                f"  - {{type: R, links: [rocker{k}, ground], points: [[0, 0], [\"{x} + g{k}\", {y}]]}}",
            ]
    head = [f"# Generated by tests/strategies.py fourbar_grid({rows}, {cols}).",
            f"name: {rows} x {cols} grid of four-bars", "parameters:"]
    return "\n".join(head + params + [f"links: [{', '.join(links)}]", "base: ground",
                                      "joints:"] + joints) + "\n"
