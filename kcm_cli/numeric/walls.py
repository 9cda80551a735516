"""The walls of the design space: every factor of every explicit condition, compiled once
into numpy functions of many designs at a time.

A design is on a Grashof-type condition of kind ``factors`` when one of its factors g
vanishes (`singular.conditions.Condition`); the zero sets g = 0 are the walls that cut the
design space into cells (`numeric.atlas`), and |g| / |∇g| is the first-order distance to
each wall (exact for a factor linear in the parameters, as the four-bar's are), which
`kcm check --designs` reports as the margin (`numeric.batch`). Conditions of codimension
≥ 2 (``all_of``) do not separate the design space; implicit ones (``system``) have no
factor to evaluate: both are listed in `Walls.skipped`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Sequence, Tuple

import numpy as np
import sympy

from kcm_cli.io.model import Mechanism
from kcm_cli.io.printing import ordered_sstr
from kcm_cli.singular.conditions import Analysis


@dataclass(frozen=True)
class Wall:
    """One factor g of one condition: the design is on the condition where g = 0."""

    condition: str  # the condition's id
    corank: int
    expr: sympy.Expr
    text: str  # the factor as printed (parameters in file order)


def _vectorised(expr: sympy.Expr, params: Sequence[sympy.Symbol]):
    """g(X) for X of shape (n, d): one value per row (constants broadcast)."""
    f = sympy.lambdify(list(params), expr, modules="numpy")

    def call(X: np.ndarray) -> np.ndarray:
        out = f(*X.T)
        return np.broadcast_to(np.asarray(out, float), (X.shape[0],)).copy()

    return call


class Walls:
    """The factors of a mechanism's explicit conditions, with their gradients, as numpy
    functions of an (n, d) array of designs (d = the parameters, in file order).

    >>> from pathlib import Path
    >>> import kcm_cli
    >>> from kcm_cli.io.loader import load_mechanism
    >>> from kcm_cli.singular.analyse import analyse
    >>> mech = load_mechanism(Path(kcm_cli.__file__).parents[1] / "mechanisms" / "fourbar.yaml")
    >>> w = Walls(mech, analyse(mech))
    >>> len(w), w.signs(np.array([[1.0, 3.5, 2.5, 3.0]]))[0].tolist()
    (7, [1, 1, -1, 1, -1, -1, -1])
    """

    def __init__(self, mech: Mechanism, analysis: Analysis):
        self.names = tuple(p.name for p in mech.parameters)
        self.params = tuple(mech.design_symbols)
        by_name = {p.name: p.symbol for p in mech.parameters}
        walls: List[Wall] = []
        skipped: List[Tuple[str, str]] = []
        for cond in analysis.conditions:
            if cond.factors:
                for g in cond.factors:
                    g = sympy.sympify(g)
                    g = g.xreplace({s: by_name[s.name] for s in g.free_symbols
                                    if s.name in by_name})
                    if not g.free_symbols:  # a constant: no wall to cross
                        skipped.append((cond.id, "its factor is identically 0: every design "
                                                 "is on it" if g == 0 else
                                        f"its factor {g} never vanishes"))
                        continue
                    walls.append(Wall(cond.id, cond.corank, g, ordered_sstr(g, self.names)))
            elif cond.all_of:
                skipped.append((cond.id, "codimension ≥ 2 (all_of): it does not cut the "
                                         "design space into cells"))
            else:
                skipped.append((cond.id, "implicit (system): no factor to evaluate"))
        self.walls = tuple(walls)
        self.skipped = tuple(skipped)
        # Conditions with a factor identically 0: every design is on them (singular).
        self.always = tuple(cid for cid, why in skipped if why.startswith("its factor is "
                                                                          "identically 0"))
        self._f = [_vectorised(w.expr, self.params) for w in walls]
        self._g = [[_vectorised(sympy.diff(w.expr, s), self.params) for s in self.params]
                   for w in walls]

    def __len__(self) -> int:
        return len(self.walls)

    def values(self, X: np.ndarray) -> np.ndarray:
        """g_k(δ_i): shape (n, m) for X of shape (n, d)."""
        X = np.atleast_2d(np.asarray(X, float))
        if not self.walls:
            return np.zeros((X.shape[0], 0))
        return np.column_stack([f(X) for f in self._f])

    def gradient_norms(self, X: np.ndarray) -> np.ndarray:
        """|∇g_k(δ_i)|: shape (n, m)."""
        X = np.atleast_2d(np.asarray(X, float))
        if not self.walls:
            return np.zeros((X.shape[0], 0))
        out = np.empty((X.shape[0], len(self.walls)))
        for k, grads in enumerate(self._g):
            sq = np.zeros(X.shape[0])
            for g in grads:
                sq += g(X) ** 2
            out[:, k] = np.sqrt(sq)
        return out

    def distances(self, X: np.ndarray) -> np.ndarray:
        """First-order distances |g| / |∇g| to every wall: shape (n, m) (inf where ∇g = 0
        and g ≠ 0)."""
        v = np.abs(self.values(X))
        n = self.gradient_norms(X)
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.where(n > 0, v / np.where(n > 0, n, 1.0), np.where(v == 0, 0.0, np.inf))
        return d

    def signs(self, X: np.ndarray, tol: float = 0.0) -> np.ndarray:
        """sign(g_k(δ_i)) as int8 (n, m); 0 within `tol` of the wall (first order)."""
        X = np.atleast_2d(np.asarray(X, float))
        v = self.values(X)
        s = np.zeros(v.shape, dtype=np.int8)  # NaN (a refused design) counts as on a wall
        s[v > 0] = 1
        s[v < 0] = -1
        if tol > 0:
            s[self.distances(X) <= tol] = 0
        return s
