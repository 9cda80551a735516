"""JSON reporters: the shapes of docs/json.md, as dicts ready for `json.dumps`.

Expressions are `sympy.sstr` strings, which `sympy.sympify(s, locals=names)` reads back with
the file's parameter and pose names (and the reduction's sign names `eps_J`). Every list
keeps the order of its source (file order, KCM row order, column order); no output depends
on dict or hash order.
"""
from __future__ import annotations

import math
from typing import Dict, Iterable, List, Optional, Sequence

import sympy

from kcm_cli.io.printing import sstr as _sstr

from kcm_cli.report import names as _names


def expr(e) -> str:
    """One expression as a string that `sympify` reads back."""
    return _sstr(e)


def number(x) -> Optional[float]:
    """A finite float, or None (JSON has no NaN or infinity)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _matrix(m, simplify=False) -> List[List[str]]:
    return [[expr(_names.shown(m[i, j], simplify)) for j in range(m.shape[1])] for i in range(m.shape[0])]


def _row_labels(kcm, rows: Iterable[int]) -> List[Dict]:
    return [{"row": i + 1, "joint": kcm.rows[i][0], "equation": kcm.row_label(i)}
            for i in rows]


# ------------------------------------------------------------------------- the mechanism


def mechanism(mech) -> Dict:
    """The file's content, normalised: what the other reports are about."""
    def vec(v):
        return [expr(c) for c in v]

    joints = []
    for j in mech.joints:
        d = {"name": j.name, "type": j.type.value, "plus": j.plus, "minus": j.minus,
             "points": [vec(p) for p in j.points]}
        if j.directions is not None:
            d["directions"] = [vec(r) for r in j.directions]
        joints.append(d)
    return {
        "name": mech.name,
        "description": mech.description,
        "source": mech.source,
        "parameters": [{"name": p.name, "value": number(p.value), "positive": p.positive,
                        "nonzero": p.nonzero, "angle": p.angle} for p in mech.parameters],
        "links": [l.name for l in mech.links],
        "base": mech.base,
        "joints": joints,
    }


def graph(mech, g) -> Dict:
    """`kcm graph`: links, joints, the loop basis (each by its joints) and the counts."""
    types = {j.name: j.type.value for j in mech.joints}
    return {
        "mechanism": mech.name,
        "links": list(g.links),
        "base": g.base,
        "joints": [{"name": n, "type": types[n], "plus": p, "minus": m}
                   for n, p, m in g.joints],
        "loops": [{"joints": list(l.joints), "links": list(l.links)} for l in g.loops],
        "k": g.k, "t": g.t, "p": g.p, "c": g.c, "d": g.d,
        "mobility": g.mobility, "gruebler": g.gruebler,
    }


# --------------------------------------------------------------------------- the KCM


def equations(kcm, simplify: bool = False) -> Dict:
    """`kcm equations`: the KCM, c strings in file order (docs/json.md)."""
    return {
        "mechanism": kcm.mechanism.name,
        "pose": list(kcm.pose.names),
        "parameters": [p.name for p in kcm.mechanism.parameters],
        "equations": [expr(_names.shown(e, simplify)) for e in kcm.equations],
        "rows": _row_labels(kcm, range(kcm.c)),
    }


def at_keys(ev) -> Dict:
    """The `--at` keys added to a Jacobian report."""
    return {
        "at": dict(ev.at),
        "design": dict(ev.design),
        "rank": ev.rank,
        "corank": ev.corank,
        "singular_values": [number(s) for s in ev.singular_values],
        "residual": number(ev.residual),
        "rtol": ev.rtol,
    }


def jacobian(kcm, evaluation=None, simplify: bool = False) -> Dict:
    """`kcm jacobian`: JF of Eq. 8, c × p, columns in pose order."""
    out = {
        "mechanism": kcm.mechanism.name,
        "rows": kcm.c,
        "cols": kcm.p,
        "variables": list(kcm.pose.names),
        "parameters": [p.name for p in kcm.mechanism.parameters],
        "matrix": _matrix(kcm.jacobian(), simplify),
        "row_labels": _row_labels(kcm, range(kcm.c)),
        "reduced": False,
    }
    if evaluation is not None:
        out.update(at_keys(evaluation))
    return out


def branch_relation(red, b) -> str:
    """"theta_link4 = theta_link1 + n*pi" for a P joint's angle branch."""
    pose = red.kcm.pose
    rhs = sympy.Integer(0)
    if b.other is not None:
        rhs += pose.theta(b.other)
    rhs += b.offset
    text = expr(rhs)
    if rhs == 0:
        return f"{pose.theta(b.link).name} = n*pi"
    return f"{pose.theta(b.link).name} = {text} + n*pi"


def reduced(red, evaluation=None, simplify: bool = False) -> Dict:
    """`kcm jacobian --reduced`: the reduced matrix (Eqs. 12, 17), its own variables, and what
    the reduction eliminated (unit pivots, P-joint angle branches)."""
    kcm = red.kcm
    m = red.jacobian()
    out = {
        "mechanism": kcm.mechanism.name,
        "rows": m.shape[0],
        "cols": m.shape[1],
        "variables": [v.name for v in red.variables],
        "parameters": [p.name for p in kcm.mechanism.parameters],
        "signs": [s.name for s in red.signs],
        "matrix": _matrix(m, simplify),
        "row_labels": _row_labels(kcm, red.rows),
        "equations": [expr(_names.shown(e, simplify)) for e in red.equations],
        "reduced": True,
        "full": {"rows": kcm.c, "cols": kcm.p},
        "eliminated": [{"variable": pv.variable.name, "value": expr(pv.value),
                        "joint": pv.joint, "row": pv.row + 1} for pv in red.pivots],
        "branches": [{"joint": b.joint, "relation": branch_relation(red, b),
                      "sign": b.sign.name, "link": b.link, "row": b.row + 1,
                      "cos": expr(b.cos_value), "sin": expr(b.sin_value)}
                     for b in red.branches],
        "corank_preserved": True,
    }
    if evaluation is not None:
        out.update(at_keys(evaluation))
    return out


# ------------------------------------------------------------ the singular analysis


def _ordered(d: Dict, order: Sequence[str]) -> Dict:
    """`d` with keys in `order` first, then the rest in natural order (never dict order)."""
    keys = [k for k in order if k in d] + sorted((k for k in d if k not in order),
                                                  key=_names.natural_key)
    return {k: number(d[k]) for k in keys}


def witness(w, parameters: Sequence[str] = (), pose_names: Optional[Sequence[str]] = None):
    if w is None:
        return None
    return {
        "design": _ordered(w.design, parameters),
        "pose": _ordered(w.pose, pose_names or ()),
        "sigma_min": number(w.sigma_min),
        "residual": number(w.residual),
        "corank": w.corank,
        "factor": w.factor,
        "found": w.found,
    }


def region(r, parameters: Sequence[str] = ()) -> Dict:
    """One branch's region (docs/json.md, `region`)."""
    parts = []
    for p in r.parts:
        if hasattr(p, "span"):
            eq = p.equation
            parts.append({"kind": "closes", "joints": list(p.joints),
                          "arms": [expr(a) for a in p.arms], "span": expr(p.span),
                          "equation": None if eq is None else expr(eq),
                          "inequalities": [expr(e) for e in p.inequalities()],
                          "text": p.text()})
        else:
            parts.append({"kind": "system", "equations": [expr(e) for e in p.equations],
                          "unknowns": [getattr(u, "name", str(u)) for u in p.unknowns],
                          "reason": p.reason})
    return {"branch": expr(r.branch),
            "factor": None if r.factor is None else _names.ordered_sstr(r.factor, parameters),
            "parts": parts}


def condition(c, parameters: Sequence[str] = (), pose_names=None) -> Dict:
    """One condition in the `grashof` shape of docs/json.md."""
    out = {
        "id": c.id,
        "corank": c.corank,
        "support": list(c.support),
        "factors": [] if c.all_of is not None else [_names.ordered_sstr(f, parameters)
                                                    for f in c.factors],
        "compact": c.compact,
        "system": None if c.system is None else {
            "equations": [expr(e) for e in c.system.equations],
            "unknowns": [getattr(u, "name", str(u)) for u in c.system.unknowns],
            "reason": c.system.reason},
        "pose_conditions": list(c.pose_conditions),
        "witness": witness(c.witness, parameters, pose_names),
    }
    if c.all_of is not None:
        out["all_of"] = [expr(e) for e in c.all_of]
    if c.regions:
        out["region"] = [region(r, parameters) for r in c.regions]
    for part in c.compact_form.parts:
        if hasattr(part, "coefficients"):  # DoubleRoot (docs/json.md, `double_root`)
            out["double_root"] = {
                "variable": part.variable.name, "angle": part.angle,
                "degree": part.degree,
                "coefficients": [expr(a) for a in part.coefficients],
                "discriminant": None if part.discriminant is None else expr(part.discriminant)}
    if c.compact_form.let:
        out["let"] = {str(x.symbol): [expr(t) for t in x.value.terms] for x in c.compact_form.let}
        either = [str(x.symbol) for x in c.compact_form.let if x.either_sign]
        if either:
            out["let_either_sign"] = either
    out.update({
        "dropped": [{"factor": _names.ordered_sstr(f, parameters), "reason": r}
                    for f, r in c.dropped],
        "codimension": c.codimension,
        "reading": c.reading,
        "loops": [list(l) for l in c.loops],
        "notes": list(c.notes),
    })
    return out


def conditions(analysis, pose_names: Optional[Sequence[str]] = None,
               view: str = "grashof", mech=None) -> Dict:
    """`kcm grashof`: the object of docs/json.md."""
    params = list(analysis.parameters)
    return {
        "mechanism": analysis.mechanism,
        "parameters": params,
        "conditions": [condition(c, params, pose_names) for c in analysis.conditions],
        "notes": list(analysis.notes),
        "complete": analysis.complete,
    }


# -------------------------------------------------------------------------- kcm analyze


def overview(ov, simplify: bool = False) -> Dict:
    """`kcm analyze`: every stage that finished; `conditions` is the `kcm grashof` list."""
    pose_names = list(ov.kcm.pose.names) if ov.kcm is not None else None
    out = {
        "mechanism": mechanism(ov.mechanism),
        "graph": graph(ov.mechanism, ov.graph) if ov.graph is not None else None,
        "equations": equations(ov.kcm, simplify) if ov.kcm is not None else None,
        "reduced_jacobian": reduced(ov.reduction, simplify=simplify) if ov.reduction is not None else None,
        "parameters": [p.name for p in ov.mechanism.parameters],
        "conditions": None,
        "analysis": None,
    }
    if ov.analysis is not None:
        a = conditions(ov.analysis, pose_names)
        out["conditions"] = a["conditions"]
        out["analysis"] = {"notes": a["notes"], "complete": a["complete"]}
    out["notes"] = list(ov.notes)
    out["complete"] = ov.complete
    out["timed_out"] = ov.timed_out
    return out


# ------------------------------------------------------------------ numeric designs


def check(r, min_margin: Optional[float] = None) -> Dict:
    """`kcm check`: the object of docs/json.md (plus per-condition details)."""
    def near(n):
        if n is None:
            return None
        out = {"id": n.id, "factor": n.factor, "distance": number(n.distance),
               "design": n.design}
        if n.first_order is not None:
            out["first_order"] = number(n.first_order)
        if n.value is not None:
            out["value"] = n.value
        out["realised"] = n.realised
        if n.realised is not None:
            out["residual"] = number(n.residual) if n.residual is not None else None
            out["sigma_min"] = number(n.sigma_min) if n.sigma_min is not None else None
        if n.pose:
            out["pose"] = n.pose
        return out

    obj = {"design": r.design, "regular": r.regular,
           "margin": number(r.margin) if r.margin is not None else None,
           "nearest": near(r.nearest)}
    obj["scale"] = number(r.scale)
    obj["relative_margin"] = (number(r.relative_margin) if r.relative_margin is not None
                              else None)
    obj["min_margin"] = min_margin
    obj["passed"] = r.passes(min_margin)
    if not obj["passed"]:
        obj["reason"] = r.failure(min_margin)
    obj["mechanism"] = r.mechanism
    obj["complete"] = r.complete
    obj["conditions"] = [{"id": c.id, "corank": c.corank, "kind": c.kind, "on": c.on,
                          "nearest": near(c.nearest), **({"note": c.note} if c.note else {}),
                          **({"unrealised": near(c.unrealised)} if c.unrealised else {}),
                          **({} if c.complete else {"complete": False})}
                         for c in r.conditions]
    obj["notes"] = list(r.notes)
    if getattr(r, "cell", None) is not None:
        from kcm_cli.report.atlas import cell_json

        obj["cell"] = cell_json(r.cell)
    return obj



def assembly(a) -> Dict:
    """`kcm assemble --format json`."""
    return {"mechanism": a.mechanism, "design": a.design, "inputs": a.inputs,
            "rows": a.rows, "cols": a.cols, "dof": a.dof, "starts": a.starts,
            "modes": [{"pose": m.pose, "rank": m.rank, "corank": a.rows - m.rank,
                       "singular": m.rank < a.rows, "sigma_min": m.sigma_min,
                       "residual": m.residual} for m in a.modes],
            "notes": list(a.notes), "complete": a.complete}



def cspace(cs, axes: Sequence[str], path: str) -> Dict:
    """`kcm cspace`: the traced C-space, counted."""
    return {"output": path, "axes": list(axes), "design": cs.design,
            "components": cs.n_components,
            "curves": [{"points": len(c.points), "closed": c.closed} for c in cs.curves],
            "component_curves": [list(c) for c in cs.components],
            "singular_points": list(cs.singular_points), "max_residual": cs.residual,
            "step": cs.step, "complete": cs.complete, "notes": list(cs.notes)}



def sweep(sw, path: Optional[str]) -> Dict:
    """`kcm cspace --sweep`: component counts along the sweep."""
    return {"output": path, "parameter": sw.parameter, "values": list(sw.values),
            "components": list(sw.components), "singular_points": list(sw.singular),
            "max_residual": max((s.residual for s in sw.spaces), default=0.0),
            "complete": sw.complete,
            "incomplete_values": [v for v, s in zip(sw.values, sw.spaces) if not s.complete]}
