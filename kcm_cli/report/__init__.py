"""Stage 5, reports: result objects in; text, JSON, LaTeX, HTML and pictures out (STYLE.md §4,
§6) — never the other way round: nothing here computes.

One registry, `REGISTRY[kind][format]`, for every kind of result the commands print:

- ``jsonout`` functions return JSON-ready dicts (the docs/json.md shapes), all written by
  the one JSON writer, `dumps`;
- ``latex`` functions return LaTeX source (str), ready to paste into a paper;
- ``text`` functions return rich renderables (tables, panels); ``lines`` functions the
  plain lines of the numeric commands (one fact per line, as CI logs want them);
- ``html`` renders the page of `kcm report` (a Jinja2 template).

`emit(kind, fmt, *args)` picks the reporter and writes its output to stdout. Modules are
imported on first use, so `--format json` never imports rich.

Kinds and their arguments:

========== ================================== ===========================================
kind       arguments                          result
========== ================================== ===========================================
graph      (mech, graph)                      `kcm graph`
equations  (kcm)                              `kcm equations` (the KCM, Eqs. 11, 16)
jacobian   (kcm, evaluation=None)             `kcm jacobian` (JF, Eq. 8)
reduced    (reduction, evaluation=None)       `kcm jacobian --reduced` (Eqs. 12, 17)
conditions (analysis, pose_names=None)        `kcm grashof` / `kcm singular` (Analysis)
mechanism  (mech)                             the file's content (first part of analyze)
overview   (overview)                         `kcm analyze`
check      (check_result, min_margin)         `kcm check` (text, json)
assembly   (assembly)                         `kcm assemble` (text, json)
cspace     (cspace, axes, path)               `kcm cspace` (text, json)
sweep      (sweep, path)                      `kcm cspace --sweep` (text, json)
drawing    (path, size, scene, witness)       `kcm draw` (text: the picture written)
report     (dossier, deadline) / (page, path) `kcm report` (html: the `Page`; text: the
                                              line saying it was written)
atlas      (atlas, path)                      `kcm atlas` (text, json; report.atlas)
designs    (batch)                            `kcm check --designs` (text: CSV, json)
========== ================================== ===========================================
"""
from __future__ import annotations

import importlib
import json
import math
import sys
from dataclasses import dataclass
from typing import Any, Callable, Optional, Tuple

FORMATS = ("text", "json", "latex")
_MODULES = {"text": "text", "json": "jsonout", "latex": "latex"}
KINDS = ("graph", "equations", "jacobian", "reduced", "conditions", "mechanism", "overview")
# Results of numeric designs: text and JSON only (there is nothing to paste into a paper).
NUMERIC_KINDS = ("check", "assembly", "cspace", "sweep")

REGISTRY = {kind: {fmt: f"{_MODULES[fmt]}:{kind}" for fmt in FORMATS} for kind in KINDS}
REGISTRY.update({kind: {"text": f"lines:{kind}", "json": f"jsonout:{kind}"}
                 for kind in NUMERIC_KINDS})
REGISTRY["drawing"] = {"text": "lines:drawing"}
REGISTRY["atlas"] = {"text": "atlas:lines", "json": "atlas:atlas_json"}
REGISTRY["designs"] = {"text": "atlas:designs_csv", "json": "atlas:designs_json"}
REGISTRY["report"] = {"html": "html:page", "text": "lines:report_written"}

# How text is written, set once by the command line (`kcm --color/--no-color`, `--full`):
# `color` None follows the output (styles on a terminal only, none when NO_COLOR is set);
# `full` prints over-long expressions whole on a terminal too (a pipe always gets them whole).
# `standalone` wraps LaTeX output in a compilable document (`latex.standalone`).
SETTINGS = {"color": None, "full": False, "standalone": False}


def configure(**settings) -> None:
    """Set how text is written (`SETTINGS`); unknown names are an error."""
    unknown = set(settings) - set(SETTINGS)
    if unknown:
        raise TypeError(f"unknown report settings: {', '.join(sorted(unknown))}")
    SETTINGS.update(settings)


@dataclass(frozen=True)
class Overview:
    """What `kcm analyze` found: every stage that finished (later ones may be None)."""

    mechanism: Any  # model.Mechanism
    graph: Any = None  # graph.MechanismGraph
    kcm: Any = None  # kcm.KCM
    reduction: Any = None  # kcm.Reduction
    analysis: Any = None  # conditions.Analysis, None when not run
    notes: Tuple[str, ...] = ()
    complete: bool = True  # False when a stage ran out of its time budget
    timed_out: Optional[str] = None  # which stage, and why


def reporter(kind: str, fmt: str) -> Callable:
    """The function that renders `kind` in format `fmt` (see the table above)."""
    module, name = REGISTRY[kind][fmt].split(":")
    return getattr(importlib.import_module(f"{__name__}.{module}"), name)


def render(kind: str, fmt: str, *args, **kwargs):
    """The reporter's output: a dict (json), a str (latex) or a rich renderable (text)."""
    from kcm_cli.io.printing import shared

    with shared():  # each expression printed once per document
        return reporter(kind, fmt)(*args, **kwargs)


def dumps(obj, width: int = 96) -> str:
    """JSON for people and programs: objects indented, short lists (and matrix rows) on one
    line. Standard JSON (NaN and infinities become null, numpy scalars numbers), key order as
    built (never sorted by hash). The one JSON writer of every command."""
    return _dumps(_plain(obj), 0, width)


def _plain(o):
    """`o` with only JSON types: numpy scalars as numbers, non-finite floats as None, any
    other object as its string."""
    if isinstance(o, dict):
        return {str(k): _plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_plain(v) for v in o]
    if hasattr(o, "item") and callable(o.item) and not isinstance(o, (str, bytes)):
        try:
            o = o.item()  # a numpy scalar
        except (TypeError, ValueError):
            return str(o)
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if o is None or isinstance(o, (str, int, float, bool)):
        return o
    return str(o)


def _scalar(o) -> bool:
    return o is None or isinstance(o, (str, int, float, bool))


def _dumps(o, level: int, width: int) -> str:
    pad, inner = "  " * level, "  " * (level + 1)
    if isinstance(o, dict):
        if not o:
            return "{}"
        flat = json.dumps(o, allow_nan=False)
        if all(_scalar(v) for v in o.values()) and len(flat) + len(inner) <= width:
            return flat
        items = [f"{inner}{json.dumps(str(k))}: {_dumps(v, level + 1, width)}" for k, v in o.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(o, (list, tuple)):
        flat = json.dumps(list(o), allow_nan=False)
        if all(_scalar(x) for x in o) and len(flat) + len(inner) <= width:
            return flat
        if all(_scalar(x) or (isinstance(x, (list, tuple)) and all(_scalar(y) for y in x))
               for x in o):
            rows = [inner + json.dumps(x if _scalar(x) else list(x), allow_nan=False) for x in o]
        else:
            rows = [inner + _dumps(x, level + 1, width) for x in o]
        return "[\n" + ",\n".join(rows) + "\n" + pad + "]" if o else "[]"
    return json.dumps(o, allow_nan=False)


def write(fmt: str, document, file=None) -> None:
    """Write one rendered document: JSON as one object, LaTeX as is, text through rich."""
    file = file or sys.stdout
    if fmt == "json":
        file.write(dumps(document) + "\n")
    elif fmt == "latex" and SETTINGS["standalone"]:
        from kcm_cli.report.latex import standalone

        file.write(standalone(document))
    elif fmt == "latex" or isinstance(document, str):  # plain lines are written as they are
        file.write(document if document.endswith("\n") else document + "\n")
    else:
        from kcm_cli.report.text import print_text

        print_text(document, file)
    file.flush()


def emit(kind: str, fmt: str, *args, file=None, **kwargs) -> None:
    """Render `kind` in `fmt` and write it to `file` (stdout)."""
    from kcm_cli.io.printing import shared

    with shared():
        write(fmt, render(kind, fmt, *args, **kwargs), file=file)
