"""The atlas as a picture, like the classical Grashof charts: a 2-D slice of the design
space with its cells coloured by class, the walls (condition curves g = 0) drawn and
labelled, the file's design marked and a legend saying what each colour means; a 1-D
slice as a strip. Everything drawn was computed by `numeric.atlas`.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Dict, List, Tuple

import numpy as np

from kcm_cli.report.atlas import class_key
from kcm_cli.report.figures.style import (COLOURS, DEFAULT_SIZE, INK, pyplot_free_figure,
                                          save_figure)

if TYPE_CHECKING:
    from kcm_cli.numeric.atlas import Atlas

NO_ASSEMBLY = "#eeeeee"
WALL = "#444444"


def _classes(atlas: "Atlas") -> Tuple[List[str], Dict[str, str]]:
    """Every class met (in cell order) and its colour; "does not assemble" is grey."""
    names: List[str] = []
    for c in atlas.cells:
        k = class_key(c.cell)
        if k not in names:
            names.append(k)
    colours, i = {}, 0
    for k in names:
        if k == "does not assemble":
            colours[k] = NO_ASSEMBLY
        else:
            colours[k] = COLOURS[i % len(COLOURS)]
            i += 1
    return names, colours


def draw_atlas(atlas: "Atlas", path: str, size: Tuple[int, int] = DEFAULT_SIZE) -> None:
    """Write the slice's map (2-D) or strip (1-D) to `path` (.png or .svg)."""
    from matplotlib.colors import ListedColormap

    if not atlas.over:
        raise ValueError("only a slice (--over) is drawn")
    fig = pyplot_free_figure(size)
    ax = fig.add_axes([0.09, 0.11, 0.56, 0.8])
    names, colours = _classes(atlas)
    per_cell = [colours[class_key(c.cell)] for c in atlas.cells]
    # Index 0: a grid point on a wall (or refused by the assumptions); i + 1: cell i.
    cmap = ListedColormap([WALL] + per_cell) if per_cell else ListedColormap([WALL])
    if len(atlas.over) == 2:
        _draw_map(ax, atlas, cmap, len(per_cell))
    else:
        _draw_strip(ax, atlas, cmap, len(per_cell))
    x = atlas.axes[0]
    ax.set_xlim(x[0], x[-1])
    ax.set_xlabel(atlas.over[0])
    import textwrap

    fixed = ", ".join(f"{k}={v:.3g}" for k, v in atlas.design.items() if k not in atlas.over)
    title = atlas.mechanism + ("\n" + "\n".join(textwrap.wrap(fixed, 70)) if fixed else "")
    ax.set_title(title, fontsize=9)
    _legend(fig, atlas, names, colours)
    save_figure(fig, path, size)


def _label_box() -> dict:
    return dict(facecolor="white", alpha=0.75, pad=1.0, edgecolor="none")


def _draw_map(ax, atlas: "Atlas", cmap, n_cells: int) -> None:
    """A 2-D slice: the cells, the curves g = 0 labelled, located unreported walls (✖) and
    the file's design (★)."""
    x, y = atlas.axes[0], atlas.axes[1]
    ax.pcolormesh(x, y, atlas.grid + 1, cmap=cmap, vmin=-0.5, vmax=n_cells + 0.5,
                  shading="nearest", rasterized=True)
    X, Y = np.meshgrid(x, y)
    for w, vals in zip(atlas.walls, atlas.wall_values):
        if np.nanmin(vals) < 0 < np.nanmax(vals):
            cs = ax.contour(X, Y, vals, levels=[0.0], colors=WALL, linewidths=1.1)
            for t in ax.clabel(cs, fmt={0.0: w.text}, fontsize=8, inline=True,
                               colors=INK):
                t.set_bbox(_label_box())
    for c in atlas.cells:  # a wall the conditions do not report, located
        if c.hidden is not None:
            a, b = c.hidden
            hx = 0.5 * (a.design[atlas.over[0]] + b.design[atlas.over[0]])
            hy = 0.5 * (a.design[atlas.over[1]] + b.design[atlas.over[1]])
            ax.plot([hx], [hy], marker="X", markersize=11, color="white",
                    markeredgecolor=INK, linestyle="none", zorder=5)
    ax.set_ylabel(atlas.over[1])
    px, py = atlas.design[atlas.over[0]], atlas.design[atlas.over[1]]
    ax.plot([px], [py], marker="*", markersize=16, color="white", markeredgecolor=INK,
            linestyle="none", zorder=5)
    ax.annotate("design", (px, py), textcoords="offset points", xytext=(8, 8),
                fontsize=9)
    ax.set_ylim(y[0], y[-1])


def _draw_strip(ax, atlas: "Atlas", cmap, n_cells: int) -> None:
    """A 1-D slice: the cells as a strip, the walls as labelled vertical lines, located
    unreported walls dashed, the file's design (★)."""
    x, grid = atlas.axes[0], atlas.grid
    ax.pcolormesh(x, np.array([0.0, 1.0]), np.vstack([grid, grid]) + 1, cmap=cmap,
                  vmin=-0.5, vmax=n_cells + 0.5, shading="nearest", rasterized=True)
    for k, (w, vals) in enumerate(zip(atlas.walls, atlas.wall_values)):
        s = np.sign(vals)
        for i in np.flatnonzero(s[:-1] * s[1:] < 0):
            x0 = x[i] - vals[i] * (x[i + 1] - x[i]) / (vals[i + 1] - vals[i])
            ax.axvline(x0, color=WALL, lw=1.1)
            ax.text(x0, 0.98, w.text, rotation=90, fontsize=7, ha="center", va="top",
                    transform=ax.get_xaxis_transform(), bbox=_label_box())
    for c in atlas.cells:  # a wall the conditions do not report, located
        if c.hidden is not None:
            a, b = c.hidden
            hx = 0.5 * (a.design[atlas.over[0]] + b.design[atlas.over[0]])
            ax.axvline(hx, color=WALL, lw=1.1, ls="--")
            ax.text(hx, 0.02, "unreported wall", rotation=90, fontsize=7, ha="center",
                    va="bottom", transform=ax.get_xaxis_transform(), bbox=_label_box())
    px = atlas.design[atlas.over[0]]
    ax.plot([px], [0.5], marker="*", markersize=16, color="white", markeredgecolor=INK,
            linestyle="none", zorder=5)
    ax.set_yticks([])
    ax.set_ylim(0, 1)


def _legend(fig, atlas: "Atlas", names, colours) -> None:
    """What each colour and mark means."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Patch(facecolor=colours[k], edgecolor=INK, label=k) for k in names]
    handles.append(Patch(facecolor=WALL, label="on a condition (wall)"))
    handles.append(Line2D([], [], marker="*", color="white", markeredgecolor=INK,
                          markersize=12, linestyle="none", label="the file's design"))
    if any(c.hidden is not None for c in atlas.cells):
        handles.append(Line2D([], [], marker="X", color="white", markeredgecolor=INK,
                              markersize=10, linestyle="--" if len(atlas.over) == 1 else "none",
                              label="a wall the conditions do not report\n(found by tracing)"))
    fig.legend(handles=handles, loc="center left", bbox_to_anchor=(0.67, 0.5),
               fontsize=8, frameon=False, title="cell class", title_fontsize=9)
