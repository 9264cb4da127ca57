"""Milner and Safran's closed forms (vesfem.theory.fluctuations) against independent
computations: scipy's associated Legendre functions, the addition theorem of the
spherical harmonics, Parseval on the equator, and the thesis's (3.37)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import factorial, lpmv

from vesfem.core.errors import ParameterError
from vesfem.theory import fluctuations as ms
from vesfem.theory.perturbation import quadratic_coefficient


@pytest.mark.parametrize("l", [0, 1, 2, 5, 12, 20])
def test_equator_weight_is_the_normalised_legendre_function_at_zero(l):
    for m in range(l + 1):
        direct = (2 * l + 1) / (4 * math.pi) * factorial(l - m) / factorial(l + m) \
            * lpmv(m, l, 0.0) ** 2
        assert ms.equator_weight(l, m) == pytest.approx(direct, rel=1e-10, abs=1e-300)


@pytest.mark.parametrize("l", [2, 7, 30, 400])
def test_addition_theorem_at_the_equator(l):
    """Σ_{m=-l}^{l} |Y_lm(π/2, φ)|² = (2l + 1)/4π: the weights of one l add up."""
    total = ms.equator_weight(l, 0) + 2 * sum(ms.equator_weight(l, m) for m in range(1, l + 1))
    assert total == pytest.approx((2 * l + 1) / (4 * math.pi), rel=1e-10)


@pytest.mark.parametrize("tension", [-5.5, 0.0, 3.0, 40.0])
def test_equatorial_spectrum_obeys_parseval(tension):
    """Σ_{m∈ℤ} ⟨|h_m|²⟩ = ⟨h²⟩ at a point of the equator = the mean-square displacement."""
    l_max = 300
    h = ms.equatorial_spectrum(np.arange(l_max + 1), tension, 20.0, l_max=l_max)
    assert h[0] + 2 * np.sum(h[1:]) == pytest.approx(
        ms.mean_square_displacement(tension, 20.0, l_max=l_max), rel=1e-10)


def test_amplitudes_scale_as_one_over_kappa_and_fall_as_l_to_the_minus_four():
    a10 = ms.mode_amplitude(np.arange(2, 200), 2.0, 10.0)
    a40 = ms.mode_amplitude(np.arange(2, 200), 2.0, 40.0)
    assert np.allclose(a10 / a40, 4.0, rtol=1e-12)
    assert a10[-1] * 10.0 * 199.0**4 == pytest.approx(1.0, rel=0.03)
    # the tension stiffens the low modes: l = 2 at σ̄ = 0 against σ̄ = 6 is (6 + 6)/6
    assert ms.mode_amplitude(2, 0.0, 1.0) / ms.mode_amplitude(2, 6.0, 1.0) == pytest.approx(2.0)


@pytest.mark.parametrize("c0,sigma", [(0.5, 0.3), (2.0, -1.0), (4.0, 2.5)])
def test_effective_tension_makes_337_the_milner_safran_form(c0, sigma):
    """On the sphere line (3.28) the thesis's C_l^(2) of a sphere of radius R = c0
    (C0 = 1 units) is ½(l−1)(l+2)[l(l+1) + σ̄] with σ̄ = σR² + R²/2 − 2R (R_A = 1)."""
    R = c0
    p = (1 + 2 * sigma) / R - 2 / R**2
    bar = ms.effective_tension(sigma * R**2, c0)
    for l in range(2, 9):
        L = l * (l + 1)
        assert quadratic_coefficient(l, sigma, p, R) == pytest.approx(0.5 * (L - 2) * (L + bar),
                                                                      rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("call,name", [
    (lambda: ms.mode_amplitude(2, 0.0, 0.0), "kappa"),
    (lambda: ms.mode_amplitude(2, 0.0, -3.0), "kappa"),
    (lambda: ms.mode_amplitude(2, -6.0, 1.0), "tension"),
    (lambda: ms.mode_amplitude(1, 0.0, 1.0), "l"),
    (lambda: ms.equatorial_spectrum(2, float("nan"), 1.0), "tension"),
])
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(ParameterError, match=name):
        call()
