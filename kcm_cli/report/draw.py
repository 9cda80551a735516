"""Pictures of a mechanism in one configuration, optionally with its self-stress.

Links are bars (two attachment points) or filled plates (three or more), R joints circles,
P joints slider blocks on their guide lines, the base hatched. For a singular configuration
(a condition's witness, like the paper's Figs. 2 and 4) the self-stress is overlaid: the left
null vector λ of JF (λᵀJF = 0) read as joint reactions — the two rows of an R joint are the
force at the joint, the second row of a P joint a force perpendicular to the slide (its
first row a couple, which moves that force's line of action along the slide).

matplotlib is imported lazily, with the Agg backend: no display is ever needed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.kinematics.kcm import Frames, KCM, compile_kcm
from kcm_cli.io.model import JointType, Mechanism
from kcm_cli.numeric.lambdified import NumericKCM

DEFAULT_SIZE = (800, 600)
COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf",
           "#bcbd22", "#7f7f7f", "#d62728")


def pyplot_free_figure(size: Tuple[int, int]):
    """A matplotlib Figure of exactly size = (W, H) pixels at 100 dpi, Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    w, h = size
    return Figure(figsize=(w / 100.0, h / 100.0), dpi=100)


def save_figure(fig, path: str, size: Tuple[int, int]) -> None:
    """PNG of exactly W×H pixels, or SVG whose width/height say W×H pixels, by suffix."""
    kind = output_kind(path)
    import matplotlib

    # No date in the metadata and a fixed salt for SVG ids: the same drawing, same bytes.
    meta = {"Date": None} if kind == "svg" else {}
    with matplotlib.rc_context({"svg.hashsalt": "kcm"}):
        fig.savefig(path, format=kind, dpi=100, metadata=meta)
    if kind == "svg":
        _svg_pixels(path, size)


def output_kind(path: str) -> str:
    low = str(path).lower()
    if low.endswith(".png"):
        return "png"
    if low.endswith(".svg"):
        return "svg"
    raise ValueError(f"cannot tell the picture format of '{path}': use a .png or .svg name")


def _svg_pixels(path: str, size: Tuple[int, int]) -> None:
    # matplotlib writes the size in points (72 per inch); say pixels, keep the viewBox.
    import re

    with open(path, encoding="utf-8") as f:
        text = f.read()
    w, h = size
    head, sep, tail = text.partition("<svg ")
    tag, gt, rest = tail.partition(">")
    tag = re.sub(r'\bwidth="[^"]*"', f'width="{w}px"', tag, count=1)
    tag = re.sub(r'\bheight="[^"]*"', f'height="{h}px"', tag, count=1)
    with open(path, "w", encoding="utf-8") as f:
        f.write(head + sep + tag + gt + rest)


# ---------------------------------------------------------------------------------------
# Geometry in the reference frame


@dataclass(frozen=True)
class JointPlace:
    name: str
    type: JointType
    plus: str
    minus: str
    p_plus: np.ndarray  # P+ in R
    p_minus: np.ndarray  # P− in R
    d_plus: Optional[np.ndarray] = None  # A+ r+ (P joints)
    d_minus: Optional[np.ndarray] = None


class Geometry:
    """World coordinates (frame R) of every joint point and slide direction at a pose."""

    def __init__(self, kcm: KCM):
        self.kcm = kcm
        mech = kcm.mechanism
        frames = Frames(mech, kcm.pose)
        exprs = []
        for j in mech.joints:
            exprs += list(frames.place(j.plus, j.points[0]))
            exprs += list(frames.place(j.minus, j.points[1]))
            if j.type is JointType.P:
                exprs += list(frames.rotate(j.plus, j.directions[0]))
                exprs += list(frames.rotate(j.minus, j.directions[1]))
        args = (sympy.Matrix(kcm.pose.symbols), sympy.Matrix(mech.design_symbols))
        self._f = sympy.lambdify(args, sympy.Matrix(exprs), modules="numpy")

    def places(self, u, delta) -> List[JointPlace]:
        v = np.asarray(self._f(np.asarray(u, float), np.asarray(delta, float)),
                       dtype=float).reshape(-1)
        out, k = [], 0
        for j in self.kcm.mechanism.joints:
            pp, pm = v[k:k + 2], v[k + 2:k + 4]
            k += 4
            dp = dm = None
            if j.type is JointType.P:
                dp, dm = v[k:k + 2], v[k + 2:k + 4]
                k += 4
            out.append(JointPlace(j.name, j.type, j.plus, j.minus, pp, pm, dp, dm))
        return out


def slider_roles(mech: Mechanism, jp: JointPlace) -> Tuple[str, str, np.ndarray, np.ndarray, np.ndarray]:
    """(block link, guide link, block point, guide point, unit slide direction) of a P joint.

    The guide is the base when the base takes part, else the L− link (the paper's choice of
    frames puts the line in M−, Fig. 1); the block sits at its own point, on the line.
    """
    if jp.plus == mech.base:
        block, guide = jp.minus, jp.plus
        pb, pg, w = jp.p_minus, jp.p_plus, jp.d_plus
    else:
        block, guide = jp.plus, jp.minus
        pb, pg, w = jp.p_plus, jp.p_minus, jp.d_minus
    w = w / max(np.linalg.norm(w), 1e-300)
    return block, guide, pb, pg, w


# ---------------------------------------------------------------------------------------
# Self-stress as joint reactions


@dataclass(frozen=True)
class Reaction:
    """A joint's share of the self-stress, as the wrench it puts on one of its links."""

    joint: str
    link: str  # the link the force acts on (the other link feels the opposite)
    point: np.ndarray  # a point on the force's line of action, near the joint
    force: np.ndarray  # (Fx, Fy)
    couple: float  # left-over moment (a pure couple when the force is ~0)


def reactions(num: NumericKCM, u, delta, lam: np.ndarray, geometry: Geometry
              ) -> List[Reaction]:
    """Read λ (λᵀJF = 0) joint by joint: the generalised force λ_jᵀ ∂F_j/∂(θ, x, y)_L on a
    link L of joint j is a force (x, y columns) and a moment about L's origin (θ column)."""
    mech = num.kcm.mechanism
    J = num.J(u, delta)
    pose = num.kcm.pose
    places = {p.name: p for p in geometry.places(u, delta)}
    out = []
    for j in mech.joints:
        r0, r1 = num.kcm.joint_rows(j.name)
        lj = lam[[r0, r1]]
        jp = places[j.name]
        if j.type is JointType.P:
            link, _, ref, _, _ = slider_roles(mech, jp)
        else:
            link, ref = j.plus, jp.p_plus
        if link == mech.base:  # the base has no columns: read the force on the other link
            link = j.other(link)
            ref = jp.p_minus if link == j.minus else jp.p_plus
        if link == mech.base:
            continue
        i = 3 * pose.links.index(link)
        th, fx, fy = lj @ J[[r0, r1], i:i + 3]
        F = np.array([fx, fy])
        origin = u[i + 1:i + 3]
        # Line of action: points Q with ((Q − origin) × F)_z = th; take the one nearest ref.
        n2 = F @ F
        if n2 > 1e-24:
            d = ref - origin
            m_ref = d[0] * F[1] - d[1] * F[0]
            shift = (th - m_ref) / n2
            Q = ref + shift * np.array([-F[1], F[0]])
            out.append(Reaction(j.name, link, Q, F, 0.0))
        else:
            out.append(Reaction(j.name, link, np.asarray(ref, float), F, float(th)))
    return out


# ---------------------------------------------------------------------------------------
# Drawing


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (Andrew's monotone chain), counter-clockwise."""
    pts = sorted(set(map(tuple, np.round(points, 12))))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _unique(points: Sequence[np.ndarray], tol: float) -> List[np.ndarray]:
    out: List[np.ndarray] = []
    for p in points:
        if all(np.linalg.norm(p - q) > tol for q in out):
            out.append(np.asarray(p, float))
    return out


def render(kcm: KCM, u, delta, path: str, size: Tuple[int, int] = DEFAULT_SIZE,
           title: Optional[str] = None, stress: Optional[np.ndarray] = None,
           num: Optional[NumericKCM] = None, caption: Optional[str] = None) -> None:
    """Draw the mechanism at pose u, design δ into `path` (.png or .svg)."""
    output_kind(path)
    fig = figure_of(kcm, u, delta, size, title, stress, num, caption)
    save_figure(fig, path, size)


def figure_of(kcm: KCM, u, delta, size=DEFAULT_SIZE, title=None, stress=None, num=None,
              caption=None):
    from matplotlib.patches import Circle, FancyArrowPatch, Polygon, Rectangle
    from matplotlib.transforms import Affine2D

    mech = kcm.mechanism
    u = np.asarray(u, float)
    delta = np.asarray(delta, float)
    geo = Geometry(kcm)
    places = geo.places(u, delta)
    anchors: Dict[str, List[np.ndarray]] = {l.name: [] for l in mech.links}
    guides = []  # (guide link, point on line, unit dir, block link, block point, joint)
    rjoints = []
    for jp in places:
        if jp.type is JointType.R:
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
    r_joint = 0.022 * extent
    eps = 1e-6 * extent

    fig = pyplot_free_figure(size)
    top = 0.88 if title else 0.97
    if caption:
        import textwrap

        # About 6.5 px per character at 9 pt: wrap to the picture's width, at most 3 lines.
        width = max(30, int(size[0] / 6.5))
        lines = textwrap.wrap(caption, width)
        if len(lines) > 3:
            lines = lines[:3]
            lines[-1] = lines[-1][:max(0, width - 1)] + "…"
        caption = "\n".join(lines)
    n_cap = caption.count("\n") + 1 if caption else 0
    bottom = (0.02 + 0.035 * n_cap * 600 / size[1]) if caption else 0.03
    ax = fig.add_axes([0.03, bottom, 0.94, top - bottom])
    ax.axis("off")
    colour = {}
    for k, l in enumerate(mech.mobile_links):
        colour[l] = COLOURS[k % len(COLOURS)]

    # Guides (slide lines) first, blocks later on top.
    for guide, pg, w, block, pb, foot, jname in guides:
        s_b = (pb - pg) @ w
        e = 0.18 * extent
        if guide == mech.base:
            a, b = min(0.0, s_b) - 1.5 * e, max(0.0, s_b) + 1.5 * e
            p0, p1 = pg + a * w, pg + b * w
            ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color="black", lw=1.6, zorder=1)
            _hatch_line(ax, p0, p1, w, extent)
        else:
            a, b = min(0.0, s_b - e), max(0.0, s_b + e)
            p0, p1 = pg + a * w, pg + b * w
            ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=colour[guide], lw=7, alpha=0.45,
                    solid_capstyle="butt", zorder=2)
            ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=colour[guide], lw=1.2, zorder=2)

    # Links: bars or plates.
    for l in mech.mobile_links:
        pts = _unique(anchors[l], eps)
        c = colour[l]
        if len(pts) >= 3:
            hull = _hull(np.array(pts))
            ax.add_patch(Polygon(hull, closed=True, facecolor=c, alpha=0.25, edgecolor=c,
                                 lw=2.0, zorder=3))
            centre = hull.mean(axis=0)
        elif len(pts) == 2:
            # Bars get thinner link by link, so that bars lying on each other (a flat,
            # singular configuration) all stay visible.
            k = mech.mobile_links.index(l)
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
            # Alternate sides and positions along the bar, so that labels of bars lying on
            # each other do not collide.
            k = mech.mobile_links.index(l)
            d = pts[1] - pts[0]
            if d[0] < -1e-9 * extent or (abs(d[0]) <= 1e-9 * extent and d[1] < 0):
                d = -d
            n = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-300)
            centre = (pts[0] + pts[1]) / 2 + 0.18 * ((k % 3) - 1) * d
            off = (0.05 if k % 2 == 0 else -0.05) * extent * n
        ax.text(*(centre + off), l, color=c, fontsize=10, ha="center", va="center",
                zorder=9, fontweight="bold")

    # Slider blocks.
    for guide, pg, w, block, pb, foot, jname in guides:
        bw, bh = 0.11 * extent, 0.06 * extent
        ang = math.degrees(math.atan2(w[1], w[0]))
        rect = Rectangle((-bw / 2, -bh / 2), bw, bh, facecolor="white",
                         edgecolor=colour.get(block, "black"), lw=2.0, zorder=5)
        rect.set_transform(Affine2D().rotate_deg(ang).translate(*pb) + ax.transData)
        ax.add_patch(rect)
        inner = Rectangle((-bw / 2, -bh / 2), bw, bh, facecolor=colour.get(block, "grey"),
                          alpha=0.35, lw=0, zorder=5)
        inner.set_transform(Affine2D().rotate_deg(ang).translate(*pb) + ax.transData)
        ax.add_patch(inner)
        ax.text(*(pb + 0.07 * extent * np.array([-w[1], w[0]])), jname, fontsize=8,
                color="dimgray", ha="center", va="center", zorder=9)

    # Base symbols under R joints on the base.
    for jp in rjoints:
        if mech.base in (jp.plus, jp.minus):
            _ground(ax, jp.p_plus, extent)
    for jp in rjoints:
        ax.add_patch(Circle(jp.p_plus, r_joint, facecolor="white", edgecolor="black", lw=1.6,
                            zorder=6))
        ax.text(jp.p_plus[0] + 1.6 * r_joint, jp.p_plus[1] + 1.6 * r_joint, jp.name,
                fontsize=8, color="dimgray", zorder=9)

    # Self-stress.
    if stress is not None:
        num = num or NumericKCM(kcm)
        for col in range(stress.shape[1]):
            rs = reactions(num, u, delta, stress[:, col], geo)
            big = max([np.linalg.norm(r.force) for r in rs] + [1e-300])
            colr = "#d62728" if col == 0 else "#9467bd"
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
                    a = FancyArrowPatch(tuple(r.point + side - half),
                                        tuple(r.point + side + half),
                                        arrowstyle="<|-|>", mutation_scale=14, color=colr,
                                        lw=2.2, zorder=8)
                    ax.add_patch(a)
                    # The line of action, faint, through the joint.
                    ext = 0.6 * extent * r.force / f
                    ax.plot([r.point[0] - ext[0], r.point[0] + ext[0]],
                            [r.point[1] - ext[1], r.point[1] + ext[1]], color=colr, lw=0.8,
                            ls="--", alpha=0.5, zorder=7)
                elif abs(r.couple) > 1e-9:
                    a = FancyArrowPatch(tuple(r.point + [0.06 * extent, 0]),
                                        tuple(r.point + [0, 0.06 * extent]),
                                        connectionstyle="arc3,rad=0.6", arrowstyle="-|>",
                                        mutation_scale=12, color=colr, lw=1.8, zorder=8)
                    ax.add_patch(a)
    _fit(ax, fig, lo, hi, 0.12 * extent)
    if title:
        fig.text(0.5, 0.955, title, ha="center", va="center", fontsize=12)
    if caption:
        fig.text(0.5, 0.01 + 0.5 * (bottom - 0.01), caption, ha="center", va="center",
                 fontsize=9, color="dimgray", linespacing=1.3)
    return fig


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
    ax.add_patch(Polygon(tri, closed=True, facecolor="#dddddd", edgecolor="black", lw=1.2,
                         zorder=4))
    y = p[1] - 1.2 * s
    ax.plot([p[0] - 1.5 * s, p[0] + 1.5 * s], [y, y], color="black", lw=1.4, zorder=4)
    for k in range(7):
        x = p[0] - 1.5 * s + k * 0.5 * s
        ax.plot([x, x - 0.4 * s], [y, y - 0.45 * s], color="black", lw=0.9, zorder=4)


def _hatch_line(ax, p0, p1, w, extent):
    """Hatch marks under a guide line that belongs to the base."""
    n = np.array([w[1], -w[0]])  # right-hand normal: the "ground" side
    L = np.linalg.norm(p1 - p0)
    step = 0.035 * extent
    k = int(L / step)
    for i in range(k + 1):
        a = p0 + (i * step) * w
        b = a + 0.03 * extent * n - 0.02 * extent * w
        ax.plot([a[0], b[0]], [a[1], b[1]], color="black", lw=0.8, zorder=1)


# ---------------------------------------------------------------------------------------
# What the command asks for


@dataclass(frozen=True)
class Drawing:
    path: str
    size: Tuple[int, int]
    pose: Dict[str, float]
    design: Dict[str, float]
    stress: Optional[Tuple[Tuple[float, ...], ...]] = None  # columns of λ
    reactions: Tuple[Reaction, ...] = ()
    sigma_min: Optional[float] = None
    complete: bool = True  # False when the assembly it shows was cut short by the deadline


def draw_configuration(mech: Mechanism, path: str, design: Optional[Dict] = None,
                       pose: Optional[Dict[str, float]] = None, mode: int = 0,
                       size: Tuple[int, int] = DEFAULT_SIZE, title: Optional[str] = None,
                       kcm: Optional[KCM] = None, deadline: Optional[float] = None) -> Drawing:
    """Draw the design in an assembled configuration.

    `pose` either gives every pose parameter (drawn as is, after checking F = 0) or some of
    them (held as inputs for `assembly.assemble`; the `mode`-th assembly mode is drawn).
    The assembly stops at the `time.monotonic()` `deadline` (`assembly.OutOfTime` when
    nothing was assembled by then; `complete=False` when the modes may be incomplete).
    """
    from kcm_cli.numeric.assembly import AssemblyError, OutOfTime, assemble, design_problems

    output_kind(path)
    if not mech.mobile_links:
        raise AssemblyError("no pose parameters (the base is the only link): nothing to draw")
    kcm = kcm or compile_kcm(mech)
    num = NumericKCM(kcm)
    delta = num.design_vector(design)
    bad = design_problems(mech, delta)
    if bad:
        raise AssemblyError("; ".join(bad))
    names = list(kcm.pose.names)
    pose = dict(pose or {})
    complete = True
    if pose and set(pose) == set(names):
        u = np.array([pose[n] for n in names], float)
    else:
        a = assemble(num, design, inputs=pose or None, deadline=deadline)
        complete = a.complete
        if not a.modes:
            if not a.complete:
                held = ", ".join(f"{k}={v:g}" for k, v in a.inputs.items())
                raise OutOfTime("the time budget ran out before the design was assembled"
                                + (f" with {held}" if held else ""))
            raise AssemblyError("the design does not assemble with "
                                + ", ".join(f"{k}={v:g}" for k, v in a.inputs.items()))
        if not 0 <= mode < len(a.modes):
            if not a.complete:
                raise OutOfTime(f"the time budget ran out with {len(a.modes)} assembly "
                                f"mode(s) found, not {mode + 1}")
            raise AssemblyError(f"assembly mode {mode + 1} does not exist: "
                                f"{len(a.modes)} found (1 … {len(a.modes)})")
        u = np.array([a.modes[mode].pose[n] for n in names])
    design_out = {p.name: float(v) for p, v in zip(mech.parameters, delta)}
    render(kcm, u, delta, path, size, title or mech.name, num=num)
    return Drawing(path, size, dict(zip(names, map(float, u))), design_out,
                   complete=complete)


def draw_witness(mech: Mechanism, condition, path: str, size: Tuple[int, int] = DEFAULT_SIZE,
                 kcm: Optional[KCM] = None, title: Optional[str] = None) -> Drawing:
    """Draw a condition's witness (design and singular pose) with its self-stress."""
    kcm = kcm or compile_kcm(mech)
    num = NumericKCM(kcm)
    u, delta, k, auto_title, caption = _witness_args(mech, condition, kcm, num)
    return draw_singular(mech, u, delta, path, size=size, kcm=kcm, num=num, corank=k,
                         title=title or auto_title, caption=caption)


def _witness_args(mech, condition, kcm, num):
    w = condition.witness
    if w is None or not w.found:
        raise ValueError(f"condition {condition.id} has no real witness to draw")
    delta = num.design_vector(w.design)
    u = np.array([float(w.pose[n]) for n in kcm.pose.names])
    title = f"{mech.name}: {condition.id} (corank {condition.corank})"
    return u, delta, max(1, int(w.corank or condition.corank)), title, condition.compact or None


def draw_witness_figure(mech: Mechanism, condition, kcm: Optional[KCM] = None,
                        num: Optional[NumericKCM] = None, size=DEFAULT_SIZE):
    """The witness picture as a matplotlib Figure (for reports)."""
    kcm = kcm or compile_kcm(mech)
    num = num or NumericKCM(kcm)
    u, delta, k, title, caption = _witness_args(mech, condition, kcm, num)
    return singular_figure(kcm, num, u, delta, size, k, title, caption)[0]


def singular_figure(kcm, num, u, delta, size=DEFAULT_SIZE, corank=1, title=None, caption=None):
    """(Figure, λ, σ_min/σ_max) of a singular configuration with its self-stress."""
    from kcm_cli.numeric.assembly import self_stress

    u = np.asarray(u, float)
    delta = np.asarray(delta, float)
    lam = self_stress(num, u, delta, corank)
    s = num.relative_sigma_min(u, delta)
    cap = (caption + "   " if caption else "") + f"σ_min/σ_max = {s:.1e}; arrows: self-stress"
    fig = figure_of(kcm, u, delta, size, title or kcm.mechanism.name, stress=lam, num=num,
                    caption=cap)
    return fig, lam, s


def draw_singular(mech: Mechanism, u, delta, path: str, size=DEFAULT_SIZE, kcm=None, num=None,
                  corank: int = 1, title=None, caption=None) -> Drawing:
    """Draw a singular configuration (u, δ) with the self-stress of JF there."""
    output_kind(path)
    kcm = kcm or compile_kcm(mech)
    num = num or NumericKCM(kcm)
    u = np.asarray(u, float)
    delta = np.asarray(delta, float)
    fig, lam, s = singular_figure(kcm, num, u, delta, size, corank, title, caption)
    save_figure(fig, path, size)
    geo = Geometry(kcm)
    rs = []
    for k in range(lam.shape[1]):
        rs.extend(reactions(num, u, delta, lam[:, k], geo))
    names = list(kcm.pose.names)
    return Drawing(path, tuple(size), dict(zip(names, map(float, u))),
                   {p.name: float(v) for p, v in zip(mech.parameters, delta)},
                   tuple(tuple(map(float, lam[:, k])) for k in range(lam.shape[1])),
                   tuple(rs), s)
