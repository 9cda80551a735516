"""Part 4 (issue 5, item 1): hostile input never crashes, hangs, runs code or eats memory.

Properties, for every input (random valid mechanisms, mutated catalogue files, hostile
YAML, random expression strings, and the committed corpus in tests/corpus/):

- the exit status is 0, 1, 2 or 3 and stderr never holds a traceback;
- status 2 comes with `FILE:LINE:COL: path: reason` on every stderr line;
- nothing is executed: no file appears in the working directory, no process is started,
  and no code object built from the input's text is ever run (a Python audit hook watches);
- memory is bounded (RLIMIT_AS in forked children and subprocesses, tracemalloc in-process);
- no command hangs on any corpus file (a hard per-command kill, well above `--timeout`).

Most examples run in-process (`clirun.run_inprocess`, the real `kcm_cli.cli.main`); the
corpus runs in forked children of the warm test process (hard time and memory limits at a
millisecond each); a handful run as real subprocesses. Hypothesis is seeded
(derandomize=True, no example database), so CI sees the same examples every time.
"""
from __future__ import annotations

import json
import os
import sys
import time
import tracemalloc
from pathlib import Path

import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import strategies as S
from clirun import (CATALOGUE, CORPUS, LOCATED, problems, run_forked_many, run_inprocess,
                    run_subprocess)
from kcm_cli.io.expressions import ExpressionError, parse_expression
from kcm_cli.io.loader import load_mechanism_text
from kcm_cli.io.model import MechanismError


def seeded(n: int):
    """Deterministic hypothesis settings with `n` examples (CI sees the same inputs)."""
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture,
                                           HealthCheck.data_too_large])


# The catalogue without its comment lines: mutations then land in the data, not in prose.
CATALOGUE_TEXTS = ["\n".join(l for l in p.read_text().splitlines() if not l.startswith("#"))
                   for p in sorted(CATALOGUE.glob("*.yaml"))]
MARKER = "pwned"  # every hostile payload in strategies.py and the corpus names this file

# ------------------------------------------------------------------------ audit watch
# An audit hook sees what Python does on our behalf. Hooks cannot be removed, so this one
# records only while armed (around a kcm call) and costs nothing otherwise.

_SPAWNS = ("os.system", "os.exec", "os.spawn", "os.posix_spawn", "os.fork", "os.forkpty",
           "subprocess.Popen", "pty.spawn", "socket.connect", "socket.bind", "os.kill",
           "os.remove", "os.rmdir", "os.rename", "shutil.rmtree", "os.chmod", "ctypes.dlopen",
           "webbrowser.open")
_watch = {"armed": False, "events": []}


def _mentions_marker(code) -> bool:
    for const in getattr(code, "co_consts", ()):
        if isinstance(const, str) and MARKER in const:
            return True
        if hasattr(const, "co_consts") and _mentions_marker(const):
            return True
    # Code compiled from text at run time (not from a module file) that calls out.
    return str(getattr(code, "co_filename", "")).startswith("<") and any(
        n in ("popen", "Popen", "check_output", "__import__", "spawnv", "execv")
        for n in getattr(code, "co_names", ()))


def _audit(event, args):
    if not _watch["armed"]:
        return
    if event in _SPAWNS:
        _watch["events"].append((event, repr(args)[:200]))
    elif event == "exec" and args and _mentions_marker(args[0]):
        _watch["events"].append((event, repr(args[0])[:200]))
    elif event == "open" and len(args) >= 3:
        path, mode, flags = args[0], args[1], args[2]
        writing = (isinstance(mode, str) and any(c in mode for c in "wax+")) or (
            isinstance(flags, int) and flags & (os.O_WRONLY | os.O_RDWR | os.O_CREAT))
        if writing and "__pycache__" not in str(path) and ".matplotlib" not in str(path) \
                and "fontlist" not in str(path):
            _watch["events"].append((event, repr(args)[:200]))


sys.addaudithook(_audit)


class watched:
    """`with watched(cwd) as w:` run kcm; then `w.events` (spawns, writes, runs of the input's
    code) and `w.new_files` (anything that appeared in `cwd` or its parent)."""

    def __init__(self, cwd: Path):
        self.cwd = Path(cwd)

    def _listing(self):
        return {p for d in (self.cwd, self.cwd.parent) for p in d.iterdir()}

    def __enter__(self):
        self.before = self._listing()
        self.old_cwd = os.getcwd()
        os.chdir(self.cwd)
        _watch["events"] = []
        _watch["armed"] = True
        return self

    def __exit__(self, *exc):
        _watch["armed"] = False
        os.chdir(self.old_cwd)
        self.events = list(_watch["events"])
        self.new_files = sorted(str(p) for p in self._listing() - self.before)
        return False


@pytest.fixture
def sandbox(tmp_path):
    """An empty working directory (and a file slot for the input, outside it)."""
    work = tmp_path / "work"
    work.mkdir()
    return work


def write(sandbox: Path, text, name="input.yaml") -> str:
    path = sandbox.parent / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
    return str(path)


def assert_kept(run, located=True):
    found = problems(run, located=located)
    assert not found, f"{'; '.join(found)}\n{run}"


# ------------------------------------------------------------- random valid mechanisms


def _check_meaning(cmd, run, doc):
    """Beyond the promises: what the JSON says agrees with the file."""
    if run.status != 0 and cmd != "grashof":
        pytest.fail(f"a valid file must not fail: {run}")
    out = json.loads(run.stdout)
    k, t = len(doc["links"]) - 1, len(doc["joints"])
    if cmd == "graph":
        assert (out["k"], out["t"], out["mobility"]) == (k, t, 3 * k - 2 * t)
        assert len(out["loops"]) == t - k  # the graph is connected: t − k independent loops
    elif cmd == "equations":
        assert len(out["equations"]) == 2 * t and len(out["pose"]) == 3 * k
    elif cmd == "jacobian":
        assert out["rows"] == len(out["matrix"]) and out["rows"] <= 2 * t
        assert all(len(r) == out["cols"] for r in out["matrix"])
        # Corank is preserved: each unit pivot or branch removes one row and one column.
        removed = len(out["eliminated"]) + len(out["branches"])
        assert (out["rows"], out["cols"]) == (2 * t - removed, 3 * k - removed)
    elif cmd == "grashof":
        params = set(out["parameters"])
        ids = [c["id"] for c in out["conditions"]]
        assert len(ids) == len(set(ids)), ids
        names = {n: sympy.Symbol(n) for n in params}
        for c in out["conditions"]:
            assert c["corank"] >= 1
            for f in c["factors"] + (c.get("all_of") or []):
                e = sympy.sympify(f, locals=names)  # FORMAT.md: sympify reads them
                assert {s.name for s in e.free_symbols} <= params, f
        assert out["complete"] is (run.status == 0)


@seeded(50)
@given(doc=S.mechanism_docs(max_mobile=4, max_chords=2))
def test_random_valid_mechanisms(sandbox, doc):
    path = write(sandbox, S.to_yaml(doc))
    for cmd, extra in (("graph", []), ("equations", []), ("jacobian", ["--reduced"]),
                       ("grashof", ["--timeout", "5"])):
        with watched(sandbox) as w:
            run = run_inprocess([cmd, path, "--format", "json", *extra])
        assert_kept(run)
        assert not w.events and not w.new_files, (w.events, w.new_files)
        _check_meaning(cmd, run, doc)


@seeded(15)
@given(doc=S.mechanism_docs(max_mobile=3, max_chords=2))
def test_random_valid_mechanisms_text_and_latex(sandbox, doc):
    path = write(sandbox, S.to_yaml(doc))
    for cmd in ("graph", "equations", "jacobian", "grashof"):
        for fmt in ("text", "latex"):
            run = run_inprocess([cmd, path, "--format", fmt]
                                + (["--timeout", "5"] if cmd == "grashof" else []))
            assert_kept(run)
            assert run.status in ((0, 3) if cmd == "grashof" else (0,)), run


@seeded(20)
@given(doc=S.mechanism_docs(max_mobile=4, max_chords=2).filter(S.numeric_values))
def test_random_valid_mechanisms_numeric_commands(sandbox, doc):
    """`check` and `assemble` on designs with values: a verdict, or a one-line refusal
    (the design does not assemble), and JSON that is JSON (no NaN)."""
    path = write(sandbox, S.to_yaml(doc))
    for cmd in (["check", "--timeout", "1"], ["assemble"]):
        with watched(sandbox) as w:
            run = run_inprocess([cmd[0], path, "--format", "json", *cmd[1:]])
        assert_kept(run, located=False)
        assert not w.events and not w.new_files, (w.events, w.new_files)
        if run.status == 2:
            assert all(l.startswith("kcm: ") for l in run.stderr.strip().splitlines()), run
        elif cmd[0] == "check":
            assert run.status in (0, 1, 3), run
            assert isinstance(json.loads(run.stdout)["regular"], bool)


# --------------------------------------------------------------- hostile and mutated


@seeded(100)
@given(text=S.mutated(CATALOGUE_TEXTS))
def test_mutated_catalogue_files(sandbox, text):
    path = write(sandbox, text)
    for cmd, extra in (("graph", []), ("equations", []),
                       ("grashof", ["--timeout", "3"])):
        with watched(sandbox) as w:
            run = run_inprocess([cmd, path, "--format", "json", *extra])
        assert_kept(run)
        assert run.status in (0, 2, 3), run
        assert not w.events and not w.new_files, (w.events, w.new_files)


@seeded(60)
@given(doc=S.mechanism_docs(max_mobile=3, max_chords=1), data=st.data())
def test_mutated_random_mechanisms(sandbox, doc, data):
    text = data.draw(S.mutated([S.to_yaml(doc)]))
    path = write(sandbox, text)
    run = run_inprocess(["jacobian", "--reduced", path, "--format", "json"])
    assert_kept(run)
    assert run.status in (0, 2), run


@seeded(80)
@given(data=st.binary(max_size=400))
def test_random_bytes(sandbox, data):
    path = write(sandbox, data)
    run = run_inprocess(["graph", path])
    assert_kept(run)
    assert run.status in (0, 2), run


SLOT_TEMPLATE = """name: @name@
parameters: {l1: @l1@, l2: {value: @l2@}}
links: [ground, @link@, slider]
base: @base@
joints:
  - {type: @type@, links: [@plus@, ground], points: [[@x@, @y@], [0, 0]]}
  - @joint@
"""
SLOT_DEFAULTS = {
    "name": "'slot test'", "l1": "{positive: true, value: 1.5}", "l2": "2", "link": "bar",
    "base": "ground", "type": "R", "plus": "bar", "x": "l1", "y": "0",
    "joint": "{type: P, links: [slider, bar], points: [[0, 0], [0, 0]], "
             "directions: [[1, 0], [1, 0]]}",
}


@seeded(80)
@given(value=S.hostile_value(), slot=st.sampled_from(sorted(SLOT_DEFAULTS)))
def test_hostile_value_in_every_slot(sandbox, value, slot):
    """A slider file with one slot (a key's value, a list item, a joint) made hostile."""
    text = SLOT_TEMPLATE
    for key, default in SLOT_DEFAULTS.items():
        text = text.replace(f"@{key}@", value if key == slot else default)
    path = write(sandbox, text)
    with watched(sandbox) as w:
        run = run_inprocess(["equations", path, "--format", "json"])
    assert_kept(run)
    assert run.status in (0, 2), run
    assert not w.events and not w.new_files, (w.events, w.new_files)


# ----------------------------------------------------------------------- expressions

_SEMANTIC_REFUSALS = ("not finite", "not real", "power too large", "number too big",
                      "is too large", "exponent must be", "more than")


@seeded(250)
@given(text=S.expression_strings())
def test_expression_strings_parse_or_are_refused(sandbox, text):
    """The parser returns a finite real expression over the declared names, or refuses with
    an ExpressionError; nothing else, and nothing runs."""
    a, b = sympy.Symbol("a", positive=True), sympy.Symbol("b", real=True)
    with watched(sandbox) as w:
        try:
            e = parse_expression(text, {"a": a, "b": b})
        except ExpressionError as err:
            assert err.message and "\n" not in err.message
            e = None
    assert not w.events and not w.new_files, (w.events, w.new_files)
    if e is not None:
        assert isinstance(e, sympy.Expr)
        assert e.free_symbols <= {a, b}
        assert not e.has(sympy.I, sympy.zoo, sympy.oo, sympy.nan)
        assert not any(p.base.is_negative and not p.exp.is_integer for p in e.atoms(sympy.Pow))


@seeded(120)
@given(text=S.expression_trees())
def test_expressions_of_the_grammar_are_accepted(text):
    """Anything built from the documented grammar parses, unless its value is refused for
    what it is (division by zero, a negative square root, a too-large power)."""
    try:
        parse_expression(text, {"a": sympy.Symbol("a", positive=True),
                                "b": sympy.Symbol("b", real=True)})
    except ExpressionError as err:
        assert any(r in err.message for r in _SEMANTIC_REFUSALS), (text, err.message)


@seeded(80)
@given(text=S.expression_strings(), where=st.sampled_from(["point", "direction", "value"]))
def test_expression_strings_in_a_file(sandbox, text, where):
    coord = json.dumps(text)  # a YAML double-quoted string is a JSON string
    point, direction, value = "a", "1", "1.5"
    if where == "point":
        point = coord
    elif where == "direction":
        direction = coord
    else:
        value = coord
    path = write(sandbox, (
        f"parameters: {{a: {{positive: true, value: {value}}}, b: 0.5}}\n"
        "links: [ground, bar, slider]\nbase: ground\njoints:\n"
        f"  - {{type: R, links: [bar, ground], points: [[{point}, 0], [0, b]]}}\n"
        "  - {type: P, links: [slider, bar], points: [[0, 0], [0, 0]],\n"
        f"     directions: [[{direction}, 0], [1, 0]]}}\n"))
    with watched(sandbox) as w:
        run = run_inprocess(["equations", path, "--format", "json"])
    assert_kept(run)
    assert run.status in (0, 2), run
    assert not w.events and not w.new_files, (w.events, w.new_files)


@pytest.mark.parametrize("payload", S.DANGEROUS[:18])
def test_code_in_expressions_is_refused_and_never_run(sandbox, payload):
    path = write(sandbox, (
        "parameters: {a: 1}\nlinks: [ground, bar]\nbase: ground\njoints:\n"
        f"  - {{type: R, links: [bar, ground], points: [[{json.dumps(payload)}, 0], [0, 0]]}}\n"))
    with watched(sandbox) as w:
        run = run_inprocess(["equations", path])
    assert run.status == 2 and not problems(run), run
    assert "joints[0].points[0][0]" in run.stderr
    assert not w.events and not w.new_files, (w.events, w.new_files)
    assert not (sandbox / MARKER).exists() and not (sandbox.parent / MARKER).exists()


# -------------------------------------------------------------------- bounded memory


def _hostile_texts():
    bomb = ["a: &a [" + ", ".join(["x"] * 10) + "]"]
    for i, n in enumerate("bcdefghij"):
        prev = "a" if i == 0 else "bcdefghij"[i - 1]
        bomb.append(f"{n}: &{n} [" + ", ".join([f"*{prev}"] * 10) + "]")
    return {
        "alias bomb": "\n".join(bomb) + "\n",
        "deep lists": "links: " + "[" * 100_000 + "]" * 100_000 + "\n",
        "deep maps": "a: " + "{a: " * 20_000 + "1" + "}" * 20_000 + "\n",
        "many nodes": "links: [" + ", ".join(["x"] * 60_000) + "]\n",
        "long string": "name: \"" + "x" * 250_000 + "\"\n",
        "long expression": ("parameters: {a: 1}\nlinks: [ground, b]\nbase: ground\njoints:\n"
                            "  - {type: R, links: [b, ground], points: [[\""
                            + "+".join(["a"] * 120_000) + "\", 0], [0, 0]]}\n"),
        "big integer": "parameters: {a: " + "9" * 200_000 + "}\n",
        "power tower": ("parameters: {a: 1}\nlinks: [ground, b]\nbase: ground\njoints:\n"
                        "  - {type: R, links: [b, ground], points: [[\"" + "^".join(["9"] * 300)
                        + "\", 0], [0, 0]]}\n"),
    }


@pytest.mark.parametrize("name", list(_hostile_texts()))
def test_hostile_yaml_is_refused_with_bounded_memory(name):
    text = _hostile_texts()[name]
    tracemalloc.start()
    try:
        load_mechanism_text(text, "hostile.yaml")
        refused = None
    except MechanismError as err:
        refused = err
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert refused is not None, name
    assert all(LOCATED.match(p) for p in refused.problems), refused.problems
    assert peak < 200 * 2**20, (name, peak / 2**20)  # MiB; the files are ≤ 256 KiB


# ------------------------------------------------------------------ the corpus (item 3)

CORPUS_FILES = sorted(CORPUS.glob("*.yaml"))
TIMEOUT = "1"  # --timeout of the commands that have one, on the corpus
HANG = 12.0  # seconds: a command still running after this is a hang, and is killed

# Every command that reports, each once, in a format its reporter must handle; pictures and
# pages go to OUT (a directory per run), and the working directory must stay empty.
CORPUS_COMMANDS = {
    "graph": ["graph"],
    "equations": ["equations", "--format", "json"],
    "jacobian": ["jacobian", "--format", "latex"],
    "jacobian-reduced": ["jacobian", "--reduced"],
    "analyze": ["analyze", "--format", "json", "--timeout", TIMEOUT],
    "grashof": ["grashof", "--format", "json", "--timeout", TIMEOUT],
    "singular": ["singular", "--timeout", TIMEOUT],
    "check": ["check", "--format", "json", "--timeout", TIMEOUT],
    "assemble": ["assemble", "--format", "json", "--timeout", TIMEOUT],
    "draw": ["draw", "-o", "OUT/drawing.svg", "--timeout", TIMEOUT],
    "cspace": ["cspace", "-o", "OUT/cspace.svg", "--timeout", TIMEOUT],
    "report": ["report", "-o", "OUT/report.html", "--timeout", TIMEOUT],
}
NUMERIC = ("check", "assemble", "draw", "cspace", "report")

# (command, file stem) pairs that fail today, each reported to the command's owner. Crashes
# are strict xfails (a fix shows up as XPASS, and the entry is removed); overruns of the hang
# limit depend on the machine's load, so those are not strict.
# None today: the off-axis 6R/7R loops, once in-process hangs of the sign families, now
# finish (their factors kept in ± form, deadline checks inside the sign-family loops).
HANGS: set = set()
KNOWN: dict = {}


def test_corpus_is_committed():
    assert len(CORPUS_FILES) >= 30
    kinds = {p.name.split("_")[0] for p in CORPUS_FILES}
    assert {"hostile", "degenerate", "big", "budget", "valid"} <= kinds


@pytest.fixture(scope="module")
def corpus_runs(tmp_path_factory):
    """Every corpus command on every corpus file, two at a time in forked children of this
    warm process (what the picture commands import is imported first)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401
    import scipy.optimize  # noqa: F401

    root = tmp_path_factory.mktemp("corpus")
    jobs, keys, dirs = [], [], []
    for path in CORPUS_FILES:
        for name, cmd in CORPUS_COMMANDS.items():
            i = len(jobs)
            work, out = root / f"work{i}", root / f"out{i}"
            work.mkdir()
            out.mkdir()
            argv = [cmd[0], str(path)] + [a.replace("OUT", str(out)) for a in cmd[1:]]
            jobs.append((argv, str(work)))
            keys.append((name, path.stem))
            dirs.append(work)
    runs = run_forked_many(jobs, timeout=HANG, parallel=2)
    return {k: (r, d) for k, r, d in zip(keys, runs, dirs)}


def _corpus_cases():
    for path in CORPUS_FILES:
        for name in CORPUS_COMMANDS:
            marks = ()
            if (name, path.stem) in KNOWN:
                marks = pytest.mark.xfail(strict=(name, path.stem) not in HANGS,
                                          reason=KNOWN[(name, path.stem)])
            yield pytest.param(name, path.stem, id=f"{name}-{path.stem}", marks=marks)


@pytest.mark.parametrize("name, stem", list(_corpus_cases()))
def test_corpus_never_hangs_or_crashes(corpus_runs, name, stem):
    run, work = corpus_runs[(name, stem)]
    # Located messages are the loader's promise; numeric commands may also refuse a valid
    # file's design (no values, does not assemble) with a one-line `kcm: reason`.
    numeric = name in NUMERIC
    found = problems(run, located=not numeric)
    if run.status == 2 and numeric:
        lines = [l for l in run.stderr.splitlines() if l.strip()]
        if not all(LOCATED.match(l) or l.startswith("kcm: ") for l in lines):
            found.append(f"status 2 message neither located nor 'kcm: reason': {lines[:3]}")
    assert not found, f"{'; '.join(found)}\n{run}"
    assert not list(Path(work).iterdir()), "files appeared in the working directory"


# --------------------------------------------------------------- real subprocesses


@pytest.mark.parametrize("name", ["hostile_alias_bomb_points", "hostile_deep_nesting",
                                  "hostile_python_tags", "hostile_expression_injection",
                                  "hostile_long_expression"])
def test_subprocess_hostile_files(name, tmp_path):
    """A fresh interpreter, 2 GiB of address space (RLIMIT_AS): located errors, no
    traceback, no file created (the 60 s kill is a hang detector, not a timing claim)."""
    path = CORPUS / f"{name}.yaml"
    run = run_subprocess(["grashof", str(path), "--format", "json"], timeout=60,
                         cwd=str(tmp_path))
    assert run.status == 2 and not problems(run), run
    assert run.stdout == ""
    assert not list(tmp_path.iterdir())


def test_subprocess_memory_limit_is_real(tmp_path):
    """The RLIMIT_AS used above does bite: a child that allocates 3 GiB fails (so a kcm
    run that stayed under it really stayed under 2 GiB)."""
    import subprocess

    from clirun import GiB

    code = "b = bytearray(3 * 2**30)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60,
                       preexec_fn=lambda: __import__("resource").setrlimit(
                           __import__("resource").RLIMIT_AS, (2 * GiB, 2 * GiB)))
    assert r.returncode != 0 and b"MemoryError" in r.stderr
