"""The Shape record: its contour, model, units and honest convergence flag."""
import math
from dataclasses import replace

import numpy as np
import pytest

from tests.shapes import neck_shape, sphere_shape
from vesfem.core.units import Units


def test_mean_curvature_is_h(prolate08):
    h = 0.5 * (prolate08.c_meridional + prolate08.c_parallel)
    assert np.array_equal(prolate08.mean_curvature, h)
    # M = ½∮(C1 + C2) dA = ∮ H dA (the contour's own quadrature)
    s, r = prolate08.s, prolate08.r
    m = 2 * math.pi * np.trapezoid(prolate08.mean_curvature * r, s)
    assert m == pytest.approx(prolate08.mean_curvature_integral, rel=1e-5)


def test_a_solved_shape_carries_its_model_units_and_state(prolate08):
    assert prolate08.model.name == "sc" and prolate08.v == 0.8 and prolate08.c0 == 0.0
    assert prolate08.units is Units.R_A and prolate08.state.units is Units.R_A
    assert prolate08.state.warm.symmetric and prolate08.converged
    summary = prolate08.summary()
    assert summary["converged"] is True and summary["units"] == "R_A = 1"
    assert summary["sigma_c0"] is None                       # C0 = 0: no C0 = 1 units


def test_an_unsolved_shape_is_not_converged():
    guess = replace(sphere_shape(), residual=float("nan"))
    assert not guess.converged and guess.summary()["converged"] is False


def test_neck_index_and_radius():
    sh = neck_shape(1e-3)
    i = sh.neck_index
    assert i is not None and sh.r[i] == sh.neck_radius == pytest.approx(sh.r[1:-1].min())
    assert sphere_shape().neck_index is None
