"""What every subcommand shares: loading a file or exiting 2, the --format and --timeout
options, and printing a result with the chosen reporter."""
from __future__ import annotations

import re
import sys
from contextlib import contextmanager
from typing import Dict, Sequence

import click

FORMATS = ("text", "json", "latex")


class Exit(Exception):
    """Leave with an exit status after output has been written (FORMAT.md statuses)."""

    def __init__(self, code: int):
        self.code = code


def load_or_exit(path: str):
    """The mechanism in `path`, or every problem on stderr (one line each) and status 2."""
    from kcm_cli.io.loader import load_mechanism
    from kcm_cli.io.model import MechanismError

    try:
        return load_mechanism(path)
    except MechanismError as err:
        for line in err.problems:
            click.echo(line, err=True)
        raise Exit(2)


@contextmanager
def status(message: str, quiet: bool = False):
    """A rich status line on a terminal's stderr, naming the step being worked on; yields
    the progress callback for the command's `Deadline` (None on a pipe or when `quiet`)."""
    if quiet or not sys.stderr.isatty():
        yield None
        return
    from rich.console import Console

    with Console(stderr=True).status(f"{message}…") as st:
        yield lambda label: st.update(f"kcm: {label}")


def format_option(f):
    return click.option("--format", "fmt", type=click.Choice(FORMATS), default="text",
                        show_default=True, help="Output format.")(f)


def timeout_option(f):
    return click.option("--timeout", type=click.FloatRange(min=0.1), default=300.0,
                        show_default=True, metavar="SECONDS",
                        help="Time budget for the whole command; exit status 3, with what was finished, when it runs out.")(f)


def mechanism_argument(f):
    return click.argument("file", type=click.Path(dir_okay=False))(f)


_ASSIGNMENT = re.compile(r"\s*([A-Za-z_][A-Za-z_0-9]*)\s*=\s*(.*\S)\s*$")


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
