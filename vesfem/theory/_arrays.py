"""Return convention of the closed forms: a 0-d result becomes a float (private)."""
from __future__ import annotations

import numpy as np


def scalar_or_array(a):
    """``a`` as a float if it is 0-d, else as an array."""
    a = np.asarray(a)
    return float(a) if a.ndim == 0 else a
