"""Pictures of a mechanism in one configuration, optionally with its self-stress.

Links are bars (two attachment points) or filled plates (three or more), R joints circles,
P joints slider blocks on their guide lines, the base hatched. For a singular configuration
(a condition's witness, like the paper's Figs. 2 and 4) the self-stress of the scene is
overlaid as joint reactions.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Dict, List, Optional, Sequence, Tuple

import numpy as np

from kcm_cli.numeric.geometry import JointPlace, slider_roles
from kcm_cli.report.figures.style import (BASE, COLOURS, DEFAULT_SIZE, INK, LABEL, STRESS,
                                          pyplot_free_figure, save_figure)

if TYPE_CHECKING:  # the result type only: drawing never runs a solver
    from kcm_cli.numeric.scene import Scene


def _hull(points: np.ndarray) -> np.ndarray:
    """The outline of a plate: the convex hull of its joint points, counter-clockwise
    (points on one line: the two ends)."""
    from scipy.spatial import ConvexHull, QhullError

    pts = np.unique(np.round(np.asarray(points, float), 12), axis=0)
    if len(pts) <= 2:
        return pts
    try:
        return pts[ConvexHull(pts).vertices]
    except QhullError:  # collinear: the extreme points along the line
        d = pts - pts.mean(axis=0)
        axis = np.linalg.svd(d)[2][0]
        t = d @ axis
        return pts[[int(np.argmin(t)), int(np.argmax(t))]]


def _unique(points: Sequence[np.ndarray], tol: float) -> List[np.ndarray]:
    out: List[np.ndarray] = []
    for p in points:
        if all(np.linalg.norm(p - q) > tol for q in out):
            out.append(np.asarray(p, float))
    return out


@dataclass(frozen=True)
class _Layout:
    """Where things go: the points each link is drawn through, the P joints' guides and
    blocks, the R joints, and the picture's extent (sizes are fractions of it)."""

    anchors: Dict[str, List[np.ndarray]]
    # (guide link, point on its line, unit direction, block link, block point, foot, joint)
    guides: List[tuple]
    rjoints: List[JointPlace]
    lo: np.ndarray
    hi: np.ndarray
    extent: float


def _layout(scene: Scene) -> _Layout:
    mech = scene.mechanism
    anchors: Dict[str, List[np.ndarray]] = {l.name: [] for l in mech.links}
    guides = []
    rjoints = []
    for jp in scene.places:
        if jp.d_plus is None:  # no slide: a pin
            rjoints.append(jp)
            anchors[jp.plus].append(jp.p_plus)
            anchors[jp.minus].append(jp.p_plus)
        else:
            block, guide, pb, pg, w = slider_roles(mech, jp)
            foot = pg + ((pb - pg) @ w) * w
            anchors[block].append(pb)
            if guide != mech.base:
                anchors[guide].append(pg)
            guides.append((guide, pg, w, block, pb, foot, jp.name))
    allpts = [p for ps in anchors.values() for p in ps] + [g[1] for g in guides] \
        + [g[4] for g in guides]
    allpts = np.array(allpts) if allpts else np.zeros((1, 2))
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    extent = max(float(np.max(hi - lo)), 1e-9)
    if extent < 1e-6:
        extent = 1.0
    return _Layout(anchors, guides, rjoints, lo, hi, extent)


def _caption_lines(caption: Optional[str], size: Tuple[int, int]) -> Optional[str]:
    """The caption wrapped to the picture's width, at most 3 lines."""
    if not caption:
        return caption
    import textwrap

    # About 6.5 px per character at 9 pt.
    width = max(30, int(size[0] / 6.5))
    lines = textwrap.wrap(caption, width)
    if len(lines) > 3:
        lines = lines[:3]
        lines[-1] = lines[-1][:max(0, width - 1)] + "…"
    return "\n".join(lines)


def figure_of(scene: Scene, size: Tuple[int, int] = DEFAULT_SIZE):
    """The mechanism of `scene` drawn in its configuration, with its self-stress if any."""
    mech = scene.mechanism
    lay = _layout(scene)
    fig = pyplot_free_figure(size)
    title = scene.title
    top = 0.88 if title else 0.97
    caption = _caption_lines(scene.caption, size)
    n_cap = caption.count("\n") + 1 if caption else 0
    bottom = (0.02 + 0.035 * n_cap * 600 / size[1]) if caption else 0.03
    ax = fig.add_axes([0.03, bottom, 0.94, top - bottom])
    ax.axis("off")
    colour = {l: COLOURS[k % len(COLOURS)] for k, l in enumerate(mech.mobile_links)}
    _draw_guides(ax, lay, colour, mech.base)  # slide lines first, blocks later on top
    _draw_links(ax, lay, colour, mech)
    _draw_blocks(ax, lay, colour)
    _draw_r_joints(ax, lay, mech.base)
    _draw_stress(ax, scene, lay)
    _fit(ax, fig, lay.lo, lay.hi, 0.12 * lay.extent)
    if title:
        fig.text(0.5, 0.955, title, ha="center", va="center", fontsize=12)
    if caption:
        fig.text(0.5, 0.01 + 0.5 * (bottom - 0.01), caption, ha="center", va="center",
                 fontsize=9, color=LABEL, linespacing=1.3)
    return fig


def _draw_guides(ax, lay: _Layout, colour, base: str) -> None:
    """The slide lines of the P joints: hatched on the base, a band on a link."""
    extent = lay.extent
    for guide, pg, w, block, pb, foot, jname in lay.guides:
        s_b = (pb - pg) @ w
        e = 0.18 * extent
        if guide == base:
            a, b = min(0.0, s_b) - 1.5 * e, max(0.0, s_b) + 1.5 * e
            p0, p1 = pg + a * w, pg + b * w
            ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=INK, lw=1.6, zorder=1)
            _hatch_line(ax, p0, p1, w, extent)
        else:
            a, b = min(0.0, s_b - e), max(0.0, s_b + e)
            p0, p1 = pg + a * w, pg + b * w
            ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=colour[guide], lw=7, alpha=0.45,
                    solid_capstyle="butt", zorder=2)
            ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=colour[guide], lw=1.2, zorder=2)


def _draw_links(ax, lay: _Layout, colour, mech) -> None:
    """Links as bars (two points) or filled plates (three or more), each labelled."""
    from matplotlib.patches import Polygon

    extent = lay.extent
    eps = 1e-6 * extent
    for l in mech.mobile_links:
        pts = _unique(lay.anchors[l], eps)
        c = colour[l]
        k = mech.mobile_links.index(l)
        if len(pts) >= 3:
            hull = _hull(np.array(pts))
            ax.add_patch(Polygon(hull, closed=True, facecolor=c, alpha=0.25, edgecolor=c,
                                 lw=2.0, zorder=3))
            centre = hull.mean(axis=0)
        elif len(pts) == 2:
            # Bars get thinner link by link, so that bars lying on each other (a flat,
            # singular configuration) all stay visible.
            ax.plot([pts[0][0], pts[1][0]], [pts[0][1], pts[1][1]], color=c,
                    lw=9 - 2.5 * (k % 3), solid_capstyle="round", zorder=3 + 0.01 * k,
                    alpha=0.9)
            centre = (pts[0] + pts[1]) / 2
        elif len(pts) == 1:
            centre = pts[0]
        else:
            continue
        off = np.array([0.0, 0.045 * extent])
        if len(pts) == 2:
            centre, off = _bar_label_place(pts, k, extent)
        ax.text(*(centre + off), l, color=c, fontsize=10, ha="center", va="center",
                zorder=9, fontweight="bold")


def _bar_label_place(pts, k: int, extent: float):
    """Alternate sides and positions along the bar, so that labels of bars lying on each
    other do not collide: (a point on the bar, the offset from it)."""
    d = pts[1] - pts[0]
    if d[0] < -1e-9 * extent or (abs(d[0]) <= 1e-9 * extent and d[1] < 0):
        d = -d
    n = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-300)
    centre = (pts[0] + pts[1]) / 2 + 0.18 * ((k % 3) - 1) * d
    return centre, (0.05 if k % 2 == 0 else -0.05) * extent * n


def _draw_blocks(ax, lay: _Layout, colour) -> None:
    """The slider blocks of the P joints, on their guides, labelled with the joint."""
    from matplotlib.patches import Rectangle
    from matplotlib.transforms import Affine2D

    extent = lay.extent
    for guide, pg, w, block, pb, foot, jname in lay.guides:
        bw, bh = 0.11 * extent, 0.06 * extent
        ang = math.degrees(math.atan2(w[1], w[0]))
        rect = Rectangle((-bw / 2, -bh / 2), bw, bh, facecolor="white",
                         edgecolor=colour.get(block, INK), lw=2.0, zorder=5)
        rect.set_transform(Affine2D().rotate_deg(ang).translate(*pb) + ax.transData)
        ax.add_patch(rect)
        inner = Rectangle((-bw / 2, -bh / 2), bw, bh, facecolor=colour.get(block, "grey"),
                          alpha=0.35, lw=0, zorder=5)
        inner.set_transform(Affine2D().rotate_deg(ang).translate(*pb) + ax.transData)
        ax.add_patch(inner)
        ax.text(*(pb + 0.07 * extent * np.array([-w[1], w[0]])), jname, fontsize=8,
                color=LABEL, ha="center", va="center", zorder=9)


def _draw_r_joints(ax, lay: _Layout, base: str) -> None:
    """R joints as circles, with the base symbol under those on the base."""
    from matplotlib.patches import Circle

    r_joint = 0.022 * lay.extent
    for jp in lay.rjoints:
        if base in (jp.plus, jp.minus):
            _ground(ax, jp.p_plus, lay.extent)
    for jp in lay.rjoints:
        ax.add_patch(Circle(jp.p_plus, r_joint, facecolor="white", edgecolor=INK, lw=1.6,
                            zorder=6))
        ax.text(jp.p_plus[0] + 1.6 * r_joint, jp.p_plus[1] + 1.6 * r_joint, jp.name,
                fontsize=8, color=LABEL, zorder=9)


def _draw_stress(ax, scene: Scene, lay: _Layout) -> None:
    """The self-stress as joint reactions: a double arrow beside each joint along the
    force, its line of action faint through the joint; a pure couple as a curved arrow."""
    from matplotlib.patches import FancyArrowPatch

    extent = lay.extent
    r_joint = 0.022 * extent
    for col, rs in enumerate(scene.reactions):
        big = max([np.linalg.norm(r.force) for r in rs] + [1e-300])
        colr = STRESS[0] if col == 0 else STRESS[1]
        for r in rs:
            f = np.linalg.norm(r.force)
            if f > 1e-6 * big:
                half = 0.1 * extent * (f / big) * r.force / f
                # Beside the joint, so that a force along a bar stays visible; always
                # on the same side of a line of action, whatever the force's sign.
                e = r.force / f
                if e[0] < -1e-9 or (abs(e[0]) <= 1e-9 and e[1] < 0):
                    e = -e
                side = 2.2 * r_joint * np.array([-e[1], e[0]])
                ax.add_patch(FancyArrowPatch(tuple(r.point + side - half),
                                             tuple(r.point + side + half),
                                             arrowstyle="<|-|>", mutation_scale=14,
                                             color=colr, lw=2.2, zorder=8))
                ext = 0.6 * extent * r.force / f
                ax.plot([r.point[0] - ext[0], r.point[0] + ext[0]],
                        [r.point[1] - ext[1], r.point[1] + ext[1]], color=colr, lw=0.8,
                        ls="--", alpha=0.5, zorder=7)
            elif abs(r.couple) > 1e-9:
                ax.add_patch(FancyArrowPatch(tuple(r.point + [0.06 * extent, 0]),
                                             tuple(r.point + [0, 0.06 * extent]),
                                             connectionstyle="arc3,rad=0.6", arrowstyle="-|>",
                                             mutation_scale=12, color=colr, lw=1.8,
                                             zorder=8))


def _fit(ax, fig, lo, hi, pad):
    """Equal scales on both axes, the data centred, without matplotlib adjusting limits."""
    (x0, y0), (x1, y1) = lo - pad, hi + pad
    bbox = ax.get_position()
    W, H = fig.get_size_inches()
    box = (bbox.width * W) / max(bbox.height * H, 1e-9)  # width / height of the axes
    w, h = x1 - x0, y1 - y0
    if w / h < box:
        cx, w = (x0 + x1) / 2, h * box
        x0, x1 = cx - w / 2, cx + w / 2
    else:
        cy, h = (y0 + y1) / 2, w / box
        y0, y1 = cy - h / 2, cy + h / 2
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")


def _ground(ax, p, extent):
    """The base symbol: a small triangle under the joint and a hatched bar."""
    from matplotlib.patches import Polygon

    s = 0.05 * extent
    tri = np.array([p, p + [-s, -1.2 * s], p + [s, -1.2 * s]])
    ax.add_patch(Polygon(tri, closed=True, facecolor=BASE, edgecolor=INK, lw=1.2,
                         zorder=4))
    y = p[1] - 1.2 * s
    ax.plot([p[0] - 1.5 * s, p[0] + 1.5 * s], [y, y], color=INK, lw=1.4, zorder=4)
    for k in range(7):
        x = p[0] - 1.5 * s + k * 0.5 * s
        ax.plot([x, x - 0.4 * s], [y, y - 0.45 * s], color=INK, lw=0.9, zorder=4)


def _hatch_line(ax, p0, p1, w, extent):
    """Hatch marks under a guide line that belongs to the base."""
    n = np.array([w[1], -w[0]])  # right-hand normal: the "ground" side
    L = np.linalg.norm(p1 - p0)
    step = 0.035 * extent
    k = int(L / step)
    for i in range(k + 1):
        a = p0 + (i * step) * w
        b = a + 0.03 * extent * n - 0.02 * extent * w
        ax.plot([a[0], b[0]], [a[1], b[1]], color=INK, lw=0.8, zorder=1)


def save_scene(scene: Scene, path: str, size: Tuple[int, int] = DEFAULT_SIZE) -> None:
    """Draw `scene` into `path` (.png or .svg, by the suffix)."""
    save_figure(figure_of(scene, size), path, size)
