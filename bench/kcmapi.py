"""The one module of bench/ that imports kcm as a library.

Everything bench needs from kcm_cli is re-exported here, so that when the package moves
(kcm_cli.io, kcm_cli.kinematics, ...: docs/architecture.md) only this file changes:

    load_mechanism(path)  → Mechanism     (parameters: name, symbol, positive, angle)
    compile_kcm(mech)     → KCM           (equations, pose.symbols, pose.theta(link))
    reduce_kcm(kcm)       → Reduction     (equations, variables, signs, branches)
    build_graph(mech)     → MechanismGraph (loops: joints, links)

plus the few readings of kcm's objects that bench makes (`is_angle`, `loop_mechanism`,
`branch_rule`). The public API (`from kcm_cli import ...`) is tried first, today's module
paths second. Only worker-side code imports this (it imports sympy).
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:  # this checkout's kcm_cli, whatever else is installed
    sys.path.insert(0, str(ROOT))

try:
    from kcm_cli import build_graph, compile_kcm, load_mechanism, reduce_kcm
except ImportError:  # before the public API
    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.kinematics.graph import build_graph
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.kinematics.reduction import reduce_kcm

__all__ = ["load_mechanism", "compile_kcm", "reduce_kcm", "build_graph", "is_angle",
           "angle_owner", "loop_mechanism", "branch_rule"]

_ANGLE = "theta_"  # FORMAT.md: a link L's pose is theta_L, x_L, y_L


def is_angle(symbol) -> bool:
    """Is this pose variable a link's angle θ (as opposed to a translation x, y)?"""
    return symbol.name.startswith(_ANGLE)


def angle_owner(symbol) -> str:
    """The link whose angle `symbol` is (for naming c_L = cos θ_L, s_L = sin θ_L)."""
    return symbol.name[len(_ANGLE):]


def loop_mechanism(mech, index: int = 0):
    """The mechanism made of the joints and links of loop `index` of the graph's basis."""
    loop = build_graph(mech).loops[index]
    return dataclasses.replace(
        mech, links=tuple(l for l in mech.links if l.name in loop.links),
        joints=tuple(j for j in mech.joints if j.name in loop.joints))


def branch_rule(kcm, branch, sign):
    """{cos θ, sin θ of the branch's link: their values on the branch with ε = sign}."""
    import sympy

    theta = kcm.pose.theta(branch.link)
    return {sympy.cos(theta): branch.cos_value.subs(branch.sign, sign),
            sympy.sin(theta): branch.sin_value.subs(branch.sign, sign)}
