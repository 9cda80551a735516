"""A self-stress read as joint reactions.

The left null vector λ of JF (λᵀJF = 0) is a system of joint reactions in equilibrium on every
mobile link: the two rows of an R joint are the force at the joint, the second row of a P joint
a force perpendicular to the slide (its first row a couple, which moves that force's line of
action along the slide).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List

import numpy as np

from kcm_cli.kinematics.joints import kind_of
from kcm_cli.numeric.geometry import Geometry, slider_roles
from kcm_cli.numeric.lambdified import NumericKCM


def self_stress(num: NumericKCM, u: np.ndarray, delta: np.ndarray, k: int = 1) -> np.ndarray:
    """The left null vectors of JF at u (λᵀJF = 0): the last k left singular vectors,
    columns of a c × k array, each of unit length, sign fixed so its largest entry is > 0."""
    U, s, _ = np.linalg.svd(num.J(u, delta))
    lam = U[:, num.c - k:][:, ::-1]
    for j in range(lam.shape[1]):
        i = int(np.argmax(np.abs(lam[:, j])))
        if lam[i, j] < 0:
            lam[:, j] = -lam[:, j]
    return lam


@dataclass(frozen=True)
class Reaction:
    """A joint's share of the self-stress, as the wrench it puts on one of its links."""

    joint: str
    link: str  # the link the force acts on (the other link feels the opposite)
    point: np.ndarray  # a point on the force's line of action, near the joint
    force: np.ndarray  # (Fx, Fy)
    couple: float  # left-over moment (a pure couple when the force is ~0)


def reactions(num: NumericKCM, u, delta, lam: np.ndarray, geometry: Geometry
              ) -> List[Reaction]:
    """Read λ (λᵀJF = 0) joint by joint: the generalised force λ_jᵀ ∂F_j/∂(θ, x, y)_L on a
    link L of joint j is a force (x, y columns) and a moment about L's origin (θ column)."""
    mech = num.kcm.mechanism
    J = num.J(u, delta)
    pose = num.kcm.pose
    places = {p.name: p for p in geometry.places(u, delta)}
    out = []
    for j in mech.joints:
        r0, r1 = num.kcm.joint_rows(j.name)
        lj = lam[[r0, r1]]
        jp = places[j.name]
        if kind_of(j).slide_roles(j, mech.base) is not None:
            link, _, ref, _, _ = slider_roles(mech, jp)
        else:
            link, ref = j.plus, jp.p_plus
        if link == mech.base:  # the base has no columns: read the force on the other link
            link = j.other(link)
            ref = jp.p_minus if link == j.minus else jp.p_plus
        if link == mech.base:
            continue
        i = 3 * pose.links.index(link)
        th, fx, fy = lj @ J[[r0, r1], i:i + 3]
        F = np.array([fx, fy])
        origin = u[i + 1:i + 3]
        # Line of action: points Q with ((Q − origin) × F)_z = th; take the one nearest ref.
        n2 = F @ F
        if n2 > 1e-24:
            d = ref - origin
            m_ref = d[0] * F[1] - d[1] * F[0]
            shift = (th - m_ref) / n2
            Q = ref + shift * np.array([-F[1], F[0]])
            out.append(Reaction(j.name, link, Q, F, 0.0))
        else:
            out.append(Reaction(j.name, link, np.asarray(ref, float), F, float(th)))
    return out
