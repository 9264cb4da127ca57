"""The errors vesfem raises, and the validation helpers that raise them."""
from __future__ import annotations

import math


class ParameterError(ValueError):
    """A parameter outside its allowed range; the message names both."""


class ConvergenceError(RuntimeError):
    """A solve did not converge (or converged to something unphysical); no shape is returned."""


def finite(name: str, value) -> float:
    """``value`` as a finite float, or ParameterError naming ``name``."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite, got {value}")
    return value
