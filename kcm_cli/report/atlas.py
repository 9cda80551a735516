"""Words and JSON for cells (`kcm check`'s `cell`), atlases (`kcm atlas`) and design batches
(`kcm check --designs`): result objects of `numeric.cell`, `numeric.atlas`, `numeric.batch`
in, text and JSON-ready dicts out (docs/json.md, "cell", "atlas", "designs").
"""
from __future__ import annotations

from typing import Dict, List, Optional

from kcm_cli.report.jsonout import number


def _num(x: float) -> str:
    s = f"{x:.3g}" if abs(x) >= 1e-12 else "0"
    return s.replace("-", "−")


def motion_words(m) -> str:
    """'J0 turns fully', 'J3 rocks in [−0.42, 1.17]', 'J4 slides in [0.3, 2.1]'."""
    if m.type == "P":
        if m.range is None:
            return f"{m.joint} does not move"
        cut = " (cut by the sampling box)" if getattr(m, "clipped", False) else ""
        return f"{m.joint} slides in [{_num(m.range[0])}, {_num(m.range[1])}]{cut}"
    if m.turns:
        return f"{m.joint} turns fully"
    return f"{m.joint} rocks in [{_num(m.range[0])}, {_num(m.range[1])}]"


def cell_summary(cell, sampled: bool = True) -> str:
    """The cell in a few words: its label (four-bar) or which joints turn, and how many
    components its C-space has (and, when `sampled`, the sample count of a sampled
    C-space)."""
    if cell is None:
        return "not traced (time budget)"
    if not cell.assembles:
        return "does not assemble"
    if not cell.traced:
        return "assembles (motion not traced: not 1-dof)"
    n = cell.n_components
    turning = sorted({m.joint for c in cell.components for m in c.motions if m.turns})
    head = cell.label or (("turns: " + ", ".join(turning)) if turning else "no joint turns")
    extra = ", singular point" if cell.singular else ""
    if sampled and getattr(cell, "sampling", None) is not None:
        extra += f", sampled: {cell.sampling.samples} points"
    return f"{head} ({n} component{'s' if n != 1 else ''}{extra})"


def class_key(cell) -> str:
    """What a map colours by: the label, or which joints turn and how many components."""
    if cell is None:
        return "not traced"
    if not cell.assembles:
        return "does not assemble"
    if cell.label:
        return cell.label
    return cell_summary(cell, sampled=False)


def cell_lines(cell, indent: str = "") -> List[str]:
    """The cell of `kcm check`: its class, then per component what every joint does."""
    if cell is None:
        return [indent + "cell: not traced (the time budget ran out)"]
    lines = [indent + f"cell: {cell_summary(cell)}"]
    if cell.assembles and cell.traced:
        for k, c in enumerate(cell.components, 1):
            lines.append(indent + f"  component {k}: "
                         + "; ".join(motion_words(m) for m in c.motions))
    for note in cell.notes:
        lines.append(indent + f"  note: {note}")
    return lines


def cell_json(cell) -> Optional[Dict]:
    """The `cell` contract of docs/json.md: assembles, and per connected component every R
    joint's relative angle θ₊ − θ₋ ({"turns": true} or {"turns": false, "range": [lo, hi]},
    radians, lo ≤ hi, hi − lo < 2π) and every P joint's slide range."""
    if cell is None:
        return None
    comps = []
    for c in cell.components:
        joints, slides, clipped = {}, {}, []
        for m in c.motions:
            if m.type == "R":
                joints[m.joint] = ({"turns": True} if m.turns else
                                   {"turns": False, "range": [number(m.range[0]),
                                                              number(m.range[1])]})
            else:
                slides[m.joint] = (None if m.range is None else
                                   [number(m.range[0]), number(m.range[1])])
                if getattr(m, "clipped", False):
                    clipped.append(m.joint)
        entry = {"joints": joints}
        if slides:
            entry["slides"] = slides
        if clipped:
            entry["clipped"] = clipped
        comps.append(entry)
    out = {"assembles": cell.assembles, "components": comps}
    if cell.label:
        out["label"] = cell.label
    out["singular"] = cell.singular
    out["traced"] = cell.traced
    out["complete"] = cell.complete
    sampling = getattr(cell, "sampling", None)
    if sampling is not None:
        out["sampling"] = {"method": sampling.method, "starts": sampling.starts,
                           "samples": sampling.samples, "seed": sampling.seed,
                           "box": number(sampling.box), "probes": sampling.probes}
    if cell.notes:
        out["notes"] = list(cell.notes)
    return out


# ---------------------------------------------------------------------------- kcm atlas


def _signs(signs) -> str:
    return "".join("+" if s > 0 else "−" if s < 0 else "0" for s in signs)


def _design(d: Dict[str, float], names=None) -> str:
    keys = names or list(d)
    return ", ".join(f"{k}={d[k]:.4g}" for k in keys)


def lines(atlas, path: Optional[str] = None) -> str:
    """`kcm atlas` text: the walls, then one block per cell."""
    where = (f"slice over {', '.join(atlas.over)}" if atlas.over else "whole design space")
    box = ", ".join(f"{k} in [{a:.4g}, {b:.4g}]" for k, (a, b) in atlas.ranges.items())
    out = [f"{atlas.mechanism}: atlas of the {where} ({box})",
           f"{len(atlas.walls)} wall(s), {len(atlas.cells)} cell(s) from {atlas.samples} "
           "sampled designs"]
    for k, w in enumerate(atlas.walls, 1):
        what = w.condition if w.kind == "factor" else f"a region boundary of {w.condition}"
        out.append(f"  wall {k}: {w.text} = 0  ({what})")
    mine = atlas.design_cell
    for i, c in enumerate(atlas.cells):
        tag = "  <- the file's design" if i == mine else ""
        part = (f" (part of cell {c.part_of + 1}, beyond the wall the conditions do not "
                "report)") if c.part_of is not None else ""
        out.append(f"cell {i + 1} [{_signs(c.signs)}]: {cell_summary(c.cell)}{tag}{part}")
        if c.cell is not None:
            out.append(f"  representative: {_design(c.cell.design)}")
            for k, comp in enumerate(c.cell.components if c.cell.traced else (), 1):
                out.append(f"  component {k}: " + "; ".join(motion_words(m) for m in comp.motions))
        if c.confirmed is not None:
            out.append("  confirmed at " + _design(c.second.design) if c.confirmed else
                       "  NOT confirmed: at " + _design(c.second.design) + " it is "
                       + cell_summary(c.second))
        if c.hidden is not None:
            a, b = c.hidden
            out.append("  a wall the conditions do not report lies between "
                       + _design(a.design) + " (" + cell_summary(a) + ") and "
                       + _design(b.design) + " (" + cell_summary(b) + ")")
    if mine is None:
        out.append("the file's design is on a wall (or in no sampled cell)")
    for note in atlas.notes:
        out.append(f"note: {note}")
    if path:
        out.append(f"wrote {path}")
    return "\n".join(out)


def atlas_json(atlas, path: Optional[str] = None) -> Dict:
    """`kcm atlas --format json` (docs/json.md, "atlas")."""
    cells = []
    for i, c in enumerate(atlas.cells):
        cells.append({
            "index": i + 1,
            "signs": list(c.signs),
            "samples": c.samples,
            "class": class_key(c.cell),
            "representative": c.cell.design if c.cell is not None else None,
            "cell": cell_json(c.cell),
            "confirmed": c.confirmed,
            "second": c.second.design if c.second is not None else None,
            "part_of": None if c.part_of is None else c.part_of + 1,
            "unreported_wall": (None if c.hidden is None else
                                {"between": [c.hidden[0].design, c.hidden[1].design],
                                 "classes": [class_key(c.hidden[0]),
                                             class_key(c.hidden[1])]}),
        })
    return {
        "mechanism": atlas.mechanism,
        "parameters": list(atlas.parameters),
        "over": list(atlas.over),
        "ranges": {k: [a, b] for k, (a, b) in atlas.ranges.items()},
        "walls": [dict({"condition": w.condition, "factor": w.text},
                       **({"kind": w.kind} if w.kind != "factor" else {}))
                  for w in atlas.walls],
        "not_walls": [{"condition": cid, "reason": why} for cid, why in atlas.skipped],
        "samples": atlas.samples,
        "design": atlas.design,
        "design_cell": None if atlas.design_cell is None else atlas.design_cell + 1,
        "cells": cells,
        "output": path,
        "complete": atlas.complete,
        "notes": list(atlas.notes),
    }


# ------------------------------------------------------------------ kcm check --designs


def designs_csv(batch) -> str:
    """`kcm check --designs` text: CSV, one row per design (docs/commands.md). Built
    column by column (100 000 rows in well under a second)."""
    head = ["row", *batch.parameters, "verdict", "margin", "nearest", "factor"]
    n = len(batch.verdicts)
    ids = [w.condition for w in batch.walls] + [""]
    texts = [f'"{w.text}"' for w in batch.walls] + [""]
    margins = batch.margins
    verdicts = list(batch.verdicts)
    if batch.min_margin > 0:
        close = [v == "regular" and m == m and m < batch.min_margin
                 for v, m in zip(verdicts, margins.tolist())]
        verdicts = ["too close" if c else v for v, c in zip(verdicts, close)]
    cols = [[str(i) for i in range(1, n + 1)]]
    cols += [["%.10g" % v for v in batch.designs[:, k].tolist()]
             for k in range(batch.designs.shape[1])]
    cols.append(verdicts)
    cols.append(["" if m != m else "%.6g" % m for m in margins.tolist()])
    near = batch.nearest.tolist()
    cols.append([ids[k] for k in near])  # −1 (none) picks the trailing ""
    cols.append([texts[k] for k in near])
    if batch.cells is not None:
        head += ["cell", "class", "components"]
        names = [f'"{class_key(c)}"' for c in batch.cells] + [""]
        comps = [str(c.n_components) if c is not None and c.traced else ""
                 for c in batch.cells] + [""]
        idx = batch.cell_index.tolist()
        cols.append([str(c + 1) if c >= 0 else "" for c in idx])
        cols.append([names[c] for c in idx])
        cols.append([comps[c] for c in idx])
    out = [",".join(head)]
    out.extend(",".join(row) for row in zip(*cols))
    for note in batch.notes:
        out.append(f"# note: {note}")
    return "\n".join(out)


def designs_json(batch) -> Dict:
    """`kcm check --designs --format json` (docs/json.md, "designs")."""
    rows = []
    too_close = batch.min_margin > 0
    for i in range(len(batch.verdicts)):
        k = int(batch.nearest[i])
        m = batch.margins[i]
        verdict = batch.verdicts[i]
        if too_close and verdict == "regular" and m == m and m < batch.min_margin:
            verdict = "too close"
        row = {"row": i + 1,
               "design": {n: float(v) for n, v in zip(batch.parameters, batch.designs[i])},
               "verdict": verdict, "margin": number(m),
               "nearest": ({"id": batch.walls[k].condition, "factor": batch.walls[k].text}
                           if k >= 0 else None)}
        if batch.cells is not None:
            c = int(batch.cell_index[i])
            row["cell"] = c + 1 if c >= 0 else None
        rows.append(row)
    out = {"mechanism": batch.mechanism, "parameters": list(batch.parameters),
           "designs": rows}
    if batch.cells is not None:
        out["cells"] = [{"index": i + 1, "class": class_key(c), "cell": cell_json(c)}
                        for i, c in enumerate(batch.cells)]
    out["min_margin"] = batch.min_margin
    out["passed"] = batch.passes()
    out["complete"] = batch.complete
    out["notes"] = list(batch.notes)
    return out
