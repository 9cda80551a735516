"""`kcm singular` and `kcm grashof`: the singular set Σ and the Grashof-type conditions.

Both run the same analysis (`singular.analyse`, witnesses by `numeric.witness`); `singular`
leads with the pose side (supports, pose conditions, codimension), `grashof` with the
design side (factors). Exit 3 with what finished when `--timeout` runs out.
"""
from __future__ import annotations

import click

from kcm_cli.cli.options import (SEED, Exit, Status, expand_option, format_option, full_option,
                                 load_or_exit, mechanism_argument, status, timeout_option)


def _run(file: str, fmt: str, deadline, witness: bool, seed: int, view: str,
         crosscheck: bool = False, expand: bool = False):
    from kcm_cli import report
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.singular.analyse import PartialAnalysis, analyse

    mech = load_or_exit(file)
    kcm = compile_kcm(mech)
    try:
        with status("analysing", quiet=fmt == "json") as progress:
            budget = deadline.with_progress(progress)
            analysis = analyse(mech, kcm=kcm, deadline=budget, crosscheck=crosscheck,
                               expand=expand)
            if witness:
                from kcm_cli.numeric.witness import attach_witnesses

                analysis = attach_witnesses(analysis, mech, kcm, budget, seed=seed)
    except PartialAnalysis as part:
        report.emit("conditions", fmt, part.analysis, pose_names=kcm.pose.names, view=view,
                    mech=mech)
        click.echo(f"kcm: {part} (budget {deadline.seconds:g} s); what finished is printed "
                   "above. Try a larger --timeout, or numeric values for some parameters.",
                   err=True)
        raise Exit(Status.OUT_OF_TIME)
    report.emit("conditions", fmt, analysis, pose_names=kcm.pose.names, view=view, mech=mech)
    if witness and any(c.witness is not None and not c.witness.found for c in analysis.conditions):
        click.echo("kcm: some conditions have no numerical witness (flagged above)", err=True)


def _options(f):
    f = expand_option(f)
    f = click.option("--crosscheck", is_flag=True,
                     help="Also eliminate the pose parameters by a Gröbner basis of the reduced "
                          "system (small mechanisms; at most 60 s) and compare.")(f)
    f = click.option("--seed", type=SEED, default=0, show_default=True,
                     help="Seed of the witness search (results are deterministic).")(f)
    f = click.option("--witness/--no-witness", default=False,
                     help="Check every condition numerically: a design on it and a singular "
                          "configuration (smallest singular value of JF ~ 0).")(f)
    return full_option(timeout_option(format_option(mechanism_argument(f))))


@click.command("grashof")
@_options
def grashof(file, fmt, deadline, witness, seed, crosscheck, expand):
    """Grashof-type conditions: the designs whose C-space is singular (Eqs. 14, 19, 20)."""
    _run(file, fmt, deadline, witness, seed, "grashof", crosscheck, expand)


@click.command("singular")
@_options
def singular(file, fmt, deadline, witness, seed, crosscheck, expand):
    """The singular set of the KCM on the C-space, by corank, with pose conditions (Eqs. 13, 18, 20)."""
    _run(file, fmt, deadline, witness, seed, "singular", crosscheck, expand)


COMMANDS = (grashof, singular)
