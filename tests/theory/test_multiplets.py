"""Sphere multiplets S+ns, vesfem.theory.multiplets (thesis (3.25)–(3.34), Fig. 3.4).

C0 = 1 units (docs/CONVENTIONS.md).  Literal numbers come only from analytic
results or from the thesis text; the source is named where used.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from vesfem.core.units import radius_of_volume, volume_of_radius
from vesfem.theory.boundaries import (
    helfrich_vesiculation_curve,
    sphere_ellipse_boundary,
    vesiculation_curve,
)
from vesfem.theory.kissing import kissing_bracket
from vesfem.theory.multiplets import (
    coexistence_multipliers,
    max_multiplet_excess_area,
    multiplet,
    multiplet_energies,
    multiplet_energy_curve,
    multiplet_excess_area,
    multiplet_reduced_radii,
    multiplet_special_points,
    two_sphere_partition,
)
from vesfem.theory.spheres import sphere_energy, sphere_pressure, sphere_radii

PI = math.pi
V272 = 272.0  # Sec. 3.4 / Fig. 3.4(a): V = 272, R_V = 4.02
V2723 = 2723.0  # Fig. 3.4(b) / Fig. 3.10: V = 2723, R_V = 8.66


# --- two spheres (3.34) ------------------------------------------------------------

@pytest.mark.parametrize("V", [V272, V2723, 40.0])
def test_two_sphere_partition_reproduces_area_and_volume(V):
    RV = radius_of_volume(V)
    for d in (1e-8, 1e-3, 0.05, 0.2, 0.2599):
        R1, R2 = two_sphere_partition(V, d)
        assert R1 >= R2 > 0
        assert 4 * PI * (R1**3 + R2**3) / 3 == pytest.approx(V, rel=1e-13)
        assert 4 * PI * (R1**2 + R2**2) == pytest.approx(4 * PI * RV**2 * (1 + d), rel=1e-13)
    dmax = 2 ** (1 / 3) - 1
    R1, R2 = two_sphere_partition(V, dmax)
    assert R1 == pytest.approx(R2, rel=1e-9)
    with pytest.raises(ValueError, match="excess_area"):
        two_sphere_partition(V, dmax + 1e-6)
    with pytest.raises(ValueError, match="excess_area"):
        two_sphere_partition(V, -0.01)


def test_coexistence_point_is_on_both_sphere_lines():
    for R1, R2 in [(3.97, 1.34), (8.0, 2.0), (2.5, 2.5), (5.0, 0.3)]:
        sigma, p = coexistence_multipliers(R1, R2)
        assert sphere_pressure(sigma, R1) == pytest.approx(p, rel=1e-12)  # (3.28)
        assert sphere_pressure(sigma, R2) == pytest.approx(p, rel=1e-12)
        Rp, Rm = sphere_radii(sigma, p)  # and (3.29) gives them back
        assert sorted([Rp, Rm]) == pytest.approx(sorted([R1, R2]), rel=1e-7)
    # equal radii: the coexistence point lies on the parabola (3.30)
    sigma, p = coexistence_multipliers(2.5, 2.5)
    assert p == pytest.approx((1 + 2 * sigma) ** 2 / 8, rel=1e-12)


# --- S+ns (3.25)-(3.27), Fig. 3.4 ---------------------------------------------------

@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_multiplet_members_share_sigma_p(n):
    # (3.27) for spheres: dE0/dR_i = −σ dA_i/dR_i + p dV_i/dR_i for every member,
    # checked by finite differences of the sphere energy
    h = 1e-5
    for V in (V272, V2723):
        for frac in (0.1, 0.5, 0.9):
            m = multiplet(V, frac * max_multiplet_excess_area(n), n)
            for R in (m.R1, m.R2):
                dE = (sphere_energy(R + h) - sphere_energy(R - h)) / (2 * h)
                assert dE == pytest.approx(-m.sigma * 8 * PI * R + m.p * 4 * PI * R**2,
                                           rel=1e-7, abs=1e-7)
            assert m.area == pytest.approx(4 * PI * m.R_V**2 * (1 + m.excess_area), rel=1e-12)
            assert 4 * PI * (m.R1**3 + n * m.R2**3) / 3 == pytest.approx(V, rel=1e-12)
            assert m.energy == pytest.approx(sphere_energy(m.R1) + n * sphere_energy(m.R2),
                                             rel=1e-13)


@pytest.mark.parametrize("n", [1, 2, 4])
@pytest.mark.parametrize("V", [V272, V2723])
def test_multiplet_legendre_relations(n, V):
    # σ = −∂E/∂A|_V, p = ∂E/∂V|_A on the multiplet sheet (3.22), (3.27)
    def E_of(A, Vol):
        RV = radius_of_volume(Vol)
        return multiplet(Vol, A / (4 * PI * RV**2) - 1, n).energy

    for frac in (0.2, 0.6):
        m = multiplet(V, frac * max_multiplet_excess_area(n), n)
        A = m.area
        hA, hV = 1e-5 * A, 1e-5 * V
        dEdA = (E_of(A + hA, V) - E_of(A - hA, V)) / (2 * hA)
        dEdV = (E_of(A, V + hV) - E_of(A, V - hV)) / (2 * hV)
        assert dEdA == pytest.approx(-m.sigma, rel=1e-6, abs=1e-8)
        assert dEdV == pytest.approx(m.p, rel=1e-6, abs=1e-8)


def _redistributed_energy(m, n, h):
    """Energy after moving area and volume from one small sphere of ``m`` to another,
    total A and V fixed (R1 and the second sphere re-solved exactly)."""
    S2 = m.R1**2 + n * m.R2**2
    S3 = m.R1**3 + n * m.R2**3
    ra = m.R2 + h
    rest2 = S2 - (n - 2) * m.R2**2 - ra**2  # R1² + rb²
    rest3 = S3 - (n - 2) * m.R2**3 - ra**3  # R1³ + rb³

    def f(rb):
        return np.sqrt(rest2 - rb**2) ** 3 + rb**3 - rest3

    rb = brentq(f, m.R2 - 3 * abs(h) - 1e-12, m.R2 + 3 * abs(h) + 1e-12, xtol=1e-15)
    R1 = math.sqrt(rest2 - rb**2)
    return (sphere_energy(R1) + sphere_energy(ra) + sphere_energy(rb)
            + (n - 2) * sphere_energy(m.R2))


@pytest.mark.parametrize("n", [2, 3])
def test_multiplet_is_minimum_under_redistribution(n):
    # Move area and volume between two of the n small spheres, keeping total A and
    # V fixed.  The energy change is second order (stationarity) with
    # d²E/dh² = 2 L''(R2) = 16π(1 − R2/R1)/R2 > 0, L(R) = E0(R) + 4πσR² − 4πpR³/3,
    # using (3.28) and (3.34): a local minimum (Sec. 3.3.1).
    for V, frac in ((V272, 0.4), (V2723, 0.3)):
        m = multiplet(V, frac * max_multiplet_excess_area(n), n)
        E0 = _redistributed_energy(m, n, 0.0)
        assert E0 == pytest.approx(m.energy, rel=1e-12)
        h = 1e-3 * m.R2
        e_plus, e_minus = _redistributed_energy(m, n, h), _redistributed_energy(m, n, -h)
        first = (e_plus - e_minus) / (2 * h)
        second = (e_plus + e_minus - 2 * E0) / h**2
        k = 16 * PI * (1 - m.R2 / m.R1) / m.R2
        assert abs(first) < 1e-6 * k * m.R2
        assert second == pytest.approx(k, rel=1e-3)
        assert second > 0


@pytest.mark.parametrize("n", [1, 2, 3, 7])
def test_largest_multiplet_excess_area(n):
    # Fig. 3.4 caption: the largest Δ of S+ns is (n+1)^(1/3) − 1, all radii equal
    dmax = (n + 1) ** (1 / 3) - 1
    assert max_multiplet_excess_area(n) == pytest.approx(dmax, rel=1e-15)
    assert sphere_ellipse_boundary(n) == pytest.approx(dmax, rel=1e-15)
    for V in (V272, V2723):
        m = multiplet(V, dmax, n)
        assert m.R1 == pytest.approx(m.R2, rel=1e-12)
        assert m.R1 == pytest.approx(m.R_V / (n + 1) ** (1 / 3), rel=1e-12)
        # (S+ns)/(E+ns) boundary: the multiplet reaches the sphere parabola (3.30)
        assert m.p == pytest.approx((1 + 2 * m.sigma) ** 2 / 8, rel=1e-9)
        # slightly below the end the small spheres are smaller
        m2 = multiplet(V, 0.999 * dmax, n)
        assert m2.R2 < m2.R1
        with pytest.raises(ValueError, match="excess_area"):
            multiplet(V, dmax * (1 + 1e-6), n)


@pytest.mark.parametrize("n", [1, 2, 5])
def test_excess_area_of_the_small_radius_inverts_the_reduced_radii(n):
    # Δ(r2) = r1² + n r2² − 1 with r1³ + n r2³ = 1 (Fig. 3.4), increasing to (n+1)^(1/3) − 1
    r2 = np.linspace(0.0, (n + 1) ** (-1 / 3), 41)
    d = multiplet_excess_area(r2, n)
    assert d[0] == 0.0 and d[-1] == pytest.approx(max_multiplet_excess_area(n), rel=1e-14)
    assert np.all(np.diff(d) > 0)
    r1 = np.cbrt(1 - n * r2**3)
    assert d == pytest.approx(r1**2 + n * r2**2 - 1, abs=1e-15)
    for x, dx in zip(r2[1:-1], d[1:-1], strict=True):
        assert multiplet_reduced_radii(dx, n)[1] == pytest.approx(x, rel=1e-12)
    assert multiplet_excess_area(1e-9, n) == pytest.approx(n * 1e-18, rel=1e-9)  # no cancellation


def test_vesiculation_point_at_V272():
    # Sec. 3.4: vesiculation (σ = 1/2, point 2 of Fig. 3.7) at Δ = 0.086 into
    # spheres R1 = 3.97 and R2 = 1.34 (thesis values, quoted to the digits given)
    assert radius_of_volume(V272) == pytest.approx(4.02, abs=0.005)
    pts = multiplet_special_points(V272, 1)["sigma_half"]
    assert len(pts) == 1
    m = pts[0]
    assert m.sigma == pytest.approx(0.5, abs=1e-12)
    assert kissing_bracket(m.R1, m.R2) == pytest.approx(0.0, abs=1e-12)
    assert m.excess_area == pytest.approx(0.086, abs=0.001)
    assert m.R1 == pytest.approx(3.97, abs=0.005)
    assert m.R2 == pytest.approx(1.34, abs=0.005)
    # p < 1/2 on this branch (Sec. 3.3.1 (ii))
    assert m.p < 0.5
    # the σ = 1/2 curve of Sec. 3.5 passes through it
    assert vesiculation_curve(m.excess_area) == pytest.approx(m.R_V, rel=1e-10)


@pytest.mark.parametrize("V", [V272, V2723])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_sigma_equals_p_points_are_helfrich_spheres(V, n):
    pts = multiplet_special_points(V, n)["sigma_eq_p"]
    assert pts  # R_V > 2 (n+1)^(1/3) for these volumes, so R2 = 2 occurs
    for m in pts:
        assert m.sigma == pytest.approx(m.p, rel=1e-12)
        assert min(abs(m.R1 - 2), abs(m.R2 - 2)) < 1e-12
    m = pts[0]
    assert m.R2 == pytest.approx(2.0, rel=1e-12)
    assert helfrich_vesiculation_curve(m.excess_area, n) == pytest.approx(m.R_V, rel=1e-10)


def test_energy_curves_gap_between_first_multiplets():
    # Fig. 3.4 / Sec. 3.3.1: at V = 272 the S+s and S+2s curves do not intersect
    # (a gap), at V = 2723 they do; "for V <= 420 a gap first occurs between
    # n = 1 and n = 2"
    d_end = max_multiplet_excess_area(1)

    def gap(V):
        return multiplet(V, d_end, 2).energy - multiplet(V, d_end, 1).energy

    assert gap(V272) > 0 and gap(V2723) < 0
    V_star = brentq(gap, V272, V2723)
    assert V_star == pytest.approx(420.0, rel=0.01)
    # the sampled curves agree with point evaluation
    for n in (1, 2):
        c = multiplet_energy_curve(V272, n, num=50)
        assert np.all(np.diff(c["excess_area"]) > 0)
        assert c["excess_area"][-1] == pytest.approx(max_multiplet_excess_area(n), rel=1e-12)
        m = multiplet(V272, c["excess_area"][17], n)
        assert c["energy"][17] == pytest.approx(m.energy, rel=1e-10)
        assert c["R2"][17] == pytest.approx(m.R2, rel=1e-8)


# --- the vectorised energies ----------------------------------------------------------

@pytest.mark.parametrize("n", [1, 2, 3])
def test_vectorised_multiplet_energies_match_the_scalar_solution(n):
    d_max = max_multiplet_excess_area(n)
    deltas = np.concatenate([[0.0, 1e-10, 1e-6, d_max], np.linspace(0.0, d_max, 97)[1:-1]])
    exact = np.array([multiplet(272.0, d, n).energy for d in deltas])
    assert np.max(np.abs(multiplet_energies(272.0, deltas, n) - exact)) < 1e-9


@pytest.mark.parametrize("n", [1, 2, 4])
def test_multiplet_energies_at_volume_radii(n):
    # (formerly of the phase diagram's own copy) at V = 4π R³/3 for R of Fig. 3.11
    ds = np.linspace(1e-4, max_multiplet_excess_area(n), 13)
    for R in (3.0, 4.02, 8.66):
        V = float(volume_of_radius(R))
        ref = [multiplet(V, d, n).energy for d in ds]
        assert np.allclose(multiplet_energies(V, ds, n), ref, rtol=1e-12, atol=1e-11)
        assert multiplet_energies(V, float(ds[5]), n) == pytest.approx(ref[5], rel=1e-12)
        assert isinstance(multiplet_energies(V, float(ds[5]), n), float)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: two_sphere_partition(-3.0, 0.1), "volume"),
        (lambda: two_sphere_partition(272.0, float("nan")), "excess_area"),
        (lambda: coexistence_multipliers(2.0, -1.0), "R2"),
        (lambda: multiplet(272.0, 0.1, 0), "n"),
        (lambda: multiplet(272.0, 0.1, 1.5), "n"),
        (lambda: multiplet(272.0, 0.5, 1), "excess_area"),
        (lambda: multiplet_excess_area(1.1, 1), "r2"),
        (lambda: multiplet_energies(-1.0, 0.1, 1), "volume"),
    ],
)
def test_bad_input_raises(call, name):
    with pytest.raises(ValueError, match=name):
        call()
