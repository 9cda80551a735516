"""What a numeric search may still spend: the one way every loop of `numeric/` asks.

A `Work` wraps the command's `Deadline` (wall clock) and, optionally, a number of Newton
iterations (deterministic: a file stops at the same place on every machine). A loop that
can run long asks `work.stop()` before each round; afterwards `work.stopped` says that the
result is incomplete, and `work.out_of_time` whether the clock was the reason. A step that
cannot be left half done names itself with `work.check(label)` instead (the deadline's
progress callback), which raises `OutOfTime` past the deadline.

>>> from kcm_cli.deadline import Deadline
>>> w = Work(iterations=2)
>>> w.spend(2); w.stop(), w.stopped, w.out_of_time
(True, True, False)
>>> Work(Deadline(0)).stop(), Work().stop()
(True, False)
"""
from __future__ import annotations

from typing import Optional

from kcm_cli.deadline import Deadline


class Work:
    """A `Deadline` and an optional budget of Newton iterations, asked by every long loop."""

    def __init__(self, deadline: Optional[Deadline] = None, iterations: Optional[float] = None):
        self.deadline = deadline
        self.iterations = iterations
        self.used = 0
        self.stopped = False  # some loop stopped early: the result is incomplete
        self.out_of_time = False  # ... because the deadline passed

    def spend(self, n: int = 1) -> None:
        """Charge `n` iterations (one Jacobian each)."""
        self.used += n

    def exhausted(self, limit: Optional[float] = None) -> bool:
        """Over the deadline, the iteration budget, or `limit` iterations (a phase's share)."""
        if self.deadline is not None and self.deadline.expired():
            self.out_of_time = True
            return True
        cap = self.iterations if limit is None else limit
        return cap is not None and self.used >= cap

    def stop(self, limit: Optional[float] = None) -> bool:
        """`exhausted`, and remember that something was left undone."""
        if self.exhausted(limit):
            self.stopped = True
            return True
        return False

    def check(self, label: str) -> None:
        """Name the step about to start (the deadline's progress callback); raise
        `OutOfTime` past the deadline."""
        if self.deadline is not None:
            self.deadline.check(label)
