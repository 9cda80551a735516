"""What a picture of one configuration shows, computed here and drawn by `report.figures`.

A `Scene` is a design, a configuration of it (assembled, given, or a condition's witness),
the world places of its joints and, for a singular configuration, its self-stress read as
joint reactions (like the paper's Figs. 2 and 4). Nothing here draws.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional, Tuple

import numpy as np

from kcm_cli.deadline import Deadline, OutOfTime
from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.kcm import KCM, compile_kcm
from kcm_cli.numeric.assembly import AssemblyError, assemble
from kcm_cli.numeric.geometry import Geometry, JointPlace
from kcm_cli.numeric.lambdified import NumericKCM
from kcm_cli.numeric.stress import Reaction, reactions, self_stress


@dataclass(frozen=True)
class Scene:
    """A configuration to draw: places of the joints and, when singular, the self-stress."""

    mechanism: Mechanism
    pose: Dict[str, float]  # every pose parameter, KCM column order
    design: Dict[str, float]  # every design parameter, file order
    places: Tuple[JointPlace, ...]
    title: str
    caption: Optional[str] = None
    stress: Optional[Tuple[Tuple[float, ...], ...]] = None  # columns of λ (λᵀJF = 0)
    reactions: Tuple[Tuple[Reaction, ...], ...] = ()  # per column of λ
    sigma_min: Optional[float] = None  # σ_min/σ_max of JF, for a singular configuration
    complete: bool = True  # False when the assembly it shows was cut short by the deadline


def pose_scene(kcm: KCM, u, delta, title: str, **extra) -> Scene:
    """The configuration u of the design δ, as it is (no stress, no checks)."""
    mech = kcm.mechanism
    places = Geometry(kcm).places(u, delta)
    return Scene(mech, dict(zip(kcm.pose.names, map(float, u))),
                 {p.name: float(v) for p, v in zip(mech.parameters, delta)},
                 tuple(places), title, **extra)


def configuration_scene(mech: Mechanism, design: Optional[Dict] = None,
                        pose: Optional[Dict[str, float]] = None, mode: int = 0,
                        title: Optional[str] = None, kcm: Optional[KCM] = None,
                        deadline: Optional[Deadline] = None) -> Scene:
    """The design in an assembled configuration.

    `pose` either gives every pose parameter (drawn as is) or some of them (held as inputs
    for `assembly.assemble`; the `mode`-th assembly mode is shown). The assembly stops at
    the `deadline` (`OutOfTime` when nothing was assembled by then; `complete=False` when
    the modes may be incomplete).
    """
    if not mech.mobile_links:
        raise AssemblyError("no pose parameters (the base is the only link): nothing to draw")
    kcm = kcm or compile_kcm(mech)
    num = NumericKCM(kcm)
    delta = num.design_vector(design)
    names = list(kcm.pose.names)
    pose = dict(pose or {})
    complete = True
    if pose and set(pose) == set(names):
        u = np.array([pose[n] for n in names], float)
    else:
        a = assemble(num, design, inputs=pose or None, deadline=deadline)
        complete = a.complete
        u = _chosen_mode(a, mode, names)
    return pose_scene(kcm, u, delta, title or mech.name, complete=complete)


def _chosen_mode(a, mode: int, names) -> np.ndarray:
    """The pose of assembly mode `mode` (0-based), or why there is none."""
    held = ", ".join(f"{k}={v:g}" for k, v in a.inputs.items())
    if not a.modes:
        if not a.complete:
            raise OutOfTime("assembly", "the time budget ran out before the design was "
                            "assembled" + (f" with {held}" if held else ""))
        raise AssemblyError("the design does not assemble with " + held)
    if not 0 <= mode < len(a.modes):
        if not a.complete:
            raise OutOfTime("assembly", f"the time budget ran out with {len(a.modes)} "
                            f"assembly mode(s) found, not {mode + 1}")
        raise AssemblyError(f"assembly mode {mode + 1} does not exist: "
                            f"{len(a.modes)} found (1 … {len(a.modes)})")
    return np.array([a.modes[mode].pose[n] for n in names])


def singular_scene(kcm: KCM, u, delta, corank: int = 1, title: Optional[str] = None,
                   caption: Optional[str] = None, num: Optional[NumericKCM] = None) -> Scene:
    """A singular configuration (u, δ) with the self-stress of JF there (`corank` columns)."""
    num = num or NumericKCM(kcm)
    u = np.asarray(u, float)
    delta = np.asarray(delta, float)
    lam = self_stress(num, u, delta, corank)
    s = num.relative_sigma_min(u, delta)
    cap = (caption + "   " if caption else "") + f"σ_min/σ_max = {s:.1e}; arrows: self-stress"
    geo = Geometry(kcm)
    columns = tuple(tuple(reactions(num, u, delta, lam[:, k], geo)) for k in range(lam.shape[1]))
    return pose_scene(kcm, u, delta, title or kcm.mechanism.name, caption=cap,
                  stress=tuple(tuple(map(float, lam[:, k])) for k in range(lam.shape[1])),
                  reactions=columns, sigma_min=s)


class UnknownCondition(LookupError):
    """No condition of the analysis has the id asked for."""


def witness_scene_of(mech: Mechanism, analysis, condition_id: str, finished: bool = True,
                     kcm: Optional[KCM] = None) -> Scene:
    """The witness scene of the condition `condition_id` of `analysis` (`finished`: False
    when the analysis or its witness search ran out of time, so a condition or its witness
    may be missing for that reason: `OutOfTime` then, `UnknownCondition` otherwise)."""
    cond = next((c for c in analysis.conditions if c.id == condition_id), None)
    if cond is None:
        if not finished:
            raise OutOfTime("analysis", f"condition {condition_id} was not reached in the "
                                        "time budget")
        ids = [c.id for c in analysis.conditions]
        raise UnknownCondition(f"no condition {condition_id!r}; the conditions are "
                               + (", ".join(ids) or "none"))
    if (cond.witness is None or not cond.witness.found) and not finished:
        raise OutOfTime("witness", "the time budget ran out before the witness of "
                                   f"{condition_id} was found")
    return witness_scene(mech, cond, kcm=kcm)


def witness_scene(mech: Mechanism, condition, kcm: Optional[KCM] = None,
                  num: Optional[NumericKCM] = None, title: Optional[str] = None) -> Scene:
    """A condition's witness (its design and singular pose) with its self-stress."""
    kcm = kcm or compile_kcm(mech)
    num = num or NumericKCM(kcm)
    w = condition.witness
    if w is None or not w.found:
        raise ValueError(f"condition {condition.id} has no real witness to draw")
    delta = num.design_vector(w.design)
    u = np.array([float(w.pose[n]) for n in kcm.pose.names])
    auto = f"{mech.name}: {condition.id} (corank {condition.corank})"
    return singular_scene(kcm, u, delta, max(1, int(w.corank or condition.corank)),
                          title or auto, condition.compact or None, num=num)
