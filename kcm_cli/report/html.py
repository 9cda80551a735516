"""`kcm report`: the whole analysis of one mechanism as one self-contained HTML page.

Everything is inline — pictures as base64 PNG, formulas rendered by matplotlib's mathtext
into PNG images (no MathJax, no network) — so the page can be mailed, attached to a review
or opened offline. Sections: summary, parameters, graph counts, the KCM (Eqs. 11, 16), the
reduced Jacobian (Eqs. 12, 17), the conditions with their witnesses and pictures, the design
check, the assembly modes and, for a 1-dof mechanism, the C-space.

Everything numeric after the analysis (design check, assembly, pictures, tracing, formulas)
shares one `time.monotonic()` deadline: past it, what is left is skipped with a note (formulas
fall back to text) and the page says it is incomplete — exit status 3 for `kcm report`.
"""
from __future__ import annotations

import base64
import html
import io
import time
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np
import sympy

from kcm_cli.deadline import Deadline
from kcm_cli.singular.conditions import Analysis, Condition
from kcm_cli.kinematics.kcm import compile_kcm
from kcm_cli.kinematics.reduction import reduce_kcm
from kcm_cli.io.design import resolve_design
from kcm_cli.io.model import Mechanism
from kcm_cli.report import names as _names

MAX_FACTORS = 8  # factors rendered as formulas per condition; the rest listed as text
MAX_LATEX = 400  # longer formulas are shown as text


def _matplotlib():
    import matplotlib

    matplotlib.use("Agg")
    return matplotlib


def _png_data(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _img(data: str, alt: str, cls: str = "") -> str:
    c = f' class="{cls}"' if cls else ""
    return f'<img{c} alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


_FORMULA_CACHE: Dict[str, str] = {}


def _late(deadline: Optional[Deadline]) -> bool:
    return deadline is not None and deadline.expired()


def formula(tex: str, alt: str, fontsize: int = 12, deadline: Optional[Deadline] = None) -> str:
    """A LaTeX formula rendered by mathtext into an inline PNG; plain text if it can't (or
    when the `time.monotonic()` deadline has passed)."""
    if len(tex) > MAX_LATEX:
        return f"<code>{html.escape(alt)}</code>"
    key = f"{fontsize}:{tex}"
    if key not in _FORMULA_CACHE and _late(deadline):
        return f"<code>{html.escape(alt)}</code>"
    if key not in _FORMULA_CACHE:
        _matplotlib()
        from matplotlib import mathtext
        from matplotlib.font_manager import FontProperties

        buf = io.BytesIO()
        try:
            mathtext.math_to_image(f"${tex}$", buf, dpi=110, format="png",
                                   prop=FontProperties(size=fontsize))
        except Exception:  # mathtext covers a subset of TeX: fall back to text
            _FORMULA_CACHE[key] = ""
        else:
            _FORMULA_CACHE[key] = base64.b64encode(buf.getvalue()).decode("ascii")
    data = _FORMULA_CACHE[key]
    if not data:
        return f"<code>{html.escape(alt)}</code>"
    return _img(data, alt, "f")


def expr_formula(expr, lhs: Optional[str] = None, rhs: Optional[str] = "0",
                 deadline: Optional[Deadline] = None) -> str:
    expr = sympy.sympify(expr)
    if _late(deadline):  # not even the LaTeX: sympy.latex of a big expression costs too
        alt = (f"{lhs} = " if lhs else "") + str(expr) + (f" = {rhs}" if rhs is not None else "")
        return f"<code>{html.escape(alt)}</code>"
    tex = sympy.latex(expr)
    if lhs:
        tex = f"{lhs} = {tex}"
    if rhs is not None:
        tex = f"{tex} = {rhs}"
    alt = (f"{lhs} = " if lhs else "") + str(expr) + (f" = {rhs}" if rhs is not None else "")
    return formula(tex, alt, deadline=deadline)


def unicode_expr(expr, names: Optional[Dict[str, str]] = None) -> str:
    """A short plain-HTML form of an expression (for matrix cells); `names` are the HTML
    forms of some symbols (`report.names.html_names`)."""
    import re

    s = str(expr)
    holders: Dict[str, str] = {}
    if names:
        words = re.compile(r"\b(%s)\b" % "|".join(map(re.escape, names)))
        s = words.sub(lambda m: holders.setdefault(m.group(1), f"\x00{len(holders)}\x00"), s)
    for a, b in (("**2", "²"), ("**3", "³"), ("*", "·"), ("sqrt", "√")):
        s = s.replace(a, b)
    s = html.escape(s)
    for name, holder in holders.items():
        s = s.replace(holder, names[name])
    return s


def _table(header: List[str], rows: List[List[str]], cls: str = "") -> str:
    c = f' class="{cls}"' if cls else ""
    out = [f"<table{c}><thead><tr>" + "".join(f"<th>{h}</th>" for h in header)
           + "</tr></thead><tbody>"]
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{x}</td>" for x in r) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def _num(x: float) -> str:
    return "—" if x is None else f"{x:.6g}"


CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{border-bottom:2px solid #1f77b4;padding-bottom:.2em}
h2{margin-top:2em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.6em 0}
td,th{border:1px solid #ddd;padding:3px 8px;text-align:left;vertical-align:middle}
th{background:#f3f6fa}
table.m td{font-family:ui-monospace,monospace;font-size:90%;text-align:center}
img.f{vertical-align:middle}
.ok{color:#2ca02c;font-weight:bold}.bad{color:#d62728;font-weight:bold}
.cond{border:1px solid #ddd;border-radius:6px;padding:.4em 1em;margin:1em 0;background:#fcfcfd}
.note{color:#666;font-size:92%}
code{background:#f4f4f4;padding:0 3px;word-break:break-all}
figure{margin:1em 0}figcaption{color:#555;font-size:92%}
"""


@dataclass(frozen=True)
class Page:
    """A report page and whether everything in it was computed in time."""

    html: str
    complete: bool
    skipped: Tuple[str, ...] = ()  # what the deadline left out


def build_report(mech: Mechanism, analysis: Analysis, design: Optional[Dict] = None,
                 complete: bool = True, deadline: Optional[Deadline] = None) -> str:
    """The HTML page (a str) for `mech`, its `analysis` and the design (file values
    overridden by `design`); see `report_page`."""
    return report_page(mech, analysis, design, complete, deadline).html


def report_page(mech: Mechanism, analysis: Analysis, design: Optional[Dict] = None,
                complete: bool = True, deadline: Optional[Deadline] = None,
                kcm=None) -> Page:
    """The report of `mech`, its `analysis` and the design (file values overridden by
    `design`). Past the `time.monotonic()` `deadline` the remaining numeric work is skipped,
    each skip noted on the page; `Page.complete` is False then, or when the analysis was
    incomplete (`complete=False` or `analysis.complete` False)."""
    from kcm_cli.deadline import OutOfTime
    from kcm_cli.numeric.assembly import AssemblyError, assemble
    from kcm_cli.numeric.check import check_design
    from kcm_cli.numeric.scene import pose_scene
    from kcm_cli.report.figures.mechanism import figure_of
    from kcm_cli.kinematics.graph import build_graph
    from kcm_cli.numeric.lambdified import NumericKCM

    _matplotlib()
    kcm = kcm or compile_kcm(mech)
    red = reduce_kcm(kcm)
    hn = _names.html_names(kcm.pose.links, red.branches)
    graph = build_graph(mech)
    values = resolve_design(mech, design)
    delta = values.vector
    made: List[NumericKCM] = []

    def num() -> NumericKCM:
        # Lambdifying F and JF of a big mechanism takes seconds: only when a number is
        # needed, and so never for a page whose time ran out in the analysis.
        if not made:
            made.append(NumericKCM(kcm))
        return made[0]
    parts: List[str] = []
    esc = html.escape
    skipped: List[str] = []

    def skip(what: str) -> str:
        skipped.append(what)
        return f'<p class="bad">Not computed: {esc(what)} (the time budget ran out).</p>'

    parts.append(f"<h1>{esc(mech.name)}</h1>")
    if mech.description:
        parts.append(f"<p>{esc(mech.description)}</p>")
    parts.append(f'<p class="note">Source: <code>{esc(mech.source)}</code>. Method: '
                 "kinematic constraint maps and Grashof-type conditions of C-space "
                 "singularities (KCM, JF, corank, self-stress λᵀJF = 0).</p>")

    # Design check first: it is the verdict a reader wants.
    chk = None if _late(deadline) else check_design(mech, analysis, values, deadline=deadline)
    if chk is None:
        verdict = '<span class="bad">not checked</span> (the time budget ran out)'
        skipped.append("the design check")
    elif chk.regular:
        verdict = (f'<span class="ok">regular</span>: the C-space of this design is a smooth '
                   f"manifold; margin {_num(chk.margin)} to "
                   f"<code>{esc(chk.nearest.id)}</code>" if chk.nearest else
                   '<span class="ok">regular</span>')
    else:
        on = [c.id for c in chk.conditions if c.on]
        verdict = ('<span class="bad">singular</span>: the design lies on '
                   + ", ".join(f"<code>{esc(i)}</code>" for i in on))
    corank1 = sum(1 for c in analysis.conditions if c.corank == 1)
    parts.append("<h2>Summary</h2>")
    parts.append(_table(["", ""], [
        ["design", esc(", ".join(f"{k} = {v:g}" for k, v in values.items()))],
        ["verdict", verdict],
        ["links k (mobile) / joints t", f"{graph.k} / {graph.t}"],
        ["pose parameters p = 3k / equations c = 2t", f"{graph.p} / {graph.c}"],
        ["mobility μ = p − c (Grübler–Kutzbach)", f"{graph.mobility} ({graph.gruebler})"],
        ["independent loops", str(len(graph.loops))],
        ["conditions (corank 1 / higher)",
         f"{corank1} / {len(analysis.conditions) - corank1}"],
        ["analysis complete", "yes" if (complete and analysis.complete) else
         '<span class="bad">no (time budget ran out)</span>'],
    ]))
    summary_at = len(parts)

    # The mechanism in an assembled configuration.
    parts.append("<h2>The mechanism</h2>")
    a = None
    if kcm.p == 0:
        parts.append('<p class="note">The base is the only link: no pose parameters, '
                     "nothing to assemble or draw.</p>")
    elif _late(deadline):
        parts.append(skip("the assembly and its picture"))
    else:
        try:
            a = assemble(num(), values, deadline=deadline)
        except OutOfTime:
            parts.append(skip("the assembly and its picture"))
        except AssemblyError as err:
            parts.append(f'<p class="bad">{esc(str(err))}</p>')
    if a is not None and not a.complete:
        skipped.append("some assembly modes")
        parts.append('<p class="note">The time budget ran out during the assembly: modes '
                     "may be missing.</p>")
    if a is not None and a.modes and _late(deadline):
        parts.append(skip("the picture of the mechanism"))
    elif a is not None and a.modes:
        m = a.modes[0]
        u = np.array([m.pose[n] for n in kcm.pose.names])
        caption = "assembly mode 1 with " + ", ".join(f"{k} = {v:g}" for k, v in a.inputs.items())
        fig = figure_of(pose_scene(kcm, u, delta, mech.name, caption=caption), (800, 560))
        parts.append(f"<figure>{_img(_png_data(fig), mech.name)}</figure>")
    rows = []
    for p in mech.parameters:
        flags = ", ".join(f for f, on in (("positive", p.positive), ("nonzero", p.nonzero),
                                          ("angle", p.angle)) if on)
        rows.append([f"<code>{esc(p.name)}</code>", _num(values[p.name]), flags])
    parts.append(_table(["parameter", "value", "assumptions"], rows))
    parts.append(_table(["joint", "type", "L+", "L−"],
                        [[esc(j.name), j.type.value, esc(j.plus), esc(j.minus)]
                         for j in mech.joints]))
    if graph.loops:
        parts.append("<p>Independent loops: " + "; ".join(
            "–".join(esc(x) for x in lp.joints) for lp in graph.loops) + "</p>")

    # KCM.
    parts.append("<h2>Kinematic constraint map F</h2>")
    parts.append(f"<p>{kcm.c} equations in the {kcm.p} pose parameters "
                 + ", ".join(unicode_expr(s, hn) for s in kcm.pose.symbols) + ".</p>")
    rows = []
    for i, (e, (jn, k)) in enumerate(zip(kcm.equations, kcm.rows), 1):
        rows.append([str(i), esc(jn), str(k + 1),
                     expr_formula(e, lhs=f"F_{{{i}}}", deadline=deadline)])
    parts.append(_table(["row", "joint", "#", "equation"], rows))

    # Reduced Jacobian.
    parts.append("<h2>Reduced Jacobian</h2>")
    J = red.jacobian()
    parts.append(f"<p>After eliminating {len(red.pivots)} unit pivot(s) and "
                 f"{len(red.branches)} P-joint angle branch(es): a {J.shape[0]} × "
                 f"{J.shape[1]} matrix with the corank of JF on the C-space.</p>")
    if J.shape[0] and J.shape[1]:
        rows = [[unicode_expr(J[i, j], hn) for j in range(J.shape[1])]
                for i in range(J.shape[0])]
        parts.append(_table([unicode_expr(v, hn) for v in red.variables], rows, "m"))
    if red.branches:
        parts.append("<p>Branches: " + "; ".join(
            f"θ<sub>{esc(b.link)}</sub> from joint {esc(b.joint)} "
            f"(sign {unicode_expr(b.sign, hn)} = ±1)" for b in red.branches) + "</p>")

    # Conditions.
    parts.append("<h2>Singular set and Grashof-type conditions</h2>")
    if not analysis.conditions:
        parts.append("<p>No condition: the C-space is regular for every design.</p>")
    for note in analysis.notes:
        parts.append(f'<p class="note">{esc(note)}</p>')
    for cond in analysis.conditions:
        parts.append(_condition_html(mech, kcm, num, cond, chk, deadline, skipped))

    # Design check details.
    parts.append("<h2>Design check</h2>")
    rows = []
    if chk is None:
        parts.append(skip("the design check"))
        skipped.pop()  # counted once, above
    elif not chk.complete:
        parts.append('<p class="note">The time budget ran out during the check: some '
                     "conditions were not (fully) checked.</p>")
    for c in (chk.conditions if chk is not None else ()):
        n = c.nearest
        rows.append([f"<code>{esc(c.id)}</code>", str(c.corank),
                     '<span class="bad">on</span>' if c.on else "no",
                     _num(n.distance) if n else esc(c.note),
                     esc(", ".join(f"{k}={v:.4g}" for k, v in n.design.items())) if n else ""])
    parts.append(_table(["condition", "corank", "on it", "distance", "nearest singular design"],
                        rows))

    # Assembly modes.
    if a is not None:
        parts.append("<h2>Assembly modes</h2>")
        parts.append(f"<p>Inputs held: {esc(', '.join(f'{k} = {v:g}' for k, v in a.inputs.items()))}; "
                     f"{len(a.modes)} mode(s) from {a.starts} starts.</p>")
        rows = []
        for k, m in enumerate(a.modes, 1):
            rows.append([str(k), str(m.rank), "regular" if m.rank == a.rows else
                         '<span class="bad">singular</span>', f"{m.sigma_min:.3g}",
                         f"{m.residual:.1e}"])
        parts.append(_table(["mode", "rank JF", "", "σmin/σmax", "max |F|"], rows))

    # C-space.
    if kcm.p - kcm.c == 1:
        parts.append("<h2>C-space</h2>")
        from kcm_cli.numeric.cspace import default_axes, trace_cspace
        from kcm_cli.report.figures.cspace import _plot_space
        from kcm_cli.report.figures.style import pyplot_free_figure

        cs = None
        if _late(deadline):
            parts.append(skip("the C-space trace"))
        else:
            try:
                cs = trace_cspace(num(), values, deadline=deadline)
            except AssemblyError as err:
                parts.append(f'<p class="bad">{esc(str(err))}</p>')
        if cs is not None:
            if not cs.complete:
                skipped.append("part of the C-space trace")
            axes = default_axes(cs)
            fig = pyplot_free_figure((800, 520))
            ax = fig.add_axes([0.1, 0.12, 0.86, 0.78])
            more = "" if cs.complete else "+"
            _plot_space(ax, cs, axes, title=f"{cs.n_components}{more} component(s), "
                                            f"{len(cs.singular_points)} singular point(s)")
            notes = "".join(f" {esc(n)}." for n in cs.notes)
            parts.append(f"<figure>{_img(_png_data(fig), 'C-space')}<figcaption>The C-space "
                         f"traced by continuation (max |F| = {cs.residual:.1e}), projected on "
                         f"{esc(axes[0])} and {esc(axes[1])}.{notes}</figcaption></figure>")

    whole = complete and analysis.complete and not skipped \
        and (chk is None or chk.complete)
    if not whole:
        what = "; ".join(dict.fromkeys(skipped)) or "the analysis"
        parts.insert(summary_at, '<p class="bad">Incomplete: the time budget ran out '
                                 f"(not done: {esc(what)}). Run again with a larger "
                                 "--timeout.</p>")
    body = "\n".join(parts)
    page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>kcm report: {esc(mech.name)}</title><style>{CSS}</style></head>"
            f"<body>\n{body}\n<p class=\"note\">Generated by kcm.</p></body></html>\n")
    return Page(page, whole, tuple(dict.fromkeys(skipped)))


def _condition_html(mech, kcm, num, cond: Condition, chk, deadline: Optional[Deadline] = None,
                    skipped: Optional[List[str]] = None) -> str:
    """One condition's box; `num()` gives the NumericKCM (made on first use)."""
    esc = html.escape
    out = [f'<div class="cond"><h3><code>{esc(cond.id)}</code> — corank {cond.corank}</h3>']
    rows = [["support", esc(", ".join(cond.support))]]
    if cond.reading:
        rows.append(["geometry", esc(cond.reading)])
    if cond.pose_conditions:
        rows.append(["pose conditions", "<br>".join(esc(p) for p in cond.pose_conditions)])
    if cond.compact:
        rows.append(["Grashof-type condition", f"<b>{esc(cond.compact)}</b>"])
    rows.append(["codimension", str(cond.codimension)])
    out.append(_table(["", ""], rows))
    if cond.factors:
        out.append(f"<p>On the condition when any of these {len(cond.factors)} factors "
                   "vanishes:</p><ul>")
        for g in cond.factors[:MAX_FACTORS]:
            out.append(f"<li>{expr_formula(g, deadline=deadline)}</li>")
        if len(cond.factors) > MAX_FACTORS:
            rest = ", ".join(esc(str(g)) for g in cond.factors[MAX_FACTORS:])
            out.append(f"<li>… and {len(cond.factors) - MAX_FACTORS} more: <code>{rest}</code></li>")
        out.append("</ul>")
    if cond.dropped:
        out.append('<p class="note">Ruled out by the assumptions: ' + "; ".join(
            f"{esc(str(g))} ({esc(why)})" for g, why in cond.dropped) + "</p>")
    if cond.all_of:
        out.append("<p>All of these at once:</p><ul>")
        out += [f"<li>{expr_formula(g, deadline=deadline)}</li>" for g in cond.all_of]
        out.append("</ul>")
    if cond.system is not None:
        out.append("<p>Implicit: the design is on the condition when some values of "
                   + ", ".join(unicode_expr(u, _names.html_names(kcm.pose.links))
                               for u in cond.system.unknowns)
                   + f" solve all {len(cond.system.equations)} equations"
                   + (f" ({esc(cond.system.reason)})" if cond.system.reason else "") + ":</p><ul>")
        out += [f"<li>{expr_formula(e, deadline=deadline)}</li>"
                for e in cond.system.equations]
        out.append("</ul>")
    for n in cond.notes:
        out.append(f'<p class="note">{esc(n)}</p>')
    w = cond.witness
    if w is not None and w.found:
        out.append("<p>Witness: " + esc(", ".join(f"{k} = {v:.4g}" for k, v in w.design.items()))
                   + f"; max |F| = {w.residual:.1e}, σmin/σmax = {w.sigma_min:.1e}, "
                     f"corank {w.corank}.</p>")
        if _late(deadline):
            if skipped is not None:
                skipped.append("witness pictures")
            out.append('<p class="note">(no picture: the time budget ran out)</p>')
        else:
            out.append(_witness_picture(mech, kcm, num(), cond))
    elif w is not None:
        out.append('<p class="bad">No real witness was found for this component.</p>')
    out.append("</div>")
    return "\n".join(out)


def _witness_picture(mech, kcm, num, cond: Condition) -> str:
    from kcm_cli.numeric.scene import witness_scene
    from kcm_cli.report.figures.mechanism import figure_of

    esc = html.escape
    try:
        fig = figure_of(witness_scene(mech, cond, kcm=kcm, num=num), (760, 520))
    except Exception as err:  # a picture must not sink the report
        return f'<p class="note">(no picture: {esc(str(err))})</p>'
    return (f"<figure>{_img(_png_data(fig), 'witness of ' + cond.id)}<figcaption>"
            "The witness configuration; red arrows: the self-stress (joint "
            "reactions, λᵀJF = 0).</figcaption></figure>")
