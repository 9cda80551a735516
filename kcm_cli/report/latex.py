"""LaTeX reporters: source ready to paste into a paper (needs `amsmath`).

The KCM is a column vector like the paper's Eq. 11, with `\\cos\\theta_{1}`-style terms;
matrices are `bmatrix`. Links named link1, link2, ... get the paper's subscripts 1, 2, ...
Over 400 lines because every result kind's LaTeX is here, next to the one naming rule
(`names.symbol_tex`) and the one condition layout they share.
"""
from __future__ import annotations

import re
from typing import Dict, List, Optional, Sequence

import sympy

from kcm_cli.io.model import pose_names
from kcm_cli.report import names as _names
from kcm_cli.singular.conditions import (AngleRelation, Compact, EveryDesign, ForcesBalance,
                                         DoubleRoot, Implicit, JointsHold, LegAtExtreme,
                                         LinesMeet, MomentsBalance, RestAssembles,
                                         SignedSum, SlideAtExtreme, StraightChain, ThroughPin,
                                         StressBalances, Vanishes)


PREAMBLE = r"""\documentclass[a4paper,10pt]{article}
\usepackage[T1]{fontenc}
\usepackage[utf8]{inputenc}
\usepackage{amsmath,amssymb}
\usepackage[margin=18mm]{geometry}
\setcounter{MaxMatrixCols}{100}
\allowdisplaybreaks
\begin{document}
"""


def standalone(body: str, title: str = "") -> str:
    """`body` (any LaTeX output of kcm) as a document pdflatex compiles: the packages the
    fragments need (amsmath, amssymb), wide matrices allowed, display breaks allowed."""
    head = PREAMBLE
    if not title:
        first = body.lstrip().splitlines()[0] if body.strip() else ""
        title = first[2:].strip() if first.startswith("% ") else ""
    if title:
        head += "\\section*{%s}\n" % _names.latex_escape(title)
    return head + body.rstrip("\n") + "\n\\end{document}\n"


def _label(name: str, what: str) -> str:
    slug = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-") or "mechanism"
    return f"eq:{what}-{slug}"


def _comment(text: str) -> str:
    return "\n".join("% " + line for line in text.splitlines())


def _maxcols(cols: int) -> List[str]:
    # amsmath's bmatrix takes 10 columns unless told otherwise.
    if cols > 10:
        return ["%% needs \\setcounter{MaxMatrixCols}{%d} in the preamble" % cols]
    return []


def bmatrix(m, names: Dict, simplify: bool = False) -> str:
    """A sympy matrix as a `bmatrix` body with rows on separate lines."""
    rows = []
    for i in range(m.shape[0]):
        cells = (_names.latex(_names.shown(m[i, j], simplify), names) for j in range(m.shape[1]))
        rows.append("  " + " & ".join(cells))
    return "\\begin{bmatrix}\n" + " \\\\\n".join(rows) + "\n\\end{bmatrix}"


def _variables(symbols: Sequence, names: Dict) -> str:
    return ", ".join(names.get(s.name) or _names.latex(s, names) for s in symbols)


def _abbreviations(kcm, names) -> str:
    return _comment("c_i = \\cos\\theta_i, s_i = \\sin\\theta_i are written out; pose symbols: "
                    + ", ".join(f"{s.name} -> {names[s.name]}" for s in kcm.pose.symbols))


# ------------------------------------------------------------------------- the mechanism


def mechanism(mech) -> str:
    names = _names.latex_names(mech.mobile_links, mech)
    lines = [_comment(f"{mech.name}: {len(mech.links)} links (base {mech.base}), "
                      f"{len(mech.joints)} joints, {len(mech.parameters)} design parameters"),
             "\\begin{tabular}{llllll}", "\\hline",
             "joint & type & $L_+$ & $L_-$ & $\\mathbf{p}_+$ & $\\mathbf{p}_-$ \\\\",
             "\\hline"]
    for j in mech.joints:
        def vec(v):
            return "$(" + ", ".join(_names.latex(c, names) for c in v) + ")^T$"
        lines.append(" & ".join([_names.latex_escape(j.name), j.type.value,
                                 _names.latex_escape(j.plus), _names.latex_escape(j.minus),
                                 vec(j.points[0]), vec(j.points[1])]) + " \\\\")
    lines += ["\\hline", "\\end{tabular}"]
    return "\n".join(lines)


def graph(mech, g) -> str:
    e = _names.latex_escape
    lines = [_comment(f"Mechanism graph of {mech.name}"),
             "\\begin{tabular}{ll}", "\\hline"]
    for k, v in (("$k$ (mobile links)", g.k), ("$t$ (joints)", g.t), ("$p = 3k$", g.p),
                 ("$c = 2t$", g.c), ("$d$ (design parameters)", g.d),
                 ("$\\mu = p - c$", g.mobility), ("Gr\\\"ubler--Kutzbach", g.gruebler)):
        lines.append(f"{k} & {v} \\\\")
    lines.append("\\hline")
    for i, l in enumerate(g.loops, 1):
        lines.append(f"loop {i} & " + "--".join(e(j) for j in l.joints) + " \\\\")
    lines += ["\\hline", "\\end{tabular}"]
    return "\n".join(lines)


# --------------------------------------------------------------------------- the KCM


def equations(kcm, simplify: bool = False) -> str:
    """The KCM as in Eq. 11: (θ_i, x_i, y_i) ↦ [f_1, ..., f_c]^T, here a column."""
    names = _names.symbol_latex(kcm)
    body = " \\\\\n".join("  " + _names.latex(_names.shown(e, simplify), names)
                         for e in kcm.equations)
    return "\n".join([
        _comment(f"KCM of {kcm.mechanism.name}: c = {kcm.c} equations in p = {kcm.p} pose "
                 "parameters (rows in file order, two per joint)"),
        _abbreviations(kcm, names),
        "\\begin{equation}",
        "\\label{%s}" % _label(kcm.mechanism.name, "kcm"),
        "F\\colon (" + _variables(kcm.pose.symbols, names) + ") \\mapsto",
        "\\begin{bmatrix}", body, "\\end{bmatrix}",
        "\\end{equation}",
    ])


def jacobian(kcm, evaluation=None, simplify: bool = False) -> str:
    names = _names.symbol_latex(kcm)
    lines = [_comment(f"Jacobian JF of {kcm.mechanism.name} (Eq. 8): {kcm.c} x {kcm.p}; "
                      "columns: " + ", ".join(kcm.pose.names))]
    lines += _maxcols(kcm.p)
    lines += ["\\begin{equation}", "\\label{%s}" % _label(kcm.mechanism.name, "jacobian"),
              "JF = " + bmatrix(kcm.jacobian(), names, simplify), "\\end{equation}"]
    if evaluation is not None:
        lines.append(at_comment(evaluation))
    return "\n".join(lines)


def reduced(red, evaluation=None, simplify: bool = False) -> str:
    kcm = red.kcm
    names = _names.symbol_latex(kcm, red.branches)
    m = red.jacobian()
    lines = [_comment(f"Reduced Jacobian of {kcm.mechanism.name} (cf. Eqs. 12, 17): "
                      f"{m.shape[0]} x {m.shape[1]} from the {kcm.c} x {kcm.p} JF; same "
                      "corank on the C-space"),
             _comment("columns: " + (", ".join(v.name for v in red.variables) or "(none)"))]
    for pv in red.pivots:
        lines.append(_comment(f"eliminated {pv.variable.name} = {pv.value} (joint {pv.joint})"))
    for b in red.branches:
        from kcm_cli.report.jsonout import branch_relation

        lines.append(_comment(f"joint {b.joint}: {branch_relation(red, b)}, "
                              f"{b.sign.name} = (-1)^n"))
    lines += _maxcols(m.shape[1])
    lines += ["\\begin{equation}", "\\label{%s}" % _label(kcm.mechanism.name, "reduced"),
              "JF^{\\mathrm{red}} = " + bmatrix(m, names, simplify), "\\end{equation}"]
    if evaluation is not None:
        lines.append(at_comment(evaluation))
    return "\n".join(lines)


def at_comment(ev) -> str:
    return _comment("at " + ", ".join(f"{k}={v:.6g}" for k, v in ev.at.items())
                    + f"\nrank {ev.rank}, corank {ev.corank}, singular values "
                    + ", ".join(f"{s:.6g}" for s in ev.singular_values)
                    + f"\nmax |F| = {ev.residual:.3g}")


# ------------------------------------------------------------ the singular analysis
# Written from the conditions' structure (`singular.conditions`): terms, relations and
# names, never by re-reading their plain text.


def _term(e, names: Dict) -> str:
    t = _names.latex(e, names)
    return f"({t})" if isinstance(e, sympy.Add) else t


def _after(e, names: Dict) -> str:
    """' + e' or ' - |e|' after another term; '' for 0."""
    if e == 0:
        return ""
    t = _names.latex(e, names)
    return f" - {t[1:].lstrip()}" if t.startswith("-") else f" + {t}"


def _text(s: str) -> str:
    return "\\text{" + _names.latex_escape(s) + "}"


def _chain(joints) -> str:
    return "--".join(joints)


def _sum(p: SignedSum, names: Dict) -> str:
    lhs = " \\pm ".join(_term(t, names) for t in p.terms) if p.terms else "0"
    return f"{lhs} = {_names.latex(p.rhs, names)}"


def _theta(link: str, names: Dict) -> str:
    name = pose_names(link)[0]
    return names.get(name) or _names.symbol_tex(name)


def relation(r, names: Dict, amp: str = "&") -> str:
    """One pose relation: an `align` row (`amp` before the relation sign; "" inline)."""
    if isinstance(r, AngleRelation):
        n = f"n_{{{r.index}}} {_names.latex(r.period, names)}"
        if r.other is None:
            rhs = n if r.offset == 0 else f"{_names.latex(r.offset, names)} + {n}"
        else:
            rhs = f"{_theta(r.other, names)}{_after(r.offset, names)} + {n}"
        return f"{_theta(r.link, names)} {amp}= {rhs}"
    if isinstance(r, SlideAtExtreme):
        return (f"{_names.latex(r.expr, names)} {amp}= 0 \\qquad "
                + _text(f"({r.joint} at its extreme: {r.centres[0]} and {r.centres[1]} face "
                        "each other across the slide)"))
    if isinstance(r, ThroughPin):
        ends = "\\,".join("\\mathrm{%s}" % _names.latex_escape(e) for e in r.ends)
        arms = " \\pm ".join(_term(t, names) for t in r.length.terms)
        return (f"\\lvert {ends} \\rvert {amp}= {arms} \\qquad "
                + _text(f"(the line of {_chain(r.joints[:-1])} through {r.joints[-1]})"))
    if isinstance(r, StraightChain):
        ends = "\\,".join("\\mathrm{%s}" % _names.latex_escape(e) for e in r.ends)
        arms = " \\pm ".join(_term(t, names) for t in r.length.terms)
        return (f"\\lvert {ends} \\rvert {amp}= {arms} \\qquad "
                + _text(f"(chain {_chain(r.joints)} straight)"))
    if isinstance(r, LegAtExtreme):
        return amp + _text(r.text())
    if isinstance(r, LinesMeet):
        return amp + _text("the lines of the chains " + ", ".join(_chain(c) for c in r.chains)
                           + " meet in one point (or are parallel)")
    if isinstance(r, ForcesBalance):
        return (amp + _text("the chains' forces ") + "\\mu_{i} \\ (\\mu_{0} = 1, "
                + _text("all non-zero") + ") " + _text(" balance every branching link"))
    if isinstance(r, MomentsBalance):
        return amp + _text(r.text())
    if isinstance(r, JointsHold):
        return f"F {amp}= 0 \\qquad " + _text("(the constraint equations of the joints "
                                          + ", ".join(r.joints) + ")")
    if isinstance(r, StressBalances):
        return (f"\\lambda^{{T}} JF {amp}= 0 \\quad " + _text("on the loaded links") + ", \\quad "
                "\\lvert \\lambda \\rvert = 1")
    raise TypeError(f"no LaTeX for pose relation {r!r}")


def _part(p, names: Dict) -> str:
    if isinstance(p, SignedSum):
        return _sum(p, names)
    if isinstance(p, Vanishes):
        return f"{_names.latex(p.expr, names)} = 0"
    if isinstance(p, EveryDesign):
        return _text("every design")
    if isinstance(p, DoubleRoot):
        t = _names.latex(p.variable, names)
        return (f"\\operatorname{{disc}}_{{{t}}} P({t}) = 0" + _text(", at a real double root, ")
                + f"{t} = \\tan(" + _names.latex(sympy.Symbol(p.angle), names) + "/2)")
    if isinstance(p, Implicit):
        return (_text("implicit: poses exist where ") + ";\\ ".join(
            relation(r, names, amp="") for r in p.relations))
    raise TypeError(f"no LaTeX for compact part {p!r}")


def _qualifier(w) -> str:
    if isinstance(w, RestAssembles):
        return _text(("and the rest (" + ", ".join(w.rest) + ") assembles")
                     if w.rest else "and the joints off the loop hold")
    raise TypeError(f"no LaTeX for qualifier {w!r}")


def compact(cf: Compact, names: Dict) -> str:
    """A condition's compact form on one line: its parts joined by 'and', then its
    qualifiers (for inline use: notebooks, the HTML page)."""
    out = " \\quad\\text{and}\\quad ".join(_part(p, names) for p in cf.parts)
    for w in cf.where:
        out += ", \\quad " + _qualifier(w)
    return out


def compact_display(cf: Compact, names: Dict) -> str:
    """The compact form for a displayed equation: one part per line (a `gathered`, "and"
    leading the later lines; an implicit part one relation per line), so that a page's
    width holds it."""
    lines: List[str] = []
    for p in cf.parts:
        if isinstance(p, Implicit):
            rel = [relation(r, names, amp="") for r in p.relations]
            lines.append(_text("poses exist where ") + (rel[0] if rel else ""))
            lines += ["\\text{and } " + r for r in rel[1:]]
        else:
            lines.append((_text("and ") if lines else "") + _part(p, names))
    lines += [_qualifier(w) for w in cf.where]
    if len(lines) <= 1:
        return lines[0] if lines else ""
    return "\\begin{gathered}\n" + " \\\\\n".join(lines) + "\n\\end{gathered}"


def _breakable(tex: str) -> str:
    """Inline math TeX can break at a page's edge: \\left( … \\right) groups are
    unbreakable boxes, plain parentheses are not."""
    for a, b in (("\\left(", "("), ("\\right)", ")"), ("\\left[", "["), ("\\right]", "]")):
        tex = tex.replace(a, b)
    return tex


# Alternatives of one condition inside its numbered equation (a `cases`) when there are at
# most this many, each short; else listed after it (a list the equation refers to).
CASES_MAX = 8
CASES_WIDTH = 120


def _signed_alternatives(c, names: Dict, order: Sequence[str]) -> Optional[List[str]]:
    """The factors of a one-sum condition written from the sum's terms, in the compact
    line's order and sign pattern by sign pattern (+ before −): None unless every kept
    factor is, up to sign, one of the 2^m sign choices (then the list is exactly them)."""
    parts = c.compact_form.parts
    if c.all_of is not None or not c.factors or len(parts) != 1 \
            or not isinstance(parts[0], SignedSum) or parts[0].rhs != 0:
        return None
    terms = parts[0].terms
    if len(terms) > 8 or len(c.factors) > 2 ** (len(terms) - 1):
        return None
    wanted = {sympy.expand(f) for f in c.factors}
    out = []
    for k in range(2 ** (len(terms) - 1)):
        signs = [1] + [-1 if (k >> (len(terms) - 2 - i)) & 1 else 1
                       for i in range(len(terms) - 1)]
        e = sympy.expand(sum(sg * t for sg, t in zip(signs, terms)))
        hit = e if e in wanted else (-e if -e in wanted else None)
        if hit is None:
            continue
        wanted.discard(hit)
        text = _term(terms[0], names)
        for sg, t in zip(signs[1:], terms[1:]):
            text += (" + " if sg > 0 else " - ") + _term(t, names)
        out.append(text + " = 0")
    return out if not wanted else None


def _alternatives(c, names: Dict, order: Sequence[str]):
    """(connective, the design equations in full, what they are): the factors ("or"), the
    simultaneous equations ("and") or an implicit system ("and", for some poses)."""
    if c.all_of is not None:
        return "and", [_names.latex(e, names, order) + " = 0" for e in c.all_of], \
            "all of"
    roots = [p for p in c.compact_form.parts if isinstance(p, DoubleRoot)]
    if roots:
        t = _names.latex(roots[0].variable, names)
        return "and", [f"a_{{{k}}} = " + _names.latex(a, names, order)
                       for k, a in enumerate(roots[0].coefficients)], \
            f"the coefficients of $P({t}) = \\sum_k a_k {t}^k$"
    if c.factors:
        alts = _signed_alternatives(c, names, order)
        if alts is None:
            alts = [_names.latex(f, names, order) + " = 0" for f in c.factors]
        return "or", alts, "any one of"
    if c.system is not None:
        unknowns = ", ".join(_names.latex(u, names) for u in c.system.unknowns)
        n = len(c.system.equations)
        return "and", [_names.latex(e, names, order) + " = 0" for e in c.system.equations], \
            f"a system of {n} equation{'s' if n != 1 else ''}, for some ${unknowns}$"
    return "", [], ""


def _equation(label: str, body: str) -> List[str]:
    return ["\\begin{equation}", "\\label{%s}" % label, body, "\\end{equation}"]


def _design_equation(c, names: Dict, order: Sequence[str], label: str) -> List[str]:
    """ONE numbered equation: the compact form; its alternatives in a `cases` beside it
    when few and short, else listed after the equation."""
    head = compact_display(c.compact_form, names)
    word, alts, what = _alternatives(c, names, order)
    if not alts:
        return _equation(label, head)
    same = len(alts) == 1 and c.all_of is None and c.system is None
    if same:
        return _equation(label, alts[0])
    if len(alts) <= CASES_MAX and all(len(a) <= CASES_WIDTH for a in alts) \
            and "gathered" not in head:
        rows = [a + " & \\text{%s}" % word for a in alts[:-1]] + [alts[-1] + " &"]
        body = ((head + ",\n\\quad\\text{i.e.}\\quad\n" if head else "")
                + "\\begin{cases}\n" + " \\\\\n".join(rows) + "\n\\end{cases}")
        if c.system is not None and c.system.unknowns:
            body += "\n\\quad\\text{for some } " + ", ".join(
                _names.latex(u, names) for u in c.system.unknowns)
        return _equation(label, body)
    lines = _equation(label, head or "\\text{%s}" % _names.latex_escape(
        what.split(",")[0] + " (below)"))
    intro = "\\noindent{\\small In full, \\eqref{%s} is %s:" % (
        label, _names.latex_escape(what) if "$" not in what else what)
    if all(len(a) <= CASES_WIDTH for a in alts):
        # Short ones: a paragraph, numbered, that wraps (32 sign choices take a few lines).
        items = [f"({i})~${_breakable(a)}$" for i, a in enumerate(alts, 1)]
        lines += [intro, (f"; {word} ").join(items) + ".\\par}"]
    else:
        lines += [intro, "\\begin{enumerate}\\setlength{\\itemsep}{0pt}"]
        lines += ["  \\item $%s$%s" % (_breakable(a), "" if i == len(alts) - 1 else f" \\ {word}")
                  for i, a in enumerate(alts)]
        lines += ["\\end{enumerate}}"]
    if c.system is not None and c.system.reason:
        lines.append(_comment(c.system.reason))
    return lines


def _pose_rows(c, names: Dict) -> List[str]:
    rows = [relation(r, names) for r in c.pose_relations]
    ints = [f"n_{{{r.index}}}" for r in c.pose_relations if isinstance(r, AngleRelation)]
    if ints:  # a row of its own: appended to the last one it runs past the margin
        rows.append("& " + ", ".join(dict.fromkeys(ints)) + _text(" integers"))
    return rows


def _pose_block(c, names: Dict) -> List[str]:
    """The pose conditions after the design's equation: unnumbered (one number per
    condition)."""
    if not c.pose_relations:
        return []
    return (["\\noindent where the configuration satisfies",
             "\\begin{align*}", " \\\\\n".join(_pose_rows(c, names)), "\\end{align*}"])


def _witness_comment(c) -> List[str]:
    if c.witness is None or not c.witness.found:
        return []
    w = c.witness
    return [_comment("witness design: " + ", ".join(
        f"{k}={_fmt(v)}" for k, v in sorted(w.design.items(),
                                            key=lambda kv: _names.natural_key(kv[0])))
        + f"; sigma_min = {_fmt(w.sigma_min)}")]


def condition(c, names: Optional[Dict] = None, view: str = "grashof",
              order: Sequence[str] = (), mechanism: str = "") -> str:
    """One condition, ONE numbered equation: the design side (view "grashof": the compact
    form, its alternatives in a `cases` or listed after it, then the pose conditions), or
    the pose side (view "singular": the pose conditions numbered, then the designs)."""
    names = names or {}
    label = _label(f"{mechanism}-{c.id}" if mechanism else c.id, "condition")
    lines = [_comment(f"{c.id}: corank {c.corank}, codimension {c.codimension}; support "
                      + ", ".join(c.support))]
    if c.reading:
        lines.append(_comment(c.reading))
    if view == "singular":
        if c.pose_relations:
            lines += _equation(label, "\\begin{aligned}\n" + " \\\\\n".join(_pose_rows(c, names))
                               + "\n\\end{aligned}")
            lines += ["\\noindent for the designs with", "\\begin{equation*}",
                      compact_display(c.compact_form, names), "\\end{equation*}"]
        else:
            lines += _equation(label, compact_display(c.compact_form, names))
        return "\n".join(lines + _witness_comment(c))
    for f, r in c.dropped:
        lines.append(_comment(f"dropped {f}: {r}"))
    for r in c.regions:
        lines.append(_comment(f"region of {r.branch} = 0: {r.text()}"))
    lines += _witness_comment(c)
    lines += _design_equation(c, names, order, label)
    return "\n".join(lines + _pose_block(c, names))


def _fmt(x) -> str:
    return "-" if x is None else f"{float(x):.6g}"


def conditions(analysis, pose_names=None, view: str = "grashof", mech=None) -> str:
    """`kcm grashof` (view "grashof") or `kcm singular` (view "singular": Σ by corank);
    with `mech`, the file's `latex:` names."""
    names = _names.latex_names(analysis.links, mech)
    for p in analysis.parameters:
        names.setdefault(p, _names.symbol_tex(p))
    order = analysis.parameters
    who = analysis.mechanism
    cut = "" if analysis.complete else " (incomplete: time budget ran out)"
    if view == "singular":
        n = len(analysis.conditions)
        parts = [_comment(f"Singular set of the KCM of {analysis.mechanism} on its C-space: "
                          f"{n} component{'s' if n != 1 else ''}{cut}")]
        for k in sorted({c.corank for c in analysis.conditions}):
            group = [c for c in analysis.conditions if c.corank == k]
            parts.append(_comment(f"Σ^{k}: corank {k}, {len(group)} component"
                                  f"{'s' if len(group) != 1 else ''}"))
            parts += [condition(c, names, view, order, who) for c in group]
    else:
        parts = [_comment(f"Grashof-type conditions of {analysis.mechanism} on "
                          + ", ".join(analysis.parameters) + cut)]
        parts += [condition(c, names, view, order, who) for c in analysis.conditions]
    for n in analysis.notes:
        parts.append(_comment(n))
    return "\n\n".join(parts)


# -------------------------------------------------------------------------- kcm analyze


def overview_parts(ov, simplify: bool = False) -> List[str]:
    parts = [mechanism(ov.mechanism)]
    if ov.graph is not None:
        parts.append(graph(ov.mechanism, ov.graph))
    if ov.kcm is not None:
        parts.append(equations(ov.kcm, simplify))
    if ov.reduction is not None:
        parts.append(reduced(ov.reduction, simplify=simplify))
    if ov.analysis is not None:
        parts.append(conditions(ov.analysis, mech=ov.mechanism))
    for n in ov.notes:
        parts.append(_comment(n))
    if ov.timed_out:
        parts.append(_comment("stopped: " + ov.timed_out))
    return parts


def overview(ov, simplify: bool = False) -> str:
    return "\n\n".join(overview_parts(ov, simplify))
