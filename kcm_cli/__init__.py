"""kcm: kinematic constraint maps, C-space singularities and Grashof-type conditions of
planar mechanisms with revolute (R) and prismatic (P) joints — the Python API.

The functions below are the pipeline of the `kcm` command, one stage after the other
(docs/architecture.md): a file becomes a `Mechanism`, its graph and its KCM (the constraint
equations F = 0, Eqs. 11 and 16 of the paper), the reduced Jacobian, the singular set with
its Grashof-type conditions, and numbers on them. Names are imported on first use, so
``import kcm_cli`` costs nothing.

==================== ======================================================================
name                 what it does
==================== ======================================================================
`load_mechanism`     a mechanism file → `Mechanism` (or `MechanismError`, every problem)
`load_mechanism_text` the same for YAML text in memory
`resolve_design`     the file's values + overrides → `Design` (or `DesignError`)
`build_graph`        `Mechanism` → `MechanismGraph`: loops and the counts k, t, p, c, d, μ
`compile_kcm`        `Mechanism` → `KCM`: F, its pose parameters and design parameters
`reduce_kcm`         `KCM` → `Reduction`: unit pivots and P-joint branches eliminated
`analyse`            `Mechanism` → `Analysis`: the conditions, symbolic (`PartialAnalysis`
                     when the `Deadline` runs out)
`attach_witnesses`   `Analysis` → the same, each condition with a numerical witness
`check_design`       `Analysis` + a design → `CheckResult`: regular? the nearest singular
                     design and the margin to it
`NumericKCM`         F and JF as numpy functions (what `assemble`, `trace_cspace` take)
`assemble`           the assembly modes of a design (solutions of F = 0)
`trace_cspace`       the C-space of a 1-dof design: curves, components, singular points
`sweep_cspace`       `trace_cspace` along one design parameter
`evaluate_jacobian`  JF at a point: rank, corank, singular values (`evaluate_reduced`:
                     the reduced Jacobian)
`Deadline`           one time budget (and progress callback) for every stage; `OutOfTime`
`schema`             the JSON Schema of mechanism files
==================== ======================================================================

Examples
--------
The RRRP linkage of the paper (Sec. 4), from the repository's catalogue, stage by stage:

>>> from kcm_cli import load_mechanism, build_graph, compile_kcm, reduce_kcm
>>> mech = load_mechanism("mechanisms/rrrp.yaml")
>>> graph = build_graph(mech)
>>> graph.loops[0].joints, graph.mobility
(('J0', 'J1', 'J2', 'J3'), 1)
>>> kcm = compile_kcm(mech)
>>> kcm.c, kcm.p
(8, 9)
>>> red = reduce_kcm(kcm)
>>> red.jacobian().shape, [v.name for v in red.variables]
((1, 2), ['theta_link1', 'theta_link2'])

The singular set and its Grashof-type condition (Eq. 14), then a witness of it:

>>> from kcm_cli import analyse, attach_witnesses
>>> analysis = analyse(mech, kcm=kcm)
>>> [(c.id, c.compact) for c in analysis.conditions]
[('loop-J0-J1-J2-J3', 'd0 ± l1 ± l2 ± d3 = 0')]
>>> witnessed = attach_witnesses(analysis, mech, kcm)
>>> witnessed.conditions[0].witness.found
True

The file's design checked against it, and the same with l1 overridden:

>>> from kcm_cli import check_design
>>> result = check_design(mech, analysis)
>>> result.regular, result.margin, result.nearest.factor
(True, 0.125, 'd0 - l1 + l2 - d3')
>>> check_design(mech, analysis, {"l1": 2.25}).regular
False

Numbers: assembly modes, the C-space, the Jacobian at a singular configuration:

>>> from kcm_cli import NumericKCM, assemble, trace_cspace, evaluate_jacobian
>>> num = NumericKCM(kcm)
>>> len(assemble(num).modes)
4
>>> trace_cspace(num).n_components
2
>>> at = {"theta_link1": 1.5707963267948966, "theta_link2": 1.5707963267948966}
>>> e = evaluate_jacobian(kcm, at, {"d3": 4.5})
>>> e.rank, e.corank
(7, 1)
>>> from kcm_cli import evaluate_reduced
>>> evaluate_reduced(red, at, {"d3": 4.5}).corank
1
"""
import importlib as _importlib

# name → the module that defines it (imported on first use: PEP 562)
_WHERE = {
    "load_mechanism": "kcm_cli.io.loader",
    "load_mechanism_text": "kcm_cli.io.loader",
    "Mechanism": "kcm_cli.io.model",
    "MechanismError": "kcm_cli.io.model",
    "resolve_design": "kcm_cli.io.design",
    "Design": "kcm_cli.io.design",
    "DesignError": "kcm_cli.io.design",
    "schema": "kcm_cli.io.schema",
    "build_graph": "kcm_cli.kinematics.graph",
    "compile_kcm": "kcm_cli.kinematics.kcm",
    "reduce_kcm": "kcm_cli.kinematics.reduction",
    "analyse": "kcm_cli.singular.analyse",
    "PartialAnalysis": "kcm_cli.singular.analyse",
    "attach_witnesses": "kcm_cli.numeric.witness",
    "NumericKCM": "kcm_cli.numeric.lambdified",
    "check_design": "kcm_cli.numeric.check",
    "assemble": "kcm_cli.numeric.assembly",
    "AssemblyError": "kcm_cli.numeric.assembly",
    "trace_cspace": "kcm_cli.numeric.cspace",
    "sweep_cspace": "kcm_cli.numeric.cspace",
    "evaluate_jacobian": "kcm_cli.numeric.evaluate",
    "evaluate_reduced": "kcm_cli.numeric.evaluate",
    "Deadline": "kcm_cli.deadline",
    "OutOfTime": "kcm_cli.deadline",
}

__all__ = list(_WHERE)


def __getattr__(name: str):
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value  # the next lookup is a plain attribute
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
