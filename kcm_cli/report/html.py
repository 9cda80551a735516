"""`kcm report`: a `Dossier` (numeric.dossier, everything computed) as one self-contained
HTML page, rendered by the Jinja2 template `templates/report.html.j2`.

Everything is inline — pictures as base64 PNG, formulas rendered by matplotlib's mathtext
into PNG images (no MathJax, no network, no scripts) — so the page can be mailed, attached
to a review or opened offline. Everything dynamic is escaped (Jinja autoescape); pictures
and formulas enter the template as ready `<img>` markup. Sections: summary, the mechanism,
the KCM (Eqs. 11, 16), the reduced Jacobian (Eqs. 12, 17), the conditions with their
witnesses and pictures, the design check, the assembly modes and, for a 1-dof mechanism,
the C-space.

Rendering formulas takes time too: past the command's `Deadline` they fall back to text
(the page stays complete: nothing is missing, only drawn plainer).
"""
from __future__ import annotations

import html
from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Tuple

import sympy
from markupsafe import Markup
from sympy.printing.str import StrPrinter

from kcm_cli.deadline import Deadline, as_deadline
from kcm_cli.report import names as _names

MAX_FACTORS = 8  # factors rendered as formulas per condition; the rest listed as text
MAX_LATEX = 400  # longer formulas are shown as text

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


def page(dossier, deadline: Optional[Deadline] = None) -> Page:
    """The HTML page of a `numeric.dossier.Dossier`; formulas as text past `deadline`."""
    from jinja2 import Environment, PackageLoader, select_autoescape

    env = Environment(loader=PackageLoader("kcm_cli.report", "templates"),
                      autoescape=select_autoescape(default=True, default_for_string=True),
                      trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    names = _html_names(dossier)
    # The one subscript convention of every LaTeX output (report.names.latex_names).
    tex_names = _names.latex_names(dossier.kcm.pose.links, dossier.kcm.mechanism,
                                   dossier.reduction.branches)
    deadline = as_deadline(deadline)
    env.globals.update(
        css=Markup(CSS), max_factors=MAX_FACTORS, zip=zip, num=_num,
        assignments=_assignments, assumptions=_assumptions,
        uexpr=lambda e: unicode_expr(e, names),
        formula=lambda e, lhs=None, rhs="0": expr_formula(e, tex_names, lhs, rhs, deadline),
        pose_formula=lambda r: _relation_formula(r, tex_names, deadline),
        compact_formula=lambda c: _compact_formula(c, tex_names, deadline),
        not_computed=_not_computed, picture=_picture, witness_picture=_witness_picture,
        cspace_picture=_cspace_picture)
    text = env.get_template("report.html.j2").render(d=dossier)
    return Page(text, dossier.complete, dossier.skipped)


# ----------------------------------------------------------------------------- formulas


_FORMULA_CACHE: Dict[str, Optional[str]] = {}


def formula(tex: str, alt: str, fontsize: int = 12,
            deadline: Optional[Deadline] = None) -> Markup:
    """A LaTeX formula rendered by mathtext into an inline PNG; the text `alt` if it can't
    be (or when the deadline has passed and it was not rendered before)."""
    from kcm_cli.report.figures.style import formula_png

    if len(tex) > MAX_LATEX:
        return _code(alt)
    key = f"{fontsize}:{tex}"
    if key not in _FORMULA_CACHE:
        if as_deadline(deadline).expired():
            return _code(alt)
        _FORMULA_CACHE[key] = formula_png(tex, fontsize)
    data = _FORMULA_CACHE[key]
    return _img(data, alt, "f") if data else _code(alt)


def expr_formula(expr, tex_names: Mapping[str, str], lhs: Optional[str] = None,
                 rhs: Optional[str] = "0", deadline: Optional[Deadline] = None) -> Markup:
    """`lhs = expr = rhs` as a formula image (`tex_names`: LaTeX names by symbol name; any
    other symbol by `names.symbol_tex`)."""
    expr = sympy.sympify(expr)
    alt = (f"{lhs} = " if lhs else "") + str(expr) + (f" = {rhs}" if rhs is not None else "")
    if as_deadline(deadline).expired():  # not even the LaTeX: sympy.latex of a big one costs
        return _code(alt)
    tex = _names.latex(expr, tex_names)
    if lhs:
        tex = f"{lhs} = {tex}"
    if rhs is not None:
        tex = f"{tex} = {rhs}"
    return formula(tex, alt, deadline=deadline)


def _relation_formula(r, tex_names, deadline=None) -> Markup:
    """A pose condition as the LaTeX output writes it (mathtext; its text if it can't)."""
    from kcm_cli.report.latex import relation

    try:
        tex = relation(r, tex_names, amp="")
    except TypeError:
        return _code(r.text())
    return formula(tex, r.text(), deadline=deadline)


def _compact_formula(c, tex_names, deadline=None) -> Markup:
    """A condition's compact design side as a formula (its text if mathtext can't)."""
    from kcm_cli.report.latex import compact

    try:
        tex = compact(c.compact_form, tex_names)
    except TypeError:
        return _code(c.compact)
    return formula(tex, c.compact, deadline=deadline) if tex else _code(c.compact)


class _TokenPrinter(StrPrinter):
    """`sympy.sstr`, with the named symbols printed as placeholders (term order is that of
    sstr: it sorts by the symbols themselves, not by what they print as)."""

    def __init__(self, names: Mapping[sympy.Symbol, str]):
        super().__init__()
        self.names = names
        self.used: Dict[str, str] = {}

    def _print_Symbol(self, s):
        if s not in self.names:
            return super()._print_Symbol(s)
        token = f"\x00{len(self.used)}\x00"
        self.used[token] = self.names[s]
        return token


def unicode_expr(expr, names: Optional[Mapping[sympy.Symbol, str]] = None) -> Markup:
    """A short plain-HTML form of an expression (for matrix cells): powers as ², ³, · for
    products, √, and the symbols in `names` as their HTML (θ<sub>link1</sub>)."""
    printer = _TokenPrinter(names or {})
    s = printer.doprint(sympy.sympify(expr))
    for a, b in (("**2", "²"), ("**3", "³"), ("*", "·"), ("sqrt", "√")):
        s = s.replace(a, b)
    s = html.escape(s)
    for token, h in printer.used.items():
        s = s.replace(token, h)
    return Markup(s)


def _html_names(dossier) -> Dict[sympy.Symbol, str]:
    """HTML names of the pose parameters (θ, x, y with the link as subscript) and of the
    reduction's branch signs (ε with the joint)."""
    pose = dossier.kcm.pose
    out: Dict[sympy.Symbol, str] = {}
    for link in pose.links:
        sub = f"<sub>{html.escape(link)}</sub>"
        x, y = pose.xy(link)
        out.update({pose.theta(link): "θ" + sub, x: "x" + sub, y: "y" + sub})
    for b in dossier.reduction.branches:
        out[b.sign] = f"ε<sub>{html.escape(b.joint)}</sub>"
    return out


# ----------------------------------------------------------------------------- pictures


def _picture(scene, size, alt: str) -> Markup:
    from kcm_cli.report.figures.mechanism import figure_of
    from kcm_cli.report.figures.style import png_base64

    return _img(png_base64(figure_of(scene, size)), alt)


def _witness_picture(scene, cond_id: str) -> Markup:
    try:
        img = _picture(scene, (760, 520), "witness of " + cond_id)
    except Exception as err:  # a picture must not sink the report
        return Markup('<p class="note">(no picture: {})</p>').format(str(err))
    return Markup("<figure>{}<figcaption>The witness configuration; red arrows: the "
                  "self-stress (joint reactions, λᵀJF = 0).</figcaption></figure>").format(img)


def _cspace_picture(cs, axes) -> Markup:
    from kcm_cli.report.figures.cspace import report_figure
    from kcm_cli.report.figures.style import png_base64

    return _img(png_base64(report_figure(cs, axes)), "C-space")


# ---------------------------------------------------------------------------- small bits


def _img(data: str, alt: str, cls: str = "") -> Markup:
    c = Markup(' class="{}"').format(cls) if cls else ""
    return Markup('<img{} alt="{}" src="data:image/png;base64,{}">').format(c, alt, data)


def _code(text: str) -> Markup:
    return Markup("<code>{}</code>").format(text)


def _not_computed(what: str) -> Markup:
    return Markup('<p class="bad">Not computed: {} (the time budget ran out).</p>').format(what)


def _num(x) -> str:
    return "—" if x is None else f"{x:.6g}"


def _assignments(values: Mapping[str, float], fmt: str, sep: str) -> str:
    """'l1 = 1, l2 = 3.5' (`fmt` a %-format of the values)."""
    return ", ".join(f"{k}{sep}{fmt % v}" for k, v in values.items())


def _assumptions(p) -> str:
    return ", ".join(f for f, on in (("positive", p.positive), ("nonzero", p.nonzero),
                                     ("angle", p.angle)) if on)
