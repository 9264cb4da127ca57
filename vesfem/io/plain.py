"""Plain JSON values: what the results database stores (``allow_nan=False``) and what a
computation that may be read back from it returns, so that both give the same thing."""
from __future__ import annotations

import math

__all__ = ["plain"]


def plain(x):
    """JSON-safe plain values: numpy scalars and arrays, tuples and dataclasses become
    floats, ints, bools and lists; a non-finite float becomes None; keys become strings
    (those starting with ``_`` are dropped).  A value already plain is returned equal,
    floats bit for bit."""
    from dataclasses import asdict, is_dataclass

    import numpy as np

    if is_dataclass(x) and not isinstance(x, type):
        x = asdict(x)
    if isinstance(x, dict):
        return {str(k): plain(v) for k, v in x.items() if not str(k).startswith("_")}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return [plain(v) for v in x.tolist()]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if x is None or isinstance(x, str):
        return x
    return str(x)
