"""Numbers for the KCM: F and JF as fast numpy functions of (pose, design).

Everything numerical in kcm (witnesses, assembly, checks, C-space tracing) goes through
`NumericKCM`, so the matrices that are evaluated are exactly the ones that are printed.
"""
from __future__ import annotations

from typing import Dict, Optional, Sequence

import numpy as np
import sympy

from kcm_cli.io.design import resolve_design
from kcm_cli.kinematics.kcm import KCM
from kcm_cli.numeric import rank


class NumericKCM:
    """F(u; δ) and JF(u; δ) lambdified once; u in KCM column order, δ in parameter order."""

    def __init__(self, kcm: KCM):
        self.kcm = kcm
        self.pose = kcm.pose.symbols
        self.params = kcm.mechanism.design_symbols
        args = (sympy.Matrix(self.pose), sympy.Matrix(self.params))
        self._F = sympy.lambdify(args, kcm.equations, modules="numpy", cse=True)
        self._J = sympy.lambdify(args, kcm.jacobian(), modules="numpy", cse=True)

    @property
    def c(self) -> int:
        return self.kcm.c

    @property
    def p(self) -> int:
        return self.kcm.p

    def design_vector(self, design: Optional[Dict] = None) -> np.ndarray:
        """δ as a vector: the file's values, overridden by `design` (`resolve_design`)."""
        return resolve_design(self.kcm.mechanism, design).vector

    def F(self, u: Sequence[float], delta: Sequence[float]) -> np.ndarray:
        return np.asarray(self._F(np.asarray(u, float), np.asarray(delta, float)),
                          dtype=float).reshape(self.c)

    def J(self, u: Sequence[float], delta: Sequence[float]) -> np.ndarray:
        return np.asarray(self._J(np.asarray(u, float), np.asarray(delta, float)),
                          dtype=float).reshape(self.c, self.p)

    def singular_values(self, u, delta) -> np.ndarray:
        """The singular values of JF at (u, δ), descending."""
        return rank.singular_values(self.J(u, delta))

    def sigma_min(self, u, delta) -> float:
        """The smallest of the c singular values of JF (0 at a C-space singularity)."""
        if self.c == 0:  # no constraint at all (no joints): nothing can be singular
            return 1.0
        return rank.sigma_min(self.singular_values(u, delta), self.c)

    def relative_sigma_min(self, u, delta) -> float:
        """σ_min/σ_max of JF at (u, δ) (`numeric.rank.relative_sigma_min`)."""
        if self.c == 0:
            return 1.0
        return rank.relative_sigma_min(self.singular_values(u, delta), self.c)

    def rank(self, u, delta) -> int:
        """The rank of JF at (u, δ), by the one rank rule (`numeric.rank`)."""
        return rank.rank_of(self.singular_values(u, delta))
