"""`kcm check` and `kcm assemble`: one numeric design, checked against the conditions or
assembled.

The design is the file's values with ``--set`` applied (`io.design.resolve_design`). The
analysis gets a share of the command's one `Deadline`, so that the numeric work after it
has time left to show what was finished; out of time is status 3, with what was done.
"""
from __future__ import annotations

import click

from kcm_cli.cli.workers import workers_options
from kcm_cli.cli.options import (SEED, Exit, FiniteFloatRange, Status, design_or_exit, fail,
                                 load_or_exit,
                                 mechanism_argument, pose_values, set_option, status,
                                 text_or_json_option, timeout_option)


def analysis_of(mech, deadline, witness: bool, share: float = 1.0, kcm=None):
    """The analysis (with witnesses if `witness`), and whether it finished.

    It may use `share` of the time left before the `deadline`: the rest is for the numeric
    work that follows it (the witness search is bounded by the same share). Out of time,
    the reason is printed and what was finished is returned."""
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.singular.analyse import PartialAnalysis, analyse

    kcm = kcm or compile_kcm(mech)
    with status("analysing") as progress:
        budget = deadline.share(share).with_progress(progress)
        try:
            analysis = analyse(mech, kcm=kcm, deadline=budget)
            if witness:
                from kcm_cli.numeric.witness import attach_witnesses

                analysis = attach_witnesses(analysis, mech, kcm, budget)
            return analysis, True
        except PartialAnalysis as err:
            click.echo(f"kcm: {err}", err=True)
            return err.analysis, False


# ----------------------------------------------------------------------------- check


@click.command("check", short_help="Check a design: regular? margin to the nearest singular design.")
@mechanism_argument
@set_option()
@click.option("--min-margin", type=FiniteFloatRange(min=0.0), default=None,
              metavar="M", help="Fail (status 1) when the nearest verified singular design "
                                "is closer than M (the metric of docs/commands.md: lengths "
                                "in their units, angles weighed by L), or when no margin "
                                "could be computed.")
@click.option("--designs", "designs", type=click.Path(dir_okay=False), metavar="CSV",
              help="Check every design of this CSV file (a header of parameter names, one "
                   "design per row; columns left out keep the file's values): one output "
                   "row per design.")
@click.option("--cell/--no-cell", "with_cell", default=None,
              help="Trace the design's cell (its C-space components and joint motions). "
                   "Default: on for one design, off with --designs.")
@workers_options
@text_or_json_option
@timeout_option
def check(file, overrides, min_margin, designs, with_cell, workers, scheduler, fmt,
          deadline):
    """Is the design's C-space regular? The file's values (overridden by --set) are checked
    against every Grashof-type condition; prints the nearest singular design, the margin
    (design-space distance to it) and the design's cell (what each joint can do). With
    --designs, one CSV row (or JSON entry) per design. Exit 0 regular with margin ≥ M
    (every design), 1 singular or closer than M, 2 bad input, 3 out of time."""
    from kcm_cli import report
    from kcm_cli.numeric.check import check_design

    from kcm_cli.kinematics.kcm import compile_kcm

    mech = load_or_exit(file)
    design = design_or_exit(mech, overrides)
    if designs:  # many designs: check_many leaves with the batch's exit status
        from kcm_cli.cli.atlas import check_many

        check_many(mech, design, designs, bool(with_cell),
                   0.0 if min_margin is None else min_margin, workers, scheduler, fmt,
                   deadline)
    kcm = compile_kcm(mech)
    analysis, finished = analysis_of(mech, deadline, witness=False, share=0.75, kcm=kcm)
    try:
        # The margin step has a label of its own: the analysis's last one would stay up.
        with status("margin: the nearest singular design of each condition") as progress:
            result = check_design(mech, analysis, design, kcm=kcm,
                                  deadline=deadline.with_progress(progress))
    except (ValueError, KeyError) as err:
        fail(str(err))
    if with_cell is not False:
        import dataclasses

        from kcm_cli.numeric.cell import design_cell

        result = dataclasses.replace(result, cell=design_cell(mech, design, deadline))
    report.emit("check", fmt, result, min_margin)
    # A cell cut short by the time budget is a partial result too (by the work budget of
    # a big mechanism it is not: its notes say so, and the status stays the check's).
    cut = result.cell is not None and not result.cell.complete and deadline.expired()
    if not finished or not result.complete or cut:
        raise Exit(Status.OUT_OF_TIME)
    raise Exit(Status.OK if result.passes(min_margin) else Status.FAILED)


# -------------------------------------------------------------------------- assemble


@click.command("assemble", short_help="Solve F = 0: the assembly modes, each with its JF rank.")
@mechanism_argument
@click.option("--input", "inputs", multiple=True, metavar="NAME=VALUE,...",
              help="Pose parameters to hold (e.g. theta_link1=0.3); default: chosen "
                   "automatically, one per degree of freedom.")
@set_option()
@click.option("--starts", type=click.IntRange(1, 100000), default=64, show_default=True,
              help="Seeded random starts for Newton.")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Random seed.")
@text_or_json_option
@timeout_option
def assemble(file, inputs, overrides, starts, seed, fmt, deadline):
    """Solve F = 0 for the design's values with the inputs held: every assembly mode
    found, each with the rank of JF there (full rank c: regular). Out of time: the modes
    found so far, status 3."""
    from kcm_cli import report
    from kcm_cli.deadline import OutOfTime
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.numeric.assembly import AssemblyError, assemble as assemble_design
    from kcm_cli.numeric.lambdified import NumericKCM

    mech = load_or_exit(file)
    design = design_or_exit(mech, overrides)
    held = pose_values(mech, inputs, "--input")
    try:
        result = assemble_design(NumericKCM(compile_kcm(mech)), design, inputs=held,
                                 starts=starts, seed=seed, deadline=deadline)
    except OutOfTime as err:
        fail(str(err), Status.OUT_OF_TIME)
    except AssemblyError as err:
        fail(str(err))
    report.emit("assembly", fmt, result)
    if not result.complete:
        raise Exit(Status.OUT_OF_TIME)


COMMANDS = (check, assemble)
