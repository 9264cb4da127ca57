"""Models, unit conversion and parameter validation."""
import math

import pytest

from vesfem.core.errors import ParameterError
from vesfem.core.model import Model
from vesfem.core.units import Units, from_chapter3, to_chapter3


def test_chapter3_round_trip():
    # V = 272 is R_V = 4.02 (CONVENTIONS.md); c0 = R_V (1 + Δ)^½, v = (1 + Δ)^(−3/2)
    v, c0 = from_chapter3(272.0, 0.05)
    assert v == pytest.approx(1.05**-1.5)
    assert c0 == pytest.approx((3 * 272 / (4 * math.pi)) ** (1 / 3) * math.sqrt(1.05))
    volume, delta = to_chapter3(v, c0)
    assert volume == pytest.approx(272.0) and delta == pytest.approx(0.05)


@pytest.mark.parametrize("kwargs,word", [
    (dict(name="sc", v=1.5), "v"), (dict(name="sc", v=0.0), "v"),
    (dict(name="sc", v=float("nan")), "v"), (dict(name="sc", v=0.8, c0=float("inf")), "c0"),
    (dict(name="xx", v=0.8), "model"), (dict(name="da", v=0.8), "m"),
    (dict(name="ade", v=0.8, m0=12.0), "alpha"),
    (dict(name="ade", v=0.8, m0=12.0, alpha=-1), "alpha"),
])
def test_bad_parameters_are_named(kwargs, word):
    with pytest.raises(ParameterError, match=word):
        Model(**kwargs)


def test_bad_chapter3_input():
    with pytest.raises(ParameterError, match="excess_area"):
        from_chapter3(272.0, -0.01)
    with pytest.raises(ParameterError, match="volume"):
        from_chapter3(-1.0, 0.1)


def test_sc_energy_expands_to_eq_4_14():
    # E = G − 2 c0 M + ½ c0² A; with A = 4π this is G − 2 c0 m + 2π c0² (4.14)
    m = Model("sc", v=0.9, c0=1.7)
    expected = 30.0 - 2 * 1.7 * 13.0 + 2 * math.pi * 1.7**2
    assert m.energy(30.0, 13.0, 4 * math.pi) == pytest.approx(expected)


def test_ade_energy_and_condition_do_not_depend_on_units():
    """W (4.14) and its q condition written for any length unit: scaling all lengths by
    c0 (C0 = 1 units) leaves W and the residual's zero unchanged."""
    model = Model("ade", v=0.9, c0=1.7, m0=12.0, alpha=2.0)
    in_c0 = model.in_c0_units()
    assert in_c0.units is Units.C0 and in_c0.c0 == 1.0 and in_c0.m0 == pytest.approx(12.0 * 1.7)
    assert in_c0.in_r_a_units(1.7) == model
    g, m = 31.0, 12.6                      # G is scale free, M has the dimension of a length
    w = model.energy(g, m, 4 * math.pi)
    assert w == pytest.approx(g - 2 * 1.7 * m + 2 * math.pi * 1.7**2 + 0.5 * 2.0 * (m - 12.0) ** 2)
    assert in_c0.energy(g, m * 1.7, 4 * math.pi * 1.7**2) == pytest.approx(w, rel=1e-14)
    q = -2 * 1.7 + 2.0 * (m - 12.0)        # (4.14): q = −2 c0 + α (m − m0)
    assert model.q_condition(q, m, 4 * math.pi) == pytest.approx(0.0, abs=1e-12)
    residual = in_c0.q_condition(q / 1.7, m * 1.7, 4 * math.pi * 1.7**2)
    assert residual == pytest.approx(0.0, abs=1e-12)


def test_c0_units_model_rules():
    with pytest.raises(ParameterError, match="c0 is 1"):
        Model("sc", v=None, c0=2.0, units=Units.C0)
    with pytest.raises(ParameterError, match="c0 must be > 0"):
        Model("sc", v=0.8, c0=0.0).in_c0_units()
    with pytest.raises(ParameterError, match="R_A = 1"):
        Model("da", v=0.8, c0=1.0, m=12.0, units=Units.C0)
    with pytest.raises(ParameterError, match="v"):
        Model("sc", v=None)
