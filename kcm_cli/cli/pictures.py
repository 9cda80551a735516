"""`kcm draw`, `kcm cspace`, `kcm report`: pictures of a design and the HTML page.

What a picture shows is computed by `numeric` (`scene`, `cspace`), drawn by
`report.figures`; the page by `report.html`. A bad request or an unwritable path is one
line and status 2; out of time, what was finished is written and the status is 3.
"""
from __future__ import annotations

import click

from kcm_cli.cli.design import analysis_of
from kcm_cli.cli.options import (Exit, FiniteFloatRange, Status, not_the_input, design_or_exit, fail, guarded, load_or_exit,
                                 mechanism_argument, output_option, parse_size, parse_sweep,
                                 picture_path, pose_values, resolve_or_exit, set_option,
                                 size_option, status, text_or_json_option, timeout_option)

# ------------------------------------------------------------------------------ draw


@click.command("draw", short_help="Draw the mechanism, or a witness with its self-stress.")
@mechanism_argument
@output_option()
@click.option("--witness", "witness", metavar="CONDITION_ID",
              help="Draw that condition's witness (a singular configuration) with its "
                   "self-stress; ids as printed by `kcm grashof`.")
@click.option("--pose", "pose", multiple=True, metavar="NAME=VALUE,...",
              help="Pose parameters: all of them, or inputs to assemble from.")
@click.option("--mode", type=click.IntRange(min=1), default=1, show_default=True,
              help="Which assembly mode to draw (as numbered by `kcm assemble`).")
@set_option()
@size_option
@timeout_option
def draw(file, output, witness, pose, mode, overrides, size, deadline):
    """A drawing of the mechanism: links as bars or plates, R joints as circles, P joints
    as slider blocks on their guides, the base hatched. PNG or SVG by the -o suffix."""
    from kcm_cli import report
    from kcm_cli.numeric import scene as scenes
    from kcm_cli.report.figures.mechanism import save_scene

    path = picture_path(not_the_input(output, file))
    wh = parse_size(size)
    mech = load_or_exit(file)
    if witness:
        if pose or overrides:
            raise click.UsageError("--witness draws the witness's own design and pose; "
                                   "it does not take --pose or --set")
        analysis, finished = analysis_of(mech, deadline, witness=True, share=0.9)
        try:
            d = guarded(scenes.witness_scene_of, mech, analysis, witness, finished)
        except scenes.UnknownCondition as err:
            raise click.BadParameter(str(err), param_hint="--witness")
        guarded(save_scene, d, path, wh)
        report.emit("drawing", "text", path, wh, d, witness)
        return
    design = design_or_exit(mech, overrides)
    held = pose_values(mech, pose, "--pose")
    d = guarded(scenes.configuration_scene, mech, design=design, pose=held, mode=mode - 1,
                deadline=deadline)
    guarded(save_scene, d, path, wh)
    report.emit("drawing", "text", path, wh, d)
    if not d.complete:
        click.echo("kcm: the time budget ran out during the assembly: the drawing shows a "
                   "mode found so far (numbering may differ from a full run)", err=True)
        raise Exit(Status.OUT_OF_TIME)


# ---------------------------------------------------------------------------- cspace


@click.command("cspace", short_help="Plot the C-space of a 1-dof mechanism; --sweep a parameter.")
@mechanism_argument
@output_option()
@click.option("--axes", metavar="NAME,NAME",
              help="The two pose parameters to plot, e.g. theta_crank,theta_rocker. "
                   "Default: the first and the last angle that move along the C-space (a "
                   "four-bar's input and output); with fewer than two moving angles, the "
                   "translations that move most.")
@click.option("--sweep", metavar="PARAM=A:B:N",
              help="Trace the C-space for N designs with PARAM from A to B and print the "
                   "number of components of each.")
@set_option()
@size_option
@click.option("--step", type=FiniteFloatRange(1e-4, 0.5), default=0.05, show_default=True,
              help="Continuation step (scaled units: radians, lengths / median length); "
                   "components closer than about one step count as one.")
@text_or_json_option
@timeout_option
def cspace(file, output, axes, sweep, overrides, size, step, fmt, deadline):
    """The C-space of a 1-dof mechanism, traced numerically and projected on two pose
    parameters; singular (crossing) points are marked. With --sweep, how the curve
    changes topology as a design parameter crosses a Grashof-type condition. Tracing is
    bounded by a work budget that shrinks with the size of JF, and by --timeout: a trace
    cut short is drawn as far as it went, status 3."""
    from kcm_cli import report
    from kcm_cli.numeric import cspace as core
    from kcm_cli.report.figures import cspace as figures

    path = picture_path(not_the_input(output, file))
    wh = parse_size(size)
    mech = load_or_exit(file)
    try:
        core.refuse_not_one_dof(mech)  # at once, from the counts: before any work
    except core.NotOneDof as err:
        fail(str(err))
    design = design_or_exit(mech, overrides)
    axes_t = _axes(mech, axes)
    if sweep is not None:
        param, a, b, n = parse_sweep(sweep)
        for end in (a, b):  # every design of the sweep lies between these two
            resolve_or_exit(mech, {**design, param: end}, "--sweep")
        sw = guarded(core.sweep_cspace, mech, param, a, b, n, design=design, step=step,
                     deadline=deadline)
        guarded(figures.save_sweep, mech.name, sw, a, b, axes_t or core.sweep_axes(sw),
                path, wh)
        report.emit("sweep", fmt, sw, path)
        if not sw.complete:
            raise Exit(Status.OUT_OF_TIME)
        return
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.numeric.lambdified import NumericKCM

    num = NumericKCM(compile_kcm(mech))
    cs = guarded(core.trace_cspace, num, design, step=step, deadline=deadline)
    used = axes_t or core.default_axes(cs)
    guarded(figures.save_cspace, mech.name, cs, used, path, wh)
    report.emit("cspace", fmt, cs, used, path)
    if not cs.complete:
        raise Exit(Status.OUT_OF_TIME)


def _axes(mech, text):
    """The two pose parameters of ``--axes NAME,NAME`` (None: the default choice)."""
    if text is None:
        return None
    from kcm_cli.io.model import pose_names
    from kcm_cli.numeric.cspace import check_axes

    axes = tuple(a.strip() for a in text.split(","))
    try:
        check_axes([n for link in mech.mobile_links for n in pose_names(link)], axes)
    except ValueError as err:
        raise click.BadParameter(str(err), param_hint="--axes")
    return axes


# ---------------------------------------------------------------------------- report


@click.command("report", short_help="The whole analysis as one self-contained HTML page.")
@mechanism_argument
@output_option(help="Output page (.html).")
@set_option()
@timeout_option
def report(file, output, overrides, deadline):
    """One self-contained HTML page with the whole analysis: summary, graph counts, KCM,
    reduced Jacobian, conditions with witnesses, the design check and pictures."""
    from kcm_cli import report as reports
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.numeric.dossier import build_dossier

    not_the_input(output, file)
    if not output.lower().endswith((".html", ".htm")):
        raise click.BadParameter(f"'{output}': the report is HTML, name it *.html",
                                 param_hint="-o")
    mech = load_or_exit(file)
    design = design_or_exit(mech, overrides)
    kcm = compile_kcm(mech)
    analysis, finished = analysis_of(mech, deadline, witness=True, share=0.6, kcm=kcm)
    with status("report: the design check, C-space and pictures") as progress:
        dossier = guarded(build_dossier, mech, analysis, design=design, complete=finished,
                          deadline=deadline.with_progress(progress), kcm=kcm)
    page = guarded(reports.render, "report", "html", dossier, deadline=deadline)
    try:
        with open(output, "w", encoding="utf-8") as f:
            f.write(page.html)
    except OSError as err:
        fail(f"cannot write {output}: {err.strerror or err}")
    reports.emit("report", "text", page, output)
    if not page.complete:
        if page.skipped:
            click.echo("kcm: the time budget ran out; not done: " + "; ".join(page.skipped),
                       err=True)
        raise Exit(Status.OUT_OF_TIME)


COMMANDS = (draw, cspace, report)
