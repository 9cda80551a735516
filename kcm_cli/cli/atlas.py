"""`kcm atlas`: the design space cut into cells by the conditions, each with its motion
(Grashof's classification, generalised); `--over` draws a slice as a map or a strip.

`check_many` is `kcm check --designs` (it shares ``--workers`` / ``--scheduler`` and the
progress bar of `cli.workers`).
"""
from __future__ import annotations

import click

from kcm_cli.cli.design import analysis_of
from kcm_cli.cli.workers import default_workers, progress_bar, workers_options
from kcm_cli.cli.options import (Exit, Status, design_or_exit, guarded, load_or_exit,
                                 mechanism_argument, parse_size, picture_path, set_option,
                                 size_option, text_or_json_option, timeout_option)


def parse_ranges(texts, option: str = "--range"):
    """'l1=0.5:4,l3=1:3' → {'l1': (0.5, 4.0), 'l3': (1.0, 3.0)}."""
    out = {}
    for text in texts:
        for item in text.split(","):
            name, eq, rng = item.partition("=")
            parts = rng.split(":")
            try:
                a, b = (float(v) for v in parts) if eq and len(parts) == 2 else (None, None)
            except ValueError:
                a = b = None
            if a is None or not name.strip():
                raise click.BadParameter(f"'{item}' is not NAME=A:B", param_hint=option)
            if not a < b:
                raise click.BadParameter(f"{item}: wants A < B", param_hint=option)
            out[name.strip()] = (a, b)
    return out


@click.command("atlas", short_help="The cells of the design space: what each design can do.")
@mechanism_argument
@click.option("--over", metavar="NAME[,NAME]",
              help="A 1-D (one parameter) or 2-D (two) slice through the file's design, "
                   "drawn with -o; the other parameters keep the design's values.")
@click.option("--range", "ranges", multiple=True, metavar="NAME=A:B,...",
              help="The bounds of parameters (default: (L/20, 2L) for a positive one, L "
                   "the design's largest length; [-pi, pi] for an angle; [-2L, 2L] else).")
@click.option("--samples", type=click.IntRange(2, 1000000), default=None, metavar="N",
              help="Sampled designs (default 4000) or, with --over, grid points per axis "
                   "(default 400 for a strip, 120 for a map).")
@click.option("--confirm/--no-confirm", default=True, show_default=True,
              help="Trace a second design of every cell to confirm its label.")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="With --over: the map (2-D) or strip (1-D), .png or .svg.")
@set_option()
@size_option
@workers_options
@text_or_json_option
@timeout_option
def atlas(file, over, ranges, samples, confirm, output, overrides, size, workers, scheduler,
          fmt, deadline):
    """The design space cut into cells by the Grashof-type conditions (and so by the
    assembly boundary); each cell with a representative design, whether it assembles,
    the number of connected components of its C-space and, per component, which R joints
    turn fully and the range of the others and of every P joint. Four-bar cells get
    Barker's names. Exit 0, 2 bad input, 3 out of time (the cells traced so far)."""
    from kcm_cli import report
    from kcm_cli.numeric.atlas import build_atlas

    names = [n.strip() for n in over.split(",")] if over else []
    if output and not names:
        raise click.UsageError("-o draws a slice: give --over NAME or --over NAME,NAME")
    if output:
        picture_path(output)
    wh = parse_size(size)
    box = parse_ranges(ranges)
    mech = load_or_exit(file)
    design = design_or_exit(mech, overrides)
    analysis, finished = analysis_of(mech, deadline, witness=False, share=0.3)
    with progress_bar("tracing cells") as tick:
        result = guarded(build_atlas, mech, analysis, design, over=names, ranges=box,
                         samples=samples, confirm=confirm, workers=default_workers(workers),
                         scheduler=scheduler, deadline=deadline, progress=tick)
    if output:
        from kcm_cli.report.figures.atlas import draw_atlas

        guarded(draw_atlas, result, output, wh)
    report.emit("atlas", fmt, result, output)
    if not finished or not result.complete:
        raise Exit(Status.OUT_OF_TIME)


def check_many(mech, design, path, with_cell, min_margin, workers, scheduler, fmt, deadline):
    """`kcm check FILE --designs CSV`: one row per design; exit 0 when every design is
    regular with margin ≥ M, 1 otherwise, 2 bad input, 3 out of time."""
    from kcm_cli import report
    from kcm_cli.numeric.batch import DesignsError, check_designs, read_designs

    try:
        X = read_designs(path, mech, dict(design.items()))
    except DesignsError as err:
        click.echo(str(err), err=True)
        raise Exit(Status.BAD_INPUT)
    analysis, finished = analysis_of(mech, deadline, witness=False, share=0.5)
    with progress_bar("checking designs") as tick:
        batch = guarded(check_designs, mech, analysis, X, cells=with_cell,
                        min_margin=min_margin, workers=default_workers(workers),
                        scheduler=scheduler, deadline=deadline, progress=tick)
    report.emit("designs", fmt, batch)
    if not finished or not batch.complete:
        raise Exit(Status.OUT_OF_TIME)
    raise Exit(Status.OK if batch.passes() else Status.FAILED)


COMMANDS = (atlas,)
