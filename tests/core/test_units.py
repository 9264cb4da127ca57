"""The two unit systems: conversions are inverse to each other and leave energies unchanged."""
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from vesfem.core.model import Model
from vesfem.core.units import (
    area_of,
    excess_area_of,
    from_chapter3,
    radius_of_volume,
    to_chapter3,
    volume_of_radius,
)

volumes = st.floats(min_value=1e-2, max_value=1e5)
excess = st.floats(min_value=0.0, max_value=10.0)


@given(volumes, excess)
def test_chapter3_round_trip(volume, delta):
    v, c0 = from_chapter3(volume, delta)
    assert 0 < v <= 1
    back_volume, back_delta = to_chapter3(v, c0)
    assert back_volume == pytest.approx(volume, rel=1e-12)
    assert back_delta == pytest.approx(delta, rel=1e-9, abs=1e-12)
    # A = 4π c0² in C0 = 1 units is the area of the state
    assert area_of(volume, delta) == pytest.approx(4 * math.pi * c0**2, rel=1e-12)
    assert excess_area_of(volume, area_of(volume, delta)) == pytest.approx(delta, abs=1e-9)


@given(st.floats(min_value=1e-3, max_value=1e3))
def test_volume_radius_inverse(radius):
    assert radius_of_volume(volume_of_radius(radius)) == pytest.approx(radius, rel=1e-12)


@given(st.floats(min_value=0.05, max_value=1.0), st.floats(min_value=0.05, max_value=20.0),
       st.floats(min_value=-30.0, max_value=30.0), st.floats(min_value=0.01, max_value=50.0),
       st.floats(min_value=0.0, max_value=100.0), st.floats(min_value=-20.0, max_value=40.0))
def test_ade_energy_is_unit_free(v, c0, m0, alpha, bending, m):
    """W (4.14) of the same shape in R_A = 1 and in C0 = 1 units is the same number."""
    model = Model("ade", v=v, c0=c0, m0=m0, alpha=alpha)
    in_c0 = model.in_c0_units()
    back = in_c0.in_r_a_units(c0)
    assert back.c0 == pytest.approx(c0, rel=1e-12) and back.m0 == pytest.approx(m0, rel=1e-12,
                                                                                  abs=1e-12)
    w = model.energy(bending, m, 4 * math.pi)
    w_c0 = in_c0.energy(bending, m * c0, 4 * math.pi * c0**2)
    assert w_c0 == pytest.approx(w, rel=1e-10, abs=1e-9 * (1 + abs(w)))
