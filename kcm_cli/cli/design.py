"""`kcm check` and `kcm assemble`: one numeric design, checked against the conditions or
assembled.

The design is the file's values with ``--set`` applied (`io.design.resolve_design`). The
analysis gets a share of the command's one `Deadline`, so that the numeric work after it
has time left to show what was finished; out of time is status 3, with what was done.
"""
from __future__ import annotations

import click

from kcm_cli.cli.options import (SEED, Exit, FiniteFloatRange, Status, design_or_exit, fail, load_or_exit,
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
@click.option("--min-margin", type=FiniteFloatRange(min=0.0), default=0.0, show_default=True,
              metavar="M", help="Fail (status 1) when the nearest singular design is closer "
                                "than M, in the parameters' own units.")
@text_or_json_option
@timeout_option
def check(file, overrides, min_margin, fmt, deadline):
    """Is the design's C-space regular? The file's values (overridden by --set) are checked
    against every Grashof-type condition; prints the nearest singular design and the margin
    (design-space distance to it). Exit 0 regular with margin ≥ M, 1 singular or closer
    than M, 2 bad input, 3 out of time."""
    from kcm_cli import report
    from kcm_cli.numeric.check import check_design

    mech = load_or_exit(file)
    design = design_or_exit(mech, overrides)
    analysis, finished = analysis_of(mech, deadline, witness=False, share=0.75)
    try:
        result = check_design(mech, analysis, design, deadline=deadline)
    except (ValueError, KeyError) as err:
        fail(str(err))
    report.emit("check", fmt, result, min_margin)
    if not finished or not result.complete:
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
