"""The singularity system of a mechanism as polynomials, for the general-purpose eliminators.

Worker side (imports sympy and kcm). The mechanism comes from its file through kcm's own
loader and compiler (kcmapi); this module only rewrites kcm's equations:

  F = 0 with θ through c = cos θ, s = sin θ and c² + s² − 1 = 0;
  λᵀ JF = 0, JF by the chain rule ∂/∂θ = −s ∂/∂c + c ∂/∂s;
  branch signs ε of P joints with ε² − 1 = 0 (presolved variants);
  angle design parameters α as cos_α, sin_α with cos_α² + sin_α² − 1 = 0.

Variants: raw (the KCM), presolved (`reduce_kcm`'s system), loop_raw / loop_presolved (one
2-RPR loop of the 3-RPR with every P-branch ε = +1, Eq. 18).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

import sympy

import kcmapi

VARIANTS = ("raw", "presolved", "loop_raw", "loop_presolved")


@dataclass(frozen=True)
class System:
    """Equations (without the design relations), the variables to eliminate in three blocks
    (pose, branch signs, λ), the design variables kept last, their angle relations."""

    equations: List[sympy.Expr]
    pose: List[sympy.Symbol]
    signs: List[sympy.Symbol]
    lam: List[sympy.Symbol]
    design: List[sympy.Symbol]
    relations: List[sympy.Expr]

    def charts(self, mode: str = "all") -> List[Tuple[list, list]]:
        """(equations, variables to eliminate) for each cokernel chart.

        Chart i: λ1 = … = λ(i−1) = 0, λi = 1. λ is defined up to scale and any one λj may
        vanish on the singular set, so only all charts together cover every non-zero λ
        (mode "all"); mode "first" is λ1 = 1 alone, which is incomplete.
        """
        out = []
        for i in range(len(self.lam) if mode == "all" else 1):
            sub = {l: 0 for l in self.lam[:i]}
            sub[self.lam[i]] = 1
            eqs = [sympy.expand(e.xreplace(sub)) for e in self.equations]
            eqs = [e for e in eqs if e != 0] + list(self.relations)
            out.append((eqs, self.pose + self.signs + self.lam[i + 1:]))
        return out

    def size(self) -> dict:
        gens = self.pose + self.signs + self.lam + self.design
        eqs = self.equations + self.relations
        return {"equations": len(eqs), "eliminate": len(gens) - len(self.design) - 1,
                "design": len(self.design), "charts": len(self.lam),
                "max_degree": max(sympy.Poly(e, *gens).total_degree() for e in eqs)}


def _cos_sin(mech, variables):
    """Symbols c_L, s_L for the angle variables; cos_α, sin_α for angle design parameters."""
    of_pose = {v: (sympy.Symbol(f"c_{kcmapi.angle_owner(v)}"),
                   sympy.Symbol(f"s_{kcmapi.angle_owner(v)}"))
               for v in variables if kcmapi.is_angle(v)}
    of_design = {p.symbol: (sympy.Symbol(f"cos_{p.name}"), sympy.Symbol(f"sin_{p.name}"))
                 for p in mech.parameters if p.angle}
    sub = {}
    for v, (c, s) in list(of_pose.items()) + list(of_design.items()):
        sub[sympy.cos(v)], sub[sympy.sin(v)] = c, s
    return of_pose, of_design, sub


def _design_block(mech, of_design, present):
    """The design variables that occur, in parameter order, and their angle relations."""
    design, relations = [], []
    for p in mech.parameters:
        if p.symbol in of_design:
            c, s = of_design[p.symbol]
            if c in present or s in present:
                design += [c, s]
                relations.append(c ** 2 + s ** 2 - 1)
        elif p.symbol in present:
            design.append(p.symbol)
    return design, relations


def polynomial_system(equations, variables, signs, mech) -> System:
    """The System of `equations` in `variables` (angles among them through cos/sin)."""
    of_pose, of_design, sub = _cos_sin(mech, variables)
    F = [sympy.expand(sympy.expand(e, trig=True).xreplace(sub)) for e in equations]
    bad = [e for e in F if not e.is_polynomial(*e.free_symbols)]
    if bad:
        raise ValueError(f"not polynomial after the c/s substitution: {bad[0]}")
    pose, columns = [], []
    for v in variables:
        if v in of_pose:
            c, s = of_pose[v]
            pose += [c, s]
            columns.append([sympy.expand(-s * sympy.diff(f, c) + c * sympy.diff(f, s))
                            for f in F])
        else:
            pose.append(v)
            columns.append([sympy.diff(f, v) for f in F])
    lam = [sympy.Symbol(f"lam{i}") for i in range(1, len(F) + 1)]
    stress = [sympy.expand(sum(l * d for l, d in zip(lam, col))) for col in columns]
    unit = [c ** 2 + s ** 2 - 1 for c, s in of_pose.values()]
    system = [e for e in F + stress + unit + [e ** 2 - 1 for e in signs] if e != 0]
    present = set().union(*(e.free_symbols for e in system))
    design, relations = _design_block(mech, of_design, present)
    return System(system, pose, list(signs), lam, design, relations)


def _raw_loop(mech):
    """KCM rows of the first loop of the graph, each P joint's angle equation replaced by
    its branch ε = +1 (translations kept)."""
    kcm = kcmapi.compile_kcm(kcmapi.loop_mechanism(mech))
    branches = kcmapi.reduce_kcm(kcm).branches
    drop = {b.row for b in branches}
    eqs = [e for i, e in enumerate(kcm.equations) if i not in drop]
    gone = set()
    for b in branches:  # in order: a branch's values use only angles still present
        rule = kcmapi.branch_rule(kcm, b, 1)
        eqs = [e.xreplace(rule) for e in eqs]
        gone.add(kcm.pose.theta(b.link))
    return eqs, [v for v in kcm.pose.symbols if v not in gone]


def build_system(path: str, variant: str) -> Tuple[object, System]:
    """The mechanism of the file and the System of one variant."""
    mech = kcmapi.load_mechanism(path)
    kcm = kcmapi.compile_kcm(mech)
    if variant == "raw":
        return mech, polynomial_system(list(kcm.equations), list(kcm.pose.symbols), [], mech)
    if variant == "loop_raw":
        return mech, polynomial_system(*_raw_loop(mech), [], mech)
    red = kcmapi.reduce_kcm(kcm)
    if variant == "presolved":
        return mech, polynomial_system(list(red.equations), list(red.variables),
                                       list(red.signs), mech)
    if variant == "loop_presolved":
        # Reduced rows 1-2: legs 1 and 2 and the platform of the 3-RPR (Eq. 18), every ε = +1.
        eqs = [e.xreplace({s: 1 for s in red.signs}) for e in list(red.equations)[:2]]
        free = set().union(*(e.free_symbols for e in eqs))
        return mech, polynomial_system(eqs, [v for v in red.variables if v in free], [], mech)
    raise ValueError(f"unknown variant {variant!r} (one of {', '.join(VARIANTS)})")
