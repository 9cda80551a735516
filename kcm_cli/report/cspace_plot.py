"""C-space pictures of a 1-dof mechanism: the traced curve C_δ projected on two pose
parameters, its singular (crossing) points marked, and sweeps of one design parameter that
show the curve changing topology as the design crosses a Grashof-type condition.

The curves come from `assembly.trace_cspace`; matplotlib is imported lazily (Agg backend).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from kcm_cli.numeric.assembly import CSpace, NotOneDof, one_dof_problem, trace_cspace
from kcm_cli.report.draw import COLOURS, DEFAULT_SIZE, output_kind, pyplot_free_figure, save_figure
from kcm_cli.kinematics.kcm import KCM, compile_kcm
from kcm_cli.io.model import Mechanism
from kcm_cli.numeric.lambdified import NumericKCM


@dataclass(frozen=True)
class Sweep:
    """One design parameter run over values: the number of C-space components of each."""

    parameter: str
    values: Tuple[float, ...]
    components: Tuple[int, ...]
    singular: Tuple[int, ...]  # how many singular points were found on each C-space
    spaces: Tuple[CSpace, ...]
    requested: int = 0  # N of --sweep; fewer values when the time budget ran out

    @property
    def complete(self) -> bool:
        return len(self.spaces) >= self.requested and all(s.complete for s in self.spaces)


def parse_sweep(text: str) -> Tuple[str, float, float, int]:
    """'l1=1:3:5' → ('l1', 1.0, 3.0, 5); ValueError with a readable message otherwise."""
    name, eq, rng = text.partition("=")
    parts = rng.split(":")
    if not eq or not name.strip() or len(parts) != 3:
        raise ValueError(f"--sweep wants PARAM=A:B:N, got '{text}'")
    try:
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise ValueError(f"--sweep wants PARAM=A:B:N with numbers A, B and a count N, "
                         f"got '{text}'") from None
    if n < 1 or n > 100:
        raise ValueError(f"--sweep: N must be between 1 and 100, got {n}")
    return name.strip(), a, b, n


def default_axes(cs: CSpace) -> Tuple[str, str]:
    """The first and the last angle that vary along the C-space (input and output of a
    four-bar), then the translations that vary most."""
    # How much each parameter moves along a curve (not across curves: the slider's θ is 0
    # on some curves and π on others, but never moves).
    span = np.zeros(len(cs.names))
    for c in cs.curves:
        span = np.maximum(span, c.points.max(axis=0) - c.points.min(axis=0))
    names = list(cs.names)
    moving = [i for i, n in enumerate(names) if n.startswith("theta_") and span[i] > 1e-6]
    order = moving[:1] + moving[-1:] if len(moving) >= 2 else moving
    order += sorted((i for i, n in enumerate(names)
                     if not n.startswith("theta_") and span[i] > 1e-6), key=lambda i: -span[i])
    order += [i for i in range(len(names)) if i not in order]
    return names[order[0]], names[order[1]]


def check_axes(names: Sequence[str], axes: Sequence[str]) -> None:
    bad = [a for a in axes if a not in names]
    if len(axes) != 2 or bad or axes[0] == axes[1]:
        raise ValueError("--axes wants two different pose parameters out of "
                         + ", ".join(names) + (f" (unknown: {', '.join(bad)})" if bad else ""))


def _segments(x: np.ndarray, y: np.ndarray, ax_angle: Tuple[bool, bool], closed: bool):
    """Split a polyline where a wrapped angle jumps by 2π, so no line crosses the plot."""
    if closed:
        x, y = np.append(x, x[0]), np.append(y, y[0])
    xs = np.mod(x + math.pi, 2 * math.pi) - math.pi if ax_angle[0] else x
    ys = np.mod(y + math.pi, 2 * math.pi) - math.pi if ax_angle[1] else y
    cut = np.zeros(len(xs), dtype=bool)
    if len(xs) > 1:
        jump = np.zeros(len(xs) - 1, dtype=bool)
        if ax_angle[0]:
            jump |= np.abs(np.diff(xs)) > math.pi
        if ax_angle[1]:
            jump |= np.abs(np.diff(ys)) > math.pi
        cut[1:] = jump
    start = 0
    for k in list(np.nonzero(cut)[0]) + [len(xs)]:
        if k - start >= 2:
            yield xs[start:k], ys[start:k]
        start = k


def _plot_space(ax, cs: CSpace, axes: Tuple[str, str], title: Optional[str] = None,
                legend: bool = True, fontsize: int = 10):
    names = list(cs.names)
    i, j = names.index(axes[0]), names.index(axes[1])
    is_angle = (axes[0].startswith("theta_"), axes[1].startswith("theta_"))
    for k, comp in enumerate(cs.components):
        col = COLOURS[k % len(COLOURS)]
        label = f"component {k + 1}"
        for ci in comp:
            c = cs.curves[ci]
            for xs, ys in _segments(c.points[:, i], c.points[:, j], is_angle, c.closed):
                ax.plot(xs, ys, color=col, lw=1.8, label=label)
                label = None
    for s in cs.singular_points:
        ax.plot([s[axes[0]]], [s[axes[1]]], marker="X", color="#d62728", markersize=11,
                markeredgecolor="black", linestyle="none", zorder=5,
                label="singular point" if s is cs.singular_points[0] else None)
    for n, is_a, setter in ((axes[0], is_angle[0], ax.set_xlim), (axes[1], is_angle[1], ax.set_ylim)):
        if is_a:
            setter(-math.pi, math.pi)
    if is_angle[0]:
        ax.set_xticks([-math.pi, -math.pi / 2, 0, math.pi / 2, math.pi])
        ax.set_xticklabels(["−π", "−π/2", "0", "π/2", "π"])
    if is_angle[1]:
        ax.set_yticks([-math.pi, -math.pi / 2, 0, math.pi / 2, math.pi])
        ax.set_yticklabels(["−π", "−π/2", "0", "π/2", "π"])
    ax.set_xlabel(axes[0], fontsize=fontsize)
    ax.set_ylabel(axes[1], fontsize=fontsize)
    ax.grid(True, alpha=0.3)
    if not cs.curves:
        ax.text(0.5, 0.5, "empty: no configuration found", transform=ax.transAxes,
                ha="center", va="center", fontsize=fontsize + 2, color="dimgray")
    if title:
        ax.set_title(title, fontsize=fontsize + 1)
    if legend and (cs.curves or cs.singular_points):
        ax.legend(loc="upper right", fontsize=fontsize - 1, framealpha=0.8)


def refuse_not_one_dof(mech: Mechanism) -> None:
    """NotOneDof at once, from the counts of the file (p = 3k, c = 2t), when μ ≠ 1: before
    any compiling or tracing."""
    why = one_dof_problem(3 * len(mech.mobile_links), 2 * len(mech.joints))
    if why:
        raise NotOneDof(why)


def _components_text(cs: CSpace) -> str:
    if not cs.curves:
        return "empty" if cs.complete else "nothing traced yet"
    return f"{cs.n_components}{'' if cs.complete else '+'} component(s)"


def _prepare(mech: Mechanism, kcm: Optional[KCM], axes: Optional[Sequence[str]]):
    """Refuse μ ≠ 1 before any work, then the compiled and numeric KCM, axes checked."""
    refuse_not_one_dof(mech)
    kcm = kcm or compile_kcm(mech)
    if axes is not None:
        check_axes(kcm.pose.names, axes)
    return kcm, NumericKCM(kcm)


def plot_cspace(mech: Mechanism, path: str, design: Optional[Dict] = None,
                axes: Optional[Sequence[str]] = None, size: Tuple[int, int] = DEFAULT_SIZE,
                kcm: Optional[KCM] = None, step: float = 0.05,
                deadline: Optional[float] = None) -> Tuple[CSpace, Tuple[str, str]]:
    """Trace C_δ and draw it into `path` (.png/.svg); returns the C-space and the axes.

    Refuses (NotOneDof) a mechanism whose mobility is not 1 before any work; the trace is
    bounded by its work budget and the `time.monotonic()` `deadline` (see `trace_cspace`):
    a trace cut short is drawn as far as it went, with `complete=False`."""
    output_kind(path)
    kcm, num = _prepare(mech, kcm, axes)
    cs = trace_cspace(num, design, step=step, deadline=deadline)
    axes = tuple(axes) if axes is not None else default_axes(cs)
    fig = pyplot_free_figure(size)
    ax = fig.add_axes([0.1, 0.1, 0.86, 0.8])
    sing = f", {len(cs.singular_points)} singular point(s)" if cs.singular_points else ""
    design_txt = ", ".join(f"{k}={v:g}" for k, v in cs.design.items())
    cut = " (incomplete: budget ran out)" if not cs.complete else ""
    _plot_space(ax, cs, axes, title=f"{mech.name}: C-space, {_components_text(cs)}"
                                    f"{sing}{cut}\n{design_txt}")
    save_figure(fig, path, size)
    return cs, axes


def sweep_cspace(mech: Mechanism, parameter: str, a: float, b: float, n: int,
                 path: Optional[str] = None, design: Optional[Dict] = None,
                 axes: Optional[Sequence[str]] = None, size: Tuple[int, int] = DEFAULT_SIZE,
                 kcm: Optional[KCM] = None, step: float = 0.05,
                 deadline: Optional[float] = None) -> Sweep:
    """The C-space for n designs with `parameter` from a to b, and its component counts;
    with `path`, a grid of small plots, one per design. Each design's trace has its own work
    budget; past the `time.monotonic()` `deadline` no further design is traced (the sweep
    then has fewer values than `requested`)."""
    import time

    names = [p.name for p in mech.parameters]
    if parameter not in names:
        raise ValueError(f"--sweep: unknown design parameter '{parameter}'; expected one of "
                         + ", ".join(names))
    if path is not None:
        output_kind(path)
    kcm, num = _prepare(mech, kcm, axes)
    values = tuple(float(v) for v in np.linspace(a, b, n)) if n > 1 else (float(a),)
    spaces = []
    for v in values:
        if spaces and deadline is not None and time.monotonic() > deadline:
            break
        d = dict(design or {})
        d[parameter] = v
        spaces.append(trace_cspace(num, d, step=step, deadline=deadline))
    values = values[:len(spaces)]
    sw = Sweep(parameter, values, tuple(s.n_components for s in spaces),
               tuple(len(s.singular_points) for s in spaces), tuple(spaces), n)
    n = len(spaces)
    if path is not None:
        first = next((s for s in spaces if s.curves), spaces[0])
        ax_names = tuple(axes) if axes is not None else default_axes(first)
        cols = min(n, 4, int(math.ceil(math.sqrt(n))))
        rows = int(math.ceil(n / cols))
        fig = pyplot_free_figure(size)
        fig.suptitle(f"{mech.name}: C-space as {parameter} goes from {a:g} to {b:g}",
                     fontsize=12)
        for k, (v, cs) in enumerate(zip(values, spaces)):
            ax = fig.add_subplot(rows, cols, k + 1)
            sing = f", {len(cs.singular_points)} sing." if cs.singular_points else ""
            comp = f"{cs.n_components}{'' if cs.complete else '+'} comp."
            _plot_space(ax, cs, ax_names, legend=False, fontsize=8,
                        title=f"{parameter} = {v:g}: {comp}{sing}")
        fig.subplots_adjust(left=0.08, right=0.98, bottom=0.08, top=0.88, wspace=0.35,
                            hspace=0.6)
        save_figure(fig, path, size)
    return sw


__all__ = ["Sweep", "parse_sweep", "plot_cspace", "sweep_cspace", "default_axes", "NotOneDof",
           "refuse_not_one_dof"]


# ---------------------------------------------------------------------------------------
# Output


def cspace_json(cs: CSpace, axes: Sequence[str], path: str) -> dict:
    return {"output": path, "axes": list(axes), "design": cs.design,
            "components": cs.n_components,
            "curves": [{"points": len(c.points), "closed": c.closed} for c in cs.curves],
            "component_curves": [list(c) for c in cs.components],
            "singular_points": list(cs.singular_points), "max_residual": cs.residual,
            "step": cs.step, "complete": cs.complete, "notes": list(cs.notes)}


def cspace_text(cs: CSpace, axes: Sequence[str], path: str) -> str:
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


def sweep_json(sw: Sweep, path: Optional[str]) -> dict:
    return {"output": path, "parameter": sw.parameter, "values": list(sw.values),
            "components": list(sw.components), "singular_points": list(sw.singular),
            "max_residual": max((s.residual for s in sw.spaces), default=0.0),
            "complete": sw.complete,
            "incomplete_values": [v for v, s in zip(sw.values, sw.spaces) if not s.complete]}


def sweep_text(sw: Sweep, path: Optional[str]) -> str:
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
