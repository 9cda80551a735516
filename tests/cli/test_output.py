"""Output a mechanism engineer can publish (issue 11): text never cut, LaTeX with one
numbered equation per condition in the compact line's order, `--standalone` documents,
colour only where wanted, `kcm` alone helps."""
from __future__ import annotations

import io
import json
import os
import re
import shutil
import subprocess
import sys

import pytest

from kcm_cli import cli, report

from paths import CATALOGUE, ROOT


def kcm(capsys, *args):
    with pytest.raises(SystemExit) as e:
        cli.main(list(args))
    out, err = capsys.readouterr()
    report.configure(color=None, full=False, standalone=False)  # the options' settings
    return e.value.code, out, err


@pytest.fixture(scope="module")
def rpr_outputs():
    """`kcm grashof 3rpr.yaml` as text into a pipe, and as JSON (run once: ~3 s each)."""
    def run(*extra):
        p = subprocess.run([sys.executable, "-m", "kcm_cli", "grashof",
                            str(CATALOGUE / "3rpr.yaml"), *extra], capture_output=True,
                           text=True, cwd=ROOT, env={**os.environ, "NO_COLOR": "1"})
        assert p.returncode == 0, p.stderr
        return p.stdout
    return run(), json.loads(run("--format", "json"))


def test_piped_text_has_every_expression_whole(rpr_outputs):
    text, doc = rpr_outputs
    lines = text.splitlines()
    count = 0
    for c in doc["conditions"]:
        exprs = list(c["factors"]) + list(c.get("all_of") or []) + \
            (c["system"]["equations"] if c["system"] else [])
        for e in exprs:
            # On one line, whole: never wrapped, never shortened.
            assert any(f"{e} = 0" in line for line in lines), e[:80]
            count += 1
        for p in c["pose_conditions"]:
            assert any(p in line for line in lines), p
    assert count > 50 and "…" not in text and "characters;" not in text
    assert max(len(l) for l in lines) > 3_000  # the corank-2 product of ± sign choices, whole


def test_double_root_coefficients_whole(rpr_outputs):
    """The all-legs component: P(t)'s coefficients, one line each, as JSON writes them
    (it was an implicit system of 4 equations before issue 9)."""
    text, doc = rpr_outputs
    (c,) = [c for c in doc["conditions"] if "double_root" in c]
    assert c["system"] is None and c["factors"] == [] and c["double_root"]["degree"] == 6
    lines = text.splitlines()
    for k, a in enumerate(c["double_root"]["coefficients"]):
        assert any(f"t^{k}: {a}" in line for line in lines), k
    assert "a system of 4 equations" not in text


def _tty_console_output(document, full=False):
    class TTY(io.StringIO):
        def isatty(self):
            return True

    f = TTY()
    report.configure(full=full, color=False)
    try:
        report.write("text", document, file=f)
    finally:
        report.configure(full=False, color=None)
    return f.getvalue()


def test_terminal_wraps_and_says_where_the_whole_is():
    import sympy

    from kcm_cli.report.text import Record

    long = " + ".join(f"a{i}*b{i}" for i in range(200))
    rec = Record("c1   corank 1", [("any one of", [f"{long} = 0"], "")])
    out = _tty_console_output(rec)
    flat = " ".join(re.sub(r"[│╭╮╰╯─]", " ", out).split())
    assert "[%d characters; the whole with --full or --format json]" % len(long + " = 0") \
        in flat
    width = max(len(l) for l in out.splitlines())
    assert width <= 200 and long not in flat
    whole = _tty_console_output(rec, full=True)
    # --full: wrapped to the terminal, nothing left out.
    assert "characters;" not in whole
    flat = re.sub(r"\s*│\s*", " ", whole)
    assert re.sub(r"\s+", "", long) in re.sub(r"\s+", "", flat)
    assert sympy.sympify(long) != 0


def test_no_zero_offset_and_no_empty_witness_rows(capsys):
    code, out, _ = kcm(capsys, "grashof", str(CATALOGUE / "fourbar.yaml"))
    assert code == 0
    assert "theta_rocker = n3*pi" in out and "= 0 +" not in out
    assert "(not computed)" not in out and "add --witness" in out
    assert "()" not in out


def test_latex_one_numbered_equation_per_condition_in_compact_order(capsys):
    code, tex, _ = kcm(capsys, "grashof", str(CATALOGUE / "rrrp.yaml"), "--format", "latex")
    assert code == 0
    assert tex.count("\\begin{equation}") == 1 and "\\begin{align}" not in tex
    # The alternatives in the compact line's order d0 ± l1 ± l2 ± d3 (sympy would sort
    # them d_{0} - d_{3} + l_{1} + l_{2}).
    alts = re.findall(r"^(d_\{0\}.*) = 0 &", tex, re.M)
    assert alts and all(re.fullmatch(r"d_\{0\} [+-] l_\{1\} [+-] l_\{2\} [+-] d_\{3\}", a)
                        for a in alts), alts
    assert "d_{0} \\pm l_{1} \\pm l_{2} \\pm d_{3} = 0" in tex


def test_latex_3rpr_standalone_structure(capsys):
    code, tex, _ = kcm(capsys, "grashof", str(CATALOGUE / "3rpr.yaml"), "--format", "latex",
                       "--standalone")
    assert code == 0
    _, doc = None, None
    assert tex.startswith("\\documentclass") and tex.rstrip().endswith("\\end{document}")
    assert tex.count("\\begin{document}") == 1
    assert tex.count("\\begin{equation}") == 5  # five conditions, one number each
    for env in set(re.findall(r"\\begin\{(\w+\*?)\}", tex)):
        assert tex.count("\\begin{%s}" % env) == tex.count("\\end{%s}" % env), env
    # Braces balance outside comments.
    body = "\n".join(l for l in tex.splitlines() if not l.lstrip().startswith("%"))
    body = body.replace("\\{", "").replace("\\}", "")
    assert body.count("{") == body.count("}")
    assert not re.search(r"[^\x00-\x7f]", body), "non-ASCII outside comments (pdflatex)"
    assert not re.search(r"[\x00-\x09\x0b-\x1f]", tex), "a control character (a lost backslash)"
    # Long sums of the implicit and corank-2 conditions: one part per line.
    assert "\\begin{gathered}" in tex


def _latex_compiles() -> bool:
    """A LaTeX with amsmath is installed (pdflatex alone, without its format, is not)."""
    import tempfile

    if shutil.which("pdflatex") is None:
        return False
    with tempfile.TemporaryDirectory() as d:
        with open(f"{d}/t.tex", "w") as f:
            f.write("\\documentclass{article}\\usepackage{amsmath,amssymb}"
                    "\\begin{document}$x$\\end{document}\n")
        try:
            p = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error",
                                "t.tex"], cwd=d, capture_output=True, timeout=120)
        except (OSError, subprocess.TimeoutExpired):
            return False
        return p.returncode == 0


@pytest.mark.slow
def test_latex_3rpr_standalone_compiles(tmp_path, capsys):
    if not _latex_compiles():
        pytest.skip("no working LaTeX (pdflatex with amsmath) installed")
    code, tex, _ = kcm(capsys, "grashof", str(CATALOGUE / "3rpr.yaml"), "--format", "latex",
                       "--standalone")
    (tmp_path / "g.tex").write_text(tex, encoding="utf-8")
    p = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "g.tex"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-2000:]
    assert (tmp_path / "g.pdf").is_file()
    log = (tmp_path / "g.log").read_text(encoding="latin-1")
    assert "Undefined control sequence" not in log and "Missing $" not in log


def test_latex_names_of_the_file(tmp_path, capsys):
    f = tmp_path / "named.yaml"
    f.write_text((CATALOGUE / "fourbar.yaml").read_text(encoding="utf-8")
                 .replace("l1: {positive: true, value: 1.0}",
                          "l1: {positive: true, value: 1.0, latex: '\\ell_{1}'}")
                 .replace("links: [ground, crank, coupler, rocker]",
                          "links: [ground, {name: crank, latex: 'A'}, coupler, rocker]"),
                 encoding="utf-8")
    code, tex, err = kcm(capsys, "grashof", str(f), "--format", "latex")
    assert code == 0, err
    assert "\\ell_{1} \\pm l_{2}" in tex and "\\theta_{A} &=" in tex
    code, tex, err = kcm(capsys, "equations", str(f), "--format", "latex")
    assert "\\ell_{1} \\cos\\theta_{A}" in tex


def test_one_subscript_convention():
    from kcm_cli.report.names import latex, symbol_tex

    assert [symbol_tex(n) for n in ("d0", "l_tern", "x_input", "theta_crank", "beta",
                                    "alpha1", "eps_J4")] == [
        "d_{0}", "l_{\\mathrm{tern}}", "x_{\\mathrm{input}}", "\\theta_{\\mathrm{crank}}",
        "\\beta", "\\alpha_{1}", "\\varepsilon_{\\mathrm{J4}}"]
    import sympy

    assert latex(sympy.Symbol("l_tern") + 1, {}) == "l_{\\mathrm{tern}} + 1"


def test_kcm_alone_prints_help_and_exits_0(capsys):
    code, out, err = kcm(capsys)
    assert code == 0 and err == ""
    assert out.startswith("Usage: kcm") and "_KCM_COMPLETE=bash_source kcm" in out
    # Whole one-line descriptions (click would cut them at "(Eqs." with "...").
    commands = out.split("Commands:")[1]
    assert "(Eqs. 14, 19, 20)." in commands and "..." not in commands


def _run(args, **env):
    e = {k: v for k, v in os.environ.items() if k not in ("NO_COLOR", "FORCE_COLOR")}
    return subprocess.run([sys.executable, "-m", "kcm_cli", *args], capture_output=True,
                          text=True, cwd=ROOT, env={**e, **env})


def test_no_color_pipe_has_no_escape_codes_and_color_forces_them():
    plain = _run(["analyze", str(CATALOGUE / "fourbar.yaml")], NO_COLOR="1")
    assert plain.returncode == 0 and "\x1b" not in plain.stdout + plain.stderr
    forced = _run(["--color", "graph", str(CATALOGUE / "fourbar.yaml")])
    assert "\x1b[" in forced.stdout
    off = _run(["--no-color", "graph", str(CATALOGUE / "fourbar.yaml")])
    assert "\x1b" not in off.stdout


def test_help_strings_match_behaviour(capsys):
    code, out, _ = kcm(capsys, "cspace", "--help")
    assert "first and the last angle that move" in re.sub(r"\s+", " ", out)
    code, out, _ = kcm(capsys, "grashof", "--help")
    assert "--full" in out and "--standalone" in out
