"""LaTeX reporters: source ready to paste into a paper (needs `amsmath`).

The KCM is a column vector like the paper's Eq. 11, with `\\cos\\theta_{1}`-style terms;
matrices are `bmatrix`. Links named link1, link2, ... get the paper's subscripts 1, 2, ...
"""
from __future__ import annotations

import re
from typing import Dict, List, Sequence

from kcm_cli.report import names as _names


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
    names = _names.symbol_latex(kcm, red.signs)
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


def condition(c) -> str:
    lines = [_comment(f"{c.id}: corank {c.corank}, codimension {c.codimension}; support "
                      + ", ".join(c.support))]
    if c.reading:
        lines.append(_comment(c.reading))
    for p in c.pose_conditions:
        lines.append(_comment("pose: " + p))
    for f, r in c.dropped:
        lines.append(_comment(f"dropped {f}: {r}"))
    if c.witness is not None and c.witness.found:
        w = c.witness
        lines.append(_comment("witness design: " + ", ".join(
            f"{k}={_fmt(v)}" for k, v in sorted(w.design.items(),
                                                key=lambda kv: _names.natural_key(kv[0])))
            + f"; sigma_min = {_fmt(w.sigma_min)}"))
    if c.all_of is not None:
        items = [_names.latex(e, {}) + " &= 0" for e in c.all_of]
        lines += ["\\begin{align}", " \\\\\n".join(items), "\\end{align}"]
    elif c.factors:
        items = [_names.latex(f, {}) + " &= 0" for f in c.factors]
        if len(items) > 1:
            items = [s + " \\quad\\text{or}" for s in items[:-1]] + items[-1:]
        lines += ["\\begin{align}", " \\\\\n".join(items), "\\end{align}"]
    elif c.system is not None:
        unknowns = ", ".join(_names.latex(u, {}) for u in c.system.unknowns)
        items = [_names.latex(e, {}) + " &= 0" for e in c.system.equations]
        lines += [_comment(f"implicit: for some values of {', '.join(map(str, c.system.unknowns))}"),
                  "\\begin{align}", " \\\\\n".join(items) + " \\qquad \\text{for some } "
                  + unknowns, "\\end{align}"]
    else:
        lines += ["\\begin{equation}", _names.latex_compact(c.compact), "\\end{equation}"]
    if c.compact and (c.factors or c.all_of is not None or c.system is not None):
        lines.append(_comment("compactly: ") + "\n" + "\\begin{equation*}\n"
                     + _names.latex_compact(c.compact) + "\n\\end{equation*}")
    return "\n".join(lines)


def _fmt(x) -> str:
    return "-" if x is None else f"{float(x):.6g}"


def conditions(analysis, pose_names=None, view: str = "grashof") -> str:
    head = _comment(f"Grashof-type conditions of {analysis.mechanism} on "
                    + ", ".join(analysis.parameters)
                    + ("" if analysis.complete else " (incomplete: time budget ran out)"))
    parts = [head] + [condition(c) for c in analysis.conditions]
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
