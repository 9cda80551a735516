"""The kinematic constraint map F of a mechanism (Eq. 5) and its Jacobian JF (Eq. 8).

Every joint contributes its kind's two equations (`joints.py`: Eq. 10 for R, Eq. 4 for P) on
the pose parameters of its links (`pose.py`), stacked in file order (Eqs. 11, 16).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import sympy

from kcm_cli.io.model import Mechanism
from kcm_cli.kinematics.joints import kind_of
from kcm_cli.kinematics.pose import Frames, Pose


@dataclass(frozen=True)
class KCM:
    """The compiled kinematic constraint map F (Eq. 5): c equations in p pose parameters."""

    mechanism: Mechanism
    pose: Pose
    equations: sympy.ImmutableMatrix  # c × 1, joints' equation pairs in file order
    rows: Tuple[Tuple[str, int], ...]  # (joint name, 0 or 1) for each row

    @property
    def c(self) -> int:
        return self.equations.shape[0]

    @property
    def p(self) -> int:
        return len(self.pose.symbols)

    def jacobian(self) -> sympy.ImmutableMatrix:
        """JF (Eq. 8): the c × p matrix of partial derivatives."""
        if not self.c or not self.p:  # no joints, or no mobile links: sympy refuses these
            return sympy.ImmutableMatrix(sympy.zeros(self.c, self.p))
        return sympy.ImmutableMatrix(self.equations.jacobian(self.pose.symbols))

    def joint_rows(self, name: str) -> Tuple[int, int]:
        i = [k for k, (jn, _) in enumerate(self.rows) if jn == name]
        return i[0], i[1]

    def row_label(self, i: int) -> str:
        """What row i says: its joint's kind names its two rows (R: x, y; P: dir, line)."""
        joint, k = self.rows[i]
        return kind_of(self.mechanism.joint(joint)).rows[k]

    def _repr_latex_(self) -> str:
        """The KCM as a column (Eq. 11), in a notebook (drawn by the reporters)."""
        from kcm_cli.report.notebook import kcm_latex

        return kcm_latex(self)


def compile_kcm(mech: Mechanism) -> KCM:
    r"""The KCM of a mechanism: every joint's two constraint equations, in file order.

    Parameters
    ----------
    mech : Mechanism
        A loaded mechanism (`load_mechanism`).

    Returns
    -------
    KCM
        The equations F (a c × 1 sympy `ImmutableMatrix`), the pose parameters and the
        joint of every row.

    Examples
    --------
    >>> from kcm_cli.io.loader import load_mechanism_text
    >>> crank = load_mechanism_text(
    ...     "name: crank\nparameters: {l: 1}\nlinks: [ground, arm]\nbase: ground\n"
    ...     "joints: [{type: R, links: [ground, arm], points: [[0, 0], [l, 0]]}]\n")
    >>> kcm = compile_kcm(crank)
    >>> kcm.c, kcm.p
    (2, 3)
    >>> list(kcm.equations)
    [-l*cos(theta_arm) - x_arm, -l*sin(theta_arm) - y_arm]
    """
    pose = Pose.of(mech)
    frames = Frames(mech, pose)
    eqs, rows = [], []
    for j in mech.joints:
        for k, e in enumerate(kind_of(j).equations(j, frames)):
            eqs.append(e)
            rows.append((j.name, k))
    return KCM(mech, pose, sympy.ImmutableMatrix(eqs), tuple(rows))
