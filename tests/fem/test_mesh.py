"""Mesh vertices of vesfem.fem.mesh: pole grading, curvature grading, element counts.

Literal numbers are the documented rules or tolerances; nothing is copied from a run.
"""
import numpy as np
import pytest

from tests.shapes import neck_shape, prolate_shape
from vesfem.core.errors import ParameterError
from vesfem.fem.mesh import default_elements, make_points, shape_points


@pytest.mark.parametrize("grading", [0.0, 0.5, 0.9])
def test_make_points_is_symmetric_and_refines_the_poles(grading):
    t = make_points(16, grading)
    assert len(t) == 17 and t[0] == 0.0 and t[-1] == 1.0 and np.all(np.diff(t) > 0)
    assert np.allclose(t + t[::-1], 1.0, rtol=0, atol=1e-15)
    h = np.diff(t)
    if grading == 0.0:
        assert np.allclose(h, 1 / 16, rtol=0, atol=1e-15)
    else:
        assert h[0] < h[8] and h[-1] < h[8]
    with pytest.raises(ParameterError, match="pole_grading"):
        make_points(16, 1.0)


def test_default_elements_follow_the_neck_rule():
    """n = 128 + ⌈64 log2(0.1/a)⌉ for a neck a < 0.1 R_A, else 128."""
    assert default_elements(prolate_shape()) == 128
    sh = neck_shape(1e-3)
    a = sh.neck_radius
    assert a is not None and a < 0.1
    assert default_elements(sh) == 128 + int(np.ceil(64 * np.log2(0.1 / a)))


def test_shape_points_grade_toward_a_neck():
    sh = neck_shape(1e-3)
    pts = shape_points(sh, 200, symmetric=False)
    assert len(pts) == 201 and pts[0] == 0.0 and pts[-1] == 1.0 and np.all(np.diff(pts) > 0)
    h = np.diff(pts)
    waist = sh.s[sh.neck_index] / sh.length
    i = min(np.searchsorted(pts, waist), len(h)) - 1
    assert h[i] < 0.2 / 200                   # a fifth of the uniform spacing
    assert np.min(h) < 0.1 * np.max(h)
    with pytest.raises(ParameterError, match="curvature_fraction"):
        shape_points(sh, 64, curvature_fraction=1.0)


def test_shape_points_of_a_symmetric_shape_are_symmetric():
    pts = shape_points(prolate_shape(), 40, symmetric=True)
    assert np.allclose(pts + pts[::-1], 1.0, rtol=0, atol=1e-15)
    # the uniform part: no element is far larger than L/n
    assert np.max(np.diff(pts)) < 2.0 / 40
