"""Independent work (atlas cells, chunks of a design batch) over local worker processes or
a Dask cluster: one `run_tasks` for every caller.

- one worker, no scheduler: in this process, one task after the other;
- ``workers`` > 1: `concurrent.futures.ProcessPoolExecutor` (the standard library's pool);
- ``scheduler`` (``tcp://HOST:PORT``, or any address a `distributed.Client` takes): the
  tasks go to that Dask cluster (`distributed` is imported only then).

Results come back in the order of the tasks, whatever the number of workers, and every
task is deterministic (seeded): the output does not depend on how the work was spread.
Past the `Deadline` no task is waited for: its slot is None.
"""
from __future__ import annotations

import os
from typing import Any, Callable, List, Optional, Sequence

from kcm_cli.deadline import Deadline

Progress = Callable[[int, int], None]  # (done, total)


def available_cores() -> int:
    """The cores this process may run on (the default of ``--workers``)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def run_tasks(fn: Callable, items: Sequence[Any], workers: int = 1,
              scheduler: Optional[str] = None, deadline: Optional[Deadline] = None,
              progress: Optional[Progress] = None) -> List[Any]:
    """[fn(item) for item in items], spread as asked; None for tasks not finished before
    the deadline. `fn` must be a module-level function (it is pickled)."""
    n = len(items)
    out: List[Any] = [None] * n
    if n == 0:
        return out

    def tick(done):
        if progress is not None:
            progress(done, n)

    if scheduler:
        return _dask(fn, items, scheduler, deadline, tick)
    if workers <= 1 or n == 1:
        for i, item in enumerate(items):
            if deadline is not None and deadline.expired():
                break
            out[i] = fn(item)
            tick(i + 1)
        return out
    import concurrent.futures as cf

    with cf.ProcessPoolExecutor(max_workers=min(workers, n)) as pool:
        futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
        timeout = None if deadline is None or deadline.at is None else max(0.0, deadline.left())
        done = 0
        try:
            for f in cf.as_completed(futures, timeout=timeout):
                out[futures[f]] = f.result()
                done += 1
                tick(done)
        except cf.TimeoutError:
            for f in futures:
                f.cancel()
    return out


def _dask(fn, items, scheduler, deadline, tick) -> List[Any]:
    from distributed import Client, as_completed

    out: List[Any] = [None] * len(items)
    with Client(scheduler) as client:
        futures = client.map(fn, list(items), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        timeout = None if deadline is None or deadline.at is None else max(0.0, deadline.left())
        done = 0
        try:
            for f in as_completed(futures, timeout=timeout):
                out[index[f.key]] = f.result()
                done += 1
                tick(done)
        except Exception as err:  # distributed's TimeoutError
            if "Timeout" not in type(err).__name__:
                raise
            client.cancel(futures)
    return out
