"""One style for every picture kcm draws: sizes, colours, the figure and how it is saved.

matplotlib is imported lazily, with the Agg backend: no display is ever needed, and the
commands that draw nothing never pay for the import.
"""
from __future__ import annotations

from typing import Tuple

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
