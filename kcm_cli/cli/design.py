"""`kcm check`, `kcm assemble`, `kcm draw`, `kcm cspace`, `kcm report`: numeric designs,
CI checks and pictures (part 3).

Thin: options → request → core (`check`, `assembly`, `draw`, `cspace`, `htmlreport`) →
text or JSON → exit status (FORMAT.md: 0 success, 1 failed check, 2 bad input, 3 timeout).
Every bad option is one line on stderr and status 2, never a traceback.

Budgets: each command starts its one `Deadline` (kcm_cli.deadline) at its start (`--timeout`
seconds later) and hands it down; the analysis of part 2 gets a share of it, so that the
numeric work after it (check refinement, assembly, tracing, pictures) has time left to show
what was finished. Out of time is status 3, with whatever was done printed or written.
"""
from __future__ import annotations

import re
from typing import Dict, Optional, Sequence, Tuple

import click

from kcm_cli.deadline import Deadline
from kcm_cli.cli.common import (Exit, load_or_exit, mechanism_argument, parse_assignments,
                                status, timeout_option)

_SIZE = re.compile(r"\s*(\d+)\s*[xX×]\s*(\d+)\s*$")


def _fail(message: str, code: int = 2):
    click.echo(f"kcm: {message}", err=True)
    raise Exit(code)


def _design(mech, overrides: Sequence[str]) -> Optional[Dict[str, float]]:
    """--set values, checked against the file's parameters; every parameter needs a value."""
    design = parse_assignments(overrides, "--set") if overrides else {}
    names = [p.name for p in mech.parameters]
    unknown = [n for n in design if n not in names]
    if unknown:
        raise click.BadParameter(
            f"unknown design parameter(s) {', '.join(unknown)}; the file has "
            + ", ".join(names), param_hint="--set")
    missing = [p.name for p in mech.parameters if p.value is None and p.name not in design]
    if missing:
        raise click.BadParameter(
            f"no value for design parameter(s) {', '.join(missing)}: give them in the file "
            "or with --set NAME=VALUE", param_hint="--set")
    for p in mech.parameters:
        v = design.get(p.name, p.value)
        if p.positive and v is not None and v <= 0:
            raise click.BadParameter(f"{p.name} is declared positive, got {v:g}",
                                     param_hint="--set")
        if p.nonzero and v is not None and v == 0:
            raise click.BadParameter(f"{p.name} is declared nonzero, got 0", param_hint="--set")
    from kcm_cli.io.design import design_problems

    # The loader refuses coordinates that are not finite or not real at the file's values;
    # --set can still reach such a design (1/(l1 - l2) with l1 = l2).
    bad = design_problems(mech, [design.get(p.name, p.value) for p in mech.parameters])
    if bad:
        for line in bad:
            click.echo(f"kcm: {'--set: ' if design else ''}{line}", err=True)
        raise Exit(2)
    return design or None


def _pose_values(mech, texts: Sequence[str], option: str) -> Optional[Dict[str, float]]:
    from kcm_cli.io.model import pose_names

    values = parse_assignments(texts, option) if texts else {}
    names = [n for l in mech.mobile_links for n in pose_names(l)]
    unknown = [n for n in values if n not in names]
    if unknown:
        raise click.BadParameter(f"unknown pose parameter(s) {', '.join(unknown)}; the "
                                 "mechanism has " + ", ".join(names), param_hint=option)
    return values or None


def _size(text: str) -> Tuple[int, int]:
    m = _SIZE.match(text or "")
    if not m:
        raise click.BadParameter(f"{text!r} is not WIDTHxHEIGHT (e.g. 800x600)",
                                 param_hint="--size")
    w, h = int(m.group(1)), int(m.group(2))
    if not (50 <= w <= 8000 and 50 <= h <= 8000):
        raise click.BadParameter(f"{w}x{h}: each side must be 50 … 8000 pixels",
                                 param_hint="--size")
    return w, h


def _output(path: str) -> str:
    from kcm_cli.report.figures.style import output_kind

    try:
        output_kind(path)
    except ValueError as err:
        raise click.BadParameter(str(err), param_hint="-o")
    return path


def _parse_sweep(text: str) -> Tuple[str, float, float, int]:
    """'l1=1:3:5' → ('l1', 1.0, 3.0, 5); a one-line usage error otherwise."""
    name, eq, rng = text.partition("=")
    parts = rng.split(":")
    if not eq or not name.strip() or len(parts) != 3:
        raise click.BadParameter(f"--sweep wants PARAM=A:B:N, got '{text}'", param_hint="--sweep")
    try:
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise click.BadParameter(f"--sweep wants PARAM=A:B:N with numbers A, B and a count N, "
                                 f"got '{text}'", param_hint="--sweep") from None
    if n < 1 or n > 100:
        raise click.BadParameter(f"--sweep: N must be between 1 and 100, got {n}",
                                 param_hint="--sweep")
    return name.strip(), a, b, n


def _text_or_json(f):
    return click.option("--format", "fmt", type=click.Choice(["text", "json"]),
                        default="text", show_default=True, help="Output format.")(f)


def _set_option(f):
    return click.option("--set", "overrides", multiple=True, metavar="NAME=VALUE,...",
                        help="Override design parameter values of the file.")(f)


def _size_option(f):
    return click.option("--size", default="800x600", show_default=True, metavar="WxH",
                        help="Picture size in pixels.")(f)


def _out_option(required=True, help="Output picture: .png or .svg."):
    def deco(f):
        return click.option("-o", "--output", "output", required=required,
                            type=click.Path(dir_okay=False), help=help)(f)
    return deco


def _analyse(mech, deadline, witness: bool, share: float = 1.0, kcm=None):
    """The analysis, and whether it finished (PartialAnalysis → what was done).

    It may use `share` of the time left before the `deadline`: the rest is for the numeric
    work that follows it (the witness search is bounded by the same share)."""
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


def _write_guard(fn, *args, **kwargs):
    """Run a core call that writes a file; bad requests and unwritable paths → status 2,
    out of time before anything could be shown → status 3."""
    from kcm_cli.deadline import OutOfTime
    from kcm_cli.numeric.assembly import AssemblyError

    try:
        return fn(*args, **kwargs)
    except OutOfTime as err:
        _fail(str(err), 3)
    except (AssemblyError, ValueError, KeyError) as err:
        _fail(str(err).strip("'\""))
    except OSError as err:
        _fail(f"cannot write {getattr(err, 'filename', '') or 'the output'}: "
              f"{err.strerror or err}")


# ----------------------------------------------------------------------------- check


@click.command("check", short_help="Check a design: regular? margin to the nearest singular design.")
@mechanism_argument
@_set_option
@click.option("--min-margin", type=click.FloatRange(min=0.0), default=0.0, show_default=True,
              metavar="M", help="Fail (status 1) when the nearest singular design is closer "
                                "than M, in the parameters' own units.")
@_text_or_json
@timeout_option
def check(file, overrides, min_margin, fmt, timeout):
    """Is the design's C-space regular? The file's values (overridden by --set) are checked
    against every Grashof-type condition; prints the nearest singular design and the margin
    (design-space distance to it). Exit 0 regular with margin ≥ M, 1 singular or closer
    than M, 2 bad input, 3 out of time."""
    from kcm_cli import report
    from kcm_cli.numeric.check import check_design

    deadline = Deadline(timeout)
    mech = load_or_exit(file)
    design = _design(mech, overrides)
    analysis, finished = _analyse(mech, deadline, witness=False, share=0.75)
    try:
        result = check_design(mech, analysis, design, deadline=deadline)
    except (ValueError, KeyError) as err:
        _fail(str(err))
    report.emit("check", fmt, result, min_margin)
    if not finished or not result.complete:
        raise Exit(3)
    raise Exit(0 if result.passes(min_margin) else 1)


# -------------------------------------------------------------------------- assemble


@click.command("assemble", short_help="Solve F = 0: the assembly modes, each with its JF rank.")
@mechanism_argument
@click.option("--input", "inputs", multiple=True, metavar="NAME=VALUE,...",
              help="Pose parameters to hold (e.g. theta_link1=0.3); default: chosen "
                   "automatically, one per degree of freedom.")
@_set_option
@click.option("--starts", type=click.IntRange(1, 100000), default=64, show_default=True,
              help="Seeded random starts for Newton.")
@click.option("--seed", type=int, default=0, show_default=True, help="Random seed.")
@_text_or_json
@timeout_option
def assemble(file, inputs, overrides, starts, seed, fmt, timeout):
    """Solve F = 0 for the design's values with the inputs held: every assembly mode
    found, each with the rank of JF there (full rank c: regular). Out of time: the modes
    found so far, status 3."""
    from kcm_cli import report
    from kcm_cli.deadline import OutOfTime
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.numeric.assembly import AssemblyError, assemble as assemble_core
    from kcm_cli.numeric.lambdified import NumericKCM

    deadline = Deadline(timeout)
    mech = load_or_exit(file)
    design = _design(mech, overrides)
    held = _pose_values(mech, inputs, "--input")
    if not mech.mobile_links:
        _fail("no pose parameters (the base is the only link): nothing to assemble")
    num = NumericKCM(compile_kcm(mech))
    try:
        result = assemble_core(num, design, inputs=held, starts=starts, seed=seed,
                               deadline=deadline)
    except OutOfTime as err:
        _fail(str(err), 3)
    except AssemblyError as err:
        _fail(str(err))
    report.emit("assembly", fmt, result)
    if not result.complete:
        raise Exit(3)


# ------------------------------------------------------------------------------ draw


@click.command("draw", short_help="Draw the mechanism, or a witness with its self-stress.")
@mechanism_argument
@_out_option()
@click.option("--witness", "witness", metavar="CONDITION_ID",
              help="Draw that condition's witness (a singular configuration) with its "
                   "self-stress; ids as printed by `kcm grashof`.")
@click.option("--pose", "pose", multiple=True, metavar="NAME=VALUE,...",
              help="Pose parameters: all of them, or inputs to assemble from.")
@click.option("--mode", type=click.IntRange(min=1), default=1, show_default=True,
              help="Which assembly mode to draw (as numbered by `kcm assemble`).")
@_set_option
@_size_option
@timeout_option
def draw(file, output, witness, pose, mode, overrides, size, timeout):
    """A drawing of the mechanism: links as bars or plates, R joints as circles, P joints
    as slider blocks on their guides, the base hatched. PNG or SVG by the -o suffix."""
    from kcm_cli import report
    from kcm_cli.numeric import scene as scenes
    from kcm_cli.report.figures.mechanism import save_scene

    deadline = Deadline(timeout)
    path = _output(output)
    wh = _size(size)
    mech = load_or_exit(file)
    if witness:
        if pose or overrides:
            raise click.UsageError("--witness draws the witness's own design and pose; "
                                   "it does not take --pose or --set")
        analysis, finished = _analyse(mech, deadline, witness=True, share=0.9)
        ids = [c.id for c in analysis.conditions]
        cond = next((c for c in analysis.conditions if c.id == witness), None)
        if cond is None:
            if not finished:
                _fail(f"condition {witness} was not reached in the time budget", 3)
            raise click.BadParameter(f"no condition {witness!r}; the conditions are "
                                     + (", ".join(ids) or "none"), param_hint="--witness")
        if (cond.witness is None or not cond.witness.found) and not finished:
            _fail(f"the time budget ran out before the witness of {witness} was found", 3)
        d = _write_guard(scenes.witness_scene, mech, cond)
        _write_guard(save_scene, d, path, wh)
        report.emit("drawing", "text", path, wh, d, cond.id)
        return
    design = _design(mech, overrides)
    held = _pose_values(mech, pose, "--pose")
    d = _write_guard(scenes.configuration_scene, mech, design=design, pose=held,
                     mode=mode - 1, deadline=deadline)
    _write_guard(save_scene, d, path, wh)
    report.emit("drawing", "text", path, wh, d)
    if not d.complete:
        click.echo("kcm: the time budget ran out during the assembly: the drawing shows a "
                   "mode found so far (numbering may differ from a full run)", err=True)
        raise Exit(3)


# ---------------------------------------------------------------------------- cspace


@click.command("cspace", short_help="Plot the C-space of a 1-dof mechanism; --sweep a parameter.")
@mechanism_argument
@_out_option()
@click.option("--axes", metavar="NAME,NAME",
              help="The two pose parameters to plot (default: the first two angles that "
                   "move).")
@click.option("--sweep", metavar="PARAM=A:B:N",
              help="Trace the C-space for N designs with PARAM from A to B and print the "
                   "number of components of each.")
@_set_option
@_size_option
@click.option("--step", type=click.FloatRange(1e-4, 0.5), default=0.05, show_default=True,
              help="Continuation step (scaled units: radians, lengths / median length); "
                   "components closer than about one step count as one.")
@_text_or_json
@timeout_option
def cspace(file, output, axes, sweep, overrides, size, step, fmt, timeout):
    """The C-space of a 1-dof mechanism, traced numerically and projected on two pose
    parameters; singular (crossing) points are marked. With --sweep, how the curve
    changes topology as a design parameter crosses a Grashof-type condition. Tracing is
    bounded by a work budget that shrinks with the size of JF, and by --timeout: a trace
    cut short is drawn as far as it went, status 3."""
    from kcm_cli import report
    from kcm_cli.numeric import cspace as core
    from kcm_cli.report.figures import cspace as figures

    deadline = Deadline(timeout)
    path = _output(output)
    wh = _size(size)
    mech = load_or_exit(file)
    try:
        core.refuse_not_one_dof(mech)  # at once, from the counts: before any work
    except core.NotOneDof as err:
        _fail(str(err))
    design = _design(mech, overrides)
    axes_t = None
    if axes is not None:
        axes_t = tuple(a.strip() for a in axes.split(","))
        from kcm_cli.io.model import pose_names

        names = [n for l in mech.mobile_links for n in pose_names(l)]
        try:
            core.check_axes(names, axes_t)
        except ValueError as err:
            raise click.BadParameter(str(err), param_hint="--axes")
    if sweep is not None:
        param, a, b, n = _parse_sweep(sweep)
        if param not in [p.name for p in mech.parameters]:
            raise click.BadParameter(f"unknown design parameter {param!r}; the file has "
                                     + ", ".join(p.name for p in mech.parameters),
                                     param_hint="--sweep")
        sw = _write_guard(core.sweep_cspace, mech, param, a, b, n, design=design, step=step,
                          deadline=deadline)
        first = next((c for c in sw.spaces if c.curves), sw.spaces[0])
        _write_guard(figures.save_sweep, mech.name, sw, a, b,
                     axes_t or core.default_axes(first), path, wh)
        report.emit("sweep", fmt, sw, path)
        if not sw.complete:
            raise Exit(3)
        return
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.numeric.lambdified import NumericKCM

    num = NumericKCM(compile_kcm(mech))
    cs = _write_guard(core.trace_cspace, num, design, step=step, deadline=deadline)
    used = axes_t or core.default_axes(cs)
    _write_guard(figures.save_cspace, mech.name, cs, used, path, wh)
    report.emit("cspace", fmt, cs, used, path)
    if not cs.complete:
        raise Exit(3)


# ---------------------------------------------------------------------------- report


@click.command("report", short_help="The whole analysis as one self-contained HTML page.")
@mechanism_argument
@_out_option(help="Output page (.html).")
@_set_option
@timeout_option
def report(file, output, overrides, timeout):
    """One self-contained HTML page with the whole analysis: summary, graph counts, KCM,
    reduced Jacobian, conditions with witnesses, the design check and pictures."""
    from kcm_cli import report as reports
    from kcm_cli.kinematics.kcm import compile_kcm
    from kcm_cli.numeric.dossier import build_dossier

    deadline = Deadline(timeout)
    if not output.lower().endswith((".html", ".htm")):
        raise click.BadParameter(f"'{output}': the report is HTML, name it *.html",
                                 param_hint="-o")
    mech = load_or_exit(file)
    design = _design(mech, overrides)
    kcm = compile_kcm(mech)
    analysis, finished = _analyse(mech, deadline, witness=True, share=0.6, kcm=kcm)
    dossier = _write_guard(build_dossier, mech, analysis, design=design, complete=finished,
                           deadline=deadline, kcm=kcm)
    page = _write_guard(reports.render, "report", "html", dossier, deadline=deadline)
    try:
        with open(output, "w", encoding="utf-8") as f:
            f.write(page.html)
    except OSError as err:
        _fail(f"cannot write {output}: {err.strerror or err}")
    reports.emit("report", "text", page, output)
    if not page.complete:
        if page.skipped:
            click.echo("kcm: the time budget ran out; not done: " + "; ".join(page.skipped),
                       err=True)
        raise Exit(3)


COMMANDS = (check, assemble, draw, cspace, report)
