"""The `kcm` command: a thin click layer over the core (STYLE.md §6).

Each command parses its options into a request, calls the core, hands the result object to a
reporter chosen by `--format`, and returns an exit status (FORMAT.md): 0 success, 1 a failed
check, 2 bad input or usage, 3 out of time budget. The core never imports click or rich.
"""
from __future__ import annotations

import sys

import click

from kcm_cli.cli import common


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="kcm")
def main_group():
    """kcm: kinematic constraint maps, C-space singularities and Grashof-type conditions
    of planar mechanisms with revolute (R) and prismatic (P) joints."""


def _register():
    # Imported here so that `kcm --help` lists every command; each module adds its own.
    from kcm_cli.cli import basic, design, singular  # noqa: F401

    for module in (basic, design, singular):
        for cmd in getattr(module, "COMMANDS", ()):
            main_group.add_command(cmd)


def main(argv=None):
    _register()
    try:
        code = main_group.main(args=argv, prog_name="kcm", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("kcm: interrupted", err=True)
        sys.exit(130)
    except click.UsageError as e:
        click.echo(f"kcm: {e.format_message()}", err=True)
        sys.exit(2)
    except click.ClickException as e:
        click.echo(f"kcm: {e.format_message()}", err=True)
        sys.exit(2)
    except common.Exit as e:
        sys.exit(e.code)
    except (MemoryError, RecursionError) as e:
        click.echo(f"kcm: refused: the input needs more {'memory' if isinstance(e, MemoryError) else 'nesting'}"
                   " than kcm allows", err=True)
        sys.exit(2)
    except Exception as e:  # a bug of kcm's, not the user's: one line, never a traceback
        where = next((a for a in (argv or sys.argv[1:]) if a.endswith((".yaml", ".yml"))), "")
        click.echo(f"kcm: internal error{' on ' + where if where else ''}: "
                   f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''} "
                   "(please report it)", err=True)
        sys.exit(2)
    sys.exit(code or 0)


if __name__ == "__main__":
    main()
