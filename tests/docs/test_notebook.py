"""docs/notebook.md is a doctest: the notebook reprs print what the page shows."""
from __future__ import annotations

import doctest

from paths import ROOT


def test_notebook_page_runs(monkeypatch):
    monkeypatch.chdir(ROOT)
    result = doctest.testfile(str(ROOT / "docs" / "notebook.md"), module_relative=False,
                              optionflags=doctest.ELLIPSIS, verbose=False)
    assert result.attempted >= 8
    assert result.failed == 0


def test_reprs_are_html_and_mathjax():
    from kcm_cli import analyse, compile_kcm, load_mechanism

    mech = load_mechanism(str(ROOT / "mechanisms" / "rrrp.yaml"))
    kcm = compile_kcm(mech)
    a = analyse(mech, kcm=kcm)
    assert a._repr_html_().startswith("<table>") and "\\(d_{0} \\pm l_{1}" in a._repr_html_()
    tex = a._repr_latex_()
    assert "\\label" not in tex and "%" not in tex and "\\begin{equation}" in tex
    assert kcm._repr_latex_().startswith("$$F\\colon (\\theta_{1}")
