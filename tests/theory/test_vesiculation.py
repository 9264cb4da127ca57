"""The vesiculation limit L^pear, vesfem.theory.vesiculation (Sec. 4.2.1, Appendix E).

R_A = 1 units (docs/CONVENTIONS.md).  Literal numbers are the thesis's printed
formulas or chosen inputs; nothing is copied from a run.
"""
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import brentq

from vesfem.core.errors import ParameterError
from vesfem.theory.kissing import kissing_bracket
from vesfem.theory.vesiculation import (
    end_point,
    inner_limit_volume,
    limit_area_difference,
    limit_m0,
    limit_multiplier,
    limit_radii,
    limit_series,
    limit_volume,
    series_coefficients,
)

SQ2 = math.sqrt(2.0)
delta_as = st.floats(1.0, SQ2)
volumes = st.floats(SQ2 / 2, 1.0)


def radii_from_delta_a(da):
    """r1 ≥ r2 with r1 + r2 = Δa, r1² + r2² = 1: roots of r² − Δa r + (Δa² − 1)/2."""
    w = math.sqrt(max(2.0 - da * da, 0.0))
    return (da + w) / 2, (da - w) / 2


@given(delta_as)
def test_limit_volume_is_two_spheres(da):
    r1, r2 = radii_from_delta_a(da)
    assert r1**2 + r2**2 == pytest.approx(1.0, abs=1e-14)
    assert limit_volume(da) == pytest.approx(r1**3 + r2**3, abs=1e-14)  # (4.26)
    assert limit_volume(da) == pytest.approx((3 * da - da**3) / 2, abs=1e-14)


@given(volumes)
def test_v_to_delta_a_round_trip(v):
    da = limit_area_difference(v)
    assert 1.0 <= da <= SQ2
    assert limit_volume(da) == pytest.approx(v, abs=1e-15)
    assert da**3 - 3 * da + 2 * v == pytest.approx(0.0, abs=1e-14)


@given(delta_as)
def test_delta_a_to_v_round_trip(da):
    # the conditioning: dv/dΔa = −(3/2)(Δa² − 1) vanishes at Δa = 1
    back = limit_area_difference(limit_volume(da))
    tol = 1e-14 + min(1e-15 / max(da * da - 1, 1e-300), 3e-8)
    assert back == pytest.approx(da, abs=tol)


@pytest.mark.parametrize("v", [SQ2 / 2 + 1e-9, 0.72, 0.8, 0.9, 0.99, 1 - 1e-8])
def test_area_difference_matches_brentq(v):
    ref = brentq(lambda a: (3 * a - a**3) / 2 - v, 1.0, SQ2, xtol=1e-16, rtol=1e-15)
    assert limit_area_difference(v) == pytest.approx(ref, abs=1e-12)


def test_vectorised_and_scalar_returns():
    v = np.linspace(SQ2 / 2, 1.0, 7)
    da = limit_area_difference(v)
    assert isinstance(da, np.ndarray) and da.shape == v.shape
    assert np.all(np.diff(da) < 0)                         # Δa falls as v rises
    assert isinstance(limit_area_difference(0.9), float)
    assert limit_area_difference(1.0) == 1.0
    assert limit_area_difference(SQ2 / 2) == pytest.approx(SQ2, abs=1e-15)
    r1, r2 = limit_radii(v)
    assert r1.shape == r2.shape == v.shape
    m0 = limit_m0(1.2, np.array([1.0, 4.0, 50.0]))
    assert m0.shape == (3,) and np.all(np.diff(m0) < 0)


@given(volumes)
def test_limit_radii(v):
    r1, r2 = limit_radii(v)
    assert r1 >= r2 - 1e-7 and r2 >= 0.0                  # √ conditioning at E
    assert r1**2 + r2**2 == pytest.approx(1.0, abs=1e-14)
    assert r1**3 + r2**3 == pytest.approx(v, abs=1e-14)
    assert r1 + r2 == pytest.approx(limit_area_difference(v), abs=1e-14)


def test_small_bud_is_accurate():
    # r2 → √(2/3)(1 − v)^{1/2} (E.2); the quadratic's minus root would lose it
    for v in (1 - 1e-10, 1 - 1e-14):
        e2 = 1 - v                                         # exact in floating point
        _, r2 = limit_radii(v)
        assert r2 == pytest.approx(math.sqrt(2 / 3 * e2), rel=1e-4)


@given(st.floats(1.0 + 1e-6, SQ2))
def test_kissing_relation(da):
    r1, r2 = radii_from_delta_a(da)
    c = limit_multiplier(da)
    assert c == pytest.approx(1 / r1 + 1 / r2, rel=1e-9)  # (E.4)
    # in C0 = 1 units the radii are c̄0 r_i and obey 1 − 1/R1 − 1/R2 = 0 (C.15)
    assert kissing_bracket(c * r1, c * r2) == pytest.approx(0.0, abs=1e-9)


@given(st.floats(1.0 + 1e-6, SQ2), st.floats(0.1, 100.0), st.floats(-5.0, 5.0))
def test_limit_m0_forms(da, alpha, c0):
    m0 = limit_m0(da, alpha, c0)
    printed = 4 * math.pi * da + 4 / alpha * da / ((da - 1) * (da + 1))  # (4.26)
    assert limit_m0(da, alpha) == pytest.approx(printed, rel=1e-12)
    assert m0 == pytest.approx(printed - 2 * c0 / alpha, rel=1e-12, abs=1e-9)  # (4.38)
    # stationarity of W in m (CONVENTIONS): G' + q = 0, q = −2c0 + α(m − m0), G' = 2c̄0
    q = -2 * c0 + alpha * (4 * math.pi * da - m0)
    assert 2 * limit_multiplier(da) + q == pytest.approx(0.0, abs=1e-8 * (1 + abs(q)))


@pytest.mark.parametrize("alpha, c0", [(4.0, 0.0), (1.0, 0.5), (50.0, -2.0)])
def test_end_point(alpha, c0):
    v_e, m0_e = end_point(alpha, c0)
    assert v_e == pytest.approx(SQ2 / 2, abs=1e-15)
    assert m0_e == pytest.approx(4 * SQ2 * (math.pi + 1 / alpha) - 2 * c0 / alpha, rel=1e-14)
    r1, r2 = limit_radii(v_e)
    assert r1 == pytest.approx(r2, abs=1e-7)              # two equal spheres


def test_printed_series_coefficients():
    m, c = series_coefficients(1)
    assert m == pytest.approx([4 * math.pi, 4 * math.pi * math.sqrt(2 / 3)], rel=1e-14)  # (4.28)
    printed = [math.sqrt(1.5), 2 / 3, -math.sqrt(1 / 6) * 7 / 12]                    # (4.29)
    assert c == pytest.approx(printed, rel=1e-14)


def test_series_coefficients_match_sympy():
    sp = pytest.importorskip("sympy")
    e = sp.symbols("e", positive=True)
    phi = 2 * sp.asin(e / sp.sqrt(2))                                # arccos v, v = 1 − e²
    delta_a = 2 * sp.cos((sp.pi - phi) / 3)                          # exact Δa_L(v)
    residual = sp.series(delta_a**3 - 3 * delta_a + 2 * (1 - e**2), e, 0, 9).removeO()
    assert sp.simplify(residual) == 0                                # it solves the cubic
    n = 5
    m_ser = sp.series(4 * sp.pi * delta_a, e, 0, n + 1).removeO()
    c_ser = sp.series(2 * delta_a / (delta_a**2 - 1), e, 0, n + 1).removeO()
    m, c = series_coefficients(n)
    assert [float(m_ser.coeff(e, k)) for k in range(n + 1)] == pytest.approx(m, rel=1e-12)
    assert [float(c_ser.coeff(e, k - 1)) for k in range(n + 2)] == pytest.approx(c, rel=1e-12)


def _slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


@pytest.mark.parametrize("order, lo, hi", [(0, 1e-6, 1e-2), (1, 1e-6, 1e-2), (2, 1e-6, 1e-2),
                                           (3, 1e-4, 1e-1), (4, 1e-3, 1e-1)])
def test_series_remainder_shrinks_at_the_next_order(order, lo, hi):
    one_minus_v = np.geomspace(lo, hi, 12)
    v = 1 - one_minus_v
    da = limit_area_difference(v)
    m_exact, c_exact = 4 * math.pi * da, limit_multiplier(da)
    m_ser, c_ser = limit_series(v, order)
    expected = (order + 1) / 2                             # remainder O((1 − v)^{(order+1)/2})
    assert _slope(one_minus_v, np.abs(m_ser - m_exact)) == pytest.approx(expected, abs=0.1)
    assert _slope(one_minus_v, np.abs(c_ser - c_exact)) == pytest.approx(expected, abs=0.1)


def test_printed_e2_expansion_of_the_radius_ratio():
    # (E.2): r2/r1 = √(2/3) ε + (2/9) ε² + √(1/6)(65/54) ε³ + O(ε⁴), ε = (1 − v)^{1/2}
    one_minus_v = np.geomspace(1e-6, 1e-2, 12)
    r1, r2 = limit_radii(1 - one_minus_v)
    e = np.sqrt(one_minus_v)
    printed = math.sqrt(2 / 3) * e + 2 / 9 * e**2 + math.sqrt(1 / 6) * 65 / 54 * e**3
    assert _slope(one_minus_v, np.abs(r2 / r1 - printed)) == pytest.approx(2.0, abs=0.05)


def test_series_converges_on_the_whole_branch():
    # nearest singularity at v = −1 (Δa = −1): at v = √2/2 the series still converge
    v = SQ2 / 2
    errs = [abs(limit_series(v, n)[1] - limit_multiplier(limit_area_difference(v)))
            for n in (2, 6, 12)]
    assert errs[2] < errs[1] < errs[0] < 1e-2


@pytest.mark.parametrize("call, name", [
    (lambda: limit_volume(0.99), "delta_a"),
    (lambda: limit_volume(1.5), "delta_a"),
    (lambda: limit_volume(np.array([1.1, np.nan])), "delta_a"),
    (lambda: limit_area_difference(0.7), "v"),
    (lambda: limit_area_difference(1.0 + 1e-12), "v"),
    (lambda: limit_area_difference("x"), "v"),
    (lambda: limit_radii(np.inf), "v"),
    (lambda: limit_multiplier(1.0), "delta_a"),
    (lambda: limit_m0(1.0, 4.0), "delta_a"),
    (lambda: limit_m0(1.2, 0.0), "alpha"),
    (lambda: limit_m0(1.2, -1.0), "alpha"),
    (lambda: limit_m0(1.2, 4.0, np.nan), "c0"),
    (lambda: end_point(0.0), "alpha"),
    (lambda: limit_series(1.0, 1), "v"),
    (lambda: limit_series(0.5, 1), "v"),
    (lambda: limit_series(0.9, -1), "order"),
    (lambda: limit_series(0.9, 1.5), "order"),
    (lambda: series_coefficients(True), "order"),
])
def test_bad_input(call, name):
    with pytest.raises(ParameterError, match=rf"^{name} must"):
        call()


def test_both_vesiculation_limits_are_one_cubic():
    """L^pear (4.26) at Δa > 1 and L^sto at Δa < 1 meet at the sphere (1, 1) with the same
    curve, v = (3Δa − Δa³)/2, whose derivative vanishes there."""
    assert inner_limit_volume(1.0) == pytest.approx(limit_volume(1.0), abs=0)
    h = 1e-4
    assert (1 - inner_limit_volume(1 - h)) == pytest.approx(1 - limit_volume(1 + h), rel=1e-3)
    assert inner_limit_volume(0.0) == 0.0
