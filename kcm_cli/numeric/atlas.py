"""`kcm atlas`: the design space cut into cells by the Grashof-type conditions, each cell
with what its designs can do — Grashof's classification, generalised.

The walls are the factors g of the explicit conditions (`numeric.walls`): the C-space
changes its topology only where a design crosses one of them (a singular design), and the
assembly boundary (where the C-space becomes empty) is one of them too, because a C-space
shrinks to nothing through a singular configuration. Designs are sampled in a bounded
box (uniformly, seeded, for the whole space; on a grid for a 1-D or 2-D slice); samples
with the same sign vector (sign g_1, …, sign g_m) are one cell. Each cell is traced at a
representative — its sample farthest from every wall (first order) — and, to confirm the
label, at a second sample of the same cell (`numeric.cell.cell_of`); the cells are
independent work, spread by `numeric.parallel.run_tasks`.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import pickle
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from kcm_cli.deadline import Deadline
from kcm_cli.io.design import resolve_design
from kcm_cli.io.model import Mechanism
from kcm_cli.numeric.cell import Cell
from kcm_cli.numeric.walls import Wall, Walls
from kcm_cli.singular.conditions import Analysis


@dataclass(frozen=True)
class AtlasCell:
    """One cell: its sign vector, how many samples fell in it, and its traced cell at the
    representative (None when the time ran out first) and at a second design."""

    signs: Tuple[int, ...]
    samples: int
    cell: Optional[Cell]
    second: Optional[Cell] = None
    # When the second design disagrees: the two designs, one on each side, between which
    # bisection located a wall the conditions do not report (and their cells).
    hidden: Optional[Tuple[Cell, Cell]] = None
    part_of: Optional[int] = None  # a strip's cell split off cell `part_of` at its hidden wall

    @property
    def confirmed(self) -> Optional[bool]:
        """Whether the second design's cell has the same signature (None: no second)."""
        if self.cell is None or self.second is None:
            return None
        return self.cell.signature() == self.second.signature()


@dataclass(frozen=True)
class Atlas:
    """The cells met in a bounded design space (or in a slice of it)."""

    mechanism: str
    parameters: Tuple[str, ...]
    walls: Tuple[Wall, ...]
    skipped: Tuple[Tuple[str, str], ...]  # conditions that are not walls, and why
    ranges: Dict[str, Tuple[float, float]]  # the box (the slice's axes, when `over`)
    over: Tuple[str, ...]  # () for the whole space, else the slice's 1 or 2 parameters
    design: Dict[str, float]  # the file's design (with --set)
    design_signs: Tuple[int, ...]
    cells: Tuple[AtlasCell, ...]
    samples: int
    # Slices only: the axes' values, the cell index at every grid point (−1 on a wall),
    # and every wall's value there (for the curves g = 0).
    axes: Tuple[np.ndarray, ...] = ()
    grid: Optional[np.ndarray] = None
    wall_values: Optional[np.ndarray] = None
    complete: bool = True
    notes: Tuple[str, ...] = field(default=())

    @property
    def design_cell(self) -> Optional[int]:
        """The index of the cell the file's design is in (None: on a wall, or not met). On
        a slice, the cell of the grid point nearest the design."""
        if 0 in self.design_signs:
            return None
        if self.grid is not None and self.axes:
            at = tuple(int(np.argmin(np.abs(ax - self.design[n])))
                       for ax, n in zip(self.axes, self.over))
            k = int(self.grid[at[::-1]]) if len(at) == 2 else int(self.grid[at[0]])
            if k >= 0 and self.cells[k].signs == self.design_signs:
                return k
        for i, c in enumerate(self.cells):
            if c.signs == self.design_signs:
                return i
        return None


# ---------------------------------------------------------------------------------------
# The box


def default_ranges(mech: Mechanism, design: Dict[str, float]) -> Dict[str, Tuple[float, float]]:
    """The bounded design space when no --range is given: with L the largest length of
    the design, (L/20, 2L) for a positive parameter, [−π, π] for an angle, [−2L, 2L]
    otherwise."""
    lengths = [abs(v) for p in mech.parameters for v in [design.get(p.name)]
               if not p.angle and v is not None]
    L = max(lengths) if lengths and max(lengths) > 0 else 1.0
    out = {}
    for p in mech.parameters:
        if p.angle:
            out[p.name] = (-math.pi, math.pi)
        elif p.positive:
            out[p.name] = (L / 20.0, 2.0 * L)
        else:
            out[p.name] = (-2.0 * L, 2.0 * L)
    return out


# ---------------------------------------------------------------------------------------
# Cells from sign vectors


def _interior(walls: Walls, X: np.ndarray) -> np.ndarray:
    """Each sample's first-order distance to the nearest wall (inf without walls)."""
    if len(walls) == 0:
        return np.full(len(X), np.inf)
    return walls.distances(X).min(axis=1)


def group_cells(walls: Walls, X: np.ndarray) -> Tuple[np.ndarray, List[Tuple[int, ...]],
                                                       List[Tuple[int, Optional[int], int]]]:
    """Cells of the samples X: (cell index per sample, −1 on a wall; the sign vectors,
    in the order the samples first meet them; per cell (representative, second sample or None, count))."""
    S = walls.signs(X) if len(walls) else np.zeros((len(X), 0), dtype=np.int8)
    on_wall = (S == 0).any(axis=1)
    keys: List[Tuple[int, ...]] = []  # in the order the samples first meet them
    seen = set()
    for row in S[~on_wall]:
        k = tuple(int(v) for v in row)
        if k not in seen:
            seen.add(k)
            keys.append(k)
    index = {k: i for i, k in enumerate(keys)}
    labels = np.full(len(X), -1, dtype=int)
    for n, row in enumerate(S):
        if not on_wall[n]:
            labels[n] = index[tuple(int(v) for v in row)]
    depth = _interior(walls, X)
    # ... and from the faces of the box (the sampled ranges), so that the representative
    # lies inside the cell's sampled part, not at a corner of the box.
    lo, hi = np.nanmin(X, axis=0), np.nanmax(X, axis=0)
    span = np.where(hi - lo > 0, hi - lo, 1.0)
    varies = hi - lo > 0
    if varies.any():
        face = np.minimum(X - lo, hi - X)[:, varies].min(axis=1)
        depth = np.minimum(depth, face)
    picks = []
    for i in range(len(keys)):
        members = np.flatnonzero(labels == i)
        order = members[np.lexsort((members, -depth[members]))]
        rep = int(order[0])
        second = None
        for m in order[1:]:
            # A second design well apart from the first (a tenth of the box away).
            if np.linalg.norm((X[m] - X[rep]) / span) >= 0.1:
                second = int(m)
                break
        if second is None and len(order) > 1:
            second = int(order[1])
        picks.append((rep, second, len(members)))
    return labels, keys, picks


# ---------------------------------------------------------------------------------------
# The traced cells (one task each)

_NUMERIC: Dict[str, object] = {}


def _key(mech: Mechanism) -> str:
    return hashlib.sha1(pickle.dumps(mech)).hexdigest()


def numeric_of(mech: Mechanism):
    """The mechanism's NumericKCM, compiled once per process."""
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.numeric.lambdified import NumericKCM

    k = _key(mech)
    if k not in _NUMERIC:
        _NUMERIC[k] = NumericKCM(compile_kcm(mech))
    return _NUMERIC[k]


def trace_task(task) -> Cell:
    """One traced cell: task = (mechanism, design). A module-level function, so that it can
    be sent to a worker process or a Dask worker."""
    from kcm_cli.numeric.cell import cell_of

    mech, design = task
    return cell_of(numeric_of(mech), design)


def _trace_cells(mech, designs: Sequence[Dict[str, float]], workers, scheduler, deadline,
                 progress) -> List[Optional[Cell]]:
    from kcm_cli.numeric.parallel import run_tasks

    return run_tasks(trace_task, [(mech, d) for d in designs], workers=workers,
                     scheduler=scheduler, deadline=deadline, progress=progress)


def locate_hidden_wall(mech: Mechanism, a: Cell, b: Cell, deadline: Optional[Deadline] = None,
                       steps: int = 7) -> Optional[Tuple[Cell, Cell]]:
    """Bisect the segment from design `a` to design `b` of one sign cell whose traced
    cells differ: the two traced designs, 2^-steps of the segment apart, on either side of
    a wall the conditions do not report (None when the time runs out first)."""
    names = list(a.design)
    xa = np.array([a.design[n] for n in names])
    xb = np.array([b.design[n] for n in names])
    lo, hi, cl, ch = 0.0, 1.0, a, b
    for _ in range(steps):
        if deadline is not None and deadline.expired():
            return None
        t = 0.5 * (lo + hi)
        c = trace_task((mech, dict(zip(names, map(float, xa + t * (xb - xa))))))
        if c.signature() == a.signature():
            lo, cl = t, c
        else:
            hi, ch = t, c
    return cl, ch


def _split_strip(cells: Tuple[AtlasCell, ...], labels: np.ndarray, x: np.ndarray,
                 name: str) -> Tuple[AtlasCell, ...]:
    """On a 1-D strip a located hidden wall is a point: the grid points of the cell beyond
    it (on the second design's side) become a cell of their own, traced at the second
    design (`labels` is updated in place)."""
    out = list(cells)
    for i, c in enumerate(cells):
        if c.hidden is None:
            continue
        mid = 0.5 * (c.hidden[0].design[name] + c.hidden[1].design[name])
        side = np.sign(c.second.design[name] - c.cell.design[name])
        far = (labels == i) & (np.sign(x - mid) == side)
        if far.any():
            labels[far] = len(out)
            out.append(AtlasCell(c.signs, int(far.sum()), c.second, part_of=i))
            out[i] = dataclasses.replace(c, samples=c.samples - int(far.sum()))
    return tuple(out)


# ---------------------------------------------------------------------------------------
# The atlas


def build_atlas(mech: Mechanism, analysis: Analysis, design: Optional[Dict] = None,
                over: Sequence[str] = (), ranges: Optional[Dict[str, Tuple[float, float]]] = None,
                samples: Optional[int] = None, confirm: bool = True, seed: int = 0,
                workers: int = 1, scheduler: Optional[str] = None,
                deadline: Optional[Deadline] = None, progress=None, num=None) -> Atlas:
    """The atlas of `mech`: the cells met in its bounded design space (`over` empty; `samples`
    uniform seeded samples, default 4000) or on a 1-D / 2-D slice through the design (`over`
    one or two parameters, the others at the design's values; `samples` grid points per
    axis, default 400 for a strip and 120 for a map). `ranges` overrides the box
    (`default_ranges`). Every cell is traced at its representative and, when `confirm`, at
    a second design of it. Past the `deadline` the cells not traced have `cell` None and
    the atlas is incomplete.

    >>> from pathlib import Path
    >>> import kcm_cli
    >>> from kcm_cli.io.loader import load_mechanism
    >>> from kcm_cli.singular.analyse import analyse
    >>> mech = load_mechanism(Path(kcm_cli.__file__).parents[1] / "mechanisms" / "fourbar.yaml")
    >>> a = build_atlas(mech, analyse(mech), over=["l1"], samples=60, confirm=False)
    >>> [c.cell.label for c in a.cells]
    ['crank-rocker', 'π-0 double rocker', 'rocker-crank', '0-0 double rocker']
    """
    if num is not None:
        _NUMERIC[_key(mech)] = num
    d0 = dict(resolve_design(mech, design).items())
    names = tuple(p.name for p in mech.parameters)
    box = _checked_box(mech, d0, names, over, ranges)
    walls = Walls(mech, analysis, regions=True)
    x0 = np.array([d0[n] for n in names], float)
    X, axes, mesh_shape, shown_box = _samples(mech, names, x0, box, over, samples, seed)
    ok = _admissible(mech, X)
    labels, keys, picks = group_cells(walls, np.where(ok[:, None], X, np.nan)
                                      if not ok.all() else X)
    labels[~ok] = -1
    extra = _seconds_nearby(mech, walls, X, keys, picks, [names.index(n) for n in over]
                            or list(range(len(names))), seed) if confirm else {}
    cells, complete = _traced_cells(mech, names, X, keys, picks, confirm, workers, scheduler,
                                    deadline, progress, extra)
    notes = [f"{cid}: not a wall ({why})" for cid, why in walls.skipped]
    if not complete:
        notes.append("not every cell was traced (time budget or work budget)")
    implicit = [cid for cid, why in walls.skipped if why.startswith("implicit")]
    cells, bad = _locate_disagreements(mech, cells, deadline, notes, implicit)
    if len(over) == 1 and bad:
        cells = _split_strip(cells, labels, X[:, names.index(over[0])], over[0])
    grid = labels.reshape(mesh_shape) if over else None
    wall_values = (walls.values(X).T.reshape((len(walls),) + mesh_shape) if over else None)
    s0 = walls.signs(x0[None, :])[0] if len(walls) else np.zeros(0, dtype=np.int8)
    return Atlas(mech.name, names, walls.walls, walls.skipped, shown_box, tuple(over), d0,
                 tuple(int(v) for v in s0), cells, int(len(X)), axes, grid, wall_values,
                 complete, tuple(notes))


def _checked_box(mech: Mechanism, d0: Dict[str, float], names, over, ranges):
    """The box of the atlas (`default_ranges`, overridden by `ranges`), after checking
    `over` and `ranges` name parameters and every range is A < B."""
    unknown = [n for n in list(over) + list(ranges or {}) if n not in names]
    if unknown:
        raise ValueError(f"unknown parameter(s) {', '.join(unknown)}; the mechanism has "
                         + ", ".join(names))
    if len(set(over)) != len(over) or len(over) > 2:
        raise ValueError("--over wants one or two different parameters")
    box = default_ranges(mech, d0)
    box.update(ranges or {})
    for n, (a, b) in box.items():
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise ValueError(f"--range {n}={a}:{b}: wants A < B, both finite")
    return box


def _samples(mech, names, x0, box, over, samples, seed):
    """The sampled designs: a grid through x0 over the slice's axes, or seeded uniform
    samples of the whole box. Returns (X, axes, the grid's shape, the box shown)."""
    rng = np.random.default_rng(seed)
    if over:
        per_axis = samples or (400 if len(over) == 1 else 120)
        axes = tuple(np.linspace(box[n][0], box[n][1], per_axis) for n in over)
        mesh = np.meshgrid(*axes, indexing="xy")  # 2-D: shape (ny, nx), x = over[0]
        X = np.tile(x0, (mesh[0].size, 1))
        for n, m in zip(over, mesh):
            X[:, names.index(n)] = m.ravel()
        return X, axes, mesh[0].shape, {n: box[n] for n in over}
    n = samples or 4000
    lo = np.array([box[k][0] for k in names])
    hi = np.array([box[k][1] for k in names])
    X = lo + (hi - lo) * rng.uniform(size=(n, len(names)))
    return X, (), (), box


def _admissible(mech: Mechanism, X: np.ndarray) -> np.ndarray:
    """Designs the file's assumptions accept (a positive parameter > 0, a nonzero one ≠ 0):
    the others are not samples."""
    ok = np.ones(len(X), dtype=bool)
    for i, p in enumerate(mech.parameters):
        if p.positive:
            ok &= X[:, i] > 0
        if p.nonzero:
            ok &= X[:, i] != 0
    return ok


def _seconds_nearby(mech, walls: Walls, X, keys, picks, free, seed: int,
                    tries: int = 200) -> Dict[int, np.ndarray]:
    """For a cell with a single sample (no second design to confirm it): a second design of
    the same cell, drawn (seeded) around its representative along the `free` parameters,
    within a tenth of the sampled span, up to `tries` draws: {cell index: design}."""
    lo, hi = np.nanmin(X, axis=0), np.nanmax(X, axis=0)
    span = np.where(hi - lo > 0, hi - lo, 1.0)
    out = {}
    for i, (rep, second, _) in enumerate(picks):
        if second is not None:
            continue
        rng = np.random.default_rng([seed, i])
        D = np.tile(X[rep], (tries, 1))
        for j in free:
            D[:, j] += rng.uniform(-0.1, 0.1, tries) * span[j]
        ok = _admissible(mech, D)
        S = walls.signs(D) if len(walls) else np.zeros((tries, 0), dtype=np.int8)
        same = ok & (S == np.array(keys[i], dtype=np.int8)).all(axis=1)
        same &= np.linalg.norm((D - X[rep]) / span, axis=1) > 0
        if same.any():
            out[i] = D[int(np.argmax(same))]
    return out


def _traced_cells(mech, names, X, keys, picks, confirm, workers, scheduler, deadline,
                  progress, extra=None) -> Tuple[Tuple[AtlasCell, ...], bool]:
    """Every cell traced at its representative and (`confirm`) at its second design (a
    sample, or for a one-sample cell a design drawn near it: `extra`), as independent
    tasks; (the cells, whether every trace was complete)."""
    designs, owners = [], []
    extra = extra or {}
    for i, (rep, second, _) in enumerate(picks):
        designs.append(dict(zip(names, map(float, X[rep]))))
        owners.append((i, 0))
        if confirm and (second is not None or i in extra):
            x2 = X[second] if second is not None else extra[i]
            designs.append(dict(zip(names, map(float, x2))))
            owners.append((i, 1))
    traced = _trace_cells(mech, designs, workers, scheduler, deadline, progress)
    firsts: List[Optional[Cell]] = [None] * len(keys)
    seconds: List[Optional[Cell]] = [None] * len(keys)
    for (i, which), c in zip(owners, traced):
        (firsts if which == 0 else seconds)[i] = c
    cells = tuple(AtlasCell(k, picks[i][2], firsts[i], seconds[i]) for i, k in enumerate(keys))
    complete = all(c is not None for c in traced) and all(
        c.cell.complete for c in cells if c.cell is not None)
    return cells, complete


def _locate_disagreements(mech, cells, deadline, notes: List[str], implicit=()):
    """Cells whose second design disagrees with the representative: a hidden wall located
    by bisection (`locate_hidden_wall`), and a note naming the implicit conditions (no
    factor, so no wall) that can make it. Returns (cells, their indices)."""
    bad = [i for i, c in enumerate(cells) if c.confirmed is False]
    if bad:
        cells = tuple(dataclasses.replace(c, hidden=locate_hidden_wall(mech, c.cell, c.second,
                                                                       deadline))
                      if i in bad else c for i, c in enumerate(cells))
        notes.append("the second design disagrees with the representative in cell(s) "
                     + ", ".join(str(i + 1) for i in bad)
                     + ": a wall the conditions do not report cuts them (located by "
                       "bisection between the two designs)"
                     + ("; implicit conditions, not walls, that can make it: "
                        + ", ".join(implicit) if implicit else
                        "; no implicit condition is reported: a wall missing from the "
                        "analysis"))
    return cells, bad
