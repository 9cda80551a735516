"""Result objects of the singularity analysis, read by reporters, `kcm check` and witnesses.

(Over 400 lines: the whole data model of a condition — its compact parts, qualifiers,
regions and pose relations — is in one place, so that a reader finds every shape here.)

The data model
--------------
An `Analysis` holds `Condition`s. Each is one component of the singular set Σ of the KCM on
the C-space (Eq. 9) together with the designs for which the component exists (its
Grashof-type condition, Eqs. 14, 19, 20). A condition says

- *where* the component lies, in `pose_relations`: `AngleRelation` (θ_L ≡ θ_M + offset
  mod π, Eq. 13), `SlideAtExtreme` (Eq. 18), and for several loops at once
  `StraightChain`, `LinesMeet`, `ForcesBalance`, or the raw self-stress system
  (`JointsHold`, `StressBalances`);
- *for which designs*, twice:
  - to compute with: `factors` (the design is on the condition when any one vanishes),
    `all_of` (equations that hold together), `system` (implicit: some values of its
    unknowns solve every equation), and `dropped` (factors the assumptions rule out);
  - to read: `compact_form`, a `Compact` whose `parts` hold together (`SignedSum`
    ρ_0 ± ρ_1 ± … = 0, `Vanishes` e = 0, `EveryDesign`, `Implicit`, `DoubleRoot` — a
    platform's forward-kinematics polynomial has a double real root, decided from its
    coefficients: neither `factors` nor a `system`) and whose `where`
    qualifiers restrict where it is realised (`RestAssembles`);
  - where it is realised: `regions`, one `Region` per branch (sign choice) of a factor,
    whose parts (`Closes`: polygon inequalities of an unloaded chain, or a `System`) must
    hold in the configuration that branch fixes.

Relations hold mathematics (sympy expressions, link and joint names), never pre-written
sentences to be parsed again. `text()` is each one's plain form, in sympy's `sstr` syntax
with the file's names: what JSON carries (`compact`, `pose_conditions`) and `sympify` reads
back. Every other form (LaTeX) is written by `kcm_cli.report` from the fields.

How the model grows
-------------------
- Closure regions of the unloaded rest of a mechanism (the rest must still assemble in the
  support's singular configuration) are `regions` (`singular/regions.py`): polygon
  inequalities "lower ≤ distance ≤ upper" with expressions in the design, or a `System`
  when no explicit form is known; `check` reads them next to the factors.
- Explicit closed forms (resultants, the 3-PRR's A² + B² − C²) are `factors` whose compact
  part is a `Vanishes`; a platform's double assembly is a `DoubleRoot` (P's coefficients;
  its discriminant only within the size budget); what stays implicit is a `system` whose
  compact part is an `Implicit` listing its pose relations.
- Corank κ ≥ 2 from any set of supports is one condition with `corank` κ, `all_of` the
  supports' equations and a `compact_form` whose parts are theirs, joined.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple, Union

import sympy

from kcm_cli.io.model import pose_names
from kcm_cli.io.printing import sstr


def _plus(e: sympy.Expr) -> str:
    """' + e' or ' - |e|' after another term; '' for 0."""
    if e == 0:
        return ""
    s = sstr(e)
    return f" - {s[1:]}" if s.startswith("-") else f" + {s}"


def _term(e: sympy.Expr) -> str:
    s = sstr(e)
    return f"({s})" if isinstance(e, sympy.Add) else s


# ------------------------------------------------------------------ design side, compactly


@dataclass(frozen=True)
class SignedSum:
    """ρ_0 ± ρ_1 ± … ± ρ_m = rhs (Eqs. 14, 19): all 2^m sign choices at once.

    `terms` are the arms in the order they are read (the declaration order of their
    parameters), each up to sign, none zero; a term may hold square roots."""

    terms: Tuple[sympy.Expr, ...]
    rhs: sympy.Expr = sympy.Integer(0)

    def lhs_text(self) -> str:
        return " ± ".join(_term(t) for t in self.terms) if self.terms else "0"

    def text(self) -> str:
        return f"{self.lhs_text()} = {sstr(self.rhs)}"


@dataclass(frozen=True)
class Vanishes:
    """expr = 0, one equation on the design (an all-P loop's closure, a compatibility)."""

    expr: sympy.Expr

    def text(self) -> str:
        return f"{sstr(self.expr)} = 0"


@dataclass(frozen=True)
class EveryDesign:
    """Every design of the family is on the condition (a factor vanishes identically)."""

    def text(self) -> str:
        return "every design"


@dataclass(frozen=True)
class Implicit:
    """No explicit form: the design is on the condition when poses satisfying
    `relations` exist (the condition's `system` states them as equations)."""

    relations: Tuple["PoseRelation", ...]

    def text(self) -> str:
        return "implicit: " + "; ".join(r.text() for r in self.relations)


@dataclass(frozen=True)
class RestAssembles:
    """A qualifier: the links `rest`, off the support, must assemble as well: implicitly
    (in the condition's `system`), or, when `closes` is given, where the condition's
    `regions` say (`closes` names the unloaded chains whose closure they state)."""

    rest: Tuple[str, ...]
    closes: Tuple[str, ...] = ()

    def text(self) -> str:
        if self.closes:
            return "where " + " and ".join(self.closes) + " can close (see region)"
        return "and the rest assembles (implicit)"


@dataclass(frozen=True)
class Closes:
    """A part of a region: the unloaded chain of the rest through `joints` (its ends on the
    loaded part, or on the base) closes in the support's singular configuration.

    The chain's links have the arms `arms`; `span` is the distance, in that configuration,
    of the chain's two end points (an explicit expression in the design). They close iff
    the polygon of sides `arms` + (`span`,) exists: every side at most the sum of the
    others (|l − l′| ≤ span ≤ l + l′ for a dyad). With one arm the polygon degenerates to
    the equation span = l, with none to span = 0 (an extra equation on the design)."""

    joints: Tuple[str, ...]
    arms: Tuple[sympy.Expr, ...]
    span: sympy.Expr

    @property
    def equation(self) -> Optional[sympy.Expr]:
        """span − l (one arm) or span (none): must vanish; None for a true polygon."""
        if len(self.arms) >= 2:
            return None
        return self.span - (self.arms[0] if self.arms else 0)

    def inequalities(self) -> Tuple[sympy.Expr, ...]:
        """Expressions that are all ≥ 0 exactly when the chain closes (none when
        `equation` is not None): Σ others − side, for every side."""
        if len(self.arms) < 2:
            return ()
        sides = (self.span,) + tuple(self.arms)
        total = sympy.Add(*sides)
        return tuple(total - 2 * side for side in sides)

    def text(self) -> str:
        chain = "–".join(self.joints)
        d = sstr(self.span)
        if not self.arms:
            return f"the joint {chain} closes: {d} = 0"
        if len(self.arms) == 1:
            return f"the link {chain} reaches: {d} = {sstr(self.arms[0])}"
        if len(self.arms) == 2:
            a, b = (sstr(x) for x in self.arms)
            return f"the dyad {chain} can close: |{a} - {b}| <= {d} <= {a} + {b}"
        sides = ", ".join([d] + [sstr(x) for x in self.arms])
        return (f"the chain {chain} can close: 2*max({sides}) <= "
                f"{sstr(sympy.Add(self.span, *self.arms))}")


@dataclass(frozen=True)
class Region:
    """Where one branch of a condition is realised (the closure of the unloaded rest).

    `branch` is the signed sum ρ_0 ± … with one choice of signs (it vanishes on the
    design); `factor` the reported factor it belongs to (the same up to sign, or, for arms
    with square roots, the product over their signs that contains it). In the singular
    configuration this branch fixes, every one of `parts` must hold: `Closes` (explicit
    polygon inequalities or equations) or a `System` (implicit: the rest's closure
    equations in the unknowns of what stays free)."""

    branch: sympy.Expr
    factor: Optional[sympy.Expr]
    parts: Tuple[Union[Closes, "System"], ...]

    def text(self) -> str:
        return "; ".join(p.text() if isinstance(p, Closes) else
                         f"the rest assembles (implicit, {len(p.unknowns)} unknowns)"
                         for p in self.parts)


@dataclass(frozen=True)
class Let:
    """An abbreviation in a compact form: `symbol` stands for `value`, any of its signs
    (s1 = l1 ± l2: the length of a straight chain)."""

    symbol: sympy.Symbol
    value: SignedSum
    either_sign: bool = False  # the first term's sign too (a platform's line leg: ±l1)

    def text(self) -> str:
        v = self.value.lhs_text()
        if self.either_sign:
            v = f"±{v}" if len(self.value.terms) == 1 else f"±({v})"
        return f"{self.symbol} = {v}"


@dataclass(frozen=True)
class PlatformLeg:
    """One leg of a platform at its extreme, in the base frame (`singular/platforms.py`):
    q = (x, y) + R(θ) `point` the platform joint; "distance": |q − `anchor`| = `length`;
    "line": `normal` · (q − `anchor`) = `length` (`normal` the guide's unit normal).
    `length` is the condition's `Let` symbol of this leg.

    A platform on a moving reference body (after a two-force step, Stephenson II): the
    same, in the reference body's frame, θ the angle relative to it.

    "pair" (two bodies each pinned to the base, held by two bars: Stephenson I): the bar
    joins P on body 1 (angle θ, the condition's `angle`) to Q on body 2; `anchor` = a1 − a2
    (the base's pin of body 1 minus that of body 2), `point` = P − q1 (body 1's frame, q1 its
    pin), `other` = Q − q2 (body 2's frame): |anchor + R(θ) point − R(θ2) other| = `length`,
    θ2 eliminated (`singular/platforms.py`, `pair_equation`)."""

    kind: str
    anchor: Tuple[sympy.Expr, sympy.Expr]
    point: Tuple[sympy.Expr, sympy.Expr]
    normal: Optional[Tuple[sympy.Expr, sympy.Expr]]
    length: sympy.Symbol
    other: Optional[Tuple[sympy.Expr, sympy.Expr]] = None

    def numbers(self) -> Tuple[sympy.Expr, ...]:
        """The six expressions `kcm check` evaluates: anchor, point, normal (or other)."""
        return (*self.anchor, *self.point, *(self.normal or self.other or (0, 0)))


@dataclass(frozen=True)
class DoubleRoot:
    """P(t) has a double real root: the forward-kinematics polynomial of a platform held by
    its three legs at their extreme lengths (`singular/platforms.py`), t = tan(φ/2) with φ
    the pose angle `angle`; φ = π is t = ∞ (P's degree drops there). The same shape
    after the two-force steps of `singular/elimination.py`: a body on three bars to a
    moving reference (`relative_to` that body's angle: `angle` is then relative to it), or
    two bodies pinned to the base and held by two bars (legs of kind "pair", P of degree
    ≤ 8 in tan(θ/2), θ the first body's angle).

    `coefficients` are P's, constant first, in the design and the legs' lengths (the
    condition's `Let` symbols: every sign choice of them is one branch); `poly` is P. `discriminant` is discriminant_t P when it fits the size
    budget (`factors.EXPAND_BUDGET`), else None: the condition is then stated by P alone
    and `kcm check` decides it from P's real roots."""

    coefficients: Tuple[sympy.Expr, ...]
    variable: sympy.Symbol
    angle: str
    discriminant: Optional[sympy.Expr] = None
    # The platform's position at a root, (x_num, y_num, den): x = x_num / den, y = y_num /
    # den, expressions in cos and sin of the pose angle, the design and the legs' lengths
    # (Cramer's rule); read by `kcm check` to seed its verification.
    position: Optional[Tuple[sympy.Expr, sympy.Expr, sympy.Expr]] = field(default=None,
                                                                          compare=False)
    # The legs P comes from (its coefficients are their elimination): `kcm check` evaluates
    # the same polynomial from them, as numbers, fast.
    legs: Tuple[PlatformLeg, ...] = field(default=(), compare=False)
    # The reference body's pose angle when `angle` is relative to it (else None); then
    # `position` is in the reference body's frame, in c_phi, s_phi (cos, sin of `angle`).
    relative_to: Optional[str] = field(default=None, compare=False)
    # How the reference body sits (a two-force step: pinned to the base at `pin_base`, its
    # point `pin_ref`, the leg `leg`'s platform joint on the line from the pin through the
    # base point `toward`, at the signed distance of that leg's length): (pin_base,
    # pin_ref, toward, leg); read by `kcm check` to seed its verification.
    pivot: Optional[Tuple] = field(default=None, compare=False)

    @property
    def poly(self) -> sympy.Expr:
        return sympy.Add(*[c * self.variable ** k for k, c in enumerate(self.coefficients)])

    @property
    def degree(self) -> int:
        return len(self.coefficients) - 1

    def text(self) -> str:
        t = self.variable.name
        return (f"P({t}) has a double real root ({t} = tan({self.angle}/2), discriminant_{t} P"
                f" = 0; P of degree {self.degree}, its coefficients in the condition)")


Part = Union[SignedSum, Vanishes, EveryDesign, Implicit, DoubleRoot]


@dataclass(frozen=True)
class Compact:
    """The design side of a condition in its shortest exact form.

    Every one of `parts` holds ("A and B"); `where` qualifies where that is realised
    ("…, and the rest assembles (implicit)")."""

    parts: Tuple[Part, ...]
    where: Tuple[RestAssembles, ...] = ()
    let: Tuple[Let, ...] = ()

    def text(self) -> str:
        return (" and ".join(p.text() for p in self.parts)
                + (", with " + ", ".join(x.text() for x in self.let) if self.let else "")
                + "".join(", " + w.text() for w in self.where))


# ------------------------------------------------------------------------ the pose side


@dataclass(frozen=True)
class AngleRelation:
    """θ_link = θ_other + offset + n·π, n an integer (Eq. 13); `other` None: the base.

    `index` numbers the integers n_1, n_2, … within one loop."""

    link: str
    other: Optional[str]
    offset: sympy.Expr
    index: int
    period: sympy.Expr = sympy.pi

    def text(self) -> str:
        lhs = pose_names(self.link)[0]
        n = f"n{self.index}*{sstr(self.period)}"
        if self.other is None:  # an offset of 0 is not written ("theta = n3*pi")
            return f"{lhs} = {n}" if self.offset == 0 else f"{lhs} = {sstr(self.offset)} + {n}"
        return f"{lhs} = {pose_names(self.other)[0]}{_plus(self.offset)} + {n}"


@dataclass(frozen=True)
class SlideAtExtreme:
    """A P joint at an extreme of its stroke: the R centres `centres` on both sides of its
    slide face each other across it, expr = 0 (Eq. 18)."""

    joint: str
    centres: Tuple[str, str]
    expr: sympy.Expr

    def text(self) -> str:
        return (f"{sstr(self.expr)} = 0   ({self.joint} at its extreme: "
                f"{self.centres[0]} and {self.centres[1]} face each other across the slide)")


@dataclass(frozen=True)
class StraightChain:
    """A loaded chain between two R centres is straight: the distance of its end centres
    |ends[0] ends[1]| is ± its arms, `length` (a strut)."""

    joints: Tuple[str, ...]
    ends: Tuple[str, str]
    length: SignedSum

    def text(self) -> str:
        return (f"chain {'-'.join(self.joints)} straight: |{self.ends[0]} {self.ends[1]}| = "
                + self.length.lhs_text())


@dataclass(frozen=True)
class ThroughPin(StraightChain):
    """A two-force step: the line of the chain `joints[:-1]` runs through the pin
    `joints[-1]`, and |ends[0] ends[1]| (chain end to pin) is ± `length`."""

    def text(self) -> str:
        return (f"the line of chain {'-'.join(self.joints[:-1])} through {self.joints[-1]}: "
                f"|{self.ends[0]} {self.ends[1]}| = " + self.length.lhs_text())


@dataclass(frozen=True)
class LegAtExtreme:
    """A platform's leg at its extreme (`singular/platforms.py`): `kind` "distance", the
    platform joint `ends[1]` at distance `length` from the base joint `ends[0]`'s centre;
    or "line", the platform joint at signed distance `length` from the guide of the base
    joint `ends[0]` (the rod perpendicular to it)."""

    joints: Tuple[str, ...]
    ends: Tuple[str, str]
    kind: str
    length: SignedSum

    def text(self) -> str:
        leg = "-".join(self.joints)
        if self.kind == "line":
            return (f"leg {leg} at its extreme: {self.ends[1]} at distance "
                    f"{self.length.lhs_text()} from the guide of {self.ends[0]} (the rod "
                    "perpendicular to it)")
        return (f"leg {leg} at its extreme: |{self.ends[0]} {self.ends[1]}| = "
                + self.length.lhs_text())


@dataclass(frozen=True)
class LinesMeet:
    """The force lines of three straight chains on one link meet in a point (or are
    parallel): three forces in equilibrium."""

    chains: Tuple[Tuple[str, ...], ...]

    def text(self) -> str:
        return ("the lines of the chains " + ", ".join("-".join(c) for c in self.chains)
                + " meet in one point (or are parallel)")


@dataclass(frozen=True)
class ForcesBalance:
    """The straight chains' forces μ_i (μ_0 = 1, all non-zero) balance every branching
    link; `multipliers` are the unknown μ_1, …"""

    multipliers: Tuple[sympy.Symbol, ...]

    def text(self) -> str:
        return "the chains' forces mu_i (mu_0 = 1, all non-zero) balance every branching link"


@dataclass(frozen=True)
class MomentsBalance:
    """Bodies each turning about one pin (`pins`) balanced by the straight chains' forces:
    the chains' moments about the pins, a square matrix, are singular (its determinant
    vanishes), so non-zero chain forces balance every body."""

    pins: Tuple[str, ...]

    def text(self) -> str:
        return ("the chains' moments about " + ", ".join(self.pins)
                + " balance (their determinant vanishes)")


@dataclass(frozen=True)
class JointsHold:
    """The constraint equations of `joints` hold (F = 0 on them)."""

    joints: Tuple[str, ...]

    def text(self) -> str:
        return "constraint equations of the joints"


@dataclass(frozen=True)
class StressBalances:
    """A self-stress λ on the support: λᵀ JF = 0 on the loaded links, |λ| = 1."""

    multipliers: Tuple[sympy.Symbol, ...]

    def text(self) -> str:
        return "lambda^T JF = 0 on the loaded links, |lambda| = 1"


PoseRelation = Union[AngleRelation, SlideAtExtreme, StraightChain, ThroughPin, LegAtExtreme,
                     LinesMeet, ForcesBalance, MomentsBalance, JointsHold, StressBalances]


# ----------------------------------------------------------------------- the results


@dataclass(frozen=True)
class Witness:
    """A numerical check of a condition: a design on it and a singular configuration.

    `design` and `pose` map names to values; `residual` is max |F| there, `sigma_min` the
    smallest singular value of JF relative to the largest, `corank` the numerical corank;
    `factor` is the factor the design lies on (if any); `found` is False when the search
    found none (the other fields are then empty or NaN)."""

    design: Dict[str, float]
    pose: Dict[str, float]
    residual: float
    sigma_min: float
    corank: int
    factor: Optional[str] = None
    found: bool = True


@dataclass(frozen=True)
class System:
    """An implicit condition: the design is on it when some values of `unknowns` solve
    every one of `equations` (`system` in docs/json.md); `reason` says why no explicit form."""

    equations: Tuple[sympy.Expr, ...]
    unknowns: Tuple[sympy.Symbol, ...]
    reason: str


def _keyword_only(cls):
    """Refuse positional arguments: a condition has many fields of alike types."""
    init = cls.__init__

    @functools.wraps(init)
    def __init__(self, **fields):
        init(self, **fields)

    cls.__init__ = __init__
    return cls


@_keyword_only
@dataclass(frozen=True)
class Condition:
    """One component of Σ and the designs that realise it (see the module docstring).

    Built with keyword arguments only.

    Attributes
    ----------
    id : str
        A stable name: ``loop-J0-J1-J2-J3`` (one loop), ``support-…`` (several loops),
        ``corank2-…+…`` (loops loaded at once).
    corank : int
        κ, the dimension of the cokernel of JF on the component (Eq. 9).
    codimension : int
        Of the component in the C-space of the whole design family.
    compact_form : Compact
        The design side, compactly; `compact` is its text.
    support : tuple of str
        The joints carrying the self-stress, in file order.
    loops : tuple of tuple of str
        The loops (their joints, in walking order) of the support.
    factors : tuple of sympy.Expr
        The design is on the condition when any one of them vanishes.
    all_of : tuple of sympy.Expr or None
        Equations that must hold together (codimension ≥ 2); then `factors` is empty.
    system : System or None
        An implicit condition, when the pose parameters were not eliminated.
    dropped : tuple of (sympy.Expr, str)
        Factors that cannot vanish, each with the reason (the declared assumptions).
    pose_relations : tuple of PoseRelation
        Where the component lies (Eqs. 13, 18); `pose_conditions` are their texts.
    reading : str
        The geometry in one sentence.
    notes : tuple of str
        What else holds (open conditions, sign rules).
    regions : tuple of Region
        Where each factor is realised when the support leaves part of the mechanism
        unloaded: a factor with regions holds on a singular design only where one of its
        regions (one per branch) holds; a factor without is not restricted.
    witness : Witness or None
        Attached by `kcm_cli.numeric.witness` on request; not compared.
    """

    id: str
    corank: int
    codimension: int
    compact_form: Compact
    support: Tuple[str, ...] = ()
    loops: Tuple[Tuple[str, ...], ...] = ()
    factors: Tuple[sympy.Expr, ...] = ()
    all_of: Optional[Tuple[sympy.Expr, ...]] = None
    system: Optional[System] = None
    dropped: Tuple[Tuple[sympy.Expr, str], ...] = ()
    pose_relations: Tuple[PoseRelation, ...] = ()
    reading: str = ""
    notes: Tuple[str, ...] = ()
    regions: Tuple[Region, ...] = ()
    witness: Optional[Witness] = field(default=None, compare=False)

    @property
    def compact(self) -> str:
        """The design side in one line, e.g. ``d0 ± l1 ± l2 ± d3 = 0``."""
        return self.compact_form.text()

    @property
    def pose_conditions(self) -> Tuple[str, ...]:
        """The pose relations in words and formulas, e.g. ``theta_link1 = theta_link2 +
        n1*pi``."""
        return tuple(r.text() for r in self.pose_relations)

    def _repr_latex_(self) -> str:
        """The compact design side, in a notebook (drawn by the reporters)."""
        from kcm_cli.report.notebook import condition_latex

        return condition_latex(self)


@dataclass(frozen=True)
class Analysis:
    """Every condition found for a mechanism family.

    `parameters` are the design parameters in declaration order; `links` the mobile
    links in file order (the pose's blocks, whose θ, x, y the relations name); `complete`
    is False when the time budget ran out (exit status 3)."""

    mechanism: str
    parameters: Tuple[str, ...]
    conditions: Tuple[Condition, ...]
    notes: Tuple[str, ...] = ()
    complete: bool = True
    links: Tuple[str, ...] = ()

    def _repr_html_(self) -> str:
        """A table of the conditions, in a notebook (drawn by the reporters)."""
        from kcm_cli.report.notebook import analysis_html

        return analysis_html(self)

    def _repr_latex_(self) -> str:
        from kcm_cli.report.notebook import analysis_latex

        return analysis_latex(self)
