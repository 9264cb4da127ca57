"""The shape equations: spheres (3.28), the conserved Hamiltonian (3.13)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vesfem.core import state as st
from vesfem.solver import equations as eq
from vesfem.theory.spheres import sphere_line_pressure, sphere_pressure


def sphere_state(s, radius, sigma_hat, q):
    """Exact sphere of radius R (ψ = s/R) with γ from the u' equation."""
    p = sphere_line_pressure(radius, sigma_hat, q)
    psi = s / radius
    y = np.zeros((st.NSTATE, s.size))
    y[st.PSI], y[st.J], y[st.R] = psi, 2 / radius, radius * np.sin(psi)
    y[st.GAMMA] = 0.5 * p * radius**2 * np.sin(psi) * np.cos(psi)
    y[st.DIFF] = 0.0   # C_p = C_m on a sphere
    return y, p


@pytest.mark.parametrize("radius,sigma_hat,q", [(1.0, -6.0, 0.0), (2.0, 0.5, -2.0),
                                                 (3.97, 0.3, -2.0), (0.7, 4.0, 1.5)])
def test_sphere_solves_shape_equations(radius, sigma_hat, q):
    s = np.linspace(0, np.pi * radius, 201)
    t = s / s[-1]
    y, p = sphere_state(s, radius, sigma_hat, q)
    dy = eq.segment_rhs(t, y, s[-1], sigma_hat, p, q) / s[-1]
    inner = slice(1, -1)  # the far pole is not a pole of this segment
    np.testing.assert_allclose(dy[st.J][inner], 0.0, atol=1e-9)
    np.testing.assert_allclose(dy[st.DIFF][inner], 0.0, atol=1e-9)
    dgamma_exact = 0.5 * p * radius * np.cos(2 * s / radius)
    np.testing.assert_allclose(dy[st.GAMMA][inner], dgamma_exact[inner], atol=1e-9)
    np.testing.assert_allclose(eq.hamiltonian(y, sigma_hat, p, q)[inner], 0.0, atol=1e-9)


def test_sphere_pressure_is_eq_3_28():
    # C0 = 1 units: σ̂ = σ + 1/2, q = −2  ⇒  p = (1 + 2σ)/R − 2/R²  (3.28)
    for sigma, radius in [(0.5, 2.0), (-0.2, 4.02), (1.3, 0.8)]:
        expected = (1 + 2 * sigma) / radius - 2 / radius**2
        assert sphere_line_pressure(radius, sigma + 0.5, -2.0) == pytest.approx(expected,
                                                                               rel=1e-14)
        assert sphere_pressure(sigma, radius) == pytest.approx(expected, rel=1e-14)
    # R_A = 1 units, R = 1: σ̂ = σ + c0²/2, q = −2 c0  ⇒  P = 2σ + c0² − 2 c0
    for sigma, c0 in [(0.3, 1.5), (-2.0, 0.0), (1.0, -1.0)]:
        assert sphere_line_pressure(1.0, sigma + c0**2 / 2, -2 * c0) == pytest.approx(
            2 * sigma + c0**2 - 2 * c0, rel=1e-14, abs=1e-14)


@pytest.mark.parametrize("curvature,sigma_hat,p,q", [(1.3, -2.0, 1.5, 0.0), (0.4, 0.7, -0.3, -2.0)])
def test_hamiltonian_is_conserved_off_closure(curvature, sigma_hat, p, q):
    """H is a first integral of the equations for *any* pole curvature, closed or not.

    This checks the derivation: a wrong sign or factor in u' or γ' breaks it.
    """
    s0 = 1e-3
    # regular series at the pole: ψ ≈ a s, r ≈ s, γ ≈ (σ̂ + q a/2) s
    y0 = np.zeros(st.NSTATE)
    y0[st.PSI], y0[st.J], y0[st.R] = curvature * s0, 2 * curvature, s0
    y0[st.GAMMA] = (sigma_hat + 0.5 * q * curvature) * s0

    def rhs(s, y):
        return eq.segment_rhs(np.array([s]), y[:, None], 1.0, sigma_hat, p, q)[:, 0]

    sol = solve_ivp(rhs, (s0, 1.5), y0, rtol=1e-11, atol=1e-13, dense_output=True)
    h = eq.hamiltonian(sol.y, sigma_hat, p, q)
    assert np.ptp(h) < 1e-8
    assert abs(h[0]) < 1e-5  # O(s0²) from the truncated series


def test_curvature_difference_stays_consistent():
    """J and D integrated as states keep (J + D)/2 = sin ψ / r along any solution."""
    sigma_hat, p, q, a, s0 = 0.4, 0.7, -2.0, 0.9, 1e-4
    y0 = np.zeros(st.NSTATE)
    y0[st.PSI], y0[st.J], y0[st.R] = a * s0, 2 * a, s0
    y0[st.GAMMA] = (sigma_hat + 0.5 * q * a) * s0

    def rhs(s, y):
        return eq.segment_rhs(np.array([s]), y[:, None], 1.0, sigma_hat, p, q)[:, 0]

    sol = solve_ivp(rhs, (s0, 2.0), y0, rtol=1e-11, atol=1e-13)
    y = sol.y[:, sol.t > 0.1]
    np.testing.assert_allclose(eq.parallel_curvature(y), np.sin(y[st.PSI]) / y[st.R], atol=1e-7)
