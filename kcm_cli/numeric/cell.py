"""What one design can do: its cell of the design space, read off its traced C-space.

`cell_of` traces the C-space of a 1-dof design (`numeric.cspace.trace_cspace`) and reads,
on every connected component, the motion of every joint:

- an R joint's relative angle θ₊ − θ₋ (FORMAT.md's plus and minus links; the base's θ is
  0) either *turns* (covers the whole circle on that component) or sweeps an arc
  [lo, hi], lo ≤ hi, hi − lo < 2π, lo in [−π, π);
- a P joint's slide s = (P_block − P_guide) · w (w the unit slide direction in the
  world) runs over [lo, hi].

The swept set of a continuous curve is the union of the short arcs between its
consecutive points (the trace steps 0.05 rad at most), so an angle turns exactly when
those arcs cover the circle; otherwise the range is the complement of the largest gap.
This is the generalised Grashof class of the design: the four-bar's is named after
Barker (`barker_name`), from the motion computed here, not from Barker's formula.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from kcm_cli.deadline import Deadline
from kcm_cli.io.model import JointType, Mechanism
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.poses import TWO_PI

# The highest C-space dimension that is sampled (`sampled_cell`); above it a cell says only
# whether the design assembles.
MAX_SAMPLED_MU = 2

# Bins of the circle when the arcs swept between consecutive points are united: an
# uncovered bin is a gap in the motion.
_BINS = 7200


@dataclass(frozen=True)
class Motion:
    """How one joint moves on one component of the C-space."""

    joint: str
    type: str  # "R" or "P"
    turns: bool  # R: the relative angle covers the full circle (always False for P)
    range: Optional[Tuple[float, float]] = None  # None when it turns
    # P, sampled C-spaces (μ ≥ 2): the slide reaches the sampling box (kcm's slides are
    # unbounded), so `range` is the box's cut, not a limit of the mechanism.
    clipped: bool = False

    def contains_angle(self, a: float) -> bool:
        """Whether some a + 2πk lies in the range (always, when the joint turns)."""
        if self.turns:
            return True
        lo, hi = self.range
        k = math.ceil((lo - a) / TWO_PI)
        return a + TWO_PI * k <= hi


@dataclass(frozen=True)
class CellComponent:
    """One connected component of the C-space and every joint's motion on it."""

    motions: Tuple[Motion, ...]
    points: int = 0  # traced configurations on it

    def motion(self, joint: str) -> Motion:
        return next(m for m in self.motions if m.joint == joint)


@dataclass(frozen=True)
class Cell:
    """The cell of one design: does it assemble, into how many pieces does its C-space
    fall, and what does every joint do on each (`kcm check`'s `cell`, the atlas' rows)."""

    mechanism: str
    design: Dict[str, float]
    assembles: bool
    components: Tuple[CellComponent, ...]
    singular: bool = False  # a singular configuration was found on the C-space
    traced: bool = True  # False when the mechanism is not 1-dof (nothing is traced)
    complete: bool = True
    notes: Tuple[str, ...] = field(default=())
    label: Optional[str] = None  # Barker's name, for a four-bar
    sampling: Optional[object] = None  # μ ≥ 2: `numeric.sampling.Sampling` (method, counts)

    @property
    def n_components(self) -> int:
        return len(self.components)

    def signature(self) -> Tuple:
        """What two designs of one cell share: assembly, component count, and per
        component (sorted) which joints turn; the label too."""
        comps = sorted(tuple(m.turns for m in c.motions) for c in self.components)
        return (self.assembles, self.traced, len(self.components), tuple(comps), self.label)


# ---------------------------------------------------------------------------------------
# Reading a motion off points


def angle_motion(curves: Sequence[np.ndarray], closed: Sequence[bool]) -> Tuple[bool, Optional[Tuple[float, float]]]:
    """(turns, range) of an angle sampled along the curves of one component.

    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> angle_motion([t], [True])
    (True, None)
    >>> turns, (lo, hi) = angle_motion([0.3 + 0.5 * np.sin(t)], [True])
    >>> turns, round(lo, 3), round(hi, 3)
    (False, -0.2, 0.8)
    """
    arrays = [np.asarray(a, float) for a in curves]
    values = [a for a in arrays if len(a)]
    covered = _coverage(arrays, closed)
    if not values:
        return False, None
    if covered.all():
        return True, None
    # The largest run of uncovered bins (cyclically): the motion is its complement.
    free = ~covered
    k0 = int(np.argmin(free))  # a covered bin: start there so that no run wraps
    f = np.roll(free, -k0)
    best, best_at, run, at = 0, 0, 0, 0
    for i, v in enumerate(f):
        if v:
            if run == 0:
                at = i
            run += 1
            if run > best:
                best, best_at = run, at
        else:
            run = 0
    gap_mid = ((best_at + best / 2.0 + k0) % _BINS) / _BINS * TWO_PI
    allv = np.concatenate(values)
    shifted = gap_mid + np.mod(allv - gap_mid, TWO_PI)  # in (gap, gap + 2π)
    lo, hi = float(shifted.min()), float(shifted.max())
    k = math.floor((lo + math.pi) / TWO_PI)
    lo, hi = lo - TWO_PI * k, hi - TWO_PI * k
    return False, (lo, hi)


class JointReader:
    """Each joint's coordinate along a C-space: R joints θ₊ − θ₋, P joints the slide."""

    def __init__(self, num: NumericKCM):
        from kcm_cli.numeric.geometry import Geometry

        self.num = num
        mech = num.kcm.mechanism
        self.mech = mech
        names = list(num.kcm.pose.names)
        self.joints = mech.joints

        def theta(link):
            return None if link == mech.base else names.index(num.kcm.pose.theta(link).name)

        self._theta = {j.name: (theta(j.plus), theta(j.minus)) for j in mech.joints
                       if j.type == JointType.R}
        self._geometry = Geometry(num.kcm) if any(j.type == JointType.P
                                                  for j in mech.joints) else None

    def relative_angle(self, joint: str, P: np.ndarray) -> np.ndarray:
        ip, im = self._theta[joint]
        a = P[:, ip] if ip is not None else np.zeros(len(P))
        b = P[:, im] if im is not None else np.zeros(len(P))
        return a - b

    def slides(self, P: np.ndarray, delta: np.ndarray) -> Dict[str, np.ndarray]:
        from kcm_cli.numeric.geometry import slider_roles

        out: Dict[str, List[float]] = {j.name: [] for j in self.joints if j.type == JointType.P}
        if not out:
            return {}
        for u in P:
            for jp in self._geometry.places(u, delta):
                if jp.type == JointType.P:
                    _, _, pb, pg, w = slider_roles(self.mech, jp)
                    out[jp.name].append(float((pb - pg) @ w))
        return {k: np.array(v) for k, v in out.items()}


def motions(reader: JointReader, curves, delta: np.ndarray) -> Tuple[Motion, ...]:
    """Every joint's motion over the curves (points, closed) of one component."""
    pts = [c.points for c in curves]
    closed = [c.closed for c in curves]
    slides: Dict[str, List[np.ndarray]] = {}
    for P in pts:
        for k, v in reader.slides(P, delta).items():
            slides.setdefault(k, []).append(v)
    out = []
    for j in reader.joints:
        if j.type == JointType.R:
            turns, rng = angle_motion([reader.relative_angle(j.name, P) for P in pts], closed)
            out.append(Motion(j.name, "R", turns, rng))
        else:
            v = np.concatenate(slides[j.name]) if slides.get(j.name) else np.zeros(0)
            rng = (float(v.min()), float(v.max())) if len(v) else None
            out.append(Motion(j.name, "P", False, rng))
    return tuple(out)


# ---------------------------------------------------------------------------------------
# The cell of one design


def cell_of(num: NumericKCM, design: Optional[Dict] = None, n_values: int = 8,
            deadline: Optional[Deadline] = None, reader: Optional[JointReader] = None,
            name: bool = True) -> Cell:
    """The cell of a design (file values overridden by `design`): trace its C-space and
    read every joint's motion per component; a four-bar's cell is named after Barker.

    >>> from pathlib import Path
    >>> import kcm_cli
    >>> from kcm_cli.io.loader import load_mechanism
    >>> from kcm_cli.kinematics.kcm import compile_kcm
    >>> mech = load_mechanism(Path(kcm_cli.__file__).parents[1] / "mechanisms" / "fourbar.yaml")
    >>> c = cell_of(NumericKCM(compile_kcm(mech)))
    >>> c.label, c.n_components, [m.turns for m in c.components[0].motions]
    ('crank-rocker', 2, [True, True, False, False])
    """
    from kcm_cli.numeric.cspace import one_dof_problem, trace_cspace

    mech = num.kcm.mechanism
    delta = num.design_vector(design)
    design_out = {p.name: float(v) for p, v in zip(mech.parameters, delta)}
    why = one_dof_problem(num.p, num.c)
    if why and 2 <= num.p - num.c <= MAX_SAMPLED_MU:
        return sampled_cell(num, delta, deadline=deadline, reader=reader)
    if why:
        from kcm_cli.numeric.assembly import assembles

        closes = assembles(num, delta, starts=24, seed=0) if num.p else False
        if num.p - num.c > MAX_SAMPLED_MU:
            why += (f"; C-spaces of dimension ≤ {MAX_SAMPLED_MU} are sampled, higher ones "
                    "are not (the sampler does not settle on them: the 3-RPR at 600 starts "
                    "gives 67 pieces of its at least 8 components)")
        return Cell(mech.name, design_out, closes, (), traced=False,
                    notes=(f"the motion is not traced: {why}",))
    cs = trace_cspace(num, design, n_values=n_values, deadline=deadline)
    reader = reader or JointReader(num)
    comps = []
    for group in cs.components:
        curves = [cs.curves[i] for i in group]
        comps.append(CellComponent(motions(reader, curves, delta),
                                   sum(len(c.points) for c in curves)))
    cell = Cell(mech.name, design_out, bool(cs.curves), tuple(comps),
                singular=bool(cs.singular_points), complete=cs.complete, notes=cs.notes)
    if name:
        label = barker_name(mech, num, cell, cs, delta)
        if label:
            cell = dataclasses.replace(cell, label=label)
    return cell


# ---------------------------------------------------------------------------------------
# C-spaces of dimension μ ≥ 2: sampled (`numeric.sampling`)


def _gaps(covered: np.ndarray, wider: float) -> List[Tuple[float, float]]:
    """The uncovered arcs (lo, hi) (counter-clockwise from lo to hi) wider than `wider`."""
    if covered.all() or not covered.any():
        return []
    k0 = int(np.argmax(covered))
    f = np.roll(~covered, -k0)
    out, run, at = [], 0, 0
    for i, v in enumerate(np.append(f, False)):
        if v:
            if run == 0:
                at = i
            run += 1
        else:
            if run and run / _BINS * TWO_PI > wider:
                lo = ((at + k0) % _BINS) / _BINS * TWO_PI
                out.append((lo, lo + run / _BINS * TWO_PI))
            run = 0
    return out


def _coverage(values: Sequence[np.ndarray], closed: Sequence[bool]) -> np.ndarray:
    """The bins of the circle an angle sweeps along the curves (consecutive points joined
    by their short arc; closed curves also last to first)."""
    covered = np.zeros(_BINS, dtype=bool)
    for a, c in zip(values, closed):
        if len(a) == 0:
            continue
        nxt = np.roll(a, -1) if c else a[1:]
        cur = a if c else a[:-1]
        d = np.mod(nxt - cur + math.pi, TWO_PI) - math.pi
        start = np.where(d >= 0, cur, cur + d)
        i0 = np.floor(np.mod(start, TWO_PI) / TWO_PI * _BINS).astype(int)
        n = np.ceil(np.abs(d) / TWO_PI * _BINS).astype(int) + 1
        for s, k in zip(i0, n):
            covered[(s + np.arange(k)) % _BINS] = True
        covered[np.floor(np.mod(a, TWO_PI) / TWO_PI * _BINS).astype(int) % _BINS] = True
    return covered


def _sampled_angle(num, sp, comp, columns, gap: float, rounds: int = 4):
    """(turns, range, probes) of one R joint on one sampled component: coverage of the
    samples and chains; every gap wider than `gap` probed by continuation."""
    from kcm_cli.numeric.sampling import probe_angle

    ip, im = columns

    def angle(P):
        P = np.atleast_2d(P)
        return ((P[:, ip] if ip is not None else 0.0)
                - (P[:, im] if im is not None else 0.0)) * np.ones(len(P))

    curves = [comp.points[i:i + 1] for i in range(len(comp.points))] + list(comp.chains)
    probes = 0
    for _ in range(rounds):
        values = [angle(c) for c in curves]
        gaps = _gaps(_coverage(values, [False] * len(values)), gap)
        if not gaps:
            return True, None, probes
        if len(gaps) == 1 and _ == rounds - 1:
            break
        grown = False
        pts = np.concatenate([c for c in curves])
        vals = angle(pts)
        for lo, hi in gaps:
            probes += 1
            for ch in probe_angle(num, sp, _Pts(pts), columns, vals, lo, hi, gap):
                curves.append(ch)
                grown = True
        if not grown:
            break
    values = [angle(c) for c in curves]
    turns, rng = angle_motion(values, [False] * len(values))
    return turns, rng, probes


@dataclass
class _Pts:
    points: np.ndarray


def sampled_cell(num: NumericKCM, delta: np.ndarray, deadline: Optional[Deadline] = None,
                 reader: Optional["JointReader"] = None, starts: Optional[int] = None,
                 seed: int = 0,
                 gap: float = 0.1) -> Cell:
    """The cell of a design whose C-space has dimension μ ≥ 2, by seeded sampling
    (`numeric.sampling.sample_cspace`): components, every R joint's turns / range (gaps
    wider than `gap` rad probed by continuation), every P joint's sampled slide range
    (`clipped` when it reaches the sampling box)."""
    from kcm_cli.numeric.sampling import _Space, sample_cspace

    mech = num.kcm.mechanism
    design_out = {p.name: float(v) for p, v in zip(mech.parameters, delta)}
    mu = num.p - num.c
    starts = starts or 300 * (mu - 1)
    cs = sample_cspace(num, delta, starts=starts, seed=seed, deadline=deadline)
    reader = reader or JointReader(num)
    sp = _Space(num, delta, 0.25)
    comps, probes = [], 0
    for comp in cs.components:
        out = []
        pts = np.concatenate([comp.points] + comp.chains) if comp.chains else comp.points
        slides = reader.slides(pts, delta)
        for j in reader.joints:
            if j.type == JointType.R:
                t, rng, k = _sampled_angle(num, sp, comp, reader._theta[j.name], gap)
                probes += k
                out.append(Motion(j.name, "R", t, rng))
            else:
                v = slides.get(j.name, np.zeros(0))
                rng = (float(v.min()), float(v.max())) if len(v) else None
                clipped = bool(len(v)) and bool(
                    (np.abs(pts[:, ~sp.mask]) >= 0.5 * cs.sampling.box).any())
                out.append(Motion(j.name, "P", False, rng, clipped=clipped))
        comps.append(CellComponent(tuple(out), len(comp.points)))
    order = sorted(range(len(comps)), key=lambda i: _component_key(comps[i]))
    comps = [comps[i] for i in order]
    sampling = dataclasses.replace(cs.sampling, probes=probes)
    notes = (f"μ = {mu}: the C-space is sampled, not traced ({sampling.samples} points on it "
             f"from {sampling.starts} seeded starts, seed {sampling.seed}, translations "
             f"within ±{sampling.box:.4g}); a component count from sampling is an upper "
             "bound (sparse samples may split a component)",) + cs.notes
    return Cell(mech.name, design_out, bool(cs.components), tuple(comps),
                singular=cs.singular, traced=True, complete=cs.complete, notes=notes,
                sampling=sampling)


def _component_key(c: CellComponent):
    """Components in a deterministic order: by their joints' motions."""
    return tuple((m.joint, not m.turns, m.range or (0.0, 0.0)) for m in c.motions)


# ---------------------------------------------------------------------------------------
# The four-bar: Barker's names, from the computed motion


def fourbar_roles(mech: Mechanism) -> Optional[Tuple[str, str, str, str]]:
    """(input joint, output joint, input–coupler joint, output–coupler joint) of a 4R
    four-bar: four links, four R joints in one loop, two of them on the base. The input is
    the base joint that comes first in the file."""
    if len(mech.links) != 4 or len(mech.joints) != 4:
        return None
    if any(j.type != JointType.R for j in mech.joints):
        return None
    on_base = [j for j in mech.joints if mech.base in (j.plus, j.minus)]
    if len(on_base) != 2:
        return None

    def other(j):
        return j.minus if j.plus == mech.base else j.plus

    a, c = other(on_base[0]), other(on_base[1])
    if a == c:
        return None
    rest = [j for j in mech.joints if j not in on_base]
    coupler = {l.name for l in mech.links} - {mech.base, a, c}
    if len(coupler) != 1:
        return None
    b = coupler.pop()
    ja = next((j for j in rest if {j.plus, j.minus} == {a, b}), None)
    jc = next((j for j in rest if {j.plus, j.minus} == {c, b}), None)
    if ja is None or jc is None:
        return None
    return on_base[0].name, on_base[1].name, ja.name, jc.name


def _frame_angles(num: NumericKCM, roles, P: np.ndarray, delta) -> Tuple[np.ndarray, np.ndarray]:
    """The input's and the output's angles measured from the frame line directed from the
    input's ground pivot to the output's (Barker's convention)."""
    from kcm_cli.numeric.geometry import Geometry

    g = Geometry(num.kcm)
    ji, jo, ja, jc = roles
    names = [j.name for j in num.kcm.mechanism.joints]
    a_in, a_out = [], []
    for u in P:
        pl = g.places(u, delta)
        O_a, O_c = pl[names.index(ji)].p_plus, pl[names.index(jo)].p_plus
        A, B = pl[names.index(ja)].p_plus, pl[names.index(jc)].p_plus
        f = O_c - O_a
        base = math.atan2(f[1], f[0])
        a_in.append(math.atan2(A[1] - O_a[1], A[0] - O_a[0]) - base)
        a_out.append(math.atan2(B[1] - O_c[1], B[0] - O_c[0]) - base)
    return np.array(a_in), np.array(a_out)


def _rocker_kind(turns: bool, rng) -> str:
    """'0' or 'π' for a rocker whose range contains 0 or π (the nearer to its middle when
    it contains both)."""
    m = Motion("", "R", turns, rng)
    has0, hasp = m.contains_angle(0.0), m.contains_angle(math.pi)
    if has0 != hasp:
        return "0" if has0 else "π"
    mid = 0.5 * (rng[0] + rng[1])
    return "0" if math.cos(mid) >= 0 else "π"


def barker_name(mech: Mechanism, num: NumericKCM, cell: Cell, cs, delta) -> Optional[str]:
    """Barker's name of a four-bar's cell, from its traced motion (None for other
    mechanisms): which of input and output turn fully, how many components the C-space
    has, whether it has a singular (change) point, and for a non-Grashof double rocker
    whether each rocker's range, measured from the frame line, contains 0 or π."""
    roles = fourbar_roles(mech)
    if roles is None or not cell.traced:
        return None
    if not cell.assembles:
        return "does not assemble"
    P_all = []
    closed = []
    for c in cs.curves:
        P_all.append(c.points)
        closed.append(c.closed)
    ins, outs = [], []
    for P in P_all:
        a, b = _frame_angles(num, roles, P, delta)
        ins.append(a)
        outs.append(b)
    in_turns, in_rng = angle_motion(ins, closed)
    out_turns, out_rng = angle_motion(outs, closed)
    grashof = cell.n_components >= 2 or cell.singular or in_turns or out_turns
    if grashof:
        kind = {(True, True): "crank-crank", (True, False): "crank-rocker",
                (False, True): "rocker-crank",
                (False, False): "Grashof double rocker"}[(in_turns, out_turns)]
        return ("change-point " + kind) if cell.singular else kind
    return f"{_rocker_kind(in_turns, in_rng)}-{_rocker_kind(out_turns, out_rng)} double rocker"


def design_cell(mech: Mechanism, design: Optional[Dict] = None,
                deadline: Optional[Deadline] = None) -> Cell:
    """The cell of `kcm check`'s design. When it cannot be traced (out of time, nothing to
    trace, a design the numbers fail on) the cell says so: `complete` False, the reason in
    its notes, and nothing claimed (no component, `assembles` False, `traced` False)."""
    from kcm_cli.deadline import OutOfTime
    from kcm_cli.io.design import resolve_design
    from kcm_cli.kinematics.kcm import compile_kcm

    def unknown(why: str) -> Cell:
        try:
            d = dict(resolve_design(mech, design).items())
        except ValueError:
            d = dict(design or {})
        return Cell(mech.name, d, False, (), traced=False, complete=False,
                    notes=(f"the cell is not known: {why}",))

    if deadline is not None and deadline.expired():
        return unknown("the time budget ran out before it was traced")
    try:
        num = NumericKCM(compile_kcm(mech))
        if num.p == 0:
            return unknown("no pose parameters (the base is the only link)")
        return cell_of(num, design, deadline=deadline)
    except OutOfTime:
        return unknown("the time budget ran out while it was traced")
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
        return unknown(f"{type(err).__name__}: {err}")
