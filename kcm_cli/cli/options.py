"""What every command shares: its options, their parsing, and how it leaves.

Options are parsed here into the objects the pipeline takes (a `Deadline` for
``--timeout``, a `Design` for ``--set``, pose values for ``--at``/``--input``/``--pose``,
a picture size, an output path), each bad one a one-line usage error and exit status 2.
Exit statuses (docs/commands.md): 0 success, 1 a failed check, 2 bad input or usage,
3 out of time budget.
"""
from __future__ import annotations

import enum
import math
import re
import sys
from contextlib import contextmanager
from typing import Dict, Optional, Sequence, Tuple

import click

FORMATS = ("text", "json", "latex")


class Status(enum.IntEnum):
    """The exit statuses of every command."""

    OK = 0
    FAILED = 1  # a check that did not pass (`kcm check`)
    BAD_INPUT = 2  # bad file, option or design
    OUT_OF_TIME = 3  # the --timeout budget ran out; what finished was written


class Exit(Exception):
    """Leave with an exit status after output has been written."""

    def __init__(self, code: int):
        self.code = int(code)


def fail(message: str, code: int = Status.BAD_INPUT):
    """`kcm: message` on stderr, then leave with `code`."""
    click.echo(f"kcm: {message}", err=True)
    raise Exit(code)


def load_or_exit(path: str):
    """The mechanism in `path`, or every problem on stderr (one line each) and status 2."""
    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.io.model import MechanismError

    from kcm_cli.deadline import release_hard_stop

    try:
        mech = load_mechanism(path)
    except MechanismError as err:
        for line in err.problems:
            click.echo(line, err=True)
        raise Exit(Status.BAD_INPUT)
    release_hard_stop()  # the --timeout binds from here on (deadline.py)
    return mech


@contextmanager
def status(message: str, quiet: bool = False):
    """A rich status line on a terminal's stderr, naming the step being worked on; yields
    the progress callback for the command's `Deadline` (None on a pipe or when `quiet`)."""
    if quiet or not sys.stderr.isatty():
        yield None
        return
    from kcm_cli.report.text import console  # colour as --color/--no-color/NO_COLOR say

    with console(stderr=True).status(f"kcm: {message}…") as st:
        yield lambda label: st.update(f"kcm: {label}")


# ------------------------------------------------------------------- option decorators


class FiniteFloatRange(click.FloatRange):
    """A float range that also refuses NaN and infinities (click's comparisons let NaN
    through every bound: `--timeout nan` would be no budget at all)."""

    def convert(self, value, param, ctx):
        number = super().convert(value, param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return number


class _Seed(click.types.IntParamType):
    """A seed of numpy's generators: an integer 0 … 2**63 − 1 (numpy refuses negative
    seeds, deep inside a command). Shown as INTEGER in the help."""

    def convert(self, value, param, ctx):
        number = super().convert(value, param, ctx)
        if not 0 <= number < 2 ** 63:
            self.fail(f"{number} is not a seed (an integer 0 … 2**63 - 1)", param, ctx)
        return number


SEED = _Seed()


def format_option(f):
    """``--format text|json|latex``, and ``--standalone`` for LaTeX documents."""
    f = standalone_option(f)
    return click.option("--format", "fmt", type=click.Choice(FORMATS), default="text",
                        show_default=True, help="Output format.")(f)


def text_or_json_option(f):
    return click.option("--format", "fmt", type=click.Choice(["text", "json"]),
                        default="text", show_default=True, help="Output format.")(f)


def _set_full(ctx, param, full):
    if full:
        from kcm_cli import report

        report.configure(full=True)
    return full


def full_option(f):
    """``--full``: over-long expressions whole on a terminal too (a pipe always gets them
    whole); the command does not see it."""
    return click.option("--full", is_flag=True, expose_value=False, callback=_set_full,
                        help="Print every expression whole on a terminal too (there, "
                             "expressions over 400 characters are shortened, with their "
                             "size; into a pipe or file they are always whole).")(f)


def _set_standalone(ctx, param, on):
    if on:
        from kcm_cli import report

        report.configure(standalone=True)
    return on


def standalone_option(f):
    """``--standalone``: LaTeX output as a whole document (the command does not see it)."""
    return click.option("--standalone", is_flag=True, expose_value=False,
                        callback=_set_standalone,
                        help="With --format latex: a whole document pdflatex compiles "
                             "(preamble with amsmath and amssymb, \\begin{document} … "
                             "\\end{document}) instead of fragments to paste.")(f)


def _start_deadline(ctx, param, seconds):
    from kcm_cli.deadline import Deadline, arm_hard_stop

    deadline = Deadline(seconds)
    from kcm_cli import cli

    if cli._SUPERVISED[0]:
        # In the `kcm` process only (its supervisor kills at the budget + 1.8 s anyway):
        # binding even inside one long sympy call (deadline.py). Called in-process
        # (tests, library users), the deadline stays cooperative.
        arm_hard_stop(deadline)
    return deadline


def timeout_option(f):
    """``--timeout SECONDS``, handed to the command as its `deadline`: the one budget of
    the whole command, started when the command line is parsed."""
    return click.option("--timeout", "deadline", type=FiniteFloatRange(min=0.1),
                        default=300.0, show_default=True, metavar="SECONDS",
                        callback=_start_deadline,
                        help="Time budget for the whole command; exit status 3, with what was finished, when it runs out.")(f)


def expand_option(f):
    """--expand: conditions with square-root arms multiplied out into polynomials, whatever
    their size (by default only within the size budget; beyond, the ± form)."""
    return click.option("--expand", is_flag=True,
                        help="Multiply out conditions with square-root arms into polynomials "
                             "whatever their size (default: only within 20,000 characters "
                             "per factor; beyond, the ± form, each root positive).")(f)


def mechanism_argument(f):
    return click.argument("file", type=click.Path(dir_okay=False))(f)


def set_option(help: str = "Override design parameter values of the file."):
    def deco(f):
        return click.option("--set", "overrides", multiple=True, metavar="NAME=VALUE,...",
                            help=help)(f)
    return deco


def size_option(f):
    return click.option("--size", default="800x600", show_default=True, metavar="WxH",
                        help="Picture size in pixels.")(f)


def output_option(required=True, help="Output picture: .png or .svg."):
    def deco(f):
        return click.option("-o", "--output", "output", required=required,
                            type=click.Path(dir_okay=False), help=help)(f)
    return deco


def simplify_option(default_help: str):
    def deco(f):
        return click.option("--simplify/--no-simplify", default=None,
                            help="Fold trigonometric sums for display (sympy.trigsimp; "
                                 f"slower). Default: {default_help}.")(f)
    return deco


# ------------------------------------------------------------------------ option values

_ASSIGNMENT = re.compile(r"\s*([A-Za-z_][A-Za-z_0-9]*)\s*=\s*(.*\S)\s*$")
_SIZE = re.compile(r"\s*(\d+)\s*[xX×]\s*(\d+)\s*$")


def parse_assignments(texts: Sequence[str], option: str) -> Dict[str, float]:
    """'theta_link1=0.3,x_link1=pi/2' (one or more options) → {name: float}.

    Values are numbers or constant expressions of the file grammar (pi, sqrt, ...), parsed
    by the safe parser. Raises click.BadParameter with a one-line message.
    """
    from kcm_cli.io.expressions import ExpressionError, parse_expression

    out: Dict[str, float] = {}
    for text in texts:
        for item in text.split(","):
            if not item.strip():
                raise click.BadParameter(f"empty item in {text!r}; expected NAME=VALUE,...",
                                         param_hint=option)
            m = _ASSIGNMENT.match(item)
            if not m:
                raise click.BadParameter(f"{item.strip()!r} is not NAME=VALUE", param_hint=option)
            name, value = m.group(1), m.group(2)
            if name in out:
                raise click.BadParameter(f"{name} given twice", param_hint=option)
            try:
                number = float(parse_expression(value, {}))
            except (ExpressionError, TypeError, ValueError) as err:
                msg = getattr(err, "message", None) or str(err) or "not a real number"
                raise click.BadParameter(f"{name}={value}: {msg}", param_hint=option)
            out[name] = number
    return out


def design_refused(err, option: str = "--set", overridden: bool = True):
    """Leave with status 2 for a `DesignError`: a usage error of `option`, or, for
    coordinates that are not finite real numbers there, one line per coordinate."""
    if err.kind == "coordinates":
        for line in err.problems:
            click.echo(f"kcm: {option + ': ' if overridden else ''}{line}", err=True)
        raise Exit(Status.BAD_INPUT)
    raise click.BadParameter(str(err), param_hint=option)


def resolve_or_exit(mech, values: Dict[str, float], option: str = "--set",
                    overridden: bool = True):
    """`io.design.resolve_design(mech, values)`, its refusals blamed on `option`."""
    from kcm_cli.io.design import DesignError, resolve_design

    try:
        return resolve_design(mech, values)
    except DesignError as err:
        design_refused(err, option, overridden)


def design_or_exit(mech, texts: Sequence[str]):
    """The design of `mech` with the ``--set`` `texts` applied (a `Design`)."""
    given = parse_assignments(texts, "--set") if texts else {}
    return resolve_or_exit(mech, given, "--set", bool(given))


def pose_values(mech, texts: Sequence[str], option: str) -> Optional[Dict[str, float]]:
    """The pose values of `option` (``--input``, ``--pose``), names checked; None if none."""
    from kcm_cli.io.model import pose_names

    values = parse_assignments(texts, option) if texts else {}
    names = [n for link in mech.mobile_links for n in pose_names(link)]
    unknown = [n for n in values if n not in names]
    if unknown:
        raise click.BadParameter(f"unknown pose parameter(s) {', '.join(unknown)}; the "
                                 "mechanism has " + ", ".join(names), param_hint=option)
    return values or None


def parse_size(text: str) -> Tuple[int, int]:
    """'800x600' → (800, 600), each side 50 … 8000 pixels."""
    m = _SIZE.match(text or "")
    if not m:
        raise click.BadParameter(f"{text!r} is not WIDTHxHEIGHT (e.g. 800x600)",
                                 param_hint="--size")
    w, h = int(m.group(1)), int(m.group(2))
    if not (50 <= w <= 8000 and 50 <= h <= 8000):
        raise click.BadParameter(f"{w}x{h}: each side must be 50 … 8000 pixels",
                                 param_hint="--size")
    return w, h


def not_the_input(output: str, file: str) -> str:
    """`output` unless it is the mechanism file itself (`kcm draw m.svg -o m.svg` would
    overwrite the file it reads): a usage error then."""
    import os

    try:
        same = os.path.exists(output) and os.path.samefile(output, file)
    except OSError:
        same = False
    if same:
        raise click.BadParameter(f"'{output}' is the input file; choose another output",
                                 param_hint="-o")
    return output


def picture_path(path: str) -> str:
    """`path` if its suffix names a picture format the figures can write."""
    from kcm_cli.report.figures.style import output_kind

    try:
        output_kind(path)
    except ValueError as err:
        raise click.BadParameter(str(err), param_hint="-o")
    return path


def parse_sweep(text: str) -> Tuple[str, float, float, int]:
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


def guarded(fn, *args, **kwargs):
    """Run a pipeline call that computes or writes: bad requests and unwritable paths →
    status 2, out of time before anything could be shown → status 3."""
    from kcm_cli.deadline import OutOfTime

    try:
        return fn(*args, **kwargs)
    except OutOfTime as err:
        fail(str(err), Status.OUT_OF_TIME)
    except (ValueError, KeyError) as err:  # AssemblyError and DesignError are ValueErrors
        fail(str(err).strip("'\""))
    except OSError as err:
        fail(f"cannot write {getattr(err, 'filename', '') or 'the output'}: "
             f"{err.strerror or err}")
