"""A Jacobian at one point: rank, corank and singular values (`kcm jacobian --at`).

The matrix that is evaluated is the printed sympy matrix itself (numbers substituted
exactly, then floated), so what `--at` reports is about what the other formats show.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Sequence, Tuple

import sympy

from kcm_cli.io.design import resolve_design
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.kinematics.reduction import Reduction
from kcm_cli.numeric import rank
from kcm_cli.numeric.rank import RTOL


@dataclass(frozen=True)
class Evaluation:
    """The Jacobian (full JF of Eq. 8 or the reduced matrix) evaluated at one point."""

    at: Dict[str, float]  # every column variable (and branch sign) used, in column order
    design: Dict[str, float]  # every design parameter used, in file order
    rows: int
    cols: int
    rank: int
    singular_values: Tuple[float, ...]  # descending, min(rows, cols) of them
    residual: float  # max |F| at the full configuration: ~0 when it is on the C-space
    rtol: float = RTOL

    @property
    def corank(self) -> int:
        """Rank deficiency of the rows (the cokernel dimension of Sec. 3)."""
        return self.rows - self.rank


def _numbers(matrix: sympy.MatrixBase, sub: Dict) -> "list":
    m = sympy.Matrix(matrix).xreplace(sub).evalf()
    rows = []
    for i in range(m.shape[0]):
        row = []
        for j in range(m.shape[1]):
            e = m[i, j]
            if e.free_symbols:
                raise ValueError("no value for " + ", ".join(sorted(s.name for s in e.free_symbols)))
            row.append(float(e))
        rows.append(row)
    return rows


def _svd(rows: Sequence[Sequence[float]], r: int, c: int):
    """The singular values of the r × c matrix `rows`, and its rank (`numeric.rank`)."""
    s = rank.singular_values(rows) if r and c else ()
    return tuple(float(x) for x in s), rank.rank_of(s)


def _residual(kcm: KCM, sub: Dict) -> float:
    values = [abs(v) for row in _numbers(kcm.equations, sub) for v in row]
    return max(values) if values else 0.0


def _design_sub(kcm: KCM, design: Mapping[str, float]) -> Dict:
    return {p.symbol: sympy.Float(design[p.name]) for p in kcm.mechanism.parameters}


def evaluate_jacobian(kcm: KCM, values: Mapping[str, float],
                      design: Optional[Mapping[str, float]] = None) -> Evaluation:
    """JF (Eq. 8) at the pose `values` (names; those not given are 0)."""
    names = kcm.pose.names
    unknown = [n for n in values if n not in names]
    if unknown:
        raise ValueError(f"unknown pose parameter {unknown[0]!r} (pose parameters: "
                         + ", ".join(names) + ")")
    d = dict(resolve_design(kcm.mechanism, design))
    at = {n: float(values.get(n, 0.0)) for n in names}
    _check_finite(at)
    sub = _design_sub(kcm, d)
    sub.update({s: sympy.Float(at[s.name]) for s in kcm.pose.symbols})
    rows = _numbers(kcm.jacobian(), sub)
    s, rank = _svd(rows, kcm.c, kcm.p)
    return Evaluation(at, d, kcm.c, kcm.p, rank, s, _residual(kcm, sub))


def evaluate_reduced(red: Reduction, values: Mapping[str, float],
                     design: Optional[Mapping[str, float]] = None) -> Evaluation:
    """The reduced Jacobian at `values` of its variables (0 if not given) and branch signs
    (+1 if not given); the residual is that of the full configuration it extends to."""
    kcm = red.kcm
    var_names = [v.name for v in red.variables]
    sign_names = [s.name for s in red.signs]
    for n in values:
        if n in var_names or n in sign_names:
            continue
        eliminated = {pv.variable.name: pv.joint for pv in red.pivots}
        eliminated.update({kcm.pose.theta(b.link).name: b.joint for b in red.branches})
        allowed = ", ".join(var_names + sign_names) or "none"
        if n in eliminated:
            raise ValueError(f"{n} was eliminated by the reduction (joint {eliminated[n]}); "
                             f"give only {allowed}")
        raise ValueError(f"unknown variable {n!r} of the reduced Jacobian (variables: {allowed})")
    for n in sign_names:
        if n in values and float(values[n]) not in (1.0, -1.0):
            raise ValueError(f"{n} is a branch sign: give +1 or -1, not {values[n]:g}")
    d = dict(resolve_design(kcm.mechanism, design))
    at = {n: float(values.get(n, 0.0)) for n in var_names}
    at.update({n: float(values.get(n, 1.0)) for n in sign_names})
    _check_finite(at)
    sub = _design_sub(kcm, d)
    sub.update({v: sympy.Float(at[v.name]) for v in red.variables})
    sub.update({s: sympy.Integer(int(at[s.name])) for s in red.signs})
    matrix = red.jacobian()
    rows = _numbers(matrix, sub)
    s, rank = _svd(rows, matrix.shape[0], matrix.shape[1])
    full = red.full_point(sub)
    return Evaluation(at, d, matrix.shape[0], matrix.shape[1], rank, s, _residual(kcm, full))


def _check_finite(at: Mapping[str, float]) -> None:
    for k, v in at.items():
        if not math.isfinite(v):
            raise ValueError(f"{k} = {v} is not a finite number")
