"""Single spheres, vesfem.theory.spheres (thesis Sec. 3.3.1, (3.28)–(3.33)).

C0 = 1 units (docs/CONVENTIONS.md).  Literal numbers come only from analytic
results or from the thesis text; the source is named where used.
"""
import math

import pytest

from tests.theory.quadrature import functionals
from vesfem.core.units import radius_of_volume
from vesfem.theory.spheres import (
    HELFRICH_RADIUS,
    sphere_energy,
    sphere_free_energy,
    sphere_pressure,
    sphere_radii,
)

PI = math.pi


def test_contour_quadrature_on_spheres():
    for R in (0.7, 2.0, 5.3):
        A, V, E = functionals(R, {})
        assert A == pytest.approx(4 * PI * R**2, rel=1e-12)
        assert V == pytest.approx(4 * PI * R**3 / 3, rel=1e-12)
        assert E == pytest.approx(2 * PI * (2 - R) ** 2, abs=1e-10)  # (3.32)


def test_sphere_line_is_stationary_point_of_free_energy():
    # (3.28) is dΦ0/dR = 0 for Φ0 of (3.33)
    h = 1e-5
    for sigma in (-0.3, 0.1, 0.5, 2.0):
        for R in (0.5, 2.0, 4.02, 9.0):
            p = sphere_pressure(sigma, R)
            dphi = (sphere_free_energy(sigma, p, R + h)
                    - sphere_free_energy(sigma, p, R - h)) / (2 * h)
            assert abs(dphi) < 1e-6 * (1 + R**2)


def test_sphere_radii_invert_sphere_line():
    for sigma in (-0.4, 0.0, 0.5, 1.3):
        b = 1 + 2 * sigma
        for frac in (0.999, 0.7, 0.2, 1e-6, -0.5):
            p = frac * b * b / 8
            Rp, Rm = sphere_radii(sigma, p)
            for R in (Rp, Rm):
                assert sphere_pressure(sigma, abs(R)) == pytest.approx(p, rel=1e-9,
                                                                       abs=1e-12) or R < 0
            # roots of p R² − (1+2σ) R + 2 (3.29)
            assert Rp * Rm * p == pytest.approx(2.0, rel=1e-12)
            if p > 0:
                assert Rp >= Rm > 0
    # on the parabola (3.30) the two radii coincide
    Rp, Rm = sphere_radii(0.3, (1.6**2) / 8)
    assert Rp == pytest.approx(Rm, rel=1e-12)
    # p → 0: only the sphere 2/(1+2σ) survives at finite radius
    Rp, Rm = sphere_radii(0.25, 0.0)
    assert Rm == pytest.approx(2 / 1.5) and math.isinf(Rp)


def test_no_sphere_above_parabola():
    with pytest.raises(ValueError, match="sigma.*p|parabola"):
        sphere_radii(0.0, 0.2)  # (1+0)²/8 = 0.125 < 0.2


def test_helfrich_spheres_on_sigma_equals_p():
    # Sec. 3.3.1 (i): on σ = p the Helfrich sphere R0 = 2 is R_+ for σ > 1/2, R_- for σ < 1/2
    assert HELFRICH_RADIUS == 2.0
    for s in (0.6, 1.0, 3.0):
        assert sphere_radii(s, s)[0] == pytest.approx(2.0, rel=1e-12)
    for s in (0.05, 0.2, 0.45):
        assert sphere_radii(s, s)[1] == pytest.approx(2.0, rel=1e-12)


def test_sphere_energy_values():
    assert sphere_energy(2.0) == 0.0
    # Sec. 3.5: a sphere of volume N V_H (V_H = 32π/3) has R_V = 2 N^(1/3) and
    # E = 8π (N^(1/3) − 1)²  (the text drops the square)
    for N in (2.0, 10.0, 100.0):
        RV = radius_of_volume(N * 32 * PI / 3)
        assert RV == pytest.approx(2 * N ** (1 / 3), rel=1e-13)
        assert sphere_energy(RV) == pytest.approx(8 * PI * (N ** (1 / 3) - 1) ** 2, rel=1e-12)


def test_vectorised_like_the_scalar_calls():
    import numpy as np

    sigma, R = np.array([-0.3, 0.1, 2.0]), np.array([0.5, 2.0, 9.0])
    p = sphere_pressure(sigma, R)
    assert isinstance(sphere_pressure(0.1, 2.0), float)
    assert p == pytest.approx([sphere_pressure(s, r) for s, r in zip(sigma, R, strict=True)],
                              rel=1e-15)
    rp, rm = sphere_radii(sigma, p)
    assert rm == pytest.approx([sphere_radii(s, q)[1] for s, q in zip(sigma, p, strict=True)],
                               rel=1e-15)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: sphere_energy(-1.0), "R"),
        (lambda: sphere_pressure(0.1, 0.0), "R"),
        (lambda: sphere_pressure(float("nan"), 1.0), "sigma"),
        (lambda: sphere_radii(0.1, float("inf")), "p"),
    ],
)
def test_bad_input_raises(call, name):
    with pytest.raises(ValueError, match=name):
        call()
