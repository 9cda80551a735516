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

import os
import signal
import sys


def _interrupted(signum, frame):  # Ctrl-C: one line, status 130, never a traceback
    try:
        os.write(2, b"kcm: interrupted\n")
    except OSError:
        pass
    os._exit(130)


# As the `kcm` script (or `python -m kcm_cli.cli`, imported by runpy while argv[0] is still
# "-m"), Ctrl-C is handled from the first import on, before click and the pipeline load.
if sys.argv and (os.path.basename(sys.argv[0]) == "kcm" or sys.argv[0] == "-m"):
    signal.signal(signal.SIGINT, _interrupted)

import click  # noqa: E402

from kcm_cli.cli.options import Exit, Status  # noqa: E402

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
    """The `kcm` console script: run one command, then exit with its status.

    Run as the console script (no `argv`), the command runs in a child process that this
    one kills at its time budget plus 1.8 s (`_supervise`), and Ctrl-C at any moment is
    one line and status 130."""
    if argv is None:
        _on_interrupt_exit()
        _supervise(sys.argv[1:])
    _register()
    try:
        code = _run(argv)
    except SystemExit as e:
        if argv is not None:
            raise
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    finally:
        from kcm_cli.deadline import disarm_hard_stop

        disarm_hard_stop()
    _flush_or_exit()
    if argv is None:
        # The output is written: leave now. Python's own teardown frees every sympy
        # object one by one, seconds after a big analysis, past the budget's end.
        try:
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        os._exit(code or 0)
    sys.exit(code or 0)


class _ClosedStdout:
    """Stands in for a closed stdout (`kcm graph FILE >&-`): writing is the error EBADF,
    which `_run` reports in one line; a command that writes only files still works."""

    encoding = "utf-8"
    errors = "strict"

    def write(self, text):
        import errno

        raise OSError(errno.EBADF, "stdout is closed")

    def flush(self):
        pass

    def isatty(self):
        return False

    def fileno(self):
        import io

        raise io.UnsupportedOperation("stdout is closed")


def _run(argv):
    from kcm_cli.deadline import OutOfTime

    if sys.stdout is None:
        sys.stdout = _ClosedStdout()

    try:
        return main_group.main(args=argv, prog_name="kcm", standalone_mode=False)
    except (click.exceptions.Abort, KeyboardInterrupt):
        _say("kcm: interrupted")
        sys.exit(130)
    except click.ClickException as e:  # usage errors included
        _say(f"kcm: {e.format_message()}")
        sys.exit(int(Status.BAD_INPUT))
    except Exit as e:
        _flush_or_exit()
        sys.exit(e.code)
    except OutOfTime as e:  # a hard stop (deadline.py) outside any step that keeps partials
        _flush_or_exit()
        _say(f"kcm: {e} (--timeout); nothing more could be written")
        sys.exit(int(Status.OUT_OF_TIME))
    except OSError as e:
        if getattr(e, "errno", None) in _OUTPUT_ERRNOS and getattr(e, "filename", None) is None:
            _output_failed(e)  # stdout closed or full, a broken pipe
        _internal(e, argv)
    except (MemoryError, RecursionError) as e:
        _say(f"kcm: refused: the input needs more {'memory' if isinstance(e, MemoryError) else 'nesting'}"
             " than kcm allows")
        sys.exit(int(Status.BAD_INPUT))
    except Exception as e:  # a bug of kcm's, not the user's: one line, never a traceback
        _internal(e, argv)


_OUTPUT_ERRNOS = (5, 9, 28, 32)  # EIO, EBADF (closed), ENOSPC (full), EPIPE


def _internal(e, argv):
    from kcm_cli.io.reader import printable

    where = next((a for a in (argv or sys.argv[1:]) if a.endswith((".yaml", ".yml"))), "")
    text = str(e).splitlines()[0] if str(e) else ""
    _say(printable(f"kcm: internal error{' on ' + where if where else ''}: "
                   f"{type(e).__name__}: {text} (please report it)"))
    sys.exit(int(Status.BAD_INPUT))


def _say(line: str) -> None:
    """One line on stderr, whatever state stderr is in (closed: nothing)."""
    try:
        click.echo(line, err=True)
    except (OSError, ValueError):
        pass


def _flush_or_exit() -> None:
    """Flush stdout; a closed or full stdout is one line on stderr and status 2."""
    try:
        if sys.stdout is not None:
            sys.stdout.flush()
    except (OSError, ValueError) as e:
        _output_failed(e)


def _output_failed(err) -> None:
    import errno as errnos

    code = getattr(err, "errno", None)
    why = {errnos.ENOSPC: "no space left (stdout is full)", errnos.EPIPE: "broken pipe",
           errnos.EBADF: "stdout is closed"}.get(code, str(err) or "stdout is not writable")
    if sys.stdout is None or isinstance(err, ValueError):
        why = "stdout is closed"
    _say(f"kcm: cannot write the output: {why}")
    try:  # nothing more may reach the broken stream at exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
    except OSError:
        pass
    os._exit(int(Status.BAD_INPUT))


# ---------------------------------------------------------------- the supervisor

_SUPERVISED = [False]  # set in the supervised child (options arms the hard stop there)
HARD_MARGIN = 1.8  # seconds past --timeout at which the supervisor kills the command
DEFAULT_BUDGET = 300.0  # the --timeout default; commands without --timeout get it too


def _budget(args) -> float:
    """The --timeout of the command line (the default when absent or unreadable: the
    command itself will refuse a bad value)."""
    import math

    for i, a in enumerate(args):
        text = None
        if a == "--timeout" and i + 1 < len(args):
            text = args[i + 1]
        elif a.startswith("--timeout="):
            text = a.split("=", 1)[1]
        if text is not None:
            try:
                value = float(text)
            except ValueError:
                return DEFAULT_BUDGET
            return value if math.isfinite(value) and value > 0 else DEFAULT_BUDGET
    return DEFAULT_BUDGET


def _supervise(args) -> None:
    """Fork: the child returns and runs the command; this process waits for it, kills it
    at its budget plus HARD_MARGIN (exit 3, one line), and leaves with its status.

    Off with KCM_NO_SUPERVISOR=1, or where there is no fork."""
    import time

    if os.environ.get("KCM_NO_SUPERVISOR") or not hasattr(os, "fork") or \
            any(a in ("-h", "--help", "--version") for a in args) or not args:
        return
    limit = time.monotonic() + _budget(args) + HARD_MARGIN
    try:
        pid = os.fork()
    except OSError:
        return
    if pid == 0:
        _SUPERVISED[0] = True  # the child: run the command, its --timeout binding
        return
    def forward(signum, frame):  # a Ctrl-C reaches both; `kill -INT` this one only
        try:
            os.kill(pid, signum)
        except OSError:
            pass

    signal.signal(signal.SIGINT, forward)  # the child says "interrupted", exits 130
    signal.signal(signal.SIGTERM, forward)
    try:
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                code = os.waitstatus_to_exitcode(status)
                os._exit(code if code >= 0 else 128 - code)
            if time.monotonic() > limit:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                _say(f"kcm: time budget of {_budget(args):g} s exhausted: the command was "
                     "stopped (--timeout)")
                os._exit(int(Status.OUT_OF_TIME))
            time.sleep(0.02)
    except BaseException:  # noqa: BLE001 - never leave the child behind
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass
        os._exit(int(Status.OUT_OF_TIME))


def _on_interrupt_exit() -> None:
    """Ctrl-C from here on: `kcm: interrupted`, status 130, never a traceback."""
    signal.signal(signal.SIGINT, _interrupted)


if __name__ == "__main__":
    main()
