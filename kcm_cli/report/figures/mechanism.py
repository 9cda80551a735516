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
from kcm_cli.report.figures.style import (BASE, COLOURS, COMPRESSION, DEFAULT_SIZE, FORCE, INK,
                                          LABEL, LEGEND_SIZE, STRESS, TENSION,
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


@dataclass
class _Label:
    """A text to place near `anchor` (data units) at the first of `candidates` (offsets)
    where it overlaps no label placed before it and no joint, block or arrow."""

    text: str
    anchor: np.ndarray
    candidates: List[np.ndarray]
    style: dict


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
    stressed = any(scene.reactions)
    legend_h = 0.06 * 600 / size[1] if stressed else 0.0
    ax = fig.add_axes([0.03, bottom + legend_h, 0.94, top - bottom - legend_h])
    ax.axis("off")
    colour = {l: COLOURS[k % len(COLOURS)] for k, l in enumerate(mech.mobile_links)}
    labels: List[_Label] = []
    obstacles: list = []
    _draw_guides(ax, lay, colour, mech.base)  # slide lines first, blocks later on top
    bars = _draw_links(ax, lay, colour, mech, labels)
    _draw_blocks(ax, lay, colour, labels, obstacles)
    _draw_r_joints(ax, lay, mech.base, labels, obstacles)
    kinds = _draw_stress(ax, scene, lay, obstacles, bars)
    _fit(ax, fig, lay.lo, lay.hi, 0.12 * lay.extent)
    # Joint labels first (small, near their joint), then the links'.
    labels.sort(key=lambda lab: 0 if lab.style.get("fontsize", 10) < 10 else 1)
    place_labels(fig, ax, labels, obstacles)
    if title:
        fig.text(0.5, 0.955, title, ha="center", va="center", fontsize=12)
    if caption:
        fig.text(0.5, 0.01 + 0.5 * (bottom - 0.01), caption, ha="center", va="center",
                 fontsize=9, color=LABEL, linespacing=1.3)
    if stressed:
        _stress_legend(fig, kinds, bottom + legend_h / 2)
    return fig


def place_labels(fig, ax, labels: Sequence[_Label], obstacles: Sequence) -> None:
    """Place every label at its first candidate offset that overlaps no label placed before
    it (and, if possible, no obstacle); where none is free, at the candidate with the least
    overlap. Sizes are measured by the Agg renderer, so what is tested is what is drawn."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()
    blocked = [o.get_window_extent(renderer) for o in obstacles]
    placed: list = []
    frame = fig.bbox

    def overlap(a, boxes) -> float:
        total = 0.0
        for b in boxes:
            w = min(a.x1, b.x1) - max(a.x0, b.x0)
            h = min(a.y1, b.y1) - max(a.y0, b.y0)
            if w > 0 and h > 0:
                total += w * h
        return total

    for lab in labels:
        t = ax.text(*(lab.anchor + lab.candidates[0]), lab.text, ha="center", va="center",
                    zorder=9, bbox=dict(boxstyle="round,pad=0.12", fc="white", ec="none",
                                        alpha=0.75), **lab.style)
        best = None
        for k, off in enumerate(lab.candidates):
            t.set_position(tuple(lab.anchor + off))
            bb = t.get_window_extent(renderer).expanded(1.04, 1.08)
            outside = bb.x0 < frame.x0 or bb.y0 < frame.y0 or bb.x1 > frame.x1 \
                or bb.y1 > frame.y1
            score = (overlap(bb, placed) > 0 or outside, overlap(bb, placed)
                     + overlap(bb, blocked), k)
            if best is None or score < best[0]:
                best = (score, off, bb)
            if score[1] == 0 and not score[0]:
                break
        t.set_position(tuple(lab.anchor + best[1]))
        placed.append(best[2])


def _around(radius: float, n: int = 8, start: float = math.pi / 4) -> List[np.ndarray]:
    return [radius * np.array([math.cos(start + 2 * math.pi * i / n),
                               math.sin(start + 2 * math.pi * i / n)]) for i in range(n)]


def _stress_legend(fig, kinds, y: float) -> None:
    from matplotlib.lines import Line2D

    entries = [(TENSION, "-", "tension (a bar pulled: arrows point out of it)"),
               (COMPRESSION, "-", "compression (pushed: arrows point into it)"),
               (FORCE, "-", "force on a link"),
               (STRESS[1], (0, (3, 2)), "second self-stress")]
    handles = [Line2D([], [], color=c, lw=2, ls=ls, marker=">", markersize=6, label=t)
               for (c, ls, t), key in zip(entries, ("tension", "compression", "force",
                                                    "second")) if key in kinds]
    if handles:
        fig.legend(handles=handles, loc="center", bbox_to_anchor=(0.5, y), ncol=len(handles),
                   fontsize=LEGEND_SIZE, frameon=False, handlelength=2.2,
                   columnspacing=1.4)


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


def _collinear_overlap(a0, a1, b0, b1, tol: float) -> bool:
    """Whether two bars lie on one line and share a stretch of it (a fold)."""
    da, db = a1 - a0, b1 - b0
    la, lb = np.linalg.norm(da), np.linalg.norm(db)
    if la < tol or lb < tol:
        return False
    ua = da / la
    cross = lambda u, v: u[0] * v[1] - u[1] * v[0]  # noqa: E731
    if abs(cross(ua, db / lb)) > 1e-3 or abs(cross(ua, b0 - a0)) > tol:
        return False
    s0, s1 = sorted(((b0 - a0) @ ua, (b1 - a0) @ ua))
    return min(la, s1) - max(0.0, s0) > tol


def _draw_links(ax, lay: _Layout, colour, mech, labels: List[_Label]) -> Dict[str, tuple]:
    """Links as bars (two points) or filled plates (three or more), each labelled.

    Bars are translucent bands with a solid centre line, in file order; a bar lying on a bar
    drawn before it (a flattened, singular configuration: the four-bar's coupler folded
    over its rocker) is drawn offset beside it, so that every fold is seen. Returns, per bar,
    (unit normal, offset, the side its stress arrows go): where the forces are drawn."""
    from matplotlib.patches import Polygon

    extent = lay.extent
    eps = 1e-6 * extent
    bars: List[Tuple[np.ndarray, np.ndarray]] = []
    info: Dict[str, tuple] = {}
    for l in mech.mobile_links:
        pts = _unique(lay.anchors[l], eps)
        c = colour[l]
        k = mech.mobile_links.index(l)
        style = dict(color=c, fontsize=10, fontweight="bold")
        if len(pts) >= 3:
            hull = _hull(np.array(pts))
            ax.add_patch(Polygon(hull, closed=True, facecolor=c, alpha=0.25, edgecolor=c,
                                 lw=2.0, zorder=3))
            centre = hull.mean(axis=0)
            labels.append(_Label(l, centre, [np.zeros(2)] + _around(0.08 * extent)
                                 + _around(0.16 * extent), style))
            continue
        if len(pts) == 1:
            labels.append(_Label(l, pts[0], _around(0.06 * extent) + _around(0.12 * extent),
                                 style))
            continue
        if len(pts) != 2:
            continue
        p0, p1 = pts
        d = p1 - p0
        n = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-300)
        m = sum(1 for q0, q1 in bars if _collinear_overlap(q0, q1, p0, p1, 1e-3 * extent))
        shift = (0.025 * extent * ((m + 1) // 2) * (1 if m % 2 else -1)) * n if m else 0 * n
        q0, q1 = p0 + shift, p1 + shift
        bars.append((p0, p1))
        info[l] = (n, shift, n if m % 2 else -n)
        ax.plot([q0[0], q1[0]], [q0[1], q1[1]], color=c, lw=8, alpha=0.45,
                solid_capstyle="round", zorder=3 + 0.01 * k)
        ax.plot([q0[0], q1[0]], [q0[1], q1[1]], color=c, lw=1.6, zorder=3.005 + 0.01 * k)
        cands = []
        for frac in (0.5, 0.32, 0.68, 0.18, 0.82):
            for side in (1, -1):
                for r in (0.05, 0.1):
                    cands.append(shift + frac * d + side * r * extent * n)
        labels.append(_Label(l, p0, cands, style))
    return info


def _draw_blocks(ax, lay: _Layout, colour, labels: List[_Label], obstacles: list) -> None:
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
        obstacles.append(rect)
        nrm = np.array([-w[1], w[0]])
        labels.append(_Label(jname, pb, [0.07 * extent * nrm, -0.07 * extent * nrm]
                             + _around(0.09 * extent) + _around(0.14 * extent),
                             dict(fontsize=8, color=LABEL)))


def _draw_r_joints(ax, lay: _Layout, base: str, labels: List[_Label], obstacles: list) -> None:
    """R joints as circles, with the base symbol under those on the base."""
    from matplotlib.patches import Circle

    r_joint = 0.022 * lay.extent
    for jp in lay.rjoints:
        if base in (jp.plus, jp.minus):
            _ground(ax, jp.p_plus, lay.extent)
    for jp in lay.rjoints:
        circle = Circle(jp.p_plus, r_joint, facecolor="white", edgecolor=INK, lw=1.6,
                        zorder=6)
        ax.add_patch(circle)
        obstacles.append(circle)
        labels.append(_Label(jp.name, jp.p_plus, _around(2.3 * r_joint) + _around(3.6 * r_joint)
                             + _around(5.5 * r_joint, 12),
                             dict(fontsize=8, color=LABEL)))


def _link_forces(scene: Scene, rs) -> Dict[str, List[Tuple[np.ndarray, np.ndarray, str]]]:
    """Per mobile link, the (point, force on it, joint) of each loaded joint: a reaction
    acts on its link, the opposite on the joint's other link."""
    mech = scene.mechanism
    ends = {j.name: (j.plus, j.minus) for j in mech.joints}
    out: Dict[str, List[Tuple[np.ndarray, np.ndarray, str]]] = {}
    big = max([np.linalg.norm(r.force) for r in rs] + [1e-300])
    for r in rs:
        if np.linalg.norm(r.force) <= 1e-6 * big:
            continue
        other = next((l for l in ends[r.joint] if l != r.link), None)
        for link, f in ((r.link, r.force), (other, -r.force)):
            if link is not None and link != mech.base:
                out.setdefault(link, []).append((np.asarray(r.point, float), f, r.joint))
    return out


def bar_stress(point, force, other) -> str:
    """"tension" when the force on a two-force link at `point` pulls it away from its other
    loaded point `other` (the bar is stretched), else "compression"."""
    return "tension" if float(np.dot(force, np.subtract(point, other))) > 0 else "compression"


def label_boxes(fig):
    """The bounding boxes (display pixels) of every non-empty text of `fig`: what the
    no-overlap test reads."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.text import Text

    canvas = FigureCanvasAgg(fig)
    canvas.draw()  # legends place their texts when drawn
    renderer = canvas.get_renderer()
    return [(t.get_text(), t.get_window_extent(renderer)) for t in fig.findobj(Text)
            if t.get_text().strip() and t.get_visible()]


def _draw_stress(ax, scene: Scene, lay: _Layout, obstacles: list,
                 bars: Optional[Dict[str, tuple]] = None) -> set:
    """The self-stress as forces on the links, like the paper's Figs. 2 and 4.

    A two-force link (a bar loaded at two joints) is in tension or compression: two
    single-headed arrows near its ends, beside the bar, pointing out of it (tension, blue)
    or into it (compression, red). Any other loaded link gets the force on it at each joint
    (purple). The line of action is faint through the joint; a pure couple is a curved arrow.
    λ is defined up to sign: all tensions and compressions may swap together. Returns the
    kinds drawn, for the legend."""
    from matplotlib.patches import FancyArrowPatch

    extent = lay.extent
    r_joint = 0.022 * extent
    kinds = set()

    def arrow(tail, head, colr, ls="-"):
        a = FancyArrowPatch(tuple(tail), tuple(head), arrowstyle="-|>", mutation_scale=13,
                            color=colr, lw=2.0, ls=ls, zorder=8, shrinkA=0, shrinkB=0)
        ax.add_patch(a)
        obstacles.append(a)

    for col, rs in enumerate(scene.reactions):
        ls = "-" if col == 0 else (0, (3, 2))
        if col:
            kinds.add("second")
        big = max([np.linalg.norm(r.force) for r in rs] + [1e-300])
        for r in rs:
            f = np.linalg.norm(r.force)
            if f > 1e-6 * big and col == 0:
                ext = 0.6 * extent * r.force / f
                ax.plot([r.point[0] - ext[0], r.point[0] + ext[0]],
                        [r.point[1] - ext[1], r.point[1] + ext[1]], color=INK, lw=0.7,
                        ls=":", alpha=0.45, zorder=7)
            elif f <= 1e-6 * big and abs(r.couple) > 1e-9:
                ax.add_patch(FancyArrowPatch(tuple(r.point + [0.06 * extent, 0]),
                                             tuple(r.point + [0, 0.06 * extent]),
                                             connectionstyle="arc3,rad=0.6", arrowstyle="-|>",
                                             mutation_scale=12, color=FORCE, lw=1.8,
                                             zorder=8))
                kinds.add("force")
        for link, loads in _link_forces(scene, rs).items():
            two = len(loads) == 2 and np.linalg.norm(loads[0][0] - loads[1][0]) > 1e-6 * extent
            for k, (pt, force, joint) in enumerate(loads):
                size = max(0.05, 0.11 * np.linalg.norm(force) / big) * extent
                e = force / np.linalg.norm(force)
                if two:
                    other = loads[1 - k][0]
                    inward = (other - pt) / np.linalg.norm(other - pt)
                    size = min(size, 0.3 * np.linalg.norm(other - pt))  # a gap between the two
                    tension = bar_stress(pt, force, other) == "tension"
                    colr = STRESS[1] if col else (TENSION if tension else COMPRESSION)
                    kinds.add("tension" if tension else "compression")
                    # Beside the bar, on one side for both ends (away from a bar it lies on).
                    _, shift, away = (bars or {}).get(link, (None, 0.0, None))
                    if away is None:
                        away = np.array([-inward[1], inward[0]])
                        if away[0] < -1e-9 or (abs(away[0]) <= 1e-9 and away[1] < 0):
                            away = -away
                    near = pt + shift + 1.9 * r_joint * away + 1.6 * r_joint * inward
                    far = near + size * inward
                    arrow(far, near, colr, ls) if tension else arrow(near, far, colr, ls)
                else:
                    colr = STRESS[1] if col else FORCE
                    kinds.add("force")
                    side = 2.0 * r_joint * np.array([-e[1], e[0]])
                    start = pt + side - 0.5 * size * e
                    arrow(start, start + size * e, colr, ls)
    return kinds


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
