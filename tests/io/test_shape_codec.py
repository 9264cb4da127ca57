"""Solved shapes to bytes and back (vesfem.io.shape_codec): every record of a shape, its
warm start included, comes back bit for bit, and a blob that is not one is refused."""
from __future__ import annotations

import dataclasses
import io
import json

import numpy as np
import pytest

from tests.shapes import necked_kissing_shape
from vesfem.core.model import Model
from vesfem.io.shape_codec import decode_shapes, encode_shapes
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve


def assert_same(a, b):
    """Every field of two records equal, arrays bit for bit, recursively (a NumPy scalar
    comes back as the Python number of the same value)."""
    a = a.item() if isinstance(a, np.generic) else a
    assert type(a) is type(b)
    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name))
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    elif isinstance(a, tuple):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            assert_same(x, y)
    else:
        assert a == b


@pytest.fixture(scope="module")
def shapes(prolate08):
    pear = solve_shape(Model("sc", v=0.8, c0=3.0), "pear")   # two segments, a neck
    ade = Model("ade", v=0.9, c0=0.0, m0=13.5, alpha=1.4)
    return [prolate08, pear, solve_shape(ade, "prolate"), necked_kissing_shape()]


def test_round_trip_gives_back_every_field(shapes):
    back = decode_shapes(encode_shapes(shapes))
    assert len(back) == len(shapes)
    for a, b in zip(shapes, back, strict=True):
        assert_same(a, b)
        assert_same(a.state, b.state)   # compare=False on Shape: checked on its own
    assert back[3].model.units is shapes[3].model.units


def test_a_decoded_warm_start_continues_as_the_original(prolate08):
    back, = decode_shapes(encode_shapes([prolate08]))
    nxt = Model("sc", v=0.79)
    a = solve(nxt, prolate08.state.warm, branch="prolate")
    b = solve(nxt, back.state.warm, branch="prolate")
    assert a.energy == b.energy and np.array_equal(a.r, b.r)


def _blob(tree, **arrays):
    buffer = io.BytesIO()
    np.savez_compressed(buffer, tree=np.frombuffer(json.dumps(tree).encode(), np.uint8),
                        **arrays)
    return buffer.getvalue()


@pytest.mark.parametrize("blob", [
    b"not an archive",
    _blob([{"record": "Popen", "fields": {"args": "ls"}}]),
    _blob([{"record": "Guess", "fields": {"x": {"array": "missing"}}}]),
    _blob([[1, 2]]),
])
def test_a_foreign_blob_is_refused(blob):
    with pytest.raises(ValueError, match="not a shape record"):
        decode_shapes(blob)


def test_an_unknown_type_is_not_written():
    with pytest.raises(TypeError, match="cannot store a set"):
        encode_shapes([{1, 2}])
