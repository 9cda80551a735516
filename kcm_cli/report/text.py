"""Text reporters: rich tables and panels for a terminal (`--format text`, the default).

Each function returns a rich renderable; `kcm_cli.report.write` prints it. Dynamic strings
always go in as `rich.text.Text`, so brackets in expressions are never read as markup.
Expressions are shown with `sympy.sstr`: the names are the ones `--at` and JSON use.
"""
from __future__ import annotations

import os
import sys
from typing import List, Optional, Sequence, Tuple

import sympy
from rich import box
from rich.console import Console, Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from kcm_cli.io.printing import sstr as _sstr
from kcm_cli.report import names as _names
from kcm_cli.report.jsonout import branch_relation


def console(file=None, stderr: bool = False) -> Console:
    """The console reporters print on (`report.SETTINGS`).

    On a terminal, text wraps to its width, over-long expressions are shortened (their size
    and where the whole is are said) and styles are used unless NO_COLOR is set; into a pipe
    or a file, every line is written whole (no width, no escape codes), as CI logs and
    `> out.txt` want it. ``--color`` forces styles, ``--no-color`` removes them."""
    from kcm_cli.report import SETTINGS

    stream = file or (sys.stderr if stderr else sys.stdout)
    tty = bool(getattr(stream, "isatty", lambda: False)())
    color = SETTINGS["color"]
    kwargs = dict(file=stream, highlight=False, soft_wrap=False, emoji=False)
    if color is None:
        color = tty and not os.environ.get("NO_COLOR")
    if color:
        kwargs["force_terminal"] = True
    else:
        kwargs["color_system"] = None
        kwargs["no_color"] = True
    if not tty:
        kwargs["width"] = PIPE_WIDTH
    c = Console(**kwargs)
    c.kcm_wraps = tty  # read by `Record` and `_Matrix`: wrap and shorten, or write whole
    return c


def print_text(document, file=None) -> None:
    """Print a rich renderable; into a pipe, without the padding rich adds at line ends."""
    c = console(file)
    if c.kcm_wraps:
        c.print(document)
        return
    with c.capture() as cap:
        c.print(document)
    out = "\n".join(line.rstrip() for line in cap.get().split("\n"))
    c.file.write(out)


# Into a pipe nothing is wrapped: the width is only a bound on rich's layout.
PIPE_WIDTH = 100_000
# Expressions longer than this are shortened on a terminal (unless --full).
SHORT = 400
# Panels into a pipe: boxed when their lines fit in this width, else open on the right.
BOXED_WIDTH = 100


def _wraps(c) -> bool:
    return getattr(c, "kcm_wraps", c.is_terminal)


def T(s, style: Optional[str] = None) -> Text:
    return Text(str(s), style=style or "")


def expr(e) -> str:
    return _sstr(e)


def _num(x) -> str:
    return "-" if x is None else f"{float(x):.6g}"


def _heading(s: str) -> Text:
    return Text(s, style="bold")


def _kv(rows) -> Table:
    t = Table.grid(padding=(0, 2))
    t.add_column(style="bold", no_wrap=True)
    t.add_column()
    for k, v in rows:
        t.add_row(T(k), v if isinstance(v, (Text, Table, Group)) else T(v))
    return t


def _row_label(kcm, i: int) -> str:
    return f"{kcm.rows[i][0]} {kcm.row_label(i)}"


# ------------------------------------------------------------------------- the mechanism


def mechanism(mech):
    params = Table(box=box.SIMPLE_HEAD, title=None, show_edge=False)
    for col in ("parameter", "value", "assumptions"):
        params.add_column(col)
    for p in mech.parameters:
        flags = [f for f, on in (("positive", p.positive), ("nonzero", p.nonzero),
                                 ("angle", p.angle)) if on]
        params.add_row(T(p.name), T(_num(p.value) if p.value is not None else "(none)"),
                       T(", ".join(flags)))
    joints = Table(box=box.SIMPLE_HEAD, show_edge=False)
    for col in ("joint", "type", "plus (L+)", "minus (L−)", "p+", "p−", "r+", "r−"):
        joints.add_column(col)
    for j in mech.joints:
        def vec(v):
            return "(" + ", ".join(expr(c) for c in v) + ")"
        dirs = [vec(r) for r in j.directions] if j.directions else ["", ""]
        joints.add_row(T(j.name), T(j.type.value), T(j.plus), T(j.minus),
                       T(vec(j.points[0])), T(vec(j.points[1])), T(dirs[0]), T(dirs[1]))
    head = [("description", mech.description)] if mech.description else []
    head += [("file", mech.source),
             ("links", ", ".join(l.name + (" (base)" if l.name == mech.base else "")
                                 for l in mech.links))]
    return Group(_heading(f"Mechanism: {mech.name}"), _kv(head), Text(""), params, joints)


def graph(mech, g):
    types = {j.name: j.type.value for j in mech.joints}
    joints = Table(box=box.SIMPLE_HEAD, show_edge=False)
    for col in ("joint", "type", "plus", "minus"):
        joints.add_column(col)
    for n, p, m in g.joints:
        joints.add_row(T(n), T(types[n]), T(p), T(m))
    loops = Table(box=box.SIMPLE_HEAD, show_edge=False)
    loops.add_column("loop")
    loops.add_column("joints")
    loops.add_column("links")
    for i, l in enumerate(g.loops, 1):
        loops.add_row(T(i), T(" – ".join(l.joints)), T(" – ".join(l.links)))
    counts = Table.grid(padding=(0, 2))
    counts.add_column(style="bold", no_wrap=True)
    counts.add_column(justify="right")
    counts.add_column()
    for name, value, what in (
            ("k", g.k, "mobile links"),
            ("t", g.t, "joints"),
            ("p = 3k", g.p, "pose parameters"),
            ("c = 2t", g.c, "constraint equations"),
            ("d", g.d, "design parameters"),
            ("μ = p − c", g.mobility, "theoretical global mobility"),
            ("Grübler–Kutzbach", g.gruebler, f"3(n − 1) − 2t with n = {len(g.links)} links"),
            ("loops", len(g.loops), "independent (t − k)")):
        counts.add_row(T(name), T(value), T(what))
    links = ", ".join(l + (" (base)" if l == g.base else "") for l in g.links)
    parts = [_heading(f"Mechanism graph of {mech.name}"), _kv([("links", links)]), joints]
    parts += [_heading("Loop basis"), loops] if g.loops else [T("No loops (an open chain).")]
    parts += [_heading("Counts"), counts]
    return Group(*parts)


# --------------------------------------------------------------------------- the KCM


def equations(kcm, simplify: bool = False):
    mech = kcm.mechanism
    t = Table(box=box.SIMPLE_HEAD, show_edge=False)
    t.add_column("#", justify="right")
    t.add_column("joint")
    t.add_column("equation")
    for i, e in enumerate(kcm.equations):
        t.add_row(T(i + 1), T(_row_label(kcm, i)), T(f"{expr(_names.shown(e, simplify))} = 0"))
    info = _kv([("pose", ", ".join(kcm.pose.names)),
                ("design", ", ".join(p.name for p in mech.parameters) or "(none)")])
    return Group(_heading(f"KCM of {mech.name}: c = {kcm.c} equations F = 0 in "
                          f"p = {kcm.p} pose parameters"), info, t)


class _Matrix:
    """A symbolic matrix: a grid when it fits the width, else its non-zero entries by row."""

    def __init__(self, m, cols: Sequence[str], rows: Sequence[str], simplify: bool = False):
        self.cells = [[expr(_names.shown(m[i, j], simplify)) for j in range(m.shape[1])] for i in range(m.shape[0])]
        self.cols, self.rows = list(cols), list(rows)

    def _width(self) -> int:
        w = max((len(r) for r in self.rows), default=0) + 3
        for j, c in enumerate(self.cols):
            w += max([len(c)] + [len(r[j]) for r in self.cells]) + 3
        return w

    def __rich_console__(self, console, options):
        if not self.cols or not self.rows:
            yield T(f"(an empty {len(self.rows)} × {len(self.cols)} matrix)")
            return
        fits = options.max_width if _wraps(console) else min(options.max_width, 160)
        if self._width() <= fits:
            t = Table(box=box.SIMPLE_HEAD, show_edge=False)
            t.add_column("row")
            for c in self.cols:
                t.add_column(T(c), justify="right", no_wrap=True)
            for label, r in zip(self.rows, self.cells):
                t.add_row(T(label), *[T(x) for x in r])
            yield t
            return
        t = Table(box=box.SIMPLE_HEAD, show_edge=False)
        t.add_column("row")
        t.add_column("non-zero entries  ∂F/∂u = value")
        for label, r in zip(self.rows, self.cells):
            entries = Text()
            first = True
            for c, x in zip(self.cols, r):
                if x == "0":
                    continue
                if not first:
                    entries.append("\n")
                entries.append(f"{c}: ", style="bold")
                entries.append(x)
                first = False
            t.add_row(T(label), entries if not first else T("(zero row)"))
        yield t


def at_table(ev, reduced: bool = False):
    sv = ", ".join(_num(s) for s in ev.singular_values) or "(none)"
    rows = [("at", ", ".join(f"{k}={_num(v)}" for k, v in ev.at.items()) or "(no variables)"),
            ("design", ", ".join(f"{k}={_num(v)}" for k, v in ev.design.items()) or "(none)"),
            ("rank", f"{ev.rank} of {ev.rows} rows"),
            ("corank", str(ev.corank)),
            ("singular values", sv),
            ("max |F|", f"{_num(ev.residual)}"
             + ("   (on the C-space)" if ev.residual <= 1e-8 else "   (NOT on the C-space)"))]
    parts = [_heading("Evaluated"), _kv(rows)]
    if ev.residual > 1e-8:
        parts.append(T("This point does not satisfy F = 0; "
                       + ("the reduced matrix has the corank of JF only on the C-space."
                          if reduced else "JF's corank here says nothing about the C-space."),
                       "italic"))
    parts.append(T(f"(rank counts singular values above {ev.rtol:g} × max(σ₁, 1))", "dim"))
    return Group(*parts)


def jacobian(kcm, evaluation=None, simplify: bool = False):
    m = kcm.jacobian()
    rows = [_row_label(kcm, i) for i in range(kcm.c)]
    parts = [_heading(f"Jacobian JF of {kcm.mechanism.name} (Eq. 8): "
                      f"{kcm.c} × {kcm.p}"), _Matrix(m, kcm.pose.names, rows, simplify)]
    if evaluation is not None:
        parts.append(at_table(evaluation))
    return Group(*parts)


def reduction_summary(red, simplify: bool = False):
    """In words: what was eliminated, and why the corank is kept."""
    kcm = red.kcm
    m = red.jacobian()
    parts = []
    if red.pivots:
        t = Table(box=box.SIMPLE_HEAD, show_edge=False, title=None)
        t.add_column("eliminated")
        t.add_column("value")
        t.add_column("solved from")
        for pv in red.pivots:
            t.add_row(T(pv.variable.name), T(expr(_names.shown(pv.value, simplify))),
                      T(f"row {pv.row + 1} ({_row_label(kcm, pv.row)})"))
        parts += [T(f"{len(red.pivots)} unit pivot(s): each equation below has a coefficient "
                    "±1 in one translation, is solved for it and substituted."), t]
    if red.branches:
        t = Table(box=box.SIMPLE_HEAD, show_edge=False)
        t.add_column("P joint")
        t.add_column("angle branch")
        t.add_column("sign")
        t.add_column("from")
        for b in red.branches:
            t.add_row(T(b.joint), T(branch_relation(red, b)), T(f"{b.sign.name} = (−1)^n"),
                      T(f"row {b.row + 1} ({_row_label(kcm, b.row)})"))
        parts += [T(f"{len(red.branches)} P-joint angle(s): the joint's direction equation fixes "
                    "the relative angle up to π (two branches)."), t]
    if not red.pivots and not red.branches:
        parts.append(T("Nothing to eliminate: the reduced matrix is JF itself."))
    zero = sum(1 for e in red.equations if e == 0)
    if zero:
        parts.append(T(f"{zero} row(s) became identically zero (a constraint repeated by "
                       "another joint): each is a dependent row of JF on the C-space and adds "
                       "one to the corank everywhere."))
    parts.append(T(f"Corank is preserved: on the C-space, corank of this {m.shape[0]} × "
                   f"{m.shape[1]} matrix = corank of the full {kcm.c} × {kcm.p} JF. A unit "
                   "pivot removes one row and one column (Schur complement); a branch removes "
                   "the direction row and the angle, whose derivative ±|r+||r−| is non-zero "
                   "on the C-space.", "italic"))
    return Group(*parts)


def reduced(red, evaluation=None, simplify: bool = False):
    kcm = red.kcm
    m = red.jacobian()
    rows = [_row_label(kcm, i) for i in red.rows]
    parts = [_heading(f"Reduced Jacobian of {kcm.mechanism.name} (cf. Eqs. 12, 17): "
                      f"{m.shape[0]} × {m.shape[1]}, from the {kcm.c} × {kcm.p} JF"),
             _kv([("variables", ", ".join(v.name for v in red.variables) or "(none)"),
                  ("signs", ", ".join(s.name for s in red.signs) or "(none)")]),
             reduction_summary(red, simplify),
             _Matrix(m, [v.name for v in red.variables], rows, simplify)]
    if evaluation is not None:
        parts.append(at_table(evaluation, reduced=True))
    return Group(*parts)


# ------------------------------------------------------------ the singular analysis


def _lines(items: Sequence[str]) -> Text:
    return Text("\n".join(items))


def shorten(text: str, limit: int = SHORT) -> str:
    """An expression too long for a panel on a terminal: its start, its size and where the
    whole is."""
    if len(text) <= limit:
        return text
    return (text[: limit // 2].rstrip() + f" … [{len(text)} characters; the whole with "
            "--full or --format json]")


class Record:
    """A titled panel of (key, lines) rows, as the conditions are shown.

    On a terminal: a rounded panel wrapped to the width, each over-long expression
    shortened (`shorten`, unless --full). Into a pipe: every line whole; boxed when its
    lines fit in `BOXED_WIDTH` columns, else open on the right (a box would pad every line
    to the longest)."""

    def __init__(self, title: str, rows: Sequence[Tuple[str, Sequence[str], str]]):
        self.title = title
        self.rows = [(k, list(v), style) for k, v, style in rows]

    def _cells(self, short: bool):
        return [(k, [shorten(x) if short else x for x in v], style) for k, v, style in self.rows]

    def __rich_console__(self, console, options):
        from kcm_cli.report import SETTINGS

        wraps = _wraps(console)
        rows = self._cells(short=wraps and not SETTINGS["full"])
        key_w = max((len(k) for k, _, _ in rows), default=0)
        widest = max([len(self.title) + 4] + [key_w + 2 + len(x) for _, v, _ in rows
                                               for x in v])
        if not wraps and widest + 4 > BOXED_WIDTH:
            yield Text("╭─ " + self.title, style="bold")
            for k, v, style in rows:
                for i, x in enumerate(v or [""]):
                    line = Text("│ ")
                    line.append((k if i == 0 else "").ljust(key_w + 2), style="bold")
                    line.append(x, style=style)
                    yield line
            yield Text("╰─")
            return
        grid = _kv([(k, Text("\n".join(v), style=style)) for k, v, style in rows])
        if len(self.title) + 6 > options.max_width:  # a title too long for the border
            yield Text(self.title, style="bold")
            yield Panel(grid, box=box.ROUNDED, expand=False)
        else:
            yield Panel(grid, title=T(self.title, "bold"), title_align="left",
                        box=box.ROUNDED, expand=False)


def witness(w, parameters: Sequence[str] = ()) -> List[str]:
    if not w.found:
        return ["not found" + (f" (factor {w.factor})" if w.factor else "")]
    out = [f"on factor {w.factor}"] if w.factor else []
    rank = {n: i for i, n in enumerate(parameters)}
    design = sorted(w.design.items(), key=lambda kv: (rank.get(kv[0], len(rank)),
                                                      _names.natural_key(kv[0])))
    pose = sorted(w.pose.items(), key=lambda kv: _names.natural_key(kv[0]))
    out.append("design: " + ", ".join(f"{k}={_num(v)}" for k, v in design))
    out.append("pose:   " + ", ".join(f"{k}={_num(v)}" for k, v in pose))
    out.append(f"σ_min = {_num(w.sigma_min)}, max |F| = {_num(w.residual)}, corank {w.corank}")
    return out


def system_summary(system) -> str:
    """'a system of 4 equations in theta_link7, x_link7, y_link7'."""
    n = len(system.equations)
    names = ", ".join(getattr(u, "name", str(u)) for u in system.unknowns)
    return (f"a system of {n} equation{'s' if n != 1 else ''}"
            + (f" in {names}" if names else ""))


def _tail(c, parameters) -> list:
    """The rows every view ends with: where, how it reads, witness, notes."""
    rows = [("support", [", ".join(c.support)], "")] if c.support else []
    if c.loops:
        rows.append(("loops", [" – ".join(l) for l in c.loops], ""))
    if c.pose_conditions:
        rows.append(("pose conditions", list(c.pose_conditions), ""))
    if c.reading:
        rows.append(("reading", [c.reading], ""))
    rows.append(("codimension", [str(c.codimension)], ""))
    if c.witness is not None:
        rows.append(("witness", witness(c.witness, parameters), ""))
    if c.notes:
        rows.append(("notes", list(c.notes), ""))
    return rows


def condition(c, parameters: Sequence[str] = ()):
    def show(e):
        return _names.ordered_sstr(e, parameters)

    rows = [("compact", [c.compact], "bold")] if c.compact else []
    # Each expression as JSON writes it (`--format json` has the same strings).
    if c.all_of is not None:
        rows.append(("all of", [f"{expr(e)} = 0" for e in c.all_of], ""))
    elif c.factors:
        rows.append(("any one of", [f"{show(f)} = 0" for f in c.factors], ""))
    if c.system is not None:
        rows.append(("system", [system_summary(c.system) + ":"]
                     + [f"{expr(e)} = 0" for e in c.system.equations]
                     + ([f"({c.system.reason})"] if c.system.reason else []), ""))
    for part in c.compact_form.parts:
        if hasattr(part, "coefficients"):  # DoubleRoot: P's coefficients, t^0 first
            t = part.variable.name
            rows.append((f"P({t})", [f"{t}^{k}: {expr(a)}" for k, a in
                                     enumerate(part.coefficients)]
                         + ([f"discriminant: {expr(part.discriminant)} = 0"]
                            if part.discriminant is not None else []), ""))
    if c.regions:
        rows.append(("region", [f"{show(r.branch)} = 0: {r.text()}" for r in c.regions], ""))
    if c.dropped:
        rows.append(("dropped", [f"{show(f)}: {r}" for f, r in c.dropped], ""))
    return Record(f"{c.id}   corank {c.corank}", rows + _tail(c, parameters))


def _witness_note(analysis) -> List:
    if analysis.conditions and all(c.witness is None for c in analysis.conditions):
        return [T("(witnesses not computed: add --witness for a numerical check of each "
                  "condition)", "dim")]
    return []


def conditions(analysis, pose_names=None, view: str = "grashof", mech=None):
    """`kcm grashof` (view "grashof": every condition with its explicit factors) or
    `kcm singular` (view "singular": Σ split by corank, Σ¹ then Σ², the pose side first and
    the design condition in its compact form)."""
    n = len(analysis.conditions)
    if view == "singular":
        parts = [_heading(f"Singular set of the KCM of {analysis.mechanism} on its C-space: "
                          f"{n} component{'s' if n != 1 else ''}")]
        for k in sorted({c.corank for c in analysis.conditions}):
            group = [c for c in analysis.conditions if c.corank == k]
            parts.append(T(f"Σ^{k}: corank {k}, {len(group)} component"
                           f"{'s' if len(group) != 1 else ''}", "bold"))
            parts += [singular_component(c, analysis.parameters) for c in group]
    else:
        on = (" on " + ", ".join(analysis.parameters)) if analysis.parameters else \
            " (the file has no design parameters)"
        parts = [_heading(f"Singular set and Grashof-type conditions of {analysis.mechanism}: "
                          f"{n} condition{'s' if n != 1 else ''}{on}")]
        parts += [condition(c, analysis.parameters) for c in analysis.conditions]
    if not analysis.conditions:
        parts.append(T("No condition: the C-space is regular for every design."))
    parts += _witness_note(analysis)
    if analysis.notes:
        parts.append(_kv([("notes", _lines(list(analysis.notes)))]))
    if not analysis.complete:
        timed_out = any(n.startswith("unfinished") for n in analysis.notes)
        parts.append(T("Incomplete: the time budget ran out before the analysis finished."
                       if timed_out else
                       "Incomplete: an enumeration stopped at its cap (see the notes).",
                       "bold"))
    return Group(*parts)


def singular_component(c, parameters: Sequence[str] = ()):
    """One component of Σ: where it is (support, pose conditions, codimension, reading) and,
    compactly, for which designs."""
    tail = _tail(c, parameters)
    # The pose side first; the designs after the codimension.
    k = next(i for i, r in enumerate(tail) if r[0] == "codimension") + 1
    rows = tail[:k] + [("designs", [c.compact or system_summary(c.system) if c.system else
                              c.compact or "-"], "bold")] + tail[k:]
    return Record(f"{c.id}   corank {c.corank}", rows)


# -------------------------------------------------------------------------- kcm analyze


def overview_parts(ov, simplify: bool = False) -> List:
    """The sections of `kcm analyze`, in order, for what has finished."""
    parts = [mechanism(ov.mechanism)]
    if ov.graph is not None:
        parts += [T(""), graph(ov.mechanism, ov.graph)]
    if ov.kcm is not None:
        parts += [T(""), equations(ov.kcm, simplify)]
    if ov.reduction is not None:
        parts += [T(""), reduced(ov.reduction, simplify=simplify)]
    if ov.analysis is not None:
        parts += [T(""), conditions(ov.analysis)]
    if ov.notes:
        parts += [T(""), _kv([("notes", _lines(list(ov.notes)))])]
    if ov.timed_out:
        parts += [T(f"Stopped: {ov.timed_out}", "bold")]
    return parts


def overview(ov, simplify: bool = False):
    return Group(*overview_parts(ov, simplify))
