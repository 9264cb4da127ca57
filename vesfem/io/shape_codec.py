"""Solved shapes to bytes and back, exactly, for the results database.

A :class:`~vesfem.core.shape.Shape` is a tree of frozen dataclasses (the model, the
contour, the solver state with its warm start) holding floats, strings, enums, tuples
and NumPy arrays.  :func:`encode_shapes` writes a list of them as one compressed NumPy
archive: the arrays bit for bit, the rest as JSON naming only the record types of
:data:`RECORDS` (nothing else is ever constructed on reading, so a foreign blob cannot
run code).  :func:`decode_shapes` gives back shapes equal to the ones written, warm
starts included, so a branch read from the database continues exactly as the computed
one would.

>>> from vesfem import Model, solve_shape
>>> s = solve_shape(Model("sc", v=0.9), "prolate")
>>> t, = decode_shapes(encode_shapes([s]))
>>> t.energy == s.energy and bool((t.state.warm.y == s.state.warm.y).all())
True
"""
from __future__ import annotations

import dataclasses
import io
import json

import numpy as np

from vesfem.core.contour import Contour
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.state import CompanionSpheres, Ensemble, Guess, SolverState
from vesfem.core.units import Units

__all__ = ["RECORDS", "encode_shapes", "decode_shapes"]

#: The record types a blob may name.
RECORDS = {cls.__name__: cls for cls in (Shape, Model, Contour, SolverState, Guess,
                                         Ensemble, CompanionSpheres)}
_ENUMS = {"Units": Units}


def encode_shapes(shapes: list[Shape]) -> bytes:
    """The shapes as one compressed ``.npz`` archive (arrays plus a JSON tree)."""
    arrays: dict[str, np.ndarray] = {}

    def tree(obj):
        if isinstance(obj, np.ndarray):
            key = f"a{len(arrays)}"
            arrays[key] = obj
            return {"array": key}
        if type(obj).__name__ in RECORDS and dataclasses.is_dataclass(obj):
            return {"record": type(obj).__name__,
                    "fields": {f.name: tree(getattr(obj, f.name))
                               for f in dataclasses.fields(obj)}}
        if isinstance(obj, Units):
            return {"enum": "Units", "value": obj.value}
        if isinstance(obj, tuple):
            return {"tuple": [tree(x) for x in obj]}
        if obj is None or isinstance(obj, (bool, int, float, str)):
            return obj
        if isinstance(obj, np.generic):
            return obj.item()
        raise TypeError(f"cannot store a {type(obj).__name__} in a shape record")

    text = json.dumps([tree(s) for s in shapes])
    buffer = io.BytesIO()
    np.savez_compressed(buffer, tree=np.frombuffer(text.encode(), dtype=np.uint8), **arrays)
    return buffer.getvalue()


def decode_shapes(blob: bytes) -> list[Shape]:
    """The shapes of :func:`encode_shapes`; ValueError for a blob that is not one."""
    try:
        with np.load(io.BytesIO(blob), allow_pickle=False) as archive:
            arrays = {key: archive[key] for key in archive.files}
        nodes = json.loads(arrays.pop("tree").tobytes().decode())
    except (OSError, ValueError, KeyError, UnicodeDecodeError) as e:
        raise ValueError(f"not a shape record ({type(e).__name__}: {e})") from None

    def build(node):
        if isinstance(node, list):
            raise ValueError("not a shape record (a bare list)")
        if not isinstance(node, dict):
            return node
        if "array" in node:
            return arrays[node["array"]]
        if "tuple" in node:
            return tuple(build(x) for x in node["tuple"])
        if "enum" in node:
            return _ENUMS[node["enum"]](node["value"])
        cls = RECORDS.get(node.get("record"))
        if cls is None:
            raise ValueError(f"not a shape record (names {node.get('record')!r})")
        return cls(**{name: build(value) for name, value in node["fields"].items()})

    try:
        return [build(node) for node in nodes]
    except (KeyError, TypeError) as e:
        raise ValueError(f"not a shape record ({type(e).__name__}: {e})") from None
