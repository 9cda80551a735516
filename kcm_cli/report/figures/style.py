"""One style for every picture kcm draws — the mechanism, the C-space, the formulas and
pictures of the HTML report: sizes, colours, fonts, the figure and how it is saved.

matplotlib is imported lazily, with the Agg backend: no display is ever needed, and the
commands that draw nothing never pay for the import.
"""
from __future__ import annotations

import base64
import io
from typing import Optional, Tuple

DEFAULT_SIZE = (800, 600)
COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf",
           "#bcbd22", "#7f7f7f", "#d62728")  # links, C-space components: one each, in turn
STRESS = ("#d62728", "#9467bd")  # self-stress arrows: first and second column of λ
# A self-stress as forces on the links: a bar pulled (tension) or pushed (compression), and
# the force on a link that is not a two-force member (a plate, a slider's guide).
TENSION, COMPRESSION, FORCE = "#1f5fbf", "#d62728", "#6a3d9a"
LEGEND_SIZE = 8  # points: legends of every picture
SINGULAR = "#d62728"  # singular points
INK, LABEL, BASE = "black", "dimgray", "#dddddd"  # outlines, joint labels, the base
DPI = 100  # pictures: a W×H figure is W×H pixels
FORMULA_DPI = 110  # formulas (mathtext), a little larger than the text around them
FORMULA_SIZE = 12  # points


def pyplot_free_figure(size: Tuple[int, int]):
    """A matplotlib Figure of exactly size = (W, H) pixels at 100 dpi, Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    w, h = size
    return Figure(figsize=(w / float(DPI), h / float(DPI)), dpi=DPI)


def png_base64(fig) -> str:
    """The figure as a PNG, base64-encoded (for an inline `data:` image)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def formula_png(tex: str, fontsize: int = FORMULA_SIZE) -> Optional[str]:
    """The LaTeX formula `tex` rendered by matplotlib's mathtext, as base64 PNG; None when
    mathtext (a subset of TeX) cannot render it."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import mathtext
    from matplotlib.font_manager import FontProperties

    buf = io.BytesIO()
    try:
        mathtext.math_to_image(f"${tex}$", buf, dpi=FORMULA_DPI, format="png",
                               prop=FontProperties(size=fontsize))
    except Exception:  # mathtext covers a subset of TeX: the caller falls back to text
        return None
    return base64.b64encode(buf.getvalue()).decode("ascii")


def save_figure(fig, path: str, size: Tuple[int, int]) -> None:
    """PNG of exactly W×H pixels, or SVG whose width/height say W×H pixels, by suffix."""
    kind = output_kind(path)
    import matplotlib

    # No date in the metadata and a fixed salt for SVG ids: the same drawing, same bytes.
    meta = {"Date": None} if kind == "svg" else {}
    with matplotlib.rc_context({"svg.hashsalt": "kcm"}):
        fig.savefig(path, format=kind, dpi=DPI, metadata=meta)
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
