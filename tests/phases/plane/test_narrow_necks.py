"""Stomatocytes with narrow necks: the junction of the two contour segments at the inner
neck, and the narrow-necked sheet at c0 = −1 traced into its limit shape L^sto (the
trace used to stall at v = 0.76, neck 0.028, with the mesh out of nodes)."""
import math

import numpy as np
import pytest

from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.phases.plane.traced import (
    INNER_NECK_END,
    INNER_NECK_JUNCTION,
    start_shape,
    trace_sc_branch,
)
from vesfem.solver.area_difference import pears
from vesfem.solver.branches import solve_shape
from vesfem.solver.sc_shapes import rejoined, waist_junction
from vesfem.theory.vesiculation import sc_limit_state

EIGHT_PI = 8.0 * math.pi


@pytest.fixture(scope="module")
def stomatocyte():
    return solve_shape(Model("sc", v=0.64, c0=0.0), "stomatocyte")


def test_the_junction_at_the_inner_neck_gives_the_same_stomatocyte(stomatocyte):
    assert waist_junction(stomatocyte) == "inner neck"
    at_neck = rejoined(stomatocyte, "inner neck", {})
    assert at_neck.state.junction == "inner neck"
    north, south = at_neck.state.warm.lengths
    assert north == pytest.approx(stomatocyte.s[stomatocyte.neck_index], abs=1e-3)
    assert at_neck.energy == pytest.approx(stomatocyte.energy, rel=1e-9)
    assert at_neck.neck_radius == pytest.approx(stomatocyte.neck_radius, abs=1e-5)
    back = rejoined(at_neck, north / (north + south), {})
    assert back.energy == pytest.approx(stomatocyte.energy, rel=1e-9)


def test_a_pear_waist_is_a_neck_and_a_stomatocyte_has_no_outer_one(stomatocyte):
    pear = pears(Model("sc", v=0.8, c0=3.0))[0]
    assert waist_junction(pear) == "neck"
    with pytest.raises(ConvergenceError, match="no neck"):
        rejoined(stomatocyte, "neck", {})


@pytest.fixture(scope="module")
def narrow_sheet():
    """The stomatocyte at c0 = −1 from its route, traced over [0.59, 0.8]: down its
    narrow-necked sheet to the neck end and up to v = 0.8."""
    start = start_shape("stomatocyte", -1.0, 0.59, 0.8)
    return start, trace_sc_branch("stomatocyte", -1.0, 0.59, 0.8, start=start)


def test_the_narrow_sheet_at_c0_minus_1_runs_into_l_sto(narrow_sheet):
    _, traced = narrow_sheet
    down, up = traced.ends
    assert (down.kind, up.kind) == ("neck", "range")
    assert down.shape.neck_radius < INNER_NECK_END
    v_l, _, e_l = sc_limit_state(-1.0, inner=True)
    assert v_l < down.v < 0.61
    # E(v) along the sheet, extrapolated linearly from its narrowest shapes to the
    # kissing volume, is the energy of the two nested spheres there
    last = sorted(traced.shapes, key=lambda s: s.v)[:2]
    slope = (last[1].energy - last[0].energy) / (last[1].v - last[0].v)
    assert (last[0].energy + slope * (v_l - last[0].v)) / EIGHT_PI == pytest.approx(e_l,
                                                                                     abs=2e-4)


def test_narrow_necks_are_solved_with_the_junction_at_them(narrow_sheet):
    _, traced = narrow_sheet
    narrow = [s for s in traced.shapes if s.neck_radius < INNER_NECK_JUNCTION[0]]
    assert len(narrow) > 10
    assert {s.state.junction for s in narrow} == {"inner neck"}
    necks = np.array([s.neck_radius for s in sorted(traced.shapes, key=lambda s: s.v)])
    assert np.all(np.diff(necks) > 0.0)   # one sheet: the neck opens with v


def test_below_d_sto_the_narrow_stomatocyte_is_lower_than_the_oblate(narrow_sheet):
    _, traced = narrow_sheet
    at = min(traced.shapes, key=lambda s: abs(s.v - 0.7))
    oblate = solve_shape(Model("sc", v=at.v, c0=-1.0), "oblate")
    assert at.energy < oblate.energy - 0.1 * EIGHT_PI
