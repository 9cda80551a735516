"""Stage 6, the command line: `kcm ARGS` in, output and an exit status out.

Each command is thin: it parses its options (`options`) into what the pipeline takes,
calls the pipeline, hands the result object to the reporter chosen by `--format`
(`report.emit`), and leaves with an exit status: 0 success, 1 a failed check, 2 bad input
or usage, 3 out of time budget. Only this stage imports click; the pipeline never does.

Modules: `options` (shared options, their parsing, exit statuses), `basic` (graph,
equations, jacobian, schema, analyze), `singular` (grashof, singular), `design` (check,
assemble), `pictures` (draw, cspace, report), `atlas` (atlas).
"""
from __future__ import annotations

import sys

import click

from kcm_cli.cli.options import Exit, Status

COMMAND_MODULES = ("basic", "design", "pictures", "singular", "atlas")


class _Group(click.Group):
    """The `kcm` group: every command listed with its whole one-line description (click
    would cut it at the terminal's width with "...")."""

    def format_commands(self, ctx, formatter):
        rows = []
        for name in self.list_commands(ctx):
            cmd = self.get_command(ctx, name)
            if cmd is not None and not cmd.hidden:
                rows.append((name, cmd.short_help or _first_paragraph(cmd.help or "")))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


def _first_paragraph(text: str) -> str:
    """A docstring's first paragraph on one line (click's default stops at a full stop,
    which cuts "… (Eqs. 14, 19, 20)" after "Eqs.")."""
    return " ".join(text.strip().split("\n\n")[0].split())


EPILOG = """\b
Exit statuses: 0 ok, 1 a check failed, 2 bad input or usage, 3 out of time.
Shell completion: add to ~/.bashrc (bash) or ~/.zshrc (zsh, with zsh_source)
  eval "$(_KCM_COMPLETE=bash_source kcm)"
or, for fish: _KCM_COMPLETE=fish_source kcm | source"""


@click.group(cls=_Group, invoke_without_command=True, epilog=EPILOG,
             context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="kcm")
@click.option("--color/--no-color", "color", default=None,
              help="Colour and styles in the text output: forced on or off. Default: on a "
                   "terminal only, and never when NO_COLOR is set.")
@click.pass_context
def main_group(ctx, color):
    """kcm: kinematic constraint maps, C-space singularities and Grashof-type conditions
    of planar mechanisms with revolute (R) and prismatic (P) joints.

    Run `kcm COMMAND --help` for a command's options; `kcm analyze FILE` first."""
    from kcm_cli import report

    report.configure(color=color)
    if ctx.invoked_subcommand is None:
        # `kcm` alone: the help, on stdout, as `kcm --help` (not a usage error).
        click.echo(ctx.get_help(), color=ctx.color)
        ctx.exit(0)


def _register():
    # Every module is imported so that `kcm --help` lists every command; each lists its
    # own in COMMANDS. The pipeline is imported inside the commands (start-up stays small).
    import importlib

    for name in COMMAND_MODULES:
        module = importlib.import_module(f"{__name__}.{name}")
        for cmd in module.COMMANDS:
            main_group.add_command(cmd)


def main(argv=None):
    """The `kcm` console script: run one command, then exit with its status."""
    _register()
    try:
        code = main_group.main(args=argv, prog_name="kcm", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("kcm: interrupted", err=True)
        sys.exit(130)
    except click.ClickException as e:  # usage errors included
        click.echo(f"kcm: {e.format_message()}", err=True)
        sys.exit(int(Status.BAD_INPUT))
    except Exit as e:
        sys.exit(e.code)
    except (MemoryError, RecursionError) as e:
        click.echo(f"kcm: refused: the input needs more {'memory' if isinstance(e, MemoryError) else 'nesting'}"
                   " than kcm allows", err=True)
        sys.exit(int(Status.BAD_INPUT))
    except Exception as e:  # a bug of kcm's, not the user's: one line, never a traceback
        where = next((a for a in (argv or sys.argv[1:]) if a.endswith((".yaml", ".yml"))), "")
        click.echo(f"kcm: internal error{' on ' + where if where else ''}: "
                   f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''} "
                   "(please report it)", err=True)
        sys.exit(int(Status.BAD_INPUT))
    sys.exit(code or 0)


if __name__ == "__main__":
    main()
