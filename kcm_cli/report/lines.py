"""Plain-line reporters (`--format text`) of numeric results — `kcm check`, `kcm assemble`,
`kcm cspace` (and `--sweep`), `kcm draw`, `kcm report` — one fact per line, as CI logs want
them (no rich tables). Each function returns a str; `kcm_cli.report.write` prints it.
"""
from __future__ import annotations

import re
from typing import Dict, Optional, Sequence, Tuple

_POSE = re.compile(r"\b(?:theta|x|y)_[A-Za-z_0-9]+\b")


def _what(c, factor: str) -> str:
    """What a condition's nearest design lies on, whole; an implicit system (its equations
    joined by "; ") summarised as "a system of 4 equations in theta_link7, x_link7, y_link7"
    (the equations themselves are in --format json)."""
    if c is None or c.kind != "system":
        return factor
    n = factor.count(";") + 1
    unknowns = sorted(dict.fromkeys(_POSE.findall(factor)), key=_natural_key)
    return (f"a system of {n} equation{'s' if n != 1 else ''}"
            + (f" in {', '.join(unknowns)}" if unknowns else "") + " (whole in --format json)")


def _natural_key(name: str):
    from kcm_cli.report.names import natural_key

    return natural_key(name)


def _fmt_design(d: Dict[str, float]) -> str:
    return ", ".join(f"{k}={v:.6g}" for k, v in d.items()) or "(no parameters)"


def _parts(c) -> str:
    """Every part of a condition's compact form ("A and B, qualifier"), whole (an implicit
    system summarised by `_what`)."""
    parts = list(c.parts) or ([c.nearest.factor + " = 0"] if c.nearest else [])
    if not parts:
        return ""
    if c.kind == "system" and c.nearest is not None and not c.parts:
        return _what(c, c.nearest.factor)
    heads = [p for p in parts if not p.startswith("and ")]
    quals = [p for p in parts if p.startswith("and ")]
    return " and ".join(heads) + "".join(", " + q for q in quals)


def check(r, min_margin: Optional[float] = None) -> str:
    """The `kcm check` text: verdict, margin, nearest singular design, every condition."""
    lines = [f"{r.mechanism}: design {_fmt_design(r.design)}"]
    on = [c for c in r.conditions if c.on]
    if on:
        for c in on:
            what = _what(c, c.nearest.factor)
            lines.append(f"SINGULAR: the design is on {c.id} ("
                         + (what if c.kind == "system" else f"{what} = 0") + ", verified)")
    elif r.nearest is None:
        verdict = ("regular" if r.complete else "regular as far as checked")
        if not r.passes(min_margin):
            verdict = f"FAILED --min-margin {min_margin:g}"
        lines.append(verdict + ": no verified singular design within reach")
    else:
        verdict = ("regular" if r.complete else "regular as far as checked") \
            if r.passes(min_margin) else f"TOO CLOSE (margin below --min-margin {min_margin:g})"
        lines.append(f"{verdict}: margin {r.margin:.6g} to {r.nearest.id} "
                     f"({r.relative_margin:.4g} L, L = {r.scale:.6g})")
    if r.nearest is not None and not on:
        n = r.nearest
        fo = f" (first order {n.first_order:.6g})" if n.first_order is not None else ""
        lines.append(f"nearest singular design: {_fmt_design(n.design)}")
        kind = next((c for c in r.conditions if c.id == n.id), None)
        what = _what(kind, n.factor)
        on_what = what if kind is not None and kind.kind == "system" else f"{what} = 0"
        lines.append(f"  on {on_what}, distance {n.distance:.6g}{fo}")
    reason = r.failure(min_margin)
    if reason and not on:
        lines.append(f"failed: {reason}")
    lines.append("conditions:")
    for c in r.conditions:
        head = f"  {c.id} (corank {c.corank}): "
        if c.nearest is None:
            state = "no verified singular design"
        elif c.on:
            state = "ON"
        else:
            state = f"distance {c.nearest.distance:.6g}"
            if c.nearest.realised is None:
                state += " (not verified)"
        lines.append(f"{head}{state}  [{_parts(c)}]")
        if c.note:
            lines.append(f"    note: {c.note}")
    if getattr(r, "cell", None) is not None:
        from kcm_cli.report.atlas import cell_lines

        lines.extend(cell_lines(r.cell))
    if not r.complete:
        lines.append("note: the time budget ran out; conditions may be missing or not fully "
                     "checked")
    for note in r.notes:
        lines.append(f"note: {note}")
    return "\n".join(lines)


def assembly(a) -> str:
    """`kcm assemble`: the assembly modes, each with its JF rank."""
    held = ", ".join(f"{k}={v:.6g}" for k, v in a.inputs.items()) or "none"
    design = ", ".join(f"{k}={v:.6g}" for k, v in a.design.items()) or "(no parameters)"
    lines = [f"{a.mechanism}: design {design}",
             f"inputs held: {held}  ({a.dof} degree(s) of freedom)",
             f"{len(a.modes)} assembly mode(s) from {a.starts} starts; JF is {a.rows} x "
             f"{a.cols}, full rank {a.rows}"]
    for k, m in enumerate(a.modes, 1):
        kind = "regular" if m.rank == a.rows else f"SINGULAR (corank {a.rows - m.rank})"
        lines.append(f"mode {k}: rank {m.rank} {kind}, sigma_min/sigma_max "
                     f"{m.sigma_min:.3g}, residual {m.residual:.1e}")
        # Round-off (1e-17 where the value is 0) is printed as 0; JSON keeps the numbers.
        pose = [f"{n}={0.0 if abs(v) < 1e-12 else v:.6g}" for n, v in m.pose.items()
                if n not in a.inputs]
        for i in range(0, len(pose), 3):
            lines.append("    " + "  ".join(pose[i:i + 3]))
    for note in a.notes:
        lines.append(f"note: {note}")
    return "\n".join(lines)


def cspace(cs, axes: Sequence[str], path: str) -> str:
    """`kcm cspace`: components, points, singular points, the picture written."""
    design = ", ".join(f"{k}={v:.6g}" for k, v in cs.design.items())
    if not cs.curves and cs.complete:
        lines = [f"design {design}",
                 "C-space: empty: the design does not assemble (no real solution of F = 0 "
                 "found)"]
    else:
        more = "" if cs.complete else " found so far"
        lines = [f"design {design}",
                 f"C-space: {cs.n_components} connected component(s){more}, "
                 f"{sum(len(c.points) for c in cs.curves)} points, max |F| = "
                 f"{cs.residual:.1e}"]
    for s in cs.singular_points:
        x, y = (0.0 if abs(s[a]) < 1e-12 else s[a] for a in axes)
        lines.append(f"singular point at {axes[0]}={x:.6g}, {axes[1]}={y:.6g}")
    for note in cs.notes:
        lines.append(f"note: {note}")
    lines.append(f"wrote {path} ({axes[0]} vs {axes[1]})")
    return "\n".join(lines)


def sweep(sw, path: Optional[str]) -> str:
    """`kcm cspace --sweep`: one line per design, and where the topology changes."""
    lines = []
    for v, n, s, cs in zip(sw.values, sw.components, sw.singular, sw.spaces):
        sing = f", {s} singular point(s)" if s else ""
        cut = " (incomplete: budget ran out)" if not cs.complete else ""
        lines.append(f"{sw.parameter} = {v:<10.6g} {n} component(s){sing}{cut}")
    changes = [(sw.values[k], sw.values[k + 1]) for k in range(len(sw.values) - 1)
               if sw.components[k] != sw.components[k + 1]]
    for a, b in changes:
        lines.append(f"topology changes between {sw.parameter} = {a:g} and {b:g}")
    if len(sw.spaces) < sw.requested:
        lines.append(f"note: the time budget ran out after {len(sw.spaces)} of "
                     f"{sw.requested} designs")
    if path:
        lines.append(f"wrote {path}")
    return "\n".join(lines)


def drawing(path: str, size: Tuple[int, int], scene=None, witness: Optional[str] = None) -> str:
    """`kcm draw`: the picture written (and, for a witness, how singular it is)."""
    line = f"wrote {path} ({size[0]}x{size[1]})"
    if witness is not None:
        line += f": witness of {witness}, σ_min/σ_max = {scene.sigma_min:.1e}"
    return line


def report_written(page, path: str) -> str:
    """`kcm report`: the page written, and its size."""
    return f"wrote {path} ({len(page.html) // 1024} KiB)"
