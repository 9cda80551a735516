"""The one design resolver: a mechanism's file values, overridden by name, into a numeric
design δ — or one `DesignError` that says why there is none.

Every stage that needs numbers for the design parameters (`kcm check`, `assemble`,
`cspace`, `draw`, `report`, `jacobian --at`, and the library functions behind them) gets
them from `resolve_design`, so a design means the same everywhere. The policy, in the order
it is checked:

1. every override names a parameter of the file (else: the unknown names, and the file's);
2. every parameter has a value, from the file or an override (else: which have none);
3. every value keeps the parameter's declared assumptions (``positive``: > 0,
   ``nonzero``: ≠ 0) — the analysis assumed them, so its conditions say nothing outside;
4. every joint coordinate is a finite real number there, at most 1e100 in size, and every
   slide direction is non-zero (longer than 1e-12; `design_problems`). The loader refuses such coordinates at the file's own
   values; an override can still reach one (1/(l1 − l2) at l1 = l2).

numpy is imported only when a design is checked or turned into a vector, so that importing
this module costs nothing at start-up.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

MAX_MAGNITUDE = 1e100  # a coordinate beyond it overflows once squared (sections.py)
ZERO_LENGTH = 1e-12  # a slide direction shorter than this at a design is zero

_COORDS: Dict[int, tuple] = {}  # id(mechanism): (mechanism, items, lambdified coordinates)


class DesignError(ValueError):
    """No numeric design: the message says why, in the words the CLI prints.

    `kind` is ``"unknown"``, ``"missing"``, ``"assumption"`` (one message each) or
    ``"coordinates"`` (`problems` holds one line per coordinate, joined by ``; `` in the
    message).
    """

    def __init__(self, kind: str, problems: Sequence[str]):
        self.kind = kind
        self.problems: Tuple[str, ...] = tuple(problems)
        super().__init__("; ".join(self.problems))


class Design(Mapping):
    """A numeric design δ: parameter name → value, for every parameter, in file order.

    Immutable; `vector` is δ as a numpy array in the same order (a fresh copy each time).

    >>> from kcm_cli.io.loader import load_mechanism_text
    >>> mech = load_mechanism_text(
    ...     "parameters: {l: {value: 2, positive: true}, e: 0.5}\\n"
    ...     "links: [ground, bar]\\nbase: ground\\njoints:\\n"
    ...     "  - {type: R, links: [ground, bar], points: [[l, e], [0, 0]]}\\n")
    >>> d = resolve_design(mech, {"e": -1})
    >>> d
    Design(l=2, e=-1)
    >>> list(d.items()), d.vector.tolist()
    ([('l', 2.0), ('e', -1.0)], [2.0, -1.0])
    """

    __slots__ = ("mechanism", "_names", "_values")

    def __init__(self, mechanism, values: Sequence[float]):
        object.__setattr__(self, "mechanism", mechanism)
        object.__setattr__(self, "_names", tuple(p.name for p in mechanism.parameters))
        object.__setattr__(self, "_values", tuple(float(v) for v in values))

    def __setattr__(self, name, value):
        raise AttributeError("a Design is immutable")

    def __getitem__(self, name: str) -> float:
        try:
            return self._values[self._names.index(name)]
        except ValueError:
            raise KeyError(name) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)

    @property
    def vector(self):
        """δ as a float numpy array, in the file's parameter order."""
        import numpy as np

        return np.array(self._values, dtype=float)

    def __repr__(self) -> str:
        return "Design(" + ", ".join(f"{n}={v:g}" for n, v in zip(self._names, self._values)) + ")"


def resolve_design(mech, overrides: Optional[Mapping] = None) -> Design:
    """The numeric design of `mech`: its file values, overridden by `overrides`.

    Parameters
    ----------
    mech : Mechanism
        The loaded mechanism.
    overrides : mapping, optional
        Parameter name (or sympy symbol) → value; names not given keep the file's value.
        A `Design` of the same mechanism is returned as it is.

    Returns
    -------
    Design
        Every parameter's value, in file order.

    Raises
    ------
    DesignError
        With the policy of the module docstring: an unknown name, a parameter without a
        value, a broken assumption, or coordinates that are not finite real numbers there.

    Examples
    --------
    >>> from kcm_cli.io.loader import load_mechanism_text
    >>> mech = load_mechanism_text(
    ...     "parameters: {l: {value: 2, positive: true}, e: 0.5}\\n"
    ...     "links: [ground, bar]\\nbase: ground\\njoints:\\n"
    ...     "  - {type: R, links: [ground, bar], points: [[l, e], [0, 0]]}\\n")
    >>> resolve_design(mech, {"l": 3})
    Design(l=3, e=0.5)
    >>> resolve_design(mech, {"l": -1})
    Traceback (most recent call last):
    ...
    kcm_cli.io.design.DesignError: l is declared positive, got -1
    >>> resolve_design(mech, {"k": 1})
    Traceback (most recent call last):
    ...
    kcm_cli.io.design.DesignError: unknown design parameter(s) k; the file has l, e
    """
    if isinstance(overrides, Design) and overrides.mechanism is mech:
        return overrides
    given: Dict[str, float] = {}
    for k, v in (overrides or {}).items():
        given[getattr(k, "name", k)] = float(v)
    names = [p.name for p in mech.parameters]
    unknown = [n for n in given if n not in names]
    if unknown:
        raise DesignError("unknown", [f"unknown design parameter(s) {', '.join(unknown)}; "
                                      "the file has " + ", ".join(names)])
    missing = [p.name for p in mech.parameters if p.value is None and p.name not in given]
    if missing:
        raise DesignError("missing", [f"no value for design parameter(s) {', '.join(missing)}"
                                      ": give them in the file or with --set NAME=VALUE"])
    values = [given.get(p.name, p.value) for p in mech.parameters]
    for p, v in zip(mech.parameters, values):
        if p.positive and v <= 0:
            raise DesignError("assumption", [f"{p.name} is declared positive, got {v:g}"])
        if p.nonzero and v == 0:
            raise DesignError("assumption", [f"{p.name} is declared nonzero, got 0"])
    bad = design_problems(mech, values)
    if bad:
        raise DesignError("coordinates", bad)
    return Design(mech, values)


def _coordinates(mech):
    import sympy

    hit = _COORDS.get(id(mech))
    if hit is not None and hit[0] is mech:
        return hit[1], hit[2]
    items = []  # (joint, what (its path in the file), expr, is a direction)
    for n, j in enumerate(mech.joints):
        for side, pt in enumerate(j.points):
            for axis, e in enumerate(pt):
                items.append((j, f"joints[{n}].points[{side}][{axis}]", e, False))
        for side, r in enumerate(j.directions or ()):
            if any(getattr(e, "free_symbols", None) for e in r):  # both, to see r = 0
                for axis, e in enumerate(r):
                    items.append((j, f"joints[{n}].directions[{side}][{axis}]", e, True))
    items = [it for it in items if it[3] or getattr(it[2], "free_symbols", None)]
    fn = None
    if items:
        fn = sympy.lambdify([list(mech.design_symbols)], [it[2] for it in items],
                            modules="numpy")
    if len(_COORDS) > 16:
        _COORDS.clear()
    _COORDS[id(mech)] = (mech, items, fn)
    return items, fn


def design_problems(mech, delta: Sequence[float]) -> List[str]:
    """Why the design δ cannot be evaluated: joint coordinates that are not finite real
    numbers there (1/(l1 − l2) at l1 = l2, sqrt(l3 − 2) at l3 = 1), slide directions that
    vanish. [] when the design is fine; `resolve_design` raises with these lines."""
    items, fn = _coordinates(mech)
    if fn is None:
        return []
    import numpy as np

    delta = np.asarray(delta, float)
    with np.errstate(all="ignore"):
        values = fn(delta)
    names = [p.name for p in mech.parameters]
    out: List[str] = []
    zero: Dict[str, List[float]] = {}  # 'joints[n].directions[s]': its two components
    for (j, what, e, is_dir), v in zip(items, values):
        x = np.asarray(v)
        real = x.dtype.kind in "biuf" or (x.dtype.kind == "c" and np.all(x.imag == 0))
        fin = bool(np.all(np.isfinite(x))) and bool(np.all(np.abs(x) <= MAX_MAGNITUDE))
        used = ", ".join(f"{n} = {d:g}" for n, d in zip(names, delta)
                         if n in {s.name for s in e.free_symbols})
        where = f", {j.where}" if j.where is not None else ""
        if not fin or not real:
            kind = "not finite" if not fin and real and not np.any(np.isnan(x)) else \
                "not a real number"
            if real and bool(np.all(np.isfinite(x))):
                kind = f"too large (|value| > {MAX_MAGNITUDE:g})"
            out.append(f"{what} = {e} is {kind} at {used} (joint {j.name}{where})")
        elif is_dir:
            zero.setdefault(what[:what.rindex("[")], []).append(float(np.real(x)))
    for n, j in enumerate(mech.joints):
        for side in range(2 if j.directions else 0):
            key = f"joints[{n}].directions[{side}]"
            comps = zero.get(key)
            if comps is not None and len(comps) == 2 and math.hypot(*comps) <= ZERO_LENGTH:
                where = f", {j.where}" if j.where is not None else ""
                out.append(f"{key}: zero slide direction at this design (joint {j.name}"
                           f"{where})")
    return out
