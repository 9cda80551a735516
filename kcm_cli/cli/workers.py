"""Options and progress shared by the commands that spread independent work
(`kcm atlas`, `kcm check --designs`): ``--workers`` / ``--scheduler`` and a progress bar (a
rich bar on a terminal's stderr, nothing on a pipe)."""
from __future__ import annotations

import sys
from contextlib import contextmanager

import click


def workers_options(f):
    """``--workers N`` and ``--scheduler ADDRESS``, handed on as `workers`, `scheduler`."""
    f = click.option("--scheduler", metavar="tcp://HOST:PORT",
                     help="Run the independent work on this Dask cluster (needs the "
                          "`distributed` package: pip install 'kcm[cluster]').")(f)
    return click.option("--workers", type=click.IntRange(min=1), default=None,
                        metavar="N", help="Local worker processes (default: the cores "
                                          "available).")(f)


def default_workers(workers):
    from kcm_cli.numeric.parallel import available_cores

    return workers if workers is not None else available_cores()


@contextmanager
def progress_bar(label: str):
    """A rich progress bar on a terminal's stderr; yields the (done, total) callback, or
    None on a pipe."""
    if not sys.stderr.isatty():
        yield None
        return
    from rich.console import Console
    from rich.progress import Progress

    with Progress(console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task(label, total=None)
        yield lambda done, total: bar.update(task, completed=done, total=total)


