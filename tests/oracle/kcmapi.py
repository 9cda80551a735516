"""The ONE place the oracle touches kcm: loading a mechanism file and compiling its KCM.

The oracle (`tests/oracle/oracle.py`) must stay independent of kcm's symbolic analysis
(singular, statics, supports, witness, check). It uses kcm only for what every user of kcm
shares: reading a mechanism file into a `Mechanism` and compiling the constraint equations
F (FORMAT.md). Those modules are being moved (see /work/plan/LAYOUT.md: kcm_cli.io.loader,
kcm_cli.kinematics.kcm, kcm_cli.numeric.lambdified), so the imports are tried from the new
public API first and fall back to today's module paths. Nothing else in the oracle imports
kcm_cli.

What the oracle needs is wrapped in `Model`: the parameters (name, value, assumptions), the
joints (name, type, plus/minus link, direction expressions), the mobile links, and the
symbolic equations with their pose and design symbols.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

try:  # the target layout (issue 8, part 5): a lazy public API
    from kcm_cli import compile_kcm, load_mechanism, load_mechanism_text  # type: ignore
except ImportError:  # today's paths
    from kcm_cli.kcm import compile_kcm  # type: ignore
    from kcm_cli.loader import load_mechanism, load_mechanism_text  # type: ignore

try:
    from kcm_cli.numeric.lambdified import NumericKCM  # type: ignore  # noqa: F401
except ImportError:
    try:
        from kcm_cli.numeric import NumericKCM  # type: ignore  # noqa: F401
    except ImportError:  # pragma: no cover - the oracle does not need it
        NumericKCM = None  # type: ignore


@dataclass(frozen=True)
class Param:
    name: str
    symbol: object  # sympy.Symbol
    value: Optional[float]
    positive: bool
    angle: bool


@dataclass(frozen=True)
class JointInfo:
    name: str
    type: str  # "R" or "P"
    plus: str
    minus: str
    points: tuple  # ((x+, y+), (x-, y-)) sympy expressions over the parameters
    directions: Optional[tuple]  # P only: ((rx+, ry+), (rx-, ry-))
    rows: Tuple[int, int]  # the joint's two rows in F


@dataclass(frozen=True)
class Model:
    """What the oracle knows about a mechanism: read from the file, compiled by kcm."""

    name: str
    source: str
    params: Tuple[Param, ...]
    base: str
    mobile_links: Tuple[str, ...]
    joints: Tuple[JointInfo, ...]
    equations: object  # sympy Matrix, c x 1, FORMAT.md's row order
    pose_symbols: tuple  # theta_L, x_L, y_L for each mobile link, in file order
    design_symbols: tuple
    kcm: object = None  # kcm's compiled KCM (opaque here: for `numeric_kcm` only)

    @property
    def c(self) -> int:
        return 2 * len(self.joints)

    @property
    def p(self) -> int:
        return 3 * len(self.mobile_links)

    @property
    def d(self) -> int:
        return len(self.params)

    def param(self, name: str) -> Param:
        for prm in self.params:
            if prm.name == name:
                return prm
        raise KeyError(name)

    def joint(self, name: str) -> JointInfo:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(name)


def _type_name(t) -> str:
    return getattr(t, "value", None) or getattr(t, "name", None) or str(t)


def model_of(mech) -> Model:
    """Wrap a kcm `Mechanism` (from `load_mechanism*`) and its compiled KCM."""
    kcm = compile_kcm(mech)
    params = tuple(Param(p.name, p.symbol, p.value, bool(p.positive), bool(p.angle))
                   for p in mech.parameters)
    rows = {}
    for k, (jn, _) in enumerate(kcm.rows):
        rows.setdefault(jn, []).append(k)
    joints = []
    for j in mech.joints:
        t = _type_name(j.type)
        t = "P" if t.upper().startswith("P") else "R"
        joints.append(JointInfo(j.name, t, j.plus, j.minus, tuple(j.points),
                                tuple(j.directions) if j.directions is not None else None,
                                tuple(rows[j.name])))
    mobile = tuple(l.name for l in mech.links if l.name != mech.base)
    return Model(mech.name, getattr(mech, "source", "<memory>"), params, mech.base, mobile,
                 tuple(joints), kcm.equations, tuple(kcm.pose.symbols),
                 tuple(p.symbol for p in mech.parameters), kcm)


def numeric_kcm(model: Model):
    """kcm's own numeric KCM (`NumericKCM`) of a model, to cross-check the oracle's
    independent lambdification of F and JF (tests only; the oracle never uses it)."""
    if NumericKCM is None:  # pragma: no cover
        raise RuntimeError("kcm_cli has no NumericKCM")
    return NumericKCM(model.kcm)


def load(path) -> Model:
    """The `Model` of the mechanism file at `path`."""
    return model_of(load_mechanism(path))


def load_text(text: str, filename: str = "<string>") -> Model:
    """The `Model` of mechanism YAML text."""
    return model_of(load_mechanism_text(text, filename))
