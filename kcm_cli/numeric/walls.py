"""The walls of the design space: every factor of every explicit condition, compiled once
into numpy functions of many designs at a time.

A design is on a Grashof-type condition of kind ``factors`` when one of its factors g
vanishes (`singular.conditions.Condition`); the zero sets g = 0 are the walls that cut the
design space into cells (`numeric.atlas`), and |g| / |∇g| is the first-order distance to
each wall to first order (exact for a factor linear in the parameters, as the
four-bar's are); `Walls.nearest` refines it by projected Newton steps onto g = 0 in the
unit-free metric of `numeric.distance`, positive parameters kept ≥ 0: the margin of
`kcm check --designs` (`numeric.batch`). Conditions of codimension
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
    # "factor": the design is singular on it; "region": a boundary of a factor's region
    # (an unloaded chain's polygon inequality or equation of `Condition.regions` becoming
    # an equality), a wall of the atlas where the factor's realisation starts or stops.
    kind: str = "factor"


def _vectorised(expr: sympy.Expr, params: Sequence[sympy.Symbol]):
    """g(X) for X of shape (n, d): one value per row (constants broadcast)."""
    f = sympy.lambdify(list(params), expr, modules="numpy")

    def call(X: np.ndarray) -> np.ndarray:
        out = f(*X.T)
        return np.broadcast_to(np.asarray(out, float), (X.shape[0],)).copy()

    return call


def _region_walls(analysis: Analysis, by_name, names, have: Sequence[Wall]) -> List[Wall]:
    """The boundaries of the conditions' explicit regions (`singular.regions`): every
    `Closes` inequality Σ others − 2·side ≥ 0 and every `Closes` equation, each h = 0 once
    (up to sign), none that is already a wall or a constant."""
    from kcm_cli.singular.conditions import Closes
    from kcm_cli.singular.factors import sign_key

    seen = {k for w in have for k in sign_key(w.expr)}
    out: List[Wall] = []
    for cond in analysis.conditions:
        for region in cond.regions:
            for part in region.parts:
                if not isinstance(part, Closes):
                    continue
                eq = part.equation
                for h in ((eq,) if eq is not None else part.inequalities()):
                    h = sympy.sympify(h)
                    h = h.xreplace({x: by_name[x.name] for x in h.free_symbols
                                    if x.name in by_name})
                    if not h.free_symbols:
                        continue
                    key = sign_key(h)
                    if key & seen:
                        continue
                    seen |= key
                    out.append(Wall(cond.id, cond.corank, h, ordered_sstr(h, names),
                                    kind="region"))
    return out


class Walls:
    """The factors of a mechanism's explicit conditions, with their gradients, as numpy
    functions of an (n, d) array of designs (d = the parameters, in file order); with
    `regions`, also the boundaries of the conditions' explicit regions (the atlas' walls;
    `kcm check --designs` uses the factors only).

    >>> from pathlib import Path
    >>> import kcm_cli
    >>> from kcm_cli.io.loader import load_mechanism
    >>> from kcm_cli.singular.analyse import analyse
    >>> mech = load_mechanism(Path(kcm_cli.__file__).parents[1] / "mechanisms" / "fourbar.yaml")
    >>> w = Walls(mech, analyse(mech))
    >>> len(w), w.signs(np.array([[1.0, 3.5, 2.5, 3.0]]))[0].tolist()
    (7, [1, 1, -1, 1, -1, -1, -1])
    """

    def __init__(self, mech: Mechanism, analysis: Analysis, regions: bool = False):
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
        if regions:
            walls += _region_walls(analysis, by_name, self.names, walls)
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

    def _grads(self, k: int, X: np.ndarray) -> np.ndarray:
        """∇g_k(δ_i): shape (n, d)."""
        out = np.empty(X.shape)
        for i, g in enumerate(self._g[k]):
            out[:, i] = g(X)
        return out

    def nearest(self, X: np.ndarray, angle: np.ndarray, positive: np.ndarray,
                candidates: int = 3, iters: int = 40) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The distance of every design to its nearest wall, by projected Newton steps onto
        g = 0 (not to first order), in the unit-free metric of `numeric.distance` (angles
        weighted by L, the RMS of the design's lengths) with the `positive` parameters kept
        ≥ 0: (distances (n,), wall index (n,), converged (n,)).

        Per design, the walls are refined in first-order order, `candidates` at a time,
        while one not yet refined is nearer to first order than the best settled distance
        (exact for linear factors; a heuristic for curved ones), each by at most `iters`
        closest-point Newton steps m ← m0 − G (g + G·(m0 − m)) / |G|² (a row stops once it
        is on g = 0 and no longer moves: one or two steps for a linear factor) in the
        metric coordinates m (lengths as they are, angles × L); a positive parameter that
        goes below 0 is set to 0 and held, and the steps are repeated on that face. The
        nearest of the projections that reach g = 0 (|g| / |G| within 1e-9 of the design's
        size) is the distance; a design none of whose candidates settles keeps the
        first-order distance of its first candidate and is reported not converged."""
        X = np.atleast_2d(np.asarray(X, float))
        n, d = X.shape
        m_walls = len(self.walls)
        if m_walls == 0 or n == 0:
            return np.full(n, np.nan), np.full(n, -1), np.ones(n, dtype=bool)
        lengths = X[:, ~angle]
        L = np.sqrt(np.mean(lengths ** 2, axis=1)) if lengths.shape[1] else np.ones(n)
        L = np.where((L > 0) & np.isfinite(L), L, 1.0)
        w = np.where(angle[None, :], L[:, None], 1.0)  # m = w · δ
        first = self._first_order(X, w)
        order = np.argsort(first, axis=1, kind="stable")
        best = np.full(n, np.inf)
        best_k = order[:, 0].copy()
        conv_best = np.zeros(n, dtype=bool)
        xi = X / np.where(angle[None, :], 1.0, L[:, None])
        size = L * np.maximum(1.0, np.linalg.norm(xi, axis=1))
        # Rounds of `candidates` walls in first-order order, while a wall not yet refined
        # is nearer to first order than the best settled distance.
        rows_all = np.arange(n)
        for start in range(0, m_walls, candidates):
            cand = order[:, start:start + candidates]
            want = rows_all if start == 0 else rows_all[first[rows_all, order[:, start]] < best]
            if len(want) == 0:
                break
            for k in range(m_walls):
                rows = want[(cand[want] == k).any(axis=1)]
                if len(rows) == 0:
                    continue
                dist, ok = self._project(k, X[rows], w[rows], angle, positive, iters,
                                         1e-9 * size[rows])
                dist = np.where(ok, dist, np.inf)  # only settled projections compete
                take = (dist < best[rows]) | ((dist == best[rows]) & (k < best_k[rows]))
                best[rows[take]] = dist[take]
                best_k[rows[take]] = k
                conv_best[rows[take]] = ok[take]
        # No candidate settled: the first-order distance, reported not converged.
        none = ~np.isfinite(best)
        best[none] = first[none, order[none, 0]]
        best_k[none] = order[none, 0]
        return best, best_k, conv_best

    def _first_order(self, X: np.ndarray, w: np.ndarray) -> np.ndarray:
        """|g| / |∇g / w| for every row and wall: the first-order distance in the metric
        (0 on a wall, inf where ∇g = 0 off it)."""
        V = self.values(X)
        first = np.empty(V.shape)
        for k in range(len(self.walls)):
            G = self._grads(k, X) / w
            gn = np.linalg.norm(G, axis=1)
            with np.errstate(divide="ignore", invalid="ignore"):
                first[:, k] = np.where(gn > 0, np.abs(V[:, k]) / np.where(gn > 0, gn, 1.0),
                                       np.where(V[:, k] == 0, 0.0, np.inf))
        return first

    def _project(self, k, X, w, angle, positive, iters, tol):
        """Closest-point Newton onto g_k = 0 from every row of X, positive coordinates kept
        ≥ 0 (held at 0 once they hit it): (distance, converged)."""
        m0 = X * w
        m = m0.copy()
        held = np.zeros(X.shape, dtype=bool)
        f = self._f[k]
        for _ in range(3):  # passes: a bound hit is held and the steps repeated
            live = np.arange(len(X))
            for _ in range(iters):
                if len(live) == 0:
                    break
                ml, wl, hl = m[live], w[live], held[live]
                D = ml / wl
                g = f(D)
                G = np.where(hl, 0.0, self._grads(k, D) / wl)
                gg = (G * G).sum(axis=1)
                safe = gg > 0
                lam = np.where(safe, (g + (G * (m0[live] - ml)).sum(axis=1))
                               / np.where(safe, gg, 1.0), 0.0)
                new = np.where(hl, ml, m0[live] - lam[:, None] * G)
                m[live] = new
                # Settled: on g = 0 (first order) and no longer moving.
                move = np.linalg.norm(new - ml, axis=1)
                gn = np.sqrt(gg)
                on = np.abs(g) <= tol[live] * np.where(gn > 0, gn, 1.0)
                live = live[~(on & (move <= tol[live]))]
            low = positive[None, :] & (m < 0)
            if not low.any():
                break
            m = np.where(low, 0.0, m)
            held |= low
        D = m / w
        g = f(D)
        G = self._grads(k, D) / w
        gn = np.linalg.norm(np.where(held, 0.0, G), axis=1)
        resid = np.where(gn > 0, np.abs(g) / np.where(gn > 0, gn, 1.0), np.abs(g))
        diff = m - m0
        # Angles compared modulo 2π (in metric units: L · wrap(Δδ)).
        wa = w[:, angle]
        diff[:, angle] = wa * (np.mod(diff[:, angle] / wa + np.pi, 2 * np.pi) - np.pi)
        dist = np.linalg.norm(diff, axis=1)
        ok = np.isfinite(dist) & (resid <= tol) & ~(positive[None, :] & (m < 0)).any(axis=1)
        return dist, ok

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
