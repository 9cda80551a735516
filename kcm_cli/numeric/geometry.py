"""World coordinates of a configuration: where every joint point and slide direction is.

`Geometry` lambdifies, once per KCM, the points P± = A± p± + a± (Eq. 1) and the slide
directions A± r± of every joint, so that pictures and the self-stress reading place things
exactly where the KCM's equations put them.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np
import sympy

from kcm_cli.io.model import JointType, Mechanism
from kcm_cli.kinematics.joints import kind_of
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.kinematics.pose import Frames


@dataclass(frozen=True)
class JointPlace:
    name: str
    type: JointType
    plus: str
    minus: str
    p_plus: np.ndarray  # P+ in R
    p_minus: np.ndarray  # P− in R
    d_plus: Optional[np.ndarray] = None  # A+ r+ (P joints)
    d_minus: Optional[np.ndarray] = None


class Geometry:
    """World coordinates (frame R) of every joint point and slide direction at a pose."""

    def __init__(self, kcm: KCM):
        self.kcm = kcm
        mech = kcm.mechanism
        frames = Frames(mech, kcm.pose)
        exprs = []
        for j in mech.joints:
            exprs += list(frames.place(j.plus, j.points[0]))
            exprs += list(frames.place(j.minus, j.points[1]))
            if j.directions is not None:  # a slide (P joint)
                exprs += list(frames.rotate(j.plus, j.directions[0]))
                exprs += list(frames.rotate(j.minus, j.directions[1]))
        args = (sympy.Matrix(kcm.pose.symbols), sympy.Matrix(mech.design_symbols))
        self._f = sympy.lambdify(args, sympy.Matrix(exprs), modules="numpy")

    def places(self, u, delta) -> List[JointPlace]:
        v = np.asarray(self._f(np.asarray(u, float), np.asarray(delta, float)),
                       dtype=float).reshape(-1)
        out, k = [], 0
        for j in self.kcm.mechanism.joints:
            pp, pm = v[k:k + 2], v[k + 2:k + 4]
            k += 4
            dp = dm = None
            if j.directions is not None:  # a slide (P joint)
                dp, dm = v[k:k + 2], v[k + 2:k + 4]
                k += 4
            out.append(JointPlace(j.name, j.type, j.plus, j.minus, pp, pm, dp, dm))
        return out


def slider_roles(mech: Mechanism, jp: JointPlace) -> Tuple[str, str, np.ndarray, np.ndarray, np.ndarray]:
    """(block link, guide link, block point, guide point, unit slide direction) of a P joint.

    Which link is the block and which the guide is the joint kind's choice
    (`joints.Prismatic.slide_roles`); the block sits at its own point, on the line.
    """
    joint = mech.joint(jp.name)
    block, guide = kind_of(joint).slide_roles(joint, mech.base)
    if block == jp.plus:
        pb, pg, w = jp.p_plus, jp.p_minus, jp.d_minus
    else:
        pb, pg, w = jp.p_minus, jp.p_plus, jp.d_plus
    w = w / max(np.linalg.norm(w), 1e-300)
    return block, guide, pb, pg, w
