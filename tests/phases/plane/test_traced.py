"""Branches traced in v through their folds: the stomatocyte at c0 = 0 turns at its
limit of metastability M^sto and goes on as the second sheet."""
import math

import numpy as np
import pytest

from vesfem.core.model import Model
from vesfem.phases.plane.traced import SYMMETRY_TOL, asymmetry, trace_sc_branch
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve


@pytest.fixture(scope="module")
def stomatocyte():
    return trace_sc_branch("stomatocyte", 0.0, 0.64, 0.68, v_start=0.65)


def test_the_fold_is_located_where_v_is_largest(stomatocyte):
    """One fold, a maximum of v: every traced shape lies at or below it, and the
    located fold shape re-solves at its own v with its energy (a solved point)."""
    (fold,) = stomatocyte.folds
    assert fold.kind == "max"
    assert np.all(stomatocyte.v <= fold.value + 1e-9)
    again = solve(Model("sc", v=fold.value, c0=0.0), fold.shape.state.warm,
                  branch="stomatocyte", junction=fold.shape.state.junction)
    assert again.energy == pytest.approx(fold.shape.energy, rel=1e-9)


def test_the_path_goes_on_past_the_fold(stomatocyte):
    """Both sheets reach the lower end of the range: two different stomatocytes at
    v = 0.64, the one of the first sheet the lower in energy and narrower-necked."""
    ends = [s for s in stomatocyte.shapes if math.isclose(s.v, 0.64, abs_tol=1e-12)]
    assert len(ends) == 2 and [e.kind for e in stomatocyte.ends] == ["range", "range"]
    first, second = ends
    assert first.energy < second.energy
    assert first.neck_radius < second.neck_radius
    assert abs(first.reduced_area_difference - second.reduced_area_difference) > 1e-2


def test_asymmetry_tells_stomatocytes_from_oblates(stomatocyte):
    oblate = solve_shape(Model("sc", v=0.65, c0=0.0), "oblate")
    assert asymmetry(oblate) < 1e-8
    assert min(asymmetry(s) for s in stomatocyte.shapes) > 100 * SYMMETRY_TOL
