"""How results look in a Jupyter notebook: the `_repr_html_` and `_repr_latex_` of
`Mechanism`, `KCM`, `Condition`, `Analysis` and `CheckResult` call these functions.

The result classes live in earlier stages, which never import `report` at module level;
their repr methods import this module when a notebook asks for them (the one documented
exception of tests/architecture/test_imports.py). LaTeX is MathJax-ready (``$$ … $$``, no
labels, no comments); HTML is a small self-contained table, names escaped.
"""
from __future__ import annotations

import html
from typing import Iterable, List, Sequence

from kcm_cli.report import latex as _latex
from kcm_cli.report import names as _names


def _table(head: Sequence[str], rows: Iterable[Sequence[str]], caption: str = "") -> str:
    out = ["<table>"]
    if caption:
        out.append(f"<caption style='text-align:left'><b>{caption}</b></caption>")
    out.append("<tr>" + "".join(f"<th style='text-align:left'>{h}</th>" for h in head)
               + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(f"<td style='text-align:left'>{c}</td>" for c in r)
                   + "</tr>")
    return "\n".join(out + ["</table>"])


def _math(tex: str) -> str:
    """Inline math for MathJax inside HTML."""
    return "\\(" + html.escape(tex, quote=False) + "\\)"


def _strip(tex: str) -> str:
    """A LaTeX fragment of `report.latex` without comments and labels (MathJax)."""
    keep = [l for l in tex.splitlines() if not l.lstrip().startswith("%")
            and not l.lstrip().startswith("\\label")]
    return "\n".join(keep)


# ------------------------------------------------------------------------- the mechanism


def mechanism_html(mech) -> str:
    """The file's content: links, joints and design parameters."""
    e = html.escape
    params = ", ".join(f"{e(p.name)} = {p.value:g}" if p.value is not None else e(p.name)
                       for p in mech.parameters) or "(none)"
    rows = [(e(j.name), j.type.value, e(j.plus), e(j.minus)) for j in mech.joints]
    head = (f"<p><b>{e(mech.name)}</b>: {len(mech.links)} links (base {e(mech.base)}), "
            f"{len(mech.joints)} joints; design {params}</p>")
    return head + _table(("joint", "type", "L+", "L−"), rows)


def mechanism_latex(mech) -> str:
    names = _names.latex_names(mech.mobile_links, mech)
    design = ", ".join(names.get(p.name, _names.symbol_tex(p.name))
                       + (f" = {p.value:g}" if p.value is not None else "")
                       for p in mech.parameters)
    return (f"$$\\text{{{_names.latex_escape(mech.name)}: {len(mech.links)} links, "
            f"{len(mech.joints)} joints}}" + (f"\\quad {design}" if design else "") + "$$")


# --------------------------------------------------------------------------- the KCM


def kcm_latex(kcm) -> str:
    """The KCM as a column (Eq. 11), for MathJax."""
    body = _strip(_latex.equations(kcm))
    body = body.replace("\\begin{equation}", "").replace("\\end{equation}", "")
    return "$$" + body.strip() + "$$"


# ------------------------------------------------------------ conditions and analyses


def condition_latex(c, parameters: Sequence[str] = ()) -> str:
    """A condition's design side in its compact form (the ± sum of Eqs. 14, 19)."""
    names = {p: _names.symbol_tex(p) for p in parameters}
    tex = _latex.compact(c.compact_form, names)
    if not tex and c.system is not None:  # implicit, with nothing compact to say
        from kcm_cli.report.text import system_summary

        tex = "\\text{%s}" % _names.latex_escape(system_summary(c.system))
    return "$$" + (tex or "\\text{%s}" % _names.latex_escape(c.id)) + "$$"


def analysis_html(a) -> str:
    """Every condition: id, corank, codimension, the compact design side in MathJax."""
    names = _names.latex_names(a.links)
    for p in a.parameters:
        names.setdefault(p, _names.symbol_tex(p))
    rows: List[Sequence[str]] = []
    for c in a.conditions:
        tex = _latex.compact(c.compact_form, names)
        rows.append((html.escape(c.id), str(c.corank), str(c.codimension),
                     _math(tex) if tex else html.escape(c.compact or "-")))
    n = len(a.conditions)
    cut = "" if a.complete else " (incomplete: the time budget ran out)"
    caption = (f"{html.escape(a.mechanism)}: {n} condition{'s' if n != 1 else ''} on "
               f"{html.escape(', '.join(a.parameters)) or '(no parameters)'}{cut}")
    return _table(("condition", "corank", "codimension", "designs"), rows, caption)


def analysis_latex(a) -> str:
    """The conditions as `kcm grashof --format latex` writes them, for MathJax."""
    return _strip(_latex.conditions(a))


# ------------------------------------------------------------------------- kcm check


def check_html(r) -> str:
    """The verdict, the margin and each condition's distance."""
    from kcm_cli.report.lines import check

    verdict, *rest = check(r).splitlines()[1:] or [""]
    rows = [(html.escape(c.id), str(c.corank), "ON" if c.on else
             (f"{c.nearest.distance:.6g}" if c.nearest is not None else html.escape(c.note)))
            for c in r.conditions]
    return (f"<p><b>{html.escape(verdict)}</b></p>"
            + _table(("condition", "corank", "distance"), rows,
                     html.escape(f"{r.mechanism}: " + ", ".join(f"{k}={v:.6g}"
                                                                for k, v in r.design.items()))))
