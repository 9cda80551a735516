"""LaTeX reporters: source ready to paste into a paper (needs `amsmath`).

The KCM is a column vector like the paper's Eq. 11, with `\\cos\\theta_{1}`-style terms;
matrices are `bmatrix`. Links named link1, link2, ... get the paper's subscripts 1, 2, ...
"""
from __future__ import annotations

import re
from typing import Dict, List, Optional, Sequence

import sympy

from kcm_cli.io.model import pose_names
from kcm_cli.report import names as _names
from kcm_cli.singular.conditions import (AngleRelation, Compact, EveryDesign, ForcesBalance,
                                         Implicit, JointsHold, LinesMeet, RestAssembles,
                                         SignedSum, SlideAtExtreme, StraightChain,
                                         StressBalances, Vanishes)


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
    return ", ".join(names.get(s) or _names.latex(s, names) for s in symbols)


def _abbreviations(kcm, names) -> str:
    return _comment("c_i = \\cos\\theta_i, s_i = \\sin\\theta_i are written out; pose symbols: "
                    + ", ".join(f"{s.name} -> {names[s]}" for s in kcm.pose.symbols))


# ------------------------------------------------------------------------- the mechanism


def mechanism(mech) -> str:
    lines = [_comment(f"{mech.name}: {len(mech.links)} links (base {mech.base}), "
                      f"{len(mech.joints)} joints, {len(mech.parameters)} design parameters"),
             "\\begin{tabular}{llllll}", "\\hline",
             "joint & type & $L_+$ & $L_-$ & $\\mathbf{p}_+$ & $\\mathbf{p}_-$ \\\\",
             "\\hline"]
    for j in mech.joints:
        def vec(v):
            return "$(" + ", ".join(_names.latex(c, {}) for c in v) + ")^T$"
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
    s = sympy.Symbol(pose_names(link)[0], real=True)
    return names.get(s) or sympy.latex(s)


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
    if isinstance(r, StraightChain):
        ends = "\\,".join("\\mathrm{%s}" % _names.latex_escape(e) for e in r.ends)
        arms = " \\pm ".join(_term(t, names) for t in r.length.terms)
        return (f"\\lvert {ends} \\rvert {amp}= {arms} \\qquad "
                + _text(f"(chain {_chain(r.joints)} straight)"))
    if isinstance(r, LinesMeet):
        return amp + _text("the lines of the chains " + ", ".join(_chain(c) for c in r.chains)
                           + " meet in one point (or are parallel)")
    if isinstance(r, ForcesBalance):
        return (amp + _text("the chains' forces ") + "\\mu_{i} \\ (\\mu_{0} = 1, "
                + _text("all non-zero") + ") " + _text(" balance every branching link"))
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
    if isinstance(p, Implicit):
        return (_text("implicit: poses exist where ") + ";\\ ".join(
            relation(r, names, amp="") for r in p.relations))
    raise TypeError(f"no LaTeX for compact part {p!r}")


def compact(cf: Compact, names: Dict) -> str:
    """A condition's compact form: its parts joined by 'and', then its qualifiers."""
    out = " \\quad\\text{and}\\quad ".join(_part(p, names) for p in cf.parts)
    for w in cf.where:
        if isinstance(w, RestAssembles):
            out += ", \\quad " + _text("and the rest (" + ", ".join(w.rest) + ") assembles")
        else:
            raise TypeError(f"no LaTeX for qualifier {w!r}")
    return out


def _align(rows: Sequence[str]) -> List[str]:
    return ["\\begin{align}", " \\\\\n".join(rows), "\\end{align}"]


def _pose_block(c, names: Dict) -> List[str]:
    if not c.pose_relations:
        return []
    rows = [relation(r, names) for r in c.pose_relations]
    ints = [f"n_{{{r.index}}}" for r in c.pose_relations if isinstance(r, AngleRelation)]
    if ints:
        rows[-1] += " \\qquad " + ", ".join(dict.fromkeys(ints)) + _text(" integers")
    return [_comment("where: the pose conditions")] + _align(rows)


def _design_block(c, names: Dict) -> List[str]:
    """The design side in full (factors, simultaneous equations or an implicit system),
    then compactly."""
    eq = " &= 0"
    if c.all_of is not None:
        lines = _align([_names.latex(e, names) + eq for e in c.all_of])
    elif c.factors:
        items = [_names.latex(f, names) + eq for f in c.factors]
        lines = _align([s + " \\quad\\text{or}" for s in items[:-1]] + items[-1:])
    elif c.system is not None:
        unknowns = ", ".join(_names.latex(u, names) for u in c.system.unknowns)
        items = [_names.latex(e, names) + eq for e in c.system.equations]
        lines = [_comment("implicit: for some values of "
                          + ", ".join(map(str, c.system.unknowns)))]
        lines += _align([" \\\\\n".join(items) + " \\qquad \\text{for some } " + unknowns])
    else:
        return ["\\begin{equation}", compact(c.compact_form, names), "\\end{equation}"]
    if not c.compact_form.parts and not c.compact_form.where:
        return lines
    return lines + [_comment("compactly: "), "\\begin{equation*}",
                    compact(c.compact_form, names), "\\end{equation*}"]


def _witness_comment(c) -> List[str]:
    if c.witness is None or not c.witness.found:
        return []
    w = c.witness
    return [_comment("witness design: " + ", ".join(
        f"{k}={_fmt(v)}" for k, v in sorted(w.design.items(),
                                            key=lambda kv: _names.natural_key(kv[0])))
        + f"; sigma_min = {_fmt(w.sigma_min)}")]


def condition(c, names: Optional[Dict] = None, view: str = "grashof") -> str:
    """One condition: the design side first (view "grashof"), or the pose side first and
    the design compactly (view "singular")."""
    names = names or {}
    lines = [_comment(f"{c.id}: corank {c.corank}, codimension {c.codimension}; support "
                      + ", ".join(c.support))]
    if c.reading:
        lines.append(_comment(c.reading))
    if view == "singular":
        lines += _pose_block(c, names)
        lines += [_comment("designs:"), "\\begin{equation}", compact(c.compact_form, names),
                  "\\end{equation}"]
        return "\n".join(lines + _witness_comment(c))
    for f, r in c.dropped:
        lines.append(_comment(f"dropped {f}: {r}"))
    for r in c.regions:
        lines.append(_comment(f"region of {r.branch} = 0: {r.text()}"))
    lines += _witness_comment(c)
    lines += _design_block(c, names)
    return "\n".join(lines + _pose_block(c, names))


def _fmt(x) -> str:
    return "-" if x is None else f"{float(x):.6g}"


def conditions(analysis, pose_names=None, view: str = "grashof") -> str:
    """`kcm grashof` (view "grashof") or `kcm singular` (view "singular": Σ by corank)."""
    names = _names.pose_latex(analysis.links)
    cut = "" if analysis.complete else " (incomplete: time budget ran out)"
    if view == "singular":
        n = len(analysis.conditions)
        parts = [_comment(f"Singular set of the KCM of {analysis.mechanism} on its C-space: "
                          f"{n} component{'s' if n != 1 else ''}{cut}")]
        for k in sorted({c.corank for c in analysis.conditions}):
            group = [c for c in analysis.conditions if c.corank == k]
            parts.append(_comment(f"Σ^{k}: corank {k}, {len(group)} component"
                                  f"{'s' if len(group) != 1 else ''}"))
            parts += [condition(c, names, view) for c in group]
    else:
        parts = [_comment(f"Grashof-type conditions of {analysis.mechanism} on "
                          + ", ".join(analysis.parameters) + cut)]
        parts += [condition(c, names, view) for c in analysis.conditions]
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
        parts.append(conditions(ov.analysis))
    for n in ov.notes:
        parts.append(_comment(n))
    if ov.timed_out:
        parts.append(_comment("stopped: " + ov.timed_out))
    return parts


def overview(ov, simplify: bool = False) -> str:
    return "\n\n".join(overview_parts(ov, simplify))
