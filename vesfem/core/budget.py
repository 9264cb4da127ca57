"""Time budgets: every solve and sweep stops when its budget is spent, and says how far it got.

A budget is set for a block of code with :func:`time_budget`; the collocation solver
checks it at every evaluation of the shape equations, and continuation turns the
interruption into a message that names the last parameter value reached::

    >>> from vesfem.core.budget import time_budget, remaining
    >>> with time_budget(60.0):
    ...     0.0 < remaining() <= 60.0
    True
    >>> remaining() is None            # no budget outside the block
    True
"""
from __future__ import annotations

import contextvars
import time
from collections.abc import Iterator
from contextlib import contextmanager

from vesfem.core.errors import ConvergenceError, ParameterError, finite

_DEADLINE: contextvars.ContextVar[tuple[float, float] | None] = contextvars.ContextVar(
    "vesfem_deadline", default=None)


class BudgetExceeded(ConvergenceError):
    """The time budget ran out before the solve or sweep finished; no shape is returned."""


@contextmanager
def time_budget(seconds: float | None) -> Iterator[None]:
    """Run the block with a budget of ``seconds`` (None: no budget).  Nested budgets
    keep the earlier deadline."""
    if seconds is None:
        yield
        return
    seconds = finite("max_seconds", seconds)
    if not seconds > 0.0:
        raise ParameterError(f"max_seconds must be > 0, got {seconds}")
    deadline = time.monotonic() + seconds
    outer = _DEADLINE.get()
    if outer is not None and outer[0] < deadline:
        deadline, seconds = outer
    token = _DEADLINE.set((deadline, seconds))
    try:
        yield
    finally:
        _DEADLINE.reset(token)


def remaining() -> float | None:
    """Seconds left in the current budget, None without one."""
    current = _DEADLINE.get()
    return None if current is None else current[0] - time.monotonic()


def budget_seconds() -> float | None:
    """The whole current budget in seconds (what its message names), None without one."""
    current = _DEADLINE.get()
    return None if current is None else current[1]


def check_budget() -> None:
    """Raise BudgetExceeded when the current budget is spent."""
    current = _DEADLINE.get()
    if current is not None and time.monotonic() > current[0]:
        raise BudgetExceeded(f"time budget of {current[1]:g} s exceeded")

