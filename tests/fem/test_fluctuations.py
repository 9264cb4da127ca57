"""Thermal fluctuations from the spectrum of every m (vesfem.fem.fluctuations).

A sphere of tension σ must reproduce Milner and Safran (vesfem.theory.fluctuations)
to the discretisation, mode by mode and in its equatorial and axis-section spectra
(any great circle of a sphere is equivalent, so the section through the axis obeys the
equatorial formula: a check of the (−1)^m factor on the φ = π half); solved
quasi-spherical prolates must approach it as v → 1; the Parseval sum rules tie ⟨δn²⟩(s)
to the amplitudes (the normalisation ∫ δn² dA = 1 of the modes), and ⟨a²⟩ ∝ 1/κ.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vesfem.core.errors import ParameterError
from vesfem.core.model import Model
from vesfem.fem.fluctuations import (
    SECTION_POINTS,
    milner_safran_tension,
    thermal_fluctuations,
)
from vesfem.fem.spectrum import stability_spectrum
from vesfem.solver.branches import solve_shape
from vesfem.theory import fluctuations as ms

M_MAX = K = 12
SIGMA = 3.0


def sphere(sigma: float, c0: float = 0.0):
    """The R_A = 1 sphere with tension σ on its sphere line p = 2σ + c0² − 2c0."""
    shape = solve_shape(Model("sc", v=1.0, c0=c0), "sphere")
    return dataclasses.replace(shape, sigma=sigma, pressure=2 * sigma + c0 * c0 - 2 * c0)


@pytest.fixture(scope="module", params=[0.0, 1.5], ids=["c0=0", "c0=1.5"])
def sphere_fluct(request):
    return thermal_fluctuations(sphere(SIGMA, request.param), kappa=1.0, m=M_MAX, k=K)


@pytest.fixture(scope="module")
def prolate_fluct():
    shape = solve_shape(Model("sc", v=0.8, c0=0.0), "prolate")
    return thermal_fluctuations(shape, kappa=20.0, m=M_MAX, k=K)


def l_cut(fl) -> int:
    """The largest l of a sphere below the cut-off Λ_c."""
    bar = milner_safran_tension(fl.shape)
    ls = np.arange(2, 200)
    return int(ls[0.5 * (ls - 1) * (ls + 2) * (ls * (ls + 1) + bar) < fl.cutoff][-1])


# --------------------------------------------------------------------------
# the sphere: Milner–Safran to the discretisation
# --------------------------------------------------------------------------
def test_sphere_mode_amplitudes_are_milner_safran(sphere_fluct):
    fl = sphere_fluct
    bar = milner_safran_tension(fl.shape)
    assert bar == pytest.approx(ms.effective_tension(SIGMA, fl.shape.c0), rel=1e-12)
    for m in range(M_MAX + 1):
        ls = max(m, 2) + np.arange(K)
        assert np.allclose(fl.amplitudes(m), ms.mode_amplitude(ls, bar, 1.0), rtol=1e-5), m


def test_sphere_equatorial_spectrum_is_milner_safran(sphere_fluct):
    fl = sphere_fluct
    bar = milner_safran_tension(fl.shape)
    assert fl.s_equator == pytest.approx(math.pi / 2, abs=1e-9)
    eq = fl.equatorial_spectrum()
    for m in range(M_MAX + 1):   # the same modes: l = max(m, 2) ... max(m, 2) + K − 1
        same = ms.equatorial_spectrum(m, bar, 1.0, l_max=max(m, 2) + K - 1)
        assert eq[m] == pytest.approx(same, rel=1e-5), m
    full = ms.equatorial_spectrum(np.arange(4), bar, 1.0)   # K modes: all but 0.6 % (l^-3)
    assert np.allclose(eq[:4], full, rtol=1e-2)


def test_sphere_axis_section_is_a_great_circle(sphere_fluct):
    fl = sphere_fluct
    bar = milner_safran_tension(fl.shape)
    top = l_cut(fl)
    assert top == M_MAX - 1                    # m = 12 bounds the cut-off: l <= 11 summed
    q = np.arange(9)
    expected = ms.equatorial_spectrum(q, bar, 1.0, l_max=top)
    assert np.allclose(fl.section_spectrum(8), expected, rtol=1e-5)


def test_sphere_mean_square_normal_and_truncation(sphere_fluct):
    fl = sphere_fluct
    bar = milner_safran_tension(fl.shape)
    top = l_cut(fl)
    s = np.linspace(0.0, math.pi, 9)
    inside = ms.mean_square_displacement(bar, 1.0, l_max=top)
    assert np.allclose(fl.mean_square_normal(s), inside, rtol=1e-5)
    assert fl.total == pytest.approx(4 * math.pi * inside, rel=1e-5)
    assert fl.modes_summed == (top + 1) ** 2 - 4          # l = 2 ... top, 2l + 1 each
    tail = 4 * math.pi * (ms.mean_square_displacement(bar, 1.0) - inside)
    assert fl.truncation == pytest.approx(tail, rel=0.25)  # Weyl's law, leading order


# --------------------------------------------------------------------------
# sum rules and κ on a prolate
# --------------------------------------------------------------------------
def test_parseval_on_the_surface(prolate_fluct):
    """∫ ⟨δn²⟩ dA = Σ g_j ⟨a_j²⟩ (F3): the modes have ∫ δn² dA = 1 and each m >= 1 counts
    twice (cos and sin)."""
    fl = prolate_fluct
    s = np.linspace(0.0, fl.shape.length, 4001)
    integral = np.trapezoid(2 * np.pi * fl.fields.r(s) * fl.mean_square_normal(s), s)
    assert integral == pytest.approx(fl.total, rel=1e-5)
    counted = sum((1 if m == 0 else 2) * np.sum(fl.amplitudes(m)[fl.in_sum(m)])
                  for m in range(M_MAX + 1))
    assert counted == pytest.approx(fl.total, rel=1e-12)
    assert 0 < fl.truncation < 0.05 * fl.total


def test_parseval_on_the_axis_section(prolate_fluct):
    """Σ_q |h_q|² over every order = the mean of ⟨δn²⟩ along the section (both halves)."""
    fl = prolate_fluct
    h = fl.section_spectrum(SECTION_POINTS)
    total = h[0] + 2 * np.sum(h[1:-1]) + h[-1]
    s = np.linspace(0.0, fl.shape.length, 4001)
    mean = np.trapezoid(fl.mean_square_normal(s), s) / fl.shape.length
    assert total == pytest.approx(mean, rel=1e-5)


def test_amplitudes_scale_as_one_over_kappa(prolate_fluct):
    fl = prolate_fluct
    stiffer = thermal_fluctuations(fl.shape, kappa=80.0, spectrum=fl.spectrum)
    assert stiffer.total == pytest.approx(fl.total / 4, rel=1e-12)
    assert np.allclose(stiffer.section_spectrum(6), fl.section_spectrum(6) / 4, rtol=1e-12)
    assert np.allclose(stiffer.amplitudes(3) * 80.0, 1 / (2 * fl.spectrum.of(3).eigenvalues))


def test_summary_is_plain_and_consistent(prolate_fluct):
    d = prolate_fluct.summary(samples=11, q_max=5)
    assert d["quasi_spherical"] is False and d["equatorial_spectrum"] is None
    assert len(d["contour"]["mean_square_normal"]) == 11 and d["section_spectrum"]["q"] == [
        0, 1, 2, 3, 4, 5]
    assert d["mean_square_normal_average"] == pytest.approx(d["total_mean_square"] / (4 * math.pi))
    assert [item["m"] for item in d["modes"]] == list(range(M_MAX + 1))


# --------------------------------------------------------------------------
# quasi-spherical prolates approach Milner–Safran as v → 1
# --------------------------------------------------------------------------
def test_quasi_spherical_prolates_approach_milner_safran():
    """Equatorial spectrum m = 3 … 6 (the l = 2 modes are the prolate's own deformation:
    m = 0 is held by the area, m = 2 stiffer than the sphere's by a factor ≈ 3, not
    quasi-spherical).  Measured deviation: 0.195, 0.143, 0.067 at v = 0.99, 0.995, 0.999
    (∝ √(1 − v))."""
    devs = []
    for v in (0.99, 0.995, 0.999):
        fl = thermal_fluctuations(solve_shape(Model("sc", v=v, c0=0.0), "prolate"), kappa=1.0,
                                  m=6, k=K)
        assert fl.quasi_spherical
        bar = milner_safran_tension(fl.shape)
        eq = fl.equatorial_spectrum()
        ref = [ms.equatorial_spectrum(m, bar, 1.0, l_max=m + K - 1) for m in range(3, 7)]
        devs.append(float(np.max(np.abs(eq[3:7] / ref - 1))))
    assert devs[0] > devs[1] > devs[2]
    assert devs[2] < 0.1 and devs[2] / devs[0] < 0.45       # √(0.001/0.01) = 0.32


# --------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------
def test_bad_input_is_a_parameter_error(prolate_fluct):
    shape = prolate_fluct.shape
    for kappa in (0.0, -1.0, float("nan")):
        with pytest.raises(ParameterError, match="kappa"):
            thermal_fluctuations(shape, kappa, spectrum=prolate_fluct.spectrum)
    with pytest.raises(ParameterError, match="unstable to m = "):
        thermal_fluctuations(sphere(-7.0), 1.0, m=3, k=3)    # l = 2: 6 + σ̄ < 0
    with pytest.raises(ParameterError, match="m = 0 ... m_max"):
        thermal_fluctuations(shape, 1.0, spectrum=stability_spectrum(shape, m=[0, 2], k=3))
    with pytest.raises(ParameterError, match="converge"):
        thermal_fluctuations(dataclasses.replace(shape, residual=float("nan")), 1.0, m=2, k=2)
