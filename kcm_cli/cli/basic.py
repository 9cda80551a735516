"""`kcm graph`, `kcm equations`, `kcm jacobian`, `kcm schema`, `kcm analyze`: the symbolic
stages, one command each, and all of them at once.

sympy is imported inside the commands, numpy only under `--at` (start-up stays that of
Python plus sympy).
"""
from __future__ import annotations

import sys

import click

from kcm_cli.cli.options import (Exit, Status, design_refused, expand_option, format_option, full_option,
                                 load_or_exit,
                                 mechanism_argument, parse_assignments, set_option,
                                 simplify_option, timeout_option)


def _at_option(f):
    return click.option(
        "--at", "at", multiple=True, metavar="NAME=VALUE,...",
        help="Evaluate numerically at these pose values (others 0; branch signs eps_J +1) "
             "and print rank, corank and singular values.")(f)


def _emit(kind: str, fmt: str, *args, **kwargs) -> None:
    from kcm_cli import report

    report.emit(kind, fmt, *args, **kwargs)


# ----------------------------------------------------------------------------- graph


@click.command("graph")
@mechanism_argument
@format_option
def graph_cmd(file, fmt):
    """The mechanism graph: loops and counts.

    Counts k, t, p = 3k, c = 2t, d and μ = p − c, with the Grübler–Kutzbach mobility."""
    from kcm_cli.kinematics.graph import build_graph

    mech = load_or_exit(file)
    _emit("graph", fmt, mech, build_graph(mech))


# ------------------------------------------------------------------------- equations


@click.command("equations")
@mechanism_argument
@format_option
@simplify_option("no")
def equations_cmd(file, fmt, simplify):
    """The KCM: its c constraint equations F = 0.

    Two per joint in file order, on the pose parameters theta_L, x_L, y_L of the mobile
    links (the paper's Eqs. 11 and 16)."""
    from kcm_cli.kinematics.kcm import compile_kcm

    mech = load_or_exit(file)
    _emit("equations", fmt, compile_kcm(mech), simplify=bool(simplify))


# -------------------------------------------------------------------------- jacobian


@click.command("jacobian")
@mechanism_argument
@click.option("--reduced", is_flag=True,
              help="Eliminate unit pivots and P-joint angle branches (Eqs. 12, 17); the "
                   "corank on the C-space is preserved.")
@_at_option
@set_option("Override design parameter values of the file (with --at).")
@format_option
@simplify_option("no")
def jacobian_cmd(file, reduced, at, overrides, fmt, simplify):
    """The Jacobian JF: full, --reduced, or --at a point.

    JF is the c × p matrix of Eq. 8; with --reduced, the reduced matrix of Eqs. 12 and 17
    and what was eliminated. With --at, also its rank, corank and singular values there."""
    values = parse_assignments(at, "--at") if at else None
    design = parse_assignments(overrides, "--set") if overrides else None
    if design and values is None:
        raise click.UsageError("--set only applies together with --at")
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.kinematics.reduction import reduce_kcm

    mech = load_or_exit(file)
    kcm = compile_kcm(mech)
    target = reduce_kcm(kcm) if reduced else kcm
    evaluation = None
    if values is not None:
        from kcm_cli.io.design import DesignError
        from kcm_cli.numeric.evaluate import evaluate_jacobian, evaluate_reduced

        try:
            evaluation = (evaluate_reduced if reduced else evaluate_jacobian)(
                target, values, design)
        except DesignError as err:
            design_refused(err, "--set", bool(design))
        except ValueError as err:
            raise click.BadParameter(str(err), param_hint="--at")
    _emit("reduced" if reduced else "jacobian", fmt, target, evaluation,
          simplify=bool(simplify))


# ---------------------------------------------------------------------------- schema


@click.command("schema")
@click.option("--format", "fmt", type=click.Choice(["json"]), default="json",
              show_default=True, help="Output format (the schema is JSON).")
def schema_cmd(fmt):
    """The JSON Schema of mechanism files.

    For editors (the YAML language server) and check-jsonschema."""
    import json

    from kcm_cli.io.schema import schema

    sys.stdout.write(json.dumps(schema(), indent=2) + "\n")


# --------------------------------------------------------------------------- analyze


@click.command("analyze")
@mechanism_argument
@format_option
@timeout_option
@full_option
@simplify_option("yes for text and latex, no for json")
@expand_option
def analyze_cmd(file, fmt, deadline, simplify, expand):
    """Graph, KCM, reduced Jacobian and singular set.

    The report to read first: the mechanism, its graph counts, the KCM, the reduced
    Jacobian, and the singular set with its Grashof-type conditions."""
    from kcm_cli import report

    if simplify is None:
        simplify = fmt != "json"
    mech = load_or_exit(file)
    stages = {"mechanism": mech}
    # Text and LaTeX print each stage as it finishes, so a timeout still shows them; JSON
    # is one object at the end, with what finished.
    # A --standalone LaTeX document is written whole at the end (one preamble).
    show = _Stream(fmt) if fmt == "text" or (fmt == "latex"
                                            and not report.SETTINGS["standalone"]) else None
    try:
        _stages(mech, stages, deadline, simplify, show, expand)
    except TimeoutError as err:
        partial = getattr(err, "analysis", None)
        if partial is not None:
            stages["analysis"] = partial
            if show:
                show("conditions", partial, pose_names=stages["kcm"].pose.names, mech=mech)
        why = f"time budget of {deadline.seconds:g} s ran out: {err}"
        if show:
            show.note("Stopped: " + why)
        else:
            report.emit("overview", fmt, report.Overview(complete=False, timed_out=why,
                                                         **stages))
        raise Exit(Status.OUT_OF_TIME)
    analysis = stages.get("analysis")
    complete = analysis is None or analysis.complete
    if not show:
        report.emit("overview", fmt, report.Overview(complete=complete, **stages),
                    simplify=simplify)
    if not complete:
        raise Exit(Status.OUT_OF_TIME)


def _stages(mech, stages, deadline, simplify: bool, show, expand: bool = False) -> None:
    """Run the stages in pipeline order into `stages`, showing each as it finishes."""
    from kcm_cli.kinematics.graph import build_graph
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.kinematics.reduction import reduce_kcm
    from kcm_cli.singular.analyse import analyse

    show = show or (lambda *args, **kwargs: None)
    show("mechanism", mech)
    stages["graph"] = build_graph(mech)
    show("graph", mech, stages["graph"])
    stages["kcm"] = compile_kcm(mech)
    show("equations", stages["kcm"], simplify=simplify)
    stages["reduction"] = reduce_kcm(stages["kcm"])
    show("reduced", stages["reduction"], simplify=simplify)
    stages["analysis"] = analyse(mech, kcm=stages["kcm"], deadline=deadline, expand=expand)
    show("conditions", stages["analysis"], pose_names=stages["kcm"].pose.names, mech=mech)


class _Stream:
    """Text or LaTeX sections written as they finish, a blank line between two."""

    def __init__(self, fmt: str):
        self.fmt = fmt
        self.started = False

    def _gap(self) -> None:
        if self.started:
            sys.stdout.write("\n")
            sys.stdout.flush()
        self.started = True

    def __call__(self, kind: str, *args, **kwargs) -> None:
        self._gap()
        _emit(kind, self.fmt, *args, **kwargs)

    def note(self, text: str) -> None:
        self._gap()
        if self.fmt == "latex":
            sys.stdout.write("% " + text + "\n")
        else:
            from kcm_cli.report import write
            from kcm_cli.report.text import T

            write("text", T(text, "bold"))


COMMANDS = (graph_cmd, equations_cmd, jacobian_cmd, schema_cmd, analyze_cmd)
