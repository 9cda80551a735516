"""One time budget for a whole command, shared by every stage of the pipeline.

A command starts one `Deadline` (``--timeout`` seconds from now) and hands it down: the
analysis, the witness search, the design check, assembly, C-space tracing and pictures all
ask the same object, so the command ends on time and says what it finished (exit status 3).
The deadline also carries the progress callback that names what is being worked on (a
status line on a terminal), since every place that checks the time is a place worth naming.

>>> d = Deadline(60)
>>> d.expired(), d.left() > 59
(False, True)
>>> Deadline().left()
inf
>>> Deadline(0).check("loop J0-J1")
Traceback (most recent call last):
...
kcm_cli.deadline.OutOfTime: time budget exhausted while working on loop J0-J1
"""
from __future__ import annotations

import math
import signal
import threading
import time
from typing import Callable, Optional

Progress = Callable[[str], None]


class OutOfTime(TimeoutError):
    """The budget ran out; `where` names the step that was being worked on, `message` (when
    given) says it in full ("the time budget ran out before the design was assembled")."""

    def __init__(self, where: str, message: Optional[str] = None):
        super().__init__(message or f"time budget exhausted while working on {where}")
        self.where = where


class Deadline:
    """A wall-clock budget (`time.monotonic`) and a progress callback, for every stage.

    Parameters
    ----------
    seconds : float, optional
        The budget from now; None (and no `at`) for a deadline that never expires.
    progress : callable, optional
        Called with the name of each step as it starts (`check`).
    at : float, optional
        The `time.monotonic()` of the deadline, instead of `seconds`.

    Notes
    -----
    `share(f)` is a deadline that ends after the fraction `f` of the time left (for a stage
    that must leave time to the stages after it); `with_progress` the same deadline with
    another callback.

    Examples
    --------
    >>> steps = []
    >>> d = Deadline(60, progress=steps.append)
    >>> d.check("loop J0-J1"); steps
    ['loop J0-J1']
    >>> d.share(0.5).left() <= 30
    True
    """

    def __init__(self, seconds: Optional[float] = None, progress: Optional[Progress] = None,
                 *, at: Optional[float] = None):
        if at is None and seconds is not None:
            at = time.monotonic() + seconds
        self.seconds = seconds  # the budget it was started with (None: from `at`, or none)
        self.at = at  # monotonic time of the deadline, None for no deadline
        self.progress = progress

    def left(self) -> float:
        """Seconds left (inf without a deadline; negative once expired)."""
        return math.inf if self.at is None else self.at - time.monotonic()

    def expired(self) -> bool:
        """Past the deadline? Asking is a cooperative check too (numeric loops ask this
        through `Work.stop`): the hard stop leaves a command that asks alone."""
        out = self.at is not None and time.monotonic() > self.at
        _noted_poll(out)
        return out

    def check(self, label: str) -> None:
        """Name the step about to start; raise `OutOfTime` if the budget is spent."""
        expired = self.expired()
        _noted_check(label)
        if self.progress is not None:
            self.progress(label)
        if expired:
            raise OutOfTime(label)

    def share(self, fraction: float) -> "Deadline":
        """A deadline `fraction` of the time left from now (same progress callback)."""
        if self.at is None:
            return Deadline(progress=self.progress)
        return Deadline(max(0.0, fraction * self.left()), self.progress)

    def with_progress(self, progress: Optional[Progress]) -> "Deadline":
        """The same deadline reporting to `progress`."""
        return Deadline(at=self.at, progress=progress)


def as_deadline(deadline: Optional[Deadline]) -> Deadline:
    """`deadline`, or one that never expires."""
    return deadline if deadline is not None else Deadline()


# ---------------------------------------------------------------- the hard stop
# The checks above are cooperative: a step that never calls `check` (one sympy call on a
# big expression, a single numeric solve) would run on past the deadline. `arm_hard_stop`
# makes the deadline binding in the main thread: from GRACE s after the deadline, SIGALRM
# (every REPEAT s) raises `OutOfTime` wherever Python is (sympy is pure Python, so it stops
# there) — but only when no step has asked the deadline (`check`, `expired`, `Work.stop`)
# for STALL s: a command that still asks stops at its next check, with what it finished,
# as it always did. An expired answer turns the alarm off (the command is writing its partial result). At most
# RAISES raises (one swallowed by some `except Exception` is followed by another). The
# CLI's supervisor process (cli.main) kills what even that cannot stop (C code holding
# the interpreter, a slow partial report) at the deadline plus 1.8 s, exit 3.

GRACE = 0.3  # seconds after the deadline before the first alarm
REPEAT = 0.2
STALL = 1.2  # seconds without asking the deadline that count as stuck
RAISES = 3
_current = "reading the mechanism"  # what the last `check` named
_last_check = 0.0  # time.monotonic() of the last `check`
_armed = {"active": False, "held": False, "raises": 0}


def _noted_check(label: str) -> None:
    """Called by `Deadline.check`: the name of the step being worked on."""
    global _current
    _current = label


def _noted_poll(expired: bool) -> None:
    """Called by `Deadline.expired`: a step asked the deadline now; if it is past, the
    alarm stops (the command's own handling of the deadline is in charge now)."""
    global _last_check
    _last_check = time.monotonic()
    if expired and _armed["active"]:
        disarm_hard_stop()


def _alarm(signum, frame):
    global _last_check
    if not _armed["active"] or _armed["held"]:
        return  # reading the file (bounded): the alarm comes back every REPEAT s
    if time.monotonic() - _last_check < STALL:
        return  # steps still check the deadline: the next check stops the command
    if _armed["raises"] >= RAISES:
        disarm_hard_stop()
        return
    _armed["raises"] += 1
    _last_check = time.monotonic()  # another STALL before the next raise
    raise OutOfTime(_current, f"time budget exhausted while working on {_current} "
                              "(stopped at the deadline)")


def arm_hard_stop(deadline: "Deadline") -> bool:
    """Make `deadline` binding (see above); False where signals cannot be used (not the
    main thread, no SIGALRM, no deadline). `disarm_hard_stop` undoes it."""
    global _current
    if deadline.at is None or not hasattr(signal, "setitimer") \
            or threading.current_thread() is not threading.main_thread():
        return False
    signal.signal(signal.SIGALRM, _alarm)
    _current = "reading the mechanism"
    _armed.update(active=True, held=True, raises=0)
    signal.setitimer(signal.ITIMER_REAL, max(0.001, deadline.left() + GRACE), REPEAT)
    return True


def release_hard_stop() -> None:
    """The file is read: from now on the hard stop may interrupt (STALL s from now at the
    earliest). Until then a bad file is reported as such (status 2), however loaded the
    machine, and not as out of time."""
    global _current, _last_check
    _armed["held"] = False
    _current = "the first step after reading the file"
    _last_check = time.monotonic()


def disarm_hard_stop() -> None:
    """Cancel the hard stop (the command is done, or is writing what it finished)."""
    _armed.update(active=False, held=False, raises=0)
    if threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer"):
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
