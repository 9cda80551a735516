"""Everything `kcm report` shows about one mechanism and design, computed: a `Dossier`.

The page (`report.html`) only renders what is here: the graph, the KCM and its reduction,
the analysis, the design check, the assembly modes with a picture of mode 1, a picture of
every condition's witness with its self-stress, and, for a 1-dof mechanism, the traced
C-space. All of it shares the command's one `Deadline`: past it, what is left is not
computed and `skipped` says what (the page is then incomplete, exit status 3).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from kcm_cli.deadline import Deadline, OutOfTime
from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.graph import MechanismGraph, build_graph
from kcm_cli.io.design import resolve_design
from kcm_cli.kinematics.kcm import KCM, compile_kcm
from kcm_cli.kinematics.reduction import Reduction, reduce_kcm
from kcm_cli.numeric.assembly import Assembly, AssemblyError, assemble
from kcm_cli.numeric.check import check_design
from kcm_cli.numeric.check_result import CheckResult
from kcm_cli.numeric.cspace import CSpace, default_axes, trace_cspace
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.scene import Scene, pose_scene, witness_scene
from kcm_cli.numeric.work import Work
from kcm_cli.singular.conditions import Analysis, Condition


@dataclass(frozen=True)
class WitnessPicture:
    """What the page shows of one condition's witness: its scene, or why there is none."""

    condition: Condition
    scene: Optional[Scene] = None
    problem: Optional[str] = None  # the error that left it without a picture
    late: bool = False  # no picture: the time budget ran out first


@dataclass(frozen=True)
class Dossier:
    """The data of one `kcm report` page (see the module docstring)."""

    mechanism: Mechanism
    kcm: KCM
    reduction: Reduction
    reduced_jacobian: Any  # the reduction's sympy matrix (Eqs. 12, 17)
    graph: MechanismGraph
    analysis: Analysis
    design: Dict[str, float]  # every design parameter, file order
    analysis_complete: bool  # the analysis (and its witnesses) finished in time
    check: Optional[CheckResult] = None  # None: not computed in time
    assembly: Optional[Assembly] = None
    assembly_problem: Optional[str] = None  # why the design does not assemble
    scene: Optional[Scene] = None  # assembly mode 1, drawn
    witnesses: Tuple[WitnessPicture, ...] = ()  # per condition with a real witness
    cspace: Optional[CSpace] = None
    cspace_axes: Optional[Tuple[str, str]] = None
    cspace_problem: Optional[str] = None  # why the C-space could not be traced
    skipped: Tuple[str, ...] = ()  # what the deadline left out, in page order

    @property
    def one_dof(self) -> bool:
        """μ = p − c = 1: the C-space is a curve, and the page traces it."""
        return self.kcm.p - self.kcm.c == 1

    @property
    def complete(self) -> bool:
        """Everything was computed in time (the page is then complete, exit status 0)."""
        return (self.analysis_complete and not self.skipped
                and (self.check is None or self.check.complete))

    def witness_of(self, cond: Condition) -> Optional[WitnessPicture]:
        return next((w for w in self.witnesses if w.condition.id == cond.id), None)


def build_dossier(mech: Mechanism, analysis: Analysis, design: Optional[Dict] = None,
                  complete: bool = True, deadline: Optional[Deadline] = None,
                  kcm: Optional[KCM] = None) -> Dossier:
    """Compute everything the report of `mech` and its `analysis` shows, for the design
    (file values overridden by `design`, names or symbols).

    Parameters
    ----------
    complete
        False when the analysis was cut short (the page says so).
    deadline
        The command's budget: past it, the remaining numeric work is skipped, each skip
        named in `Dossier.skipped`.
    kcm
        The compiled KCM, when the caller has it already.
    """
    kcm = kcm or compile_kcm(mech)
    values = resolve_design(mech, design)
    delta = values.vector
    work = Work(deadline)
    lazy = _LazyNumeric(kcm)
    skipped: List[str] = []
    out: Dict[str, Any] = {}
    out["check"] = None if work.stop() else check_design(mech, analysis, values,
                                                         deadline=deadline)
    if out["check"] is None:
        skipped.append("the design check")
    out.update(_assembled(kcm, lazy, values, delta, deadline, work, skipped))
    out["witnesses"] = tuple(_witness_picture(mech, kcm, lazy, c, work, skipped)
                             for c in analysis.conditions
                             if c.witness is not None and c.witness.found)
    if kcm.p - kcm.c == 1:
        out.update(_traced(lazy, values, deadline, work, skipped))
    red = reduce_kcm(kcm)
    return Dossier(mech, kcm, red, red.jacobian(), build_graph(mech), analysis, values,
                   complete and analysis.complete, skipped=tuple(dict.fromkeys(skipped)),
                   **out)


class _LazyNumeric:
    """The `NumericKCM`, made on first use: lambdifying F and JF of a big mechanism takes
    seconds, never spent for a page whose time ran out in the analysis."""

    def __init__(self, kcm: KCM):
        self.kcm = kcm
        self._num: Optional[NumericKCM] = None

    def __call__(self) -> NumericKCM:
        if self._num is None:
            self._num = NumericKCM(self.kcm)
        return self._num


def _assembled(kcm: KCM, lazy: _LazyNumeric, values, delta, deadline, work: Work,
               skipped: List[str]) -> Dict[str, Any]:
    """The assembly modes and the scene of mode 1 (as far as time allows)."""
    out: Dict[str, Any] = {}
    if kcm.p == 0:
        return out
    if work.stop():
        skipped.append("the assembly and its picture")
        return out
    try:
        a = assemble(lazy(), values, deadline=deadline)
    except OutOfTime:
        skipped.append("the assembly and its picture")
        return out
    except AssemblyError as err:
        out["assembly_problem"] = str(err)
        return out
    out["assembly"] = a
    if not a.complete:
        skipped.append("some assembly modes")
    if a.modes and work.stop():
        skipped.append("the picture of the mechanism")
    elif a.modes:
        u = np.array([a.modes[0].pose[n] for n in kcm.pose.names])
        caption = "assembly mode 1 with " + ", ".join(f"{k} = {v:g}" for k, v in a.inputs.items())
        out["scene"] = pose_scene(kcm, u, delta, kcm.mechanism.name, caption=caption)
    return out


def _witness_picture(mech: Mechanism, kcm: KCM, lazy: _LazyNumeric, cond: Condition,
                     work: Work, skipped: List[str]) -> WitnessPicture:
    if work.stop():
        skipped.append("witness pictures")
        return WitnessPicture(cond, late=True)
    try:
        return WitnessPicture(cond, witness_scene(mech, cond, kcm=kcm, num=lazy()))
    except Exception as err:  # a picture must not sink the report
        return WitnessPicture(cond, problem=str(err))


def _traced(lazy: _LazyNumeric, values, deadline, work: Work,
            skipped: List[str]) -> Dict[str, Any]:
    """The C-space of a 1-dof design, and the two pose parameters it is drawn on."""
    if work.stop():
        skipped.append("the C-space trace")
        return {}
    try:
        cs = trace_cspace(lazy(), values, deadline=deadline)
    except AssemblyError as err:
        return {"cspace_problem": str(err)}
    if not cs.complete:
        skipped.append("part of the C-space trace")
    return {"cspace": cs, "cspace_axes": default_axes(cs)}

