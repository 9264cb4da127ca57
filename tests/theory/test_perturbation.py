"""Perturbation theory about spheres, vesfem.theory.perturbation (Sec. 3.3.2, Appendix D).

C0 = 1 units (docs/CONVENTIONS.md).  Literal numbers come only from analytic
results or from the thesis text; the source is named where used.  Area, volume
and bending energy of perturbed spheres come from an independent spectral
quadrature of the contour (tests/theory/quadrature.py), not from the series
being tested.  The numerical branches are compared with these series in
test_perturbation_branches.py.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize

from tests.theory.quadrature import functionals
from vesfem.core.units import radius_of_volume
from vesfem.theory.perturbation import (
    bifurcation_line,
    ellipse_coefficients,
    ellipse_energy,
    ellipse_multipliers,
    ellipse_pole_curvature,
    perturbed_contour,
    quadratic_coefficient,
    spherical_harmonic_y0,
)
from vesfem.theory.spheres import sphere_pressure

PI = math.pi


@pytest.mark.parametrize("l", [1, 2, 3, 4, 5])
def test_quadratic_coefficient_against_quadrature(l):
    # C_l^(2) is the a_l² coefficient of Φ = E + σA − pV at fixed R (3.36)
    sigma, p, R = 0.3, 0.17, 2.7

    def phi(a):
        A, V, E = functionals(R, {l: a})
        return E + sigma * A - p * V

    c = []
    for a in (2e-3, 1e-3):
        c.append((phi(a) + phi(-a) - 2 * phi(0.0)) / (2 * a * a))
    c_rich = (4 * c[1] - c[0]) / 3  # remove the O(a²) (quartic) remainder
    assert c_rich == pytest.approx(quadratic_coefficient(l, sigma, p, R), rel=1e-6, abs=1e-6)


@pytest.mark.parametrize("l", [2, 3, 4, 6])
def test_bifurcation_lines(l):
    for R0 in (0.8, 2.0, 4.02, 8.66, 30.0):
        s, p = bifurcation_line(l, R0)
        assert quadratic_coefficient(l, s, p, R0) == pytest.approx(0.0, abs=1e-9 * (1 + R0**3))
        assert sphere_pressure(s, R0) == pytest.approx(p, abs=1e-13)  # on the sphere line (3.28)
        # C_1 is the translation mode and vanishes on the whole sphere line
        assert quadratic_coefficient(1, s, p, R0) == pytest.approx(0.0, abs=1e-9 * (1 + R0**3))
    # Fig. 3.3 inset: all lines emerge from (−1/2, 0)
    s, p = bifurcation_line(l, 1e8)
    assert s == pytest.approx(-0.5, abs=1e-7) and p == pytest.approx(0.0, abs=1e-7)


def test_d26_a4_is_quadratic_in_a2():
    # (D.26) a4 = (R0 + 32)/(98√π) a2² to leading order, from ∂Φ/∂a4 = 0 with
    # (D.19), (D.21) — consistent with the (A, V)-ensemble coefficients (D.36), (D.37)
    for RV in (2.0, 4.02, 8.66):
        d = 1e-10
        _, a = ellipse_coefficients(RV, d)
        assert a[4] == pytest.approx((RV + 32) / (98 * math.sqrt(PI)) * a[2] ** 2, rel=1e-4)
        assert a[2] == pytest.approx(math.sqrt(2 * PI * d), rel=1e-4)  # (3.39)


def _check_order(deltas, err, order, lower_scale):
    """err(Δ) = O(Δ^order): the fitted Δ^(order−½) coefficient is negligible and the
    error ratio on halving is ≈ 2^order or better.

    ``lower_scale`` is the size of a typical coefficient at order Δ^(order−½) that a
    wrong formula would leave behind; it must come out below 1e-3 of that.
    """
    deltas, err = np.asarray(deltas), np.asarray(err)
    basis = np.vstack([deltas ** (order - 0.5), deltas**order, deltas ** (order + 0.5)]).T
    coef, *_ = np.linalg.lstsq(basis / deltas[:, None] ** order, err / deltas**order, rcond=None)
    assert abs(coef[0]) < 1e-3 * lower_scale, coef
    ratio = abs(err[-2] / err[-1])  # deltas halve along the array
    assert ratio > 2 ** (order - 0.3), (err, ratio)


ORDER_DELTAS = np.array([0.002, 0.001, 0.0005, 0.00025])


@pytest.mark.parametrize("RV", [2.0, 4.02, 8.66])
def test_ellipse_contour_area_volume_energy_converge(RV):
    # The perturbative shape (3.39)/(D.35)-(D.37) has the sphere's volume and excess
    # area Δ up to O(Δ^(5/2)); its quadrature energy matches (3.40)+(D.39) to O(Δ^(5/2)),
    # while (3.40) alone is off by O(Δ^(3/2)).
    V0 = 4 * PI * RV**3 / 3
    eV, eD, eE, eE1 = [], [], [], []
    for d in ORDER_DELTAS:
        R, a = ellipse_coefficients(RV, d)
        A, V, E = functionals(R, a)
        eV.append(V / V0 - 1)
        eD.append(A / (4 * PI * RV**2) - 1 - d)
        eE.append(E - ellipse_energy(RV, d))
        eE1.append(E - ellipse_energy(RV, d, order=1))
    _check_order(ORDER_DELTAS, eV, 2.5, 1.0)
    _check_order(ORDER_DELTAS, eD, 2.5, 1.0)
    # scale: the Δ² coefficient of (D.39) times 2π
    c2 = 2 * PI * (27 * RV**2 + 76 * RV + 12612) / 1029
    _check_order(ORDER_DELTAS, eE, 2.5, c2)
    rates = np.diff(np.log(np.abs(eE1))) / np.diff(np.log(ORDER_DELTAS))
    assert rates == pytest.approx(1.5, abs=0.1)


def _min_energy_fixed_A_V(RV, d, modes=(4, 6)):
    """Minimum bending energy over R(θ) = R{1 + Σ a_l Y_l0}, l ∈ {2} ∪ modes,
    at V = 4πR_V³/3, A = 4πR_V²(1+Δ)."""
    def reduced(a2, rest):
        coeffs = {2: a2, **dict(zip(modes, rest, strict=True))}
        A, V, _ = functionals(1.0, coeffs)
        return A / (36 * PI) ** (1 / 3) / V ** (2 / 3) - 1.0, coeffs, V

    def energy(rest):
        a2c = math.sqrt(2 * PI * d)
        a2 = brentq(lambda x: reduced(x, rest)[0] - d, 0.8 * a2c, 1.2 * a2c,
                    xtol=1e-15, rtol=1e-15)
        _, coeffs, Vu = reduced(a2, rest)
        R = RV * (4 * PI / (3 * Vu)) ** (1 / 3)
        return functionals(R, coeffs)[2]

    x0 = np.zeros(len(modes))
    _, a = ellipse_coefficients(RV, d)
    x0[0] = a[4]
    simplex = x0 + np.vstack([np.zeros(len(modes)), 0.1 * a[4] * np.eye(len(modes))])
    res = minimize(energy, x0, method="Nelder-Mead",
                   options=dict(xatol=1e-12, fatol=1e-14, maxiter=2000, initial_simplex=simplex))
    return res.fun


@pytest.mark.parametrize("RV", [4.02, 8.66])
def test_ellipse_energy_is_constrained_minimum(RV):
    # (3.40)+(D.39) against a direct minimisation of the bending energy at fixed
    # A and V over axisymmetric even-l shapes (l = 2, 4, 6): the error is O(Δ^(5/2)),
    # without the Δ² term of (D.39) it is O(Δ²)
    c2 = 2 * PI * (27 * RV**2 + 76 * RV + 12612) / 1029
    Emin = np.array([_min_energy_fixed_A_V(RV, d) for d in ORDER_DELTAS])
    err = Emin - np.array([ellipse_energy(RV, d) for d in ORDER_DELTAS])
    _check_order(ORDER_DELTAS, err, 2.5, c2)
    err15 = Emin - np.array([ellipse_energy(RV, d, order=1.5) for d in ORDER_DELTAS])
    assert err15 / ORDER_DELTAS**2 == pytest.approx(-c2, rel=0.1)
    # the series is only correct to O(Δ^(5/2)), but the truncated shape family is an upper bound
    assert np.all(err >= -1e-12)


def test_ellipse_energy_is_vectorised_and_is_the_printed_formula():
    # one implementation for scalars and arrays; the formula of (3.40) + (D.39)
    R = np.array([2.6, 4.02, 9.0])[:, None]
    d = np.array([0.0, 0.01, 0.1, 0.3])[None, :]
    printed = 2 * PI * ((2 - R) ** 2 + (R * R - 4 * R + 12) * d
                        - 4 * math.sqrt(10) / 21 * (5 * R + 6) * d**1.5
                        - (27 * R * R + 76 * R + 12612) / 1029 * d * d)
    grid = ellipse_energy(R, d)
    assert grid.shape == (3, 4)
    np.testing.assert_allclose(grid, printed, rtol=1e-13)
    for i in range(3):
        for j in range(4):
            scalar = ellipse_energy(float(R[i, 0]), float(d[0, j]))
            assert isinstance(scalar, float)
            assert scalar == pytest.approx(grid[i, j], rel=1e-13)


def test_ellipse_multipliers_are_legendre_conjugates():
    # (D.38): σ = −∂E/∂A|_V exactly for the truncated series, p = ∂E/∂V|_A up to O(Δ^(3/2))
    ds = ORDER_DELTAS
    for RV in (4.02, 8.66):
        errs_p = []
        for d in ds:
            V = 4 * PI * RV**3 / 3
            A = 4 * PI * RV**2 * (1 + d)

            def E(Aa, Vv):
                rv = radius_of_volume(Vv)
                return ellipse_energy(rv, Aa / (4 * PI * rv**2) - 1)

            hA, hV = 1e-6 * A, 1e-6 * V
            sig = -(E(A + hA, V) - E(A - hA, V)) / (2 * hA)
            p = (E(A, V + hV) - E(A, V - hV)) / (2 * hV)
            s_th, p_th = ellipse_multipliers(RV, d)
            assert sig == pytest.approx(s_th, abs=1e-7)
            errs_p.append(p - p_th)
        # scale: the O(Δ) coefficient of p in (D.38)
        _check_order(ds, errs_p, 1.5, 2 * (27 * RV**2 + 1105 * RV + 6438) / (1029 * RV**3))
        assert ellipse_multipliers(RV, 0.0) == pytest.approx(bifurcation_line(2, RV))


def test_perturbed_contour_geometry():
    th = np.linspace(0, PI, 9)
    r, z = perturbed_contour(3.0, {2: 0.1, 4: -0.02}, theta=th)
    rho = 3.0 * (1 + 0.1 * spherical_harmonic_y0(2, th) - 0.02 * spherical_harmonic_y0(4, th))
    assert np.allclose(r, rho * np.sin(th)) and np.allclose(z, rho * np.cos(th))
    r2, z2 = perturbed_contour(3.0, [0, 0, 0.1, 0, -0.02], n_points=9)
    assert np.allclose(r2, r) and np.allclose(z2, z)
    assert z[0] > 0 and r[0] == 0.0  # starts at the north pole
    # Y_l0 orthonormal on the sphere
    x, w = np.polynomial.legendre.leggauss(40)
    th = np.arccos(x)
    for l1 in range(5):
        for l2 in range(5):
            g = 2 * PI * np.sum(w * spherical_harmonic_y0(l1, th) * spherical_harmonic_y0(l2, th))
            assert g == pytest.approx(float(l1 == l2), abs=1e-13)


def test_pole_curvature_by_finite_differences():
    R_V, d = 3.2, 0.05
    R, coeffs = ellipse_coefficients(R_V, d)
    h = 1e-3
    r, z = perturbed_contour(R, coeffs, theta=np.array([-h, 0.0, h]))
    # circle through the three pole points: curvature = 1 / radius
    (x1, y1), (x2, y2), (x3, y3) = zip(r, z, strict=True)
    a = math.dist((x1, y1), (x2, y2))
    b = math.dist((x2, y2), (x3, y3))
    c = math.dist((x1, y1), (x3, y3))
    area2 = abs((x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1))
    kappa = 2.0 * area2 / (a * b * c)
    assert ellipse_pole_curvature(R_V, d) == pytest.approx(kappa, rel=1e-5)
    assert ellipse_pole_curvature(R_V, d) > 1.0 / R_V   # prolate: sharper at the pole
    assert ellipse_pole_curvature(R_V, 0.0) == pytest.approx(1.0 / R_V, rel=1e-14)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: quadratic_coefficient(0, 0.1, 0.1, 2.0), "l"),
        (lambda: bifurcation_line(1, 2.0), "l"),
        (lambda: bifurcation_line(2, -2.0), "R0"),
        (lambda: ellipse_energy(4.02, -0.01), "excess_area"),
        (lambda: ellipse_energy(0.0, 0.01), "R_V"),
        (lambda: ellipse_energy(4.02, 0.01, order=3), "order"),
        (lambda: ellipse_coefficients(float("inf"), 0.01), "R_V"),
        (lambda: perturbed_contour(-1.0, {2: 0.1}), "R"),
    ],
)
def test_bad_input_raises(call, name):
    with pytest.raises(ValueError, match=name):
        call()
