"""How every ``vesfem`` command ends: its time budget, its exit status and its one stderr line.

Exit status (the same for every command):

* 0: done (a solved shape that passed its checks, a finished sweep);
* 1: not converged, a check failed, the time budget ran out, or a named numerical
  failure (:func:`numerical`); no shape is printed as solved;
* 2: bad input (:class:`~vesfem.core.errors.ParameterError` or a usage error), one line
  naming the parameter and its allowed range;
* 3: an internal error (any other exception: a bug).  One line names the exception;
  ``vesfem --debug COMMAND ...`` prints its traceback as well.

:func:`guarded` wraps each command: it adds ``--max-seconds``, runs the command inside
:func:`vesfem.core.budget.time_budget` (with a watchdog for stretches of code that do not
check the budget) and turns what escapes into the line and status above.
:func:`report` is the one place that maps an exception to both; the app's group calls it
too for anything raised outside a command.
"""
from __future__ import annotations

import contextlib
import contextvars
import functools
import inspect
import math
import signal
import sys
import threading
import traceback
import warnings
from typing import Annotated

import typer

from vesfem.core.budget import BudgetExceeded, time_budget
from vesfem.core.errors import ConvergenceError, ParameterError

try:  # typer >= 0.2x vendors click; its exceptions are the ones raised
    from typer._click import exceptions as click_exceptions
except ImportError:  # pragma: no cover - older typer on top of click
    from click import exceptions as click_exceptions

__all__ = ["Failure", "report", "guarded", "budget", "stage", "set_debug", "reset_debug",
           "debugging", "exit_status", "numerical", "EXIT_STATUS", "WATCHDOG_GRACE"]


def exit_status(command: str, done: str, one: str) -> str:
    """The "Exit status" paragraph of a help text: what 0 (``done``) and 1 (``one``) mean
    for ``command``; 2 and 3 mean the same for every command."""
    return (f"Exit status: 0 {done}; 1 {one}; 2 bad input; 3 internal error (a bug: "
            f"'vesfem --debug {command} ...' prints the traceback).")


EXIT_STATUS = exit_status("COMMAND", "done", "not converged, a check failed or the time budget "
                          "(--max-seconds) ran out")


# The watchdog fires this long after the budget, for code that never checks it (the
# cooperative check in the collocation solver normally stops the command first).
WATCHDOG_GRACE = 1.0

# exits and usage errors raised inside a command: the group prints them
_PASS = tuple({typer.Exit, typer.Abort, click_exceptions.ClickException,
               getattr(click_exceptions, "Exit", typer.Exit),
               getattr(click_exceptions, "Abort", typer.Abort)})
_DEBUG: contextvars.ContextVar[bool] = contextvars.ContextVar("vesfem_cli_debug", default=False)
_STAGE: contextvars.ContextVar[str | None] = contextvars.ContextVar("vesfem_cli_stage",
                                                                   default=None)


class Failure(Exception):
    """Raised inside a command; turned into one stderr line and an exit code."""

    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.code = code


def one_line(message) -> str:
    return " ".join(str(message).split())


def set_debug(on: bool) -> contextvars.Token:
    """``vesfem --debug``: print the traceback of an internal error."""
    return _DEBUG.set(bool(on))


def reset_debug(token: contextvars.Token) -> None:
    _DEBUG.reset(token)


def debugging() -> bool:
    return _DEBUG.get()


def numerical() -> tuple[type[BaseException], ...]:
    """The numerical failures that are not bugs; each ends a solve with exit 1, like a
    ConvergenceError (anything else, ValueError, KeyError, ..., is a bug).

    A floating-point trap (FloatingPointError, where np.errstate asks for it), Python's
    float overflow (1e200**2 raises OverflowError where numpy would give inf) at extreme
    but finite parameters, a singular or ill-conditioned linear system (numpy/scipy
    LinAlgError) and ARPACK's ArpackNoConvergence; the last two only once their library
    is loaded (before, they cannot have been raised).
    """
    found: list[type[BaseException]] = [FloatingPointError, OverflowError]
    if "numpy" in sys.modules:
        from numpy.linalg import LinAlgError
        found.append(LinAlgError)
    if "scipy.sparse.linalg" in sys.modules:
        from scipy.sparse.linalg import ArpackNoConvergence
        found.append(ArpackNoConvergence)
    return tuple(found)


def classify(exc: BaseException) -> tuple[int, str]:
    """(exit status, message) for an exception that ended a command."""
    where = _STAGE.get()
    if isinstance(exc, Failure):
        return exc.code, str(exc)
    if isinstance(exc, ParameterError):
        return 2, str(exc)
    if isinstance(exc, BudgetExceeded):
        at = f" in the {where} step" if where and ":" not in str(exc) else ""
        return 1, f"{exc}{at} (a larger --max-seconds may get further)"
    if isinstance(exc, ConvergenceError):
        return 1, f"not converged, no shape returned: {exc}"
    if isinstance(exc, numerical()):
        return 1, f"not converged, no shape returned: numerical failure {type(exc).__name__}: {exc}"
    return 3, (f"internal error: {type(exc).__name__}: {exc} "
               "(rerun with --debug for the traceback)")


def report(exc: BaseException, warned: tuple[str, ...] = ()) -> int:
    """Print the one stderr line for ``exc`` (after its traceback, for an internal error
    under --debug), ending with what the command ``warned`` before it failed, and return
    the exit status."""
    code, message = classify(exc)
    if code == 3 and debugging():
        traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)
        sys.stderr.flush()
    if warned:
        message = f"{message} (it had warned: {'; '.join(warned)})"
    typer.echo(f"vesfem: {one_line(message)}", err=True)
    return code


def stage(label: str | None) -> None:
    """Name the step a command is in (progress bars do); a budget message names it."""
    _STAGE.set(label)


# --------------------------------------------------------------------------
# the time budget
# --------------------------------------------------------------------------
def max_seconds(value) -> float:
    """The --max-seconds value, or ParameterError naming the option."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"max-seconds must be a number of seconds > 0, "
                             f"got {value!r}") from None
    if not (math.isfinite(value) and 0.0 < value <= 1e7):
        raise ParameterError(f"max-seconds must lie in (0, 1e7] seconds, got {value:g}")
    return value


class _Watchdog:
    """Raise BudgetExceeded in the main thread ``WATCHDOG_GRACE`` s after the budget, and
    again every half second until the block is left, for code that does not check the
    budget itself (or swallows one ConvergenceError).  A no-op off the main thread,
    without SIGALRM, or inside an outer watchdog."""

    def __init__(self, seconds: float):
        self.seconds = seconds
        self.active = False
        self.fired = False
        self.previous = None

    def _expire(self, signum, frame):
        if not self.active:
            return
        self.fired = True
        signal.setitimer(signal.ITIMER_REAL, 0.5)
        raise BudgetExceeded(f"time budget of {self.seconds:g} s exceeded")

    def __enter__(self):
        if (hasattr(signal, "setitimer")
                and threading.current_thread() is threading.main_thread()
                and signal.getitimer(signal.ITIMER_REAL)[0] == 0.0):
            self.previous = signal.signal(signal.SIGALRM, self._expire)
            self.active = True
            signal.setitimer(signal.ITIMER_REAL, self.seconds + WATCHDOG_GRACE)
        return self

    def __exit__(self, *exc):
        if self.previous is None:
            return False
        while True:   # the alarm may fire while we disarm it: disarm again
            try:
                self.active = False
                signal.setitimer(signal.ITIMER_REAL, 0.0)
                signal.signal(signal.SIGALRM, self.previous)
                self.previous = None
                return False
            except BudgetExceeded:
                continue


@contextlib.contextmanager
def budget(seconds: float | None):
    """:func:`~vesfem.core.budget.time_budget` plus the watchdog (None: no budget)."""
    if seconds is None:
        yield
        return
    dog = _Watchdog(seconds)
    try:
        with time_budget(seconds), dog:
            yield
    except BudgetExceeded:
        raise
    except Exception as e:
        # the watchdog interrupts whatever runs; code that turns its BudgetExceeded into
        # another exception (an import inside a lazy loader: ModuleNotFoundError) ends
        # on the budget all the same
        if dog.fired:
            raise BudgetExceeded(f"time budget of {seconds:g} s exceeded (it interrupted: "
                                 f"{type(e).__name__}: {e})") from e
        raise


@contextlib.contextmanager
def _quiet_numerics(warned: list[str]):
    """Floating-point warnings of failed intermediate attempts are not the user's
    business: the outcome is a checked shape or one line.  The warnings meant for the user
    (UserWarning: vesfem's AtlasFallback, CheckpointWarning) are collected in ``warned``
    (one line each, once), for :func:`guarded` to show; the libraries' others are not."""
    import numpy as np

    with warnings.catch_warnings(record=True) as caught, np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            yield
        finally:
            for w in caught:
                line = one_line(f"{w.category.__name__}: {w.message}")
                if issubclass(w.category, UserWarning) and line not in warned:
                    warned.append(line)


def _budget_parameter(default: float, per: str | None) -> inspect.Parameter:
    scope = f"each {per}" if per else "the command"
    text = (f"time budget in seconds for {scope} (default {default:g} s); when it is spent "
            "the command stops with exit 1 and says how far it got")
    return inspect.Parameter("max_seconds", inspect.Parameter.KEYWORD_ONLY, default=default,
                             annotation=Annotated[float, typer.Option("--max-seconds",
                                                                      help=text)])


def _show(warned: list[str]) -> None:
    """The warnings of a command that did not fail, one stderr line each after its output."""
    for line in warned:
        typer.echo(f"vesfem: warning: {line}", err=True)


def guarded(func=None, *, max_seconds_default: float | None = None, per: str | None = None):
    """Decorator for a command: map what it raises to the documented exit status.

    With ``max_seconds_default`` the command gets ``--max-seconds`` and runs inside
    :func:`budget`; with ``per`` ("shape") the budget applies to each item and the
    command receives ``max_seconds`` to apply it itself.
    """
    if func is None:
        return functools.partial(guarded, max_seconds_default=max_seconds_default, per=per)

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        token, warned = _STAGE.set(None), []
        try:
            with _quiet_numerics(warned):
                if max_seconds_default is None:
                    result = func(*args, **kwargs)
                else:
                    seconds = max_seconds(kwargs.pop("max_seconds", max_seconds_default))
                    if per:
                        result = func(*args, max_seconds=seconds, **kwargs)
                    else:
                        with budget(seconds):
                            result = func(*args, **kwargs)
        except _PASS:
            _show(warned)
            raise
        except Exception as e:   # noqa: BLE001 - every exception gets its status (report)
            raise typer.Exit(report(e, tuple(warned))) from None
        finally:
            _STAGE.reset(token)
        _show(warned)
        return result

    if max_seconds_default is not None:
        sig = inspect.signature(func, eval_str=True)
        params = [p for name, p in sig.parameters.items() if name != "max_seconds"]
        params.append(_budget_parameter(max_seconds_default, per))
        wrapper.__signature__ = sig.replace(parameters=params)
        wrapper.__annotations__ = {}
        del wrapper.__wrapped__
    return wrapper
