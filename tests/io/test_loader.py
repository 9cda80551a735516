"""The loader: the catalogue loads, every bad input gives its exact one-line problems, and
hostile input is refused quickly."""
import os
import re
from pathlib import Path

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares

from kcm_cli.io.loader import MAX_BYTES, format_problems, load_mechanism, load_mechanism_text
from kcm_cli.io.model import JointType, Mechanism, MechanismError, pose_names

from paths import ROOT
CATALOGUE = sorted((ROOT / "mechanisms").glob("*.yaml"))
from paths import BAD as BAD_DIR

BAD = sorted(BAD_DIR.glob("*.yaml"))
# FILE:LINE:COL: path: message, one line; a path holds no whitespace (so no ": ").
PROBLEM = re.compile(r"^[^\n]+:\d+:\d+: \S+: [^\n]+$")

PIN = """\
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [X, 0]]}
"""


def problems_of(path_or_text, filename="m.yaml"):
    """The problems of a file (Path) or of text, asserting that loading fails."""
    with pytest.raises(MechanismError) as err:
        if isinstance(path_or_text, Path):
            load_mechanism(path_or_text)
        else:
            load_mechanism_text(path_or_text, filename)
    for line in err.value.problems:
        assert PROBLEM.match(line), line
    return err.value.problems


def expectations(path):
    """The `# expect:` lines of a bad file, as full problem lines."""
    text = path.read_bytes().decode("utf-8", "replace")
    return [f"{path}:{m}" for m in re.findall(r"^# expect: (.*)$", text, re.M)]


# -- the catalogue ----------------------------------------------------------------------

@pytest.mark.parametrize("path", CATALOGUE, ids=lambda p: p.name)
def test_catalogue_loads(path):
    mechanism = load_mechanism(path)
    assert isinstance(mechanism, Mechanism)
    assert path.read_text().startswith("#"), "each file says where it comes from"
    assert mechanism.source == str(path)
    for p in mechanism.parameters:
        assert p.value is not None, f"{p.name} has no value: the numeric commands need one"


def test_catalogue_is_complete():
    assert {p.name for p in CATALOGUE} >= {"rrrp.yaml", "3rpr.yaml", "fourbar.yaml",
                                          "slider_crank.yaml", "fivebar.yaml", "3rrr.yaml"}


def test_rrrp_is_the_format_example():
    m = load_mechanism(ROOT / "mechanisms" / "rrrp.yaml")
    assert m.name == "RRRP linkage"
    assert m.description == "Closed 4-bar with three revolute joints and one prismatic joint."
    assert [(p.name, p.value, p.positive) for p in m.parameters] == [
        ("d0", 1.0, True), ("l1", 2.0, True), ("l2", 1.5, True), ("d3", 0.25, True)]
    assert all(p.symbol.is_positive for p in m.parameters)
    assert [link.name for link in m.links] == ["ground", "link1", "link2", "link3"]
    assert m.base == "ground" and m.mobile_links == ("link1", "link2", "link3")
    assert [(j.name, j.type, j.plus, j.minus) for j in m.joints] == [
        ("J0", JointType.R, "ground", "link1"), ("J1", JointType.R, "link1", "link2"),
        ("J2", JointType.R, "link2", "link3"), ("J3", JointType.P, "ground", "link3")]
    d0, l1, l2, d3 = m.design_symbols
    assert m.joints[0].points == ((0, d0), (0, 0))
    assert m.joints[3].points == ((0, 0), (0, -d3))
    assert m.joints[3].directions == ((1, 0), (1, 0))


def test_3rpr_order():
    m = load_mechanism(ROOT / "mechanisms" / "3rpr.yaml")
    assert [p.name for p in m.parameters] == [
        "d1", "d2", "d3", "d4", "d5", "d6", "b1", "b2", "beta", "a1", "a2", "alpha"]
    assert [j.name for j in m.joints] == [f"J{i}" for i in range(1, 10)]
    assert [link.name for link in m.links] == ["ground"] + [f"link{i}" for i in range(1, 8)]
    assert m.parameter("beta").angle and m.parameter("alpha").angle
    assert all(m.parameter(n).positive for n in ("a1", "a2", "b1", "b2"))


def _displacement(mechanism, link, pose):
    if link == mechanism.base:
        return sympy.eye(2), sympy.zeros(2, 1)
    t, x, y = pose[link]
    return (sympy.Matrix([[sympy.cos(t), -sympy.sin(t)], [sympy.sin(t), sympy.cos(t)]]),
            sympy.Matrix([x, y]))


def constraints(mechanism):
    """{joint: its two equations} per FORMAT.md, written out here independently of kcm.py."""
    pose = {L: sympy.symbols(pose_names(L), real=True) for L in mechanism.mobile_links}
    rows = {}
    for j in mechanism.joints:
        (Ap, ap), (Am, am) = (_displacement(mechanism, L, pose) for L in j.links)
        Pp = Ap * sympy.Matrix(j.points[0]) + ap
        Pm = Am * sympy.Matrix(j.points[1]) + am
        if j.type is JointType.R:  # A+ p+ + a+ - (A- p- + a-)
            rows[j.name] = list(Pp - Pm)
        else:  # Eq. (4)
            rp, rm = Ap * sympy.Matrix(j.directions[0]), Am * sympy.Matrix(j.directions[1])
            d = Pp - Pm
            rows[j.name] = [rp[0] * rm[1] - rp[1] * rm[0], d[0] * rm[1] - d[1] * rm[0]]
    return rows, pose


def same_up_to_sign(a, b):
    return any(sympy.simplify(sympy.expand_trig(a - s * b)) == 0 for s in (1, -1))


def test_rrrp_reproduces_eq_11():
    m = load_mechanism(ROOT / "mechanisms" / "rrrp.yaml")
    rows, pose = constraints(m)
    (t1, x1, y1), (t2, x2, y2), (t3, x3, y3) = (pose[L] for L in m.mobile_links)
    d0, l1, l2, d3 = m.design_symbols
    c, s = sympy.cos, sympy.sin
    eq11 = [-x1, d0 - y1, l1 * c(t1) + x1 - x2, l1 * s(t1) + y1 - y2,
            l2 * c(t2) + x2 - x3, l2 * s(t2) + y2 - y3, -s(t3), d3 + s(t3) * x3 - c(t3) * y3]
    ours = [e for name in ("J0", "J1", "J2", "J3") for e in rows[name]]
    assert all(same_up_to_sign(a, b) for a, b in zip(ours, eq11))


def test_3rpr_reproduces_eq_16():
    m = load_mechanism(ROOT / "mechanisms" / "3rpr.yaml")
    rows, pose = constraints(m)
    t, x, y = ({i: pose[f"link{i}"][k] for i in range(1, 8)} for k in range(3))
    P = {p.name: p.symbol for p in m.parameters}
    c, s = sympy.cos, sympy.sin
    eq16 = {
        "J1": [-x[1], -y[1]],
        "J2": [P["b1"] - x[2], -y[2]],
        "J3": [-x[3] + P["b2"] * c(P["beta"]), -y[3] + P["b2"] * s(P["beta"])],
        "J7": [x[4] - x[7] - P["d4"] * s(t[4]), y[4] - y[7] + P["d4"] * c(t[4])],
        "J8": [x[5] - x[7] - P["a1"] * c(t[7]) - P["d5"] * s(t[5]),
               y[5] - y[7] + P["d5"] * c(t[5]) - P["a1"] * s(t[7])],
        "J9": [x[6] - x[7] - P["a2"] * c(P["alpha"] + t[7]) - P["d6"] * s(t[6]),
               y[6] - y[7] + P["d6"] * c(t[6]) - P["a2"] * s(P["alpha"] + t[7])],
    }
    for i in (1, 2, 3):  # the P joints J4, J5, J6
        eq16[f"J{i + 3}"] = [
            s(t[i] - t[i + 3]),
            P[f"d{i}"] + (y[i] - y[i + 3]) * c(t[i]) - (x[i] - x[i + 3]) * s(t[i])]
    for name, expected in eq16.items():
        assert all(same_up_to_sign(a, b) for a, b in zip(rows[name], expected)), name


@pytest.mark.parametrize("path", CATALOGUE, ids=lambda p: p.name)
def test_catalogue_values_assemble(path):
    """The file's values admit a configuration: the constraints solve numerically."""
    m = load_mechanism(path)
    rows, pose = constraints(m)
    unknowns = [v for L in m.mobile_links for v in pose[L]]
    equations = [e.subs(m.values()) for pair in rows.values() for e in pair]
    f = sympy.lambdify(unknowns, equations, "numpy")
    rng = np.random.default_rng(1)
    best = min((least_squares(lambda u: np.array(f(*u), dtype=float),
                              rng.uniform(-2, 2, len(unknowns)), xtol=1e-15, ftol=1e-15,
                              gtol=1e-15)
                for _ in range(5)), key=lambda r: r.cost)
    assert np.max(np.abs(f(*best.x))) < 1e-9


# -- the bad inputs: exact problems ------------------------------------------------------

@pytest.mark.parametrize("path", BAD, ids=lambda p: p.name)
def test_bad_input(path):
    expected = expectations(path)
    assert expected, f"{path.name} names no expected problem"
    assert problems_of(path) == expected


def test_bad_files_cover_every_message():
    """Each message kind of the format has a bad file (texts are kept stable for tests)."""
    lines = [line for path in BAD for line in expectations(path)]
    messages = {line.split(": ", 2)[2] for line in lines}
    for required in [
        "unknown key 'foo'", "missing key 'base'", "duplicate name 'link1'",
        "duplicate key 'type'", "not an identifier: '1abc'", "reserved name 'pi'",
        "non-numeric value 'abc'", "value -1 violates positive: true",
        "unknown link 'foo'", "unknown joint type 'Q'", "unknown link 'leg9'",
        "joint on one link 'link1'", "missing key 'directions'",
        "unexpected key 'directions' for an R joint", "zero slide direction",
        "undeclared symbol 'q'",
        "invalid expression '__import__('os').system('touch x')': "
        "calls to '__import__' are not allowed",
        "link 'link2' is not connected to the base", "expected a list", "expected a mapping",
        "expected a number", "empty file", "expected 2 items, got 3",
    ]:
        assert required in messages, required


def test_paths_and_positions():
    problems = problems_of(BAD_DIR / "unknown_link.yaml")
    assert problems == [f"{ROOT / 'tests' / 'bad' / 'unknown_link.yaml'}:9:23: "
                        f"joints[2].links: unknown link 'leg9'"]
    text = PIN.replace("[X, 0]]", "[0, q]]")
    assert problems_of(text) == ["m.yaml:4:58: joints[0].points[1][1]: undeclared symbol 'q'"]


def test_several_errors_reported_together():
    problems = problems_of(BAD_DIR / "many_errors.yaml")
    assert len(problems) == 8
    lines = [int(re.match(r".*?\.yaml:(\d+):", p).group(1)) for p in problems]
    assert lines == sorted(lines), "in file order"
    assert len({p.split(": ", 2)[2] for p in problems}) == 8


def test_format_problems():
    with pytest.raises(MechanismError) as err:
        load_mechanism(BAD_DIR / "many_errors.yaml")
    text = format_problems(err.value)
    assert text.splitlines() == err.value.problems
    assert str(err.value) == text


# -- hostile input ------------------------------------------------------------------------

def test_code_in_a_coordinate_is_never_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "evil.yaml"
    path.write_text(PIN.replace("X", "\"__import__('os').system('touch x')\""))
    assert problems_of(path) == [
        f"{path}:4:55: joints[0].points[1][0]: invalid expression "
        f"'__import__('os').system('touch x')': calls to '__import__' are not allowed"]
    path.write_text(PIN.replace("links: [ground", "links: !!python/object/apply:os.system "
                                                  "['touch x']\nx: [ground"))
    problems_of(path)  # a python tag is a tag like any other: never constructed
    assert not (tmp_path / "x").exists()


def test_alias_bomb_refused_quickly():
    problems = problems_of(BAD_DIR / "alias_bomb.yaml")
    assert problems[0].endswith("$: refused: aliases expand to more than 50000 nodes")


def test_bigger_alias_bomb_refused_quickly():
    lines = ['l0: &l0 ["lol", "lol"]']
    lines += [f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 2)}]" for i in range(1, 60)]
    text = "\n".join(lines) + "\nlinks: *l59\nbase: ground\njoints: []\n"  # 2^60 nodes
    problems = problems_of(text)
    assert "refused: aliases expand to more than" in problems[0]


def test_huge_file_refused_before_reading(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as f:
        f.truncate(100 * 1024 * 1024)  # sparse: 100 MB without writing them
    assert problems_of(path) == [f"{path}:1:1: $: file too large (the limit is {MAX_BYTES} bytes)"]


def test_just_over_the_limit(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_bytes(b"#" * MAX_BYTES + b"\n")
    assert problems_of(path)[0].endswith("file too large (the limit is 262144 bytes)")
    assert problems_of("#" * (MAX_BYTES + 1))[0].endswith("file too large (the limit is "
                                                          "262144 bytes)")


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_endless_device_read_is_bounded():
    assert problems_of(Path("/dev/zero"))[0].endswith("file too large (the limit is "
                                                      "262144 bytes)")


def test_many_nodes_refused_quickly():
    text = "links: [" + "a, " * 100_000 + "]\n"
    problems = problems_of(text[:MAX_BYTES])
    assert problems[0].endswith("$: refused: more than 20000 YAML nodes")


def test_expression_budget():
    joint = "  - {type: R, links: [bar, ground], points: [[0, 0], ['%s', 0]]}\n"
    text = ("parameters: {a: 1}\nlinks: [ground, bar]\nbase: ground\njoints:\n"
            + "".join(joint % "+".join(["sin(a)^2"] * 40) for _ in range(40)))
    problems = problems_of(text)
    assert len(problems) == 1
    assert problems[0].endswith("refused: the expressions total more than 10000 characters"
                                " (YAML aliases counted each time used)")


def test_expression_budget_counts_aliases_each_time_used():
    """A 17-character expression reused 1000 times through an alias is 17,000 characters
    of work for the later stages: over the budget, although the text is short."""
    head = ("parameters: {a: 1, b: 2}\nlinks: [ground, bar]\nbase: ground\njoints:\n"
            "  - {type: R, links: [bar, ground], points: [[&e '(a+b)^2*(a-b)^2', 0], [0, 0]]}\n")
    joint = "  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}\n"
    problems = problems_of(head + joint * 150)
    assert len(problems) == 1, problems
    assert "refused: the expressions total more than" in problems[0]
    assert "aliases counted each time used" in problems[0]


def test_expression_terms_budget_counts_aliases():
    """Each use of an aliased expression charges its terms once multiplied out."""
    head = ("parameters: {a: 1, b: 2, c: 3}\nlinks: [ground, bar]\nbase: ground\njoints:\n"
            "  - {type: R, links: [bar, ground], points: [[&e '(a+b+c)^9', 0], [0, 0]]}\n")
    joint = "  - {type: R, links: [bar, ground], points: [[*e, 0], [0, 0]]}\n"
    assert len(load_mechanism_text(head + joint * 5).joints) == 6  # 6 × 55 terms
    problems = problems_of(head + joint * 40)  # 41 × 55 > 2000
    assert len(problems) == 1 and "2000 terms once multiplied out" in problems[0], problems


@pytest.mark.parametrize("text", ["((a+b+c+d+e+f+g+h)^4)^16", "(a+b+c+d+e+f)^16",
                                  "(cos(a)+sin(b)+cos(c)+sin(d))^10"])
def test_expansion_bombs_are_refused_before_expanding(text):
    names = "abcdefgh"
    doc = ("parameters: {" + ", ".join(f"{n}: 1" for n in names) + "}\n"
           "links: [ground, bar]\nbase: ground\njoints:\n"
           f"  - {{type: R, links: [bar, ground], points: [['{text}', 0], [0, 0]]}}\n")
    problems = problems_of(doc)
    assert len(problems) == 1 and "too large once multiplied out" in problems[0], problems


@pytest.mark.parametrize("path, message", [
    ("missing.yaml", "cannot read file: No such file or directory"),
    (".", "cannot read file: Is a directory"),
])
def test_unreadable(tmp_path, path, message):
    target = tmp_path / path
    assert problems_of(target) == [f"{target}:1:1: $: {message}"]


@pytest.mark.parametrize("text, message", [
    ("", "1:1: $: empty file"),
    ("# just a comment\n", "1:1: $: empty file"),
    ("just a string", "1:1: $: expected a mapping"),
    ("[1, 2]", "1:1: $: expected a mapping"),
    ("a: [1, 2", "1:9: $: not valid YAML: expected ',' or ']', but got '<stream end>'"),
    ("a: b: c", "1:5: $: not valid YAML: mapping values are not allowed here"),
    ("\tlinks: []", "1:1: $: not valid YAML: found character '\\t' that cannot start any token"),
    ("a: *nowhere", "1:4: $: not valid YAML: found undefined alias 'nowhere'"),
    ("a: &x 1\nb: &x 2", "2:4: $: not valid YAML: found duplicate anchor 'x'"),
    ("a: \"\\q\"", "1:6: $: not valid YAML: found unknown escape character 'q'"),
])
def test_not_yaml(text, message):
    assert problems_of(text) == [f"m.yaml:{message}"]


def test_bytes_that_are_not_utf8():
    assert problems_of(b"links: [\xff]\n") == ["m.yaml:1:9: $: not UTF-8 text (byte 0xff)"]


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=200))
def test_garbage_never_raises_anything_else(data):
    try:
        load_mechanism_text(data, "g.yaml")
    except MechanismError as err:
        assert err.problems and all(PROBLEM.match(p) for p in err.problems)


@settings(max_examples=80, deadline=None)
@given(st.data())
def test_damaged_catalogue_files_never_raise_anything_else(data):
    text = data.draw(st.sampled_from(CATALOGUE)).read_text()
    start = data.draw(st.integers(0, len(text) - 1))
    length = data.draw(st.integers(1, 20))
    insert = data.draw(st.sampled_from(["", "x", "[", "{", ":", "-", "'", "q", "0", "\n  "]))
    damaged = text[:start] + insert + text[start + length:]
    try:
        load_mechanism_text(damaged, "d.yaml")
    except MechanismError as err:
        assert err.problems and all(PROBLEM.match(p) for p in err.problems)


# -- what valid files mean ------------------------------------------------------------------

def test_numbers_are_exact():
    m = load_mechanism_text(PIN.replace("X", "0.1"), "m.yaml")
    assert m.joints[0].points[1] == (sympy.Rational(1, 10), 0)
    m = load_mechanism_text(PIN.replace("X", "'1/3 + 0.25'"), "m.yaml")
    assert m.joints[0].points[1][0] == sympy.Rational(7, 12)


def test_caret_is_power():
    text = "parameters: {a: 2}\n" + PIN.replace("X", "a^2 + 2^-1")
    m = load_mechanism_text(text, "m.yaml")
    a = m.parameter("a").symbol
    assert m.joints[0].points[1][0] == a**2 + sympy.Rational(1, 2)


def test_parameter_forms_and_symbols():
    text = """\
parameters:
  p: {positive: true, value: 2}
  n: {nonzero: true, value: -1.5}
  t: {angle: true, value: 0.25}
  r: 3
  u:
  v: {}
""" + PIN.replace("X", "p + n + t + r + u + v")
    m = load_mechanism_text(text, "m.yaml")
    assert [p.name for p in m.parameters] == ["p", "n", "t", "r", "u", "v"]  # as declared
    p, n, t, r, u, v = m.parameters
    assert p.symbol.is_positive and p.positive and p.value == 2.0
    assert n.symbol.is_nonzero and n.symbol.is_real and n.nonzero and n.value == -1.5
    assert n.symbol.is_positive is None
    assert t.angle and t.symbol.is_real and t.symbol.is_positive is None
    assert r.value == 3.0 and r.symbol.is_real and not (r.positive or r.nonzero or r.angle)
    assert u.value is None and v.value is None
    assert isinstance(p.value, float)
    assert m.values() == {p.symbol: 2.0, n.symbol: -1.5, t.symbol: 0.25, r.symbol: 3.0}
    assert (p.where.line, p.where.col) == (2, 3)


def test_defaults_and_link_mappings():
    text = """\
links:
  - ground
  - {name: bar, description: the moving bar}
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [0, 0]]}
  - {name: again, type: R, links: [bar, ground], points: [[1, 0], [1, 0]]}
"""
    m = load_mechanism_text(text, "some/dir/pin_joint.yaml")
    assert m.name == "pin_joint" and m.description == ""
    assert m.parameters == ()
    assert [(link.name, link.description) for link in m.links] == [
        ("ground", ""), ("bar", "the moving bar")]
    assert [j.name for j in m.joints] == ["J0", "again"]
    assert (m.joints[1].where.line, m.joints[1].where.col) == (7, 5)
    assert m.links[1].where.file == "some/dir/pin_joint.yaml"


def test_moderate_aliases_are_fine():
    text = """\
links: [ground, slider]
base: ground
joints:
  - {type: P, links: [slider, ground], points: [[0, 0], [0, 1]],
     directions: &x [[1, 0], [1, 0]]}
  - {type: P, links: [slider, ground], points: [[0, 0], [0, 2]], directions: *x}
"""
    m = load_mechanism_text(text, "m.yaml")
    assert m.joints[0].directions == m.joints[1].directions == ((1, 0), (1, 0))


def test_text_and_bytes_and_bom():
    text = PIN.replace("X", "1")
    for source in (text, text.encode(), b"\xef\xbb\xbf" + text.encode()):
        assert load_mechanism_text(source, "m.yaml").joints[0].points[1] == (1, 0)
