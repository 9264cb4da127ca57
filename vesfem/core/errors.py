"""The errors vesfem raises, and the validation helpers that raise them."""
from __future__ import annotations

import math
from numbers import Integral
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # numpy is imported where an array is checked
    import numpy as np


class ParameterError(ValueError):
    """A parameter outside its allowed range; the message names both."""


class CheckpointWarning(UserWarning):
    """A stored result was ignored (other code or settings, or unreadable); the next run
    replaces it."""


class ConvergenceError(RuntimeError):
    """A solve did not converge (or converged to something unphysical); no shape is returned."""


def _check_minimum(name: str, value, ok: bool, minimum, strict: bool) -> None:
    if not ok:
        raise ParameterError(f"{name} must be {'>' if strict else '>='} {minimum}, got {value!r}")


def finite(name: str, value, *, minimum: float | None = None, strict: bool = False) -> float:
    """``value`` as a finite float, or ParameterError naming ``name``.

    With ``minimum`` the value must also be >= ``minimum`` (> with ``strict``).
    """
    try:
        value = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite, got {value}")
    if minimum is not None:
        _check_minimum(name, value, value > minimum if strict else value >= minimum, minimum,
                       strict)
    return value


def finite_array(name: str, value, *, minimum: float | None = None,
                 strict: bool = False) -> np.ndarray:
    """``value`` (a number or an array) as a float array with every element finite,
    and >= ``minimum`` (> with ``strict``) if given; else ParameterError naming ``name``."""
    import numpy as np

    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number or an array of numbers, "
                             f"got {value!r}") from None
    if not np.isfinite(a).all():
        raise ParameterError(f"{name} must be finite, got {value!r}")
    if minimum is not None:
        _check_minimum(name, value, bool((a > minimum if strict else a >= minimum).all()),
                       minimum, strict)
    return a


def integer(name: str, value, minimum: int) -> int:
    """``value`` as an int >= ``minimum`` (an integral float is accepted, a bool is not),
    or ParameterError naming ``name``."""
    if isinstance(value, Integral):   # numpy's bool is not Integral
        ok = not isinstance(value, bool)
    else:
        ok = isinstance(value, float) and math.isfinite(value) and value.is_integer()
    if not ok or int(value) < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)
