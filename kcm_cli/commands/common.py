"""What every subcommand shares: loading a file or exiting 2, the --format and --timeout
options, and printing a result with the chosen reporter."""
from __future__ import annotations

import json
import sys

import click

FORMATS = ("text", "json", "latex")


class Exit(Exception):
    """Leave with an exit status after output has been written (FORMAT.md statuses)."""

    def __init__(self, code: int):
        self.code = code


def load_or_exit(path: str):
    """The mechanism in `path`, or every problem on stderr (one line each) and status 2."""
    from ..loader import load_mechanism
    from ..model import MechanismError

    try:
        return load_mechanism(path)
    except MechanismError as err:
        for line in err.problems:
            click.echo(line, err=True)
        raise Exit(2)


def format_option(f):
    return click.option("--format", "fmt", type=click.Choice(FORMATS), default="text",
                        show_default=True, help="Output format.")(f)


def timeout_option(f):
    return click.option("--timeout", type=click.FloatRange(min=0.1), default=300.0,
                        show_default=True, metavar="SECONDS",
                        help="Time budget for symbolic work; exit status 3 when exceeded.")(f)


def mechanism_argument(f):
    return click.argument("file", type=click.Path(dir_okay=False))(f)


def emit_json(obj) -> None:
    """One JSON object on stdout and nothing else (FORMAT.md)."""
    sys.stdout.write(json.dumps(obj, indent=2, sort_keys=False, allow_nan=False) + "\n")
