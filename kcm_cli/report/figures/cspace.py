"""C-space pictures of a 1-dof mechanism: the traced curve C_δ projected on two pose
parameters, its singular (crossing) points marked, and the grid of a sweep of one design
parameter that shows the curve changing topology as the design crosses a Grashof-type
condition. The curves come from `kcm_cli.numeric.cspace`.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Optional, Tuple

import numpy as np

from kcm_cli.report.figures.style import (COLOURS, DEFAULT_SIZE, INK, LABEL, SINGULAR,
                                          pyplot_free_figure, save_figure)

# The axes of a C-space picture: room on the right for the legend, outside the data.
LEGEND_RIGHT = [0.09, 0.1, 0.64, 0.78]

if TYPE_CHECKING:  # the result types only: drawing never runs a solver
    from kcm_cli.numeric.cspace import CSpace, Sweep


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


def _projected(cs: CSpace, comp, i: int, j: int, is_angle) -> np.ndarray:
    """A component's points in the plot's coordinates (angles wrapped to (−π, π])."""
    pts = np.concatenate([cs.curves[ci].points[:, [i, j]] for ci in comp]) if comp else \
        np.zeros((0, 2))
    for k in (0, 1):
        if is_angle[k]:
            pts[:, k] = np.mod(pts[:, k] + math.pi, 2 * math.pi) - math.pi
    return pts


def coinciding(cs: CSpace, axes: Tuple[str, str], tol: float = 0.02) -> dict:
    """{component index: the earlier component it coincides with in this projection}: every
    point of the one within `tol` (a fraction of the plot's span; angles compared modulo 2π)
    of the other. Two components of C_δ can project on the same curve (the slider-crank's
    two assembly branches on θ_crank, x_slider): drawn as one line, one would be hidden."""
    names = list(cs.names)
    i, j = names.index(axes[0]), names.index(axes[1])
    is_angle = (cs.is_angle(axes[0]), cs.is_angle(axes[1]))
    pts = [_projected(cs, comp, i, j, is_angle) for comp in cs.components]
    allp = np.concatenate(pts) if pts and sum(len(p) for p in pts) else np.zeros((1, 2))
    span = np.maximum(allp.max(axis=0) - allp.min(axis=0), 1e-9)
    span = np.where(is_angle, 2 * math.pi, span)
    out = {}
    for b in range(1, len(pts)):
        for a in range(b):
            if a in out or not len(pts[a]) or not len(pts[b]):
                continue
            sample = pts[b][:: max(1, len(pts[b]) // 200)]
            d = np.abs(sample[:, None, :] - pts[a][None, :, :])
            for k in (0, 1):
                if is_angle[k]:
                    d[..., k] = np.minimum(d[..., k], 2 * math.pi - d[..., k])
            near = (np.sqrt(((d / span) ** 2).sum(axis=2)).min(axis=1) <= tol)
            if near.mean() >= 0.95:
                out[b] = a
                break
    return out


def _plot_space(ax, cs: CSpace, axes: Tuple[str, str], title: Optional[str] = None,
                legend: bool = True, fontsize: int = 10):
    """The curves of `cs` projected on `axes`, one colour per component, singular points
    marked on top of everything; angles on (−π, π] with ticks at multiples of π/2. A
    component that coincides with an earlier one in this projection is drawn dashed over it
    and said so in the legend; the legend goes outside the data (right of the axes)."""
    names = list(cs.names)
    i, j = names.index(axes[0]), names.index(axes[1])
    is_angle = (cs.is_angle(axes[0]), cs.is_angle(axes[1]))
    same = coinciding(cs, axes)
    for k, comp in enumerate(cs.components):
        col = COLOURS[k % len(COLOURS)]
        label = f"component {k + 1}"
        style = dict(lw=1.8, ls="-", zorder=2)
        if k in same:
            label += f" (on {same[k] + 1} here)"
            style = dict(lw=1.8, ls=(0, (4, 3)), zorder=3)
        for ci in comp:
            c = cs.curves[ci]
            for xs, ys in _segments(c.points[:, i], c.points[:, j], is_angle, c.closed):
                ax.plot(xs, ys, color=col, label=label, **style)
                label = None
    for n, s in enumerate(cs.singular_points):
        x, y = s[axes[0]], s[axes[1]]
        if is_angle[0]:
            x = math.remainder(x, 2 * math.pi)
        if is_angle[1]:
            y = math.remainder(y, 2 * math.pi)
        ax.plot([x], [y], marker="X", color=SINGULAR, markersize=11, markeredgecolor=INK,
                linestyle="none", zorder=10, clip_on=False,
                label="singular point" if n == 0 else None)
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
                ha="center", va="center", fontsize=fontsize + 2, color=LABEL)
    if title:
        ax.set_title(title, fontsize=fontsize + 1)
    if legend and (cs.curves or cs.singular_points):
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                  fontsize=fontsize - 1, frameon=False)


def _components_text(cs: CSpace) -> str:
    if not cs.curves:
        return "empty" if cs.complete else "nothing traced yet"
    return f"{cs.n_components}{'' if cs.complete else '+'} component(s)"


def cspace_figure(title: str, cs: CSpace, axes: Tuple[str, str],
                  size: Tuple[int, int] = DEFAULT_SIZE):
    """One traced C-space projected on `axes`, titled with its counts and design."""
    fig = pyplot_free_figure(size)
    ax = fig.add_axes(LEGEND_RIGHT)
    sing = f", {len(cs.singular_points)} singular point(s)" if cs.singular_points else ""
    design_txt = ", ".join(f"{k}={v:g}" for k, v in cs.design.items())
    cut = " (incomplete: budget ran out)" if not cs.complete else ""
    _plot_space(ax, cs, axes, title=f"{title}: C-space, {_components_text(cs)}"
                                    f"{sing}{cut}\n{design_txt}")
    return fig


def report_figure(cs: CSpace, axes: Tuple[str, str], size: Tuple[int, int] = (800, 520)):
    """The C-space as the HTML report shows it: titled with its counts only (the page
    says the rest)."""
    fig = pyplot_free_figure(size)
    ax = fig.add_axes([LEGEND_RIGHT[0], 0.12, LEGEND_RIGHT[2], 0.78])
    more = "" if cs.complete else "+"
    _plot_space(ax, cs, axes, title=f"{cs.n_components}{more} component(s), "
                                    f"{len(cs.singular_points)} singular point(s)")
    return fig


def save_cspace(title: str, cs: CSpace, axes: Tuple[str, str], path: str,
                size: Tuple[int, int] = DEFAULT_SIZE) -> None:
    save_figure(cspace_figure(title, cs, axes, size), path, size)


def sweep_figure(title: str, sw: Sweep, a: float, b: float, axes: Tuple[str, str],
                 size: Tuple[int, int] = DEFAULT_SIZE):
    """A grid of small C-space plots, one per design of the sweep."""
    n = len(sw.spaces)
    cols = min(n, 4, int(math.ceil(math.sqrt(n))))
    rows = int(math.ceil(n / cols))
    fig = pyplot_free_figure(size)
    fig.suptitle(f"{title}: C-space as {sw.parameter} goes from {a:g} to {b:g}", fontsize=12)
    for k, (v, cs) in enumerate(zip(sw.values, sw.spaces)):
        ax = fig.add_subplot(rows, cols, k + 1)
        sing = f", {len(cs.singular_points)} sing." if cs.singular_points else ""
        comp = f"{cs.n_components}{'' if cs.complete else '+'} comp."
        _plot_space(ax, cs, axes, legend=False, fontsize=8,
                    title=f"{sw.parameter} = {v:g}: {comp}{sing}")
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.08, top=0.88, wspace=0.35, hspace=0.6)
    return fig


def save_sweep(title: str, sw: Sweep, a: float, b: float, axes: Tuple[str, str], path: str,
               size: Tuple[int, int] = DEFAULT_SIZE) -> None:
    save_figure(sweep_figure(title, sw, a, b, axes, size), path, size)
