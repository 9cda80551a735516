"""`kcm check --designs designs.csv`: many designs checked in one call.

The factors of the conditions are compiled once (`numeric.walls`) and evaluated with
numpy on blocks of designs, so a four-bar batch runs at hundreds of thousands of designs
per second on one core (bench/). Per design: the verdict (``regular``, ``singular`` when
it lies on a wall, ``refused`` when it breaks a declared assumption), the margin — the
distance to the nearest wall in the unit-free metric of `numeric.distance` (angles
weighted by the RMS of the design's lengths), found by a few projected Newton steps onto
g = 0 from the walls nearest to first order, positive parameters kept ≥ 0
(`Walls.nearest`) — and the nearest condition with its factor. With ``cell``, every row also gets
its cell (`numeric.cell`): designs with the same sign vector of the factors are in one
cell, traced once at the first of its rows. Blocks and cells are independent work
(`numeric.parallel.run_tasks`): results are the same for any number of workers.
"""
from __future__ import annotations

import csv
import hashlib
import io
import pickle
from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

import numpy as np

from kcm_cli.deadline import Deadline
from kcm_cli.io.model import Mechanism
from kcm_cli.numeric.cell import Cell
from kcm_cli.numeric.walls import Wall, Walls
from kcm_cli.singular.conditions import Analysis

BLOCK = 20000  # designs per task: fixed, so that the work is cut alike for any worker count


class DesignsError(ValueError):
    """A designs file that cannot be read; the message is `FILE:LINE: reason`."""


@dataclass(frozen=True)
class Batch:
    """The check of many designs (rows of the designs file, in order)."""

    mechanism: str
    parameters: Tuple[str, ...]
    designs: np.ndarray  # (n, d)
    walls: Tuple[Wall, ...]
    verdicts: Tuple[str, ...]  # "regular", "singular" or "refused", per row
    margins: np.ndarray  # (n,), nan when there is no wall (or refused)
    nearest: np.ndarray  # (n,) index into walls, −1 when none
    signs: Optional[np.ndarray] = None  # (n, m) int8, with cells
    cells: Optional[Tuple[Optional[Cell], ...]] = None  # the cells met, with cells
    cell_index: Optional[np.ndarray] = None  # (n,) each row's cell in `cells`, −1: none
    skipped: Tuple[Tuple[str, str], ...] = ()
    min_margin: float = 0.0
    complete: bool = True
    notes: Tuple[str, ...] = field(default=())

    def passes(self) -> bool:
        """Every design regular and at least `min_margin` from the nearest wall."""
        ok = all(v == "regular" for v in self.verdicts)
        m = self.margins[~np.isnan(self.margins)]
        return ok and (len(m) == 0 or bool(m.min() >= self.min_margin))


# ---------------------------------------------------------------------------------------
# The designs file


def read_designs(path: str, mech: Mechanism, base: Dict[str, float]) -> np.ndarray:
    """The designs of a CSV file: a header row of parameter names (any subset, any order;
    a parameter left out keeps its value in `base`), then one design per row."""
    names = [p.name for p in mech.parameters]
    try:
        with open(path, encoding="utf-8", newline="") as f:
            text = f.read()
    except OSError as err:
        raise DesignsError(f"{path}: cannot read: {err.strerror or err}")
    except UnicodeDecodeError:
        raise DesignsError(f"{path}:1: not UTF-8 text")
    first, _, body_text = text.partition("\n")
    head_row = next(csv.reader([first]), [])
    if not any(c.strip() for c in head_row):
        raise DesignsError(f"{path}:1: expected a header row of parameter names "
                           f"({', '.join(names)})")
    header = [c.strip() for c in head_row]
    bad = [h for h in header if h not in names]
    if bad:
        raise DesignsError(f"{path}:1: unknown parameter(s) {', '.join(bad)}; the mechanism "
                           f"has {', '.join(names)}")
    if len(set(header)) != len(header):
        raise DesignsError(f"{path}:1: a parameter is given twice")
    missing = [n for n in names if n not in header and base.get(n) is None]
    if missing:
        raise DesignsError(f"{path}:1: no column and no value in the file for "
                           f"{', '.join(missing)}")
    try:  # numpy's C parser; blank lines are skipped
        if body_text.strip():
            vals = np.loadtxt(io.StringIO(body_text), delimiter=",", ndmin=2, dtype=float,
                              comments=None)
        else:
            vals = np.zeros((0, len(header)))
        if vals.shape[1] != len(header) or not np.isfinite(vals).all():
            raise ValueError
    except ValueError:
        _locate(path, header, body_text)
        raise DesignsError(f"{path}: cannot read the designs")
    X = np.tile(np.array([base.get(n, np.nan) if base.get(n) is not None else np.nan
                          for n in names], float), (len(vals), 1))
    cols = [names.index(h) for h in header]
    X[:, cols] = vals
    return X


def _locate(path: str, header, body_text: str) -> None:
    """Raise the `FILE:LINE: reason` of the first bad row (line 1 is the header)."""
    for k, r in enumerate(csv.reader(io.StringIO(body_text)), 2):
        if not r or not "".join(r).strip():
            continue
        if len(r) != len(header):
            raise DesignsError(f"{path}:{k}: {len(r)} value(s), the header has {len(header)}")
        for h, v in zip(header, r):
            try:
                x = float(v)
            except ValueError:
                raise DesignsError(f"{path}:{k}: {h}: '{v.strip()}' is not a number")
            if not np.isfinite(x):
                raise DesignsError(f"{path}:{k}: {h}: not a finite number")


# ---------------------------------------------------------------------------------------
# The work of one block (a module-level function: sent to workers)

_WALLS: Dict[str, Walls] = {}


def _walls_for(mech: Mechanism, analysis: Analysis) -> Walls:
    key = hashlib.sha1(pickle.dumps((mech, analysis))).hexdigest()
    if key not in _WALLS:
        _WALLS[key] = Walls(mech, analysis)
    return _WALLS[key]


def block_task(task):
    """(mech, analysis, X block) → (verdict codes, margins, nearest wall, signs)."""
    mech, analysis, X = task
    walls = _walls_for(mech, analysis)
    n = len(X)
    refused = np.zeros(n, dtype=bool)
    for i, p in enumerate(mech.parameters):
        if p.positive:
            refused |= ~(X[:, i] > 0)
        if p.nonzero:
            refused |= X[:, i] == 0
    if len(walls) == 0:
        return (np.where(refused, 2, 0).astype(np.int8), np.full(n, np.nan),
                np.full(n, -1), np.zeros((n, 0), dtype=np.int8), np.zeros(n, dtype=bool))
    S = walls.signs(X)
    angle = np.array([p.angle for p in mech.parameters], bool)
    positive = np.array([p.positive for p in mech.parameters], bool)
    Xs = np.where(refused[:, None], 1.0, X)  # refused rows: no distance (set below)
    margin, nearest, converged = walls.nearest(Xs, angle, positive)
    # On a wall: a factor vanishes exactly, or the distance is below `kcm check`'s
    # tolerance (1e-9 of the design's size).
    tol = 1e-9 * np.maximum(1.0, np.linalg.norm(X, axis=1))
    on = (S == 0).any(axis=1) | (margin <= tol)
    margin = np.where(on, 0.0, margin)
    code = np.where(refused, 2, np.where(on, 1, 0)).astype(np.int8)
    margin = np.where(refused, np.nan, margin)
    nearest = np.where(refused, -1, nearest)
    return code, margin, nearest, S, ~converged & ~refused


VERDICTS = ("regular", "singular", "refused")


def check_designs(mech: Mechanism, analysis: Analysis, X: np.ndarray, cells: bool = False,
                  min_margin: float = 0.0, workers: int = 1, scheduler: Optional[str] = None,
                  deadline: Optional[Deadline] = None, progress=None) -> Batch:
    """Check every row of X (n × d, parameters in file order); with `cells`, also the cell
    of every row (traced once per sign vector). Past the deadline, the rows of blocks not
    done are "refused"-free but missing: the batch is incomplete and has only the rows
    done (in order, from the first)."""
    from kcm_cli.numeric.parallel import run_tasks

    X = np.asarray(X, float)
    blocks = [X[i:i + BLOCK] for i in range(0, len(X), BLOCK)] or [X[:0]]
    out = run_tasks(block_task, [(mech, analysis, b) for b in blocks], workers=workers,
                    scheduler=scheduler, deadline=deadline, progress=progress)
    done = 0
    while done < len(out) and out[done] is not None:
        done += 1
    complete = done == len(out)
    parts = out[:done]
    rows = sum(len(b) for b in blocks[:done])
    walls = _walls_for(mech, analysis)
    m = len(walls)
    if parts:
        code = np.concatenate([p[0] for p in parts])
        margin = np.concatenate([p[1] for p in parts])
        nearest = np.concatenate([p[2] for p in parts])
        S = np.concatenate([p[3] for p in parts])
        unsettled = int(sum(int(p[4].sum()) for p in parts))
    else:
        unsettled = 0
        code, margin = np.zeros(0, np.int8), np.zeros(0)
        nearest, S = np.zeros(0, int), np.zeros((0, m), np.int8)
    notes = [f"{cid}: not evaluated per design ({why}); check such a design alone with "
             "`kcm check`" for cid, why in walls.skipped if cid not in walls.always]
    if walls.always:
        # Every design is on these conditions: singular, margin 0 (`kcm check` says so too).
        on = code == 0
        code = np.where(on, 1, code).astype(np.int8)
        margin = np.where(on, 0.0, margin)
        notes.append("every design is singular: " + ", ".join(walls.always)
                     + " has a factor identically 0 (the columns nearest/factor name the "
                       "nearest other wall)")
    if unsettled:
        notes.append(f"{unsettled} design(s): the Newton steps onto the nearest wall did not "
                     "settle; their margin is the first-order distance |g|/|∇g|")
    if not complete:
        notes.append(f"the time budget ran out: {rows} of {len(X)} designs checked")
    row_cells = cell_index = None
    if cells and rows:
        row_cells, cell_index, traced_all = _row_cells(mech, X[:rows], S, code, workers, scheduler,
                                           deadline)
        if not traced_all:
            complete = False
            notes.append("the time budget ran out: not every cell was traced")
    return Batch(mech.name, tuple(p.name for p in mech.parameters), X[:rows], walls.walls,
                 tuple(VERDICTS[c] for c in code), margin, nearest,
                 S if cells else None, row_cells, cell_index, walls.skipped, min_margin, complete,
                 tuple(notes))


def _row_cells(mech, X, S, code, workers, scheduler, deadline):
    """The cells met (one trace per sign vector, at its first row) and the index of every
    row's cell among them (−1: on a wall or refused)."""
    from kcm_cli.numeric.atlas import trace_task
    from kcm_cli.numeric.parallel import run_tasks

    first: Dict[Tuple[int, ...], int] = {}
    index = np.full(len(X), -1, dtype=int)
    for i, row in enumerate(S):
        if code[i] != 0:  # on a wall or refused: no cell of its own
            continue
        k = tuple(int(v) for v in row)
        if k not in first:
            first[k] = len(first)
        index[i] = first[k]
    starts = {}
    for i in range(len(X)):
        if index[i] >= 0 and index[i] not in starts:
            starts[int(index[i])] = i
    names = [p.name for p in mech.parameters]
    traced = run_tasks(trace_task, [(mech, dict(zip(names, map(float, X[starts[c]]))))
                                    for c in range(len(first))], workers=workers,
                       scheduler=scheduler, deadline=deadline)
    return tuple(traced), index, all(c is not None for c in traced)
