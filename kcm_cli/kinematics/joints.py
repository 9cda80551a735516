"""Joint kinds: what an R or a P joint brings to every stage, one class each.

As sympy.physics.mechanics' `PinJoint` and `PrismaticJoint` fill in one base class, each
kind here fills in `JointKind`:

- `rows`, `equations(joint, frames)`: its two constraint equations (Eq. 10 for R, Eq. 4 for
  P) and what each row says (the row labels of `kcm equations` and `kcm jacobian`);
- `fixes_angle`, `angle_branch(...)`: whether its equations fix the relative angle of its
  links up to π, and then that angle's two branches, which the reduction eliminates
  (Eqs. 12, 17); on a loaded loop such an angle is no extra pose condition;
- `element(joint, link)`: what it presents to a link in the statics of a self-stress: a
  centre (an R joint transmits no moment about it, so the force line passes through it)
  or a slide line (a P joint transmits no force along it, so the force line is
  perpendicular to it). `singular/statics.py` measures the arms between elements;
- `slide_roles(joint, base)`: for pictures, which link carries the block and which the
  guide (None for a joint without a slide);
- `base_input(joint, pose, base)`: its part in assembly, the pose parameter a user would
  turn when the joint sits on the base (an R joint's crank angle), or None.

Adding a joint kind: its value in `model.JointType` and in the schema (its `type` and the
keys it takes, which the loader checks), and one subclass here, registered in `KINDS`, that
implements every item above. Nothing downstream branches on R or P: the statics reads
elements, the reduction `fixes_angle`, assembly `base_input`, and pictures draw a joint
with slide roles as a block on its guide, any other as a pin.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import sympy

from kcm_cli.io.model import Joint, JointType
from kcm_cli.kinematics.pose import Frames, Pose, cross, trig_normal

Vec = Tuple[sympy.Expr, sympy.Expr]


@dataclass(frozen=True)
class Element:
    """What a joint presents to one of its links in the statics (in the link's frame): a
    centre `point`, or the slide line through `point` along `direction`."""

    point: Vec
    direction: Optional[Vec] = None

    @property
    def is_centre(self) -> bool:
        return self.direction is None


@dataclass(frozen=True)
class AngleBranch:
    """cos θ, sin θ of a link whose angle a joint fixes up to π, in the remaining pose
    variables and the branch sign ε = ±1, and the offset: θ = θ_other + offset + nπ."""

    cos_value: sympy.Expr
    sin_value: sympy.Expr
    offset: sympy.Expr


class JointKind:
    """The behaviour of one kind of 1-dof planar joint (module docstring)."""

    type: JointType
    rows: Tuple[str, str]  # what each of its two equations says
    fixes_angle: bool = False

    def equations(self, joint: Joint, frames: Frames) -> List[sympy.Expr]:
        raise NotImplementedError

    def element(self, joint: Joint, link: str) -> Element:
        raise NotImplementedError

    def angle_branch(self, joint: Joint, link: str, frames: Frames,
                     sign: sympy.Symbol) -> AngleBranch:
        raise NotImplementedError(f"a {self.type.value} joint fixes no angle")

    def slide_roles(self, joint: Joint, base: str) -> Optional[Tuple[str, str]]:
        return None

    def base_input(self, joint: Joint, pose: Pose, base: str) -> Optional[sympy.Symbol]:
        return None


class Revolute(JointKind):
    """R: the two links share a point (Eq. 10)."""

    type = JointType.R
    rows = ("x", "y")

    def equations(self, joint: Joint, frames: Frames) -> List[sympy.Expr]:
        """Eq. (10): A+ p+ + a+ − (A− p− + a−) = 0, x then y."""
        d = frames.place(joint.plus, joint.points[0]) - frames.place(joint.minus, joint.points[1])
        return [trig_normal(d[0]), trig_normal(d[1])]

    def element(self, joint: Joint, link: str) -> Element:
        return Element(joint.point_on(link))

    def base_input(self, joint: Joint, pose: Pose, base: str) -> Optional[sympy.Symbol]:
        """A crank: the angle of the link it joins to the base."""
        if base not in joint.links:
            return None
        return pose.theta(joint.other(base))


class Prismatic(JointKind):
    """P: the two links share a line (Eqs. 2–4)."""

    type = JointType.P
    rows = ("dir", "line")  # parallel directions; the point on the line
    fixes_angle = True

    def equations(self, joint: Joint, frames: Frames) -> List[sympy.Expr]:
        """Eq. (4): (A+ r+ × A− r−)_z = 0 and ([P+ − P−] × A− r−)_z = 0."""
        rp = frames.rotate(joint.plus, joint.directions[0])
        rm = frames.rotate(joint.minus, joint.directions[1])
        gap = frames.place(joint.plus, joint.points[0]) - frames.place(joint.minus, joint.points[1])
        return [trig_normal(cross(rp, rm)), trig_normal(cross(gap, rm))]

    def element(self, joint: Joint, link: str) -> Element:
        return Element(joint.point_on(link), joint.direction_on(link))

    def angle_branch(self, joint: Joint, link: str, frames: Frames,
                     sign: sympy.Symbol) -> AngleBranch:
        """Eq. (4), first row, solved for θ_link: A_link r_link = ε (|r_link|/|r_other|)
        A_other r_other, so cos θ and sin θ are explicit in the other link's angle."""
        other = joint.other(link)
        rv, ro = sympy.Matrix(joint.direction_on(link)), sympy.Matrix(joint.direction_on(other))
        w = frames.rotate(other, ro)
        norm = sympy.sqrt(sympy.expand(rv.dot(rv) * ro.dot(ro)))
        return AngleBranch(sympy.expand(sign * rv.dot(w) / norm),
                           sympy.expand(sign * cross(rv, w) / norm),
                           angle_between(cross(rv, ro), rv.dot(ro)))

    def slide_roles(self, joint: Joint, base: str) -> Optional[Tuple[str, str]]:
        """(block link, guide link): the guide is the base when the base takes part, else
        L− (the paper's frames put the line in M−, Fig. 1)."""
        if joint.plus == base:
            return joint.minus, joint.plus
        return joint.plus, joint.minus


KINDS: Dict[JointType, JointKind] = {k.type: k for k in (Revolute(), Prismatic())}


def kind_of(joint: Joint) -> JointKind:
    """The behaviour of `joint`'s kind."""
    return KINDS[joint.type]


# simplify() is exponential in the nesting of functions (sin(sin(...(a)))) and slow on long
# sums: only small, shallow arguments are simplified; anything else stays as written.
SIMPLIFY_OPS = 24
SIMPLIFY_NESTING = 2


def angle_between(y: sympy.Expr, x: sympy.Expr) -> sympy.Expr:
    """atan2(y, x), simplified when y and x are small (atan2(sin b, cos b) → b); as it is
    otherwise, so that no file can make the reduction run unbounded."""
    angle = sympy.atan2(y, x)
    if all(sympy.count_ops(e) <= SIMPLIFY_OPS and _nesting(e) <= SIMPLIFY_NESTING
           for e in (y, x)):
        return sympy.simplify(angle)
    return angle


def _nesting(e: sympy.Expr) -> int:
    """How deeply functions (sin, cos, ...) nest in `e`."""
    if e.is_Atom:
        return 0
    inner = max((_nesting(a) for a in e.args), default=0)
    return inner + 1 if isinstance(e, sympy.Function) else inner
