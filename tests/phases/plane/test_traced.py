"""Branches traced in v through their folds: the pear branch at c0 = 3 turns at M^pear
and goes on as the budded shapes (the section used to stop there, or interpolate it)."""
import numpy as np
import pytest

from vesfem.core.model import Model
from vesfem.phases.plane.traced import SYMMETRY_TOL, asymmetry, trace_sc_branch
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve

C0 = 3.0


@pytest.fixture(scope="module")
def pear():
    """Started at v = 0.85 (where its guess converges), so traced over [0.85, 0.9]."""
    return trace_sc_branch("pear", C0, 0.87, 0.90)


def _solve(shape, v):
    return solve(Model("sc", v=v, c0=C0), shape.state.warm, branch=shape.branch,
                 junction=shape.state.junction)


def test_the_fold_is_located_where_v_is_largest(pear):
    """One fold, a maximum of v: every traced shape lies at or below it, and the
    located fold shape re-solves at its own v with its energy (a solved point)."""
    (fold,) = pear.folds
    assert fold.kind == "max" and 0.87 < fold.value < 0.9
    assert np.all(pear.v <= fold.value + 1e-9)
    again = _solve(fold.shape, fold.value)
    assert again.energy == pytest.approx(fold.shape.energy, rel=1e-9)


def test_two_sheets_meet_at_the_fold(pear):
    """Just below the fold there are two shapes, the budded one (after the fold along
    the path) lower in energy and narrower-necked, both below the fold's energy, which
    is where they merge."""
    (fold,) = pear.folds
    k = next(i for i, s in enumerate(pear.shapes) if s is fold.shape)
    v = fold.value - 2e-3
    before = _solve(min(pear.shapes[:k], key=lambda s: abs(s.v - v)), v)
    after = _solve(min(pear.shapes[k + 1:], key=lambda s: abs(s.v - v)), v)
    assert after.energy < before.energy < fold.shape.energy
    assert after.neck_radius < before.neck_radius
    assert abs(after.m - before.m) > 1e-2
    assert [e.kind for e in pear.ends] == ["range", "range"]
    assert min(s.v for s in pear.shapes) == pytest.approx(0.85, abs=1e-12)


def test_asymmetry_tells_pears_from_oblates(pear):
    oblate = solve_shape(Model("sc", v=0.85, c0=0.0), "oblate")
    assert asymmetry(oblate) < 1e-8
    assert min(asymmetry(s) for s in pear.shapes) > 100 * SYMMETRY_TOL


def test_the_path_is_named_pear_up_to_the_fold_and_budded_beyond(pear):
    """The section names the saddle sheet (wider neck, higher energy) pear and the other
    budded; both end at the fold shape."""
    from vesfem.phases.plane.section import named_paths

    paths = named_paths({"pear": pear})
    (fold,) = pear.folds
    assert paths["pear"][-1] is fold.shape and paths["budded"][0] is fold.shape
    v = fold.value - 2e-3
    saddle = _solve(min(paths["pear"], key=lambda s: abs(s.v - v)), v)
    budded = _solve(min(paths["budded"], key=lambda s: abs(s.v - v)), v)
    assert budded.energy < saddle.energy and budded.neck_radius < saddle.neck_radius
