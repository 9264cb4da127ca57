"""Tests of vesfem.io.contour_mesh: the 1D arclength mesh of a contour (R_A = 1 units)."""
from __future__ import annotations

import numpy as np

from tests.shapes import neck_shape
from vesfem.io.contour_mesh import POINT_FIELDS, SCALAR_FIELDS, contour_mesh


def test_contour_mesh_layout():
    sh = neck_shape(1e-3)
    m = contour_mesh(sh)
    n = len(sh.s)
    assert m.points.shape == (n, 3)
    assert np.array_equal(m.points[:, 0], sh.r) and np.array_equal(m.points[:, 2], sh.z)
    assert np.all(m.points[:, 1] == 0.0)
    assert m.cells[0].type == "line" and m.cells[0].data.shape == (n - 1, 2)
    assert np.array_equal(m.cells[0].data, np.column_stack([np.arange(n - 1), np.arange(1, n)]))
    assert set(m.point_data) == {"s", "r", "z", "psi", "C_m", "C_p"} == set(POINT_FIELDS)
    assert np.array_equal(m.point_data["C_m"], sh.c_meridional)
    for key, name in (("s", "s"), ("r", "r"), ("z", "z"), ("psi", "psi"),
                      ("C_p", "c_parallel")):
        assert np.array_equal(m.point_data[key], getattr(sh, name)), key


def test_contour_mesh_field_data_are_the_shapes_scalars():
    sh = neck_shape(1e-3)
    fd = contour_mesh(sh).field_data
    # an SC shape has no m0 or alpha: those are left out, not stored as nan
    expected = {k for k in SCALAR_FIELDS if getattr(sh, k) is not None}
    assert set(fd) == expected and {"m0", "alpha"}.isdisjoint(fd)
    for k in expected:
        assert fd[k].shape == (1,) and fd[k][0] == getattr(sh, k), k
