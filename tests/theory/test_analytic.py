"""Physics checks of vesfem.theory.analytic (thesis Sec. 3.3, 3.5, Appendices C and D).

C0 = 1 units throughout (CONVENTIONS.md).  Literal numbers come only from
analytic results or from the thesis text; the source is named where used.
Area, volume and bending energy of perturbed spheres are computed here by an
independent spectral quadrature of the contour returned by
``perturbed_contour`` (no use of the series being tested).
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize

from vesfem.theory import analytic as an

PI = math.pi
V272 = 272.0  # Sec. 3.4 / Fig. 3.4(a): V = 272, R_V = 4.02
V2723 = 2723.0  # Fig. 3.4(b) / Fig. 3.10: V = 2723, R_V = 8.66


# ---------------------------------------------------------------------------
# independent contour quadrature
# ---------------------------------------------------------------------------
NQ = 128  # points on (0, π); the curve is extended to a 2π-periodic one


def _theta_grid(n=NQ):
    return PI * (np.arange(n) + 0.5) / n  # midpoints: never on the axis


def _contour_functionals(r, z, n=NQ):
    """(A, V, E) of the axisymmetric surface with meridian (r, z) sampled on _theta_grid.

    The meridian is continued through the poles (r odd, z even about θ = 0, π)
    into a smooth 2π-periodic closed curve; derivatives and the integrals over
    (0, π) are evaluated spectrally from its Fourier series.
    """
    rf = np.concatenate([r, -r[::-1]])
    zf = np.concatenate([z, z[::-1]])
    N = 2 * n
    k = np.fft.fftfreq(N, d=1.0 / N)
    ik = 1j * k
    ik1 = ik.copy()
    ik1[N // 2] = 0.0

    def d(f, m=1):
        return np.real(np.fft.ifft((ik1 if m == 1 else ik**2) * np.fft.fft(f)))

    r1, z1, r2, z2 = d(rf), d(zf), d(rf, 2), d(zf, 2)
    t = np.hypot(r1, z1)
    c_mer = (z1 * r2 - r1 * z2) / t**3
    c_par = -z1 / (rf * t)
    theta0 = PI / (2 * n)
    w = np.zeros(N, dtype=complex)  # ∫_0^π e^{ikθ} dθ
    w[0] = PI
    odd = (np.abs(k.astype(int)) % 2) == 1
    w[odd] = 2j / k[odd]

    def integral(g):
        gh = np.fft.fft(g) * np.exp(-1j * k * theta0) / N
        return float(np.real(np.sum(gh * w)))

    A = integral(2 * PI * rf * t)
    V = integral(-PI * rf**2 * z1)
    E = integral(0.5 * (c_mer + c_par - 1.0) ** 2 * 2 * PI * rf * t)
    return A, V, E


def _functionals(R, coeffs):
    r, z = an.perturbed_contour(R, coeffs, theta=_theta_grid())
    return _contour_functionals(r, z)


def _rate(x, err):
    """Least-squares slope of log|err| against log x."""
    return np.polyfit(np.log(x), np.log(np.abs(err)), 1)[0]


def test_contour_quadrature_on_spheres():
    for R in (0.7, 2.0, 5.3):
        A, V, E = _functionals(R, {})
        assert A == pytest.approx(4 * PI * R**2, rel=1e-12)
        assert V == pytest.approx(4 * PI * R**3 / 3, rel=1e-12)
        assert E == pytest.approx(2 * PI * (2 - R) ** 2, abs=1e-10)  # (3.32)


# ---------------------------------------------------------------------------
# spheres (3.28)-(3.33)
# ---------------------------------------------------------------------------
def test_sphere_line_is_stationary_point_of_free_energy():
    # (3.28) is dΦ0/dR = 0 for Φ0 of (3.33)
    h = 1e-5
    for sigma in (-0.3, 0.1, 0.5, 2.0):
        for R in (0.5, 2.0, 4.02, 9.0):
            p = an.sphere_pressure(sigma, R)
            dphi = (an.sphere_free_energy(sigma, p, R + h) - an.sphere_free_energy(sigma, p, R - h)) / (2 * h)
            assert abs(dphi) < 1e-6 * (1 + R**2)


def test_sphere_radii_invert_sphere_line():
    for sigma in (-0.4, 0.0, 0.5, 1.3):
        b = 1 + 2 * sigma
        for frac in (0.999, 0.7, 0.2, 1e-6, -0.5):
            p = frac * b * b / 8
            Rp, Rm = an.sphere_radii(sigma, p)
            for R in (Rp, Rm):
                assert an.sphere_pressure(sigma, abs(R)) == pytest.approx(p, rel=1e-9, abs=1e-12) or R < 0
            # roots of p R² − (1+2σ) R + 2 (3.29)
            assert Rp * Rm * p == pytest.approx(2.0, rel=1e-12)
            if p > 0:
                assert Rp >= Rm > 0
    # on the parabola (3.30) the two radii coincide
    Rp, Rm = an.sphere_radii(0.3, (1.6**2) / 8)
    assert Rp == pytest.approx(Rm, rel=1e-12)
    # p → 0: only the sphere 2/(1+2σ) survives at finite radius
    Rp, Rm = an.sphere_radii(0.25, 0.0)
    assert Rm == pytest.approx(2 / 1.5) and math.isinf(Rp)


def test_no_sphere_above_parabola():
    with pytest.raises(ValueError, match="sigma.*p|parabola"):
        an.sphere_radii(0.0, 0.2)  # (1+0)²/8 = 0.125 < 0.2


def test_helfrich_spheres_on_sigma_equals_p():
    # Sec. 3.3.1 (i): on σ = p the Helfrich sphere R0 = 2 is R_+ for σ > 1/2, R_- for σ < 1/2
    for s in (0.6, 1.0, 3.0):
        assert an.sphere_radii(s, s)[0] == pytest.approx(2.0, rel=1e-12)
    for s in (0.05, 0.2, 0.45):
        assert an.sphere_radii(s, s)[1] == pytest.approx(2.0, rel=1e-12)


def test_sphere_energy_values():
    assert an.sphere_energy(2.0) == 0.0
    # Sec. 3.5: a sphere of volume N V_H (V_H = 32π/3) has R_V = 2 N^(1/3) and
    # E = 8π (N^(1/3) − 1)²  (the text drops the square)
    for N in (2.0, 10.0, 100.0):
        RV = an.volume_radius(N * 32 * PI / 3)
        assert RV == pytest.approx(2 * N ** (1 / 3), rel=1e-13)
        assert an.sphere_energy(RV) == pytest.approx(8 * PI * (N ** (1 / 3) - 1) ** 2, rel=1e-12)


# ---------------------------------------------------------------------------
# two-sphere multiplets (3.34)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("V", [V272, V2723, 40.0])
def test_two_sphere_partition_reproduces_area_and_volume(V):
    RV = an.volume_radius(V)
    for d in (1e-8, 1e-3, 0.05, 0.2, 0.2599):
        R1, R2 = an.two_sphere_partition(V, d)
        assert R1 >= R2 > 0
        assert 4 * PI * (R1**3 + R2**3) / 3 == pytest.approx(V, rel=1e-13)
        assert 4 * PI * (R1**2 + R2**2) == pytest.approx(4 * PI * RV**2 * (1 + d), rel=1e-13)
    dmax = 2 ** (1 / 3) - 1
    R1, R2 = an.two_sphere_partition(V, dmax)
    assert R1 == pytest.approx(R2, rel=1e-9)
    with pytest.raises(ValueError, match="excess_area"):
        an.two_sphere_partition(V, dmax + 1e-6)
    with pytest.raises(ValueError, match="excess_area"):
        an.two_sphere_partition(V, -0.01)


def test_coexistence_point_is_on_both_sphere_lines():
    for R1, R2 in [(3.97, 1.34), (8.0, 2.0), (2.5, 2.5), (5.0, 0.3)]:
        sigma, p = an.coexistence_multipliers(R1, R2)
        assert an.sphere_pressure(sigma, R1) == pytest.approx(p, rel=1e-12)  # (3.28)
        assert an.sphere_pressure(sigma, R2) == pytest.approx(p, rel=1e-12)
        Rp, Rm = an.sphere_radii(sigma, p)  # and (3.29) gives them back
        assert sorted([Rp, Rm]) == pytest.approx(sorted([R1, R2]), rel=1e-7)
    # equal radii: the coexistence point lies on the parabola (3.30)
    sigma, p = an.coexistence_multipliers(2.5, 2.5)
    assert p == pytest.approx((1 + 2 * sigma) ** 2 / 8, rel=1e-12)


def test_kissing_boundaries():
    # (C.15) with R_± of (3.29): 1/R_+ + 1/R_- = (1+2σ)/2 = 1 on σ = 1/2 (any p < 1/2)
    for p in (-0.3, 0.05, 0.2, 0.49):
        Rp, Rm = an.sphere_radii(0.5, p)
        if Rp > 0:
            assert an.kissing_bracket(Rp, Rm) == pytest.approx(0.0, abs=1e-12)
        assert an.kissing_condition(1 / Rp, 1 / Rm) == pytest.approx(0.0, abs=1e-12)  # (C.1)
    assert an.kissing_bracket(2.0, 2.0) == 0.0  # Helfrich spheres, σ = p
    assert an.kissing_bracket(3.0, 1.2) == pytest.approx(-an.kissing_condition(1 / 3.0, 1 / 1.2))


# ---------------------------------------------------------------------------
# S+ns multiplets (3.25)-(3.27), Fig. 3.4
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_multiplet_members_share_sigma_p(n):
    # (3.27) for spheres: dE0/dR_i = −σ dA_i/dR_i + p dV_i/dR_i for every member,
    # checked by finite differences of the sphere energy
    h = 1e-5
    for V in (V272, V2723):
        for frac in (0.1, 0.5, 0.9):
            m = an.multiplet(V, frac * an.max_multiplet_excess_area(n), n)
            for R in (m.R1, m.R2):
                dE = (an.sphere_energy(R + h) - an.sphere_energy(R - h)) / (2 * h)
                assert dE == pytest.approx(-m.sigma * 8 * PI * R + m.p * 4 * PI * R**2, rel=1e-7, abs=1e-7)
            assert m.area == pytest.approx(4 * PI * m.R_V**2 * (1 + m.excess_area), rel=1e-12)
            assert 4 * PI * (m.R1**3 + n * m.R2**3) / 3 == pytest.approx(V, rel=1e-12)
            assert m.energy == pytest.approx(an.sphere_energy(m.R1) + n * an.sphere_energy(m.R2), rel=1e-13)


@pytest.mark.parametrize("n", [1, 2, 4])
@pytest.mark.parametrize("V", [V272, V2723])
def test_multiplet_legendre_relations(n, V):
    # σ = −∂E/∂A|_V, p = ∂E/∂V|_A on the multiplet sheet (3.22), (3.27)
    def E_of(A, Vol):
        RV = an.volume_radius(Vol)
        return an.multiplet(Vol, A / (4 * PI * RV**2) - 1, n).energy

    for frac in (0.2, 0.6):
        m = an.multiplet(V, frac * an.max_multiplet_excess_area(n), n)
        A = m.area
        hA, hV = 1e-5 * A, 1e-5 * V
        dEdA = (E_of(A + hA, V) - E_of(A - hA, V)) / (2 * hA)
        dEdV = (E_of(A, V + hV) - E_of(A, V - hV)) / (2 * hV)
        assert dEdA == pytest.approx(-m.sigma, rel=1e-6, abs=1e-8)
        assert dEdV == pytest.approx(m.p, rel=1e-6, abs=1e-8)


@pytest.mark.parametrize("n", [2, 3])
def test_multiplet_is_minimum_under_redistribution(n):
    # Move area and volume between two of the n small spheres, keeping total A and
    # V fixed (R1 and the second sphere re-solved exactly).  The energy change is
    # second order (stationarity) with d²E/dh² = 2 L''(R2) = 16π(1 − R2/R1)/R2 > 0,
    # L(R) = E0(R) + 4πσR² − 4πpR³/3, using (3.28) and (3.34): a local minimum (Sec. 3.3.1).
    for V, frac in ((V272, 0.4), (V2723, 0.3)):
        m = an.multiplet(V, frac * an.max_multiplet_excess_area(n), n)
        S2 = m.R1**2 + n * m.R2**2
        S3 = m.R1**3 + n * m.R2**3

        def energy(h):
            ra = m.R2 + h
            rest2 = S2 - (n - 2) * m.R2**2 - ra**2  # R1² + rb²
            rest3 = S3 - (n - 2) * m.R2**3 - ra**3  # R1³ + rb³

            def f(rb):
                return np.sqrt(rest2 - rb**2) ** 3 + rb**3 - rest3

            rb = brentq(f, m.R2 - 3 * abs(h) - 1e-12, m.R2 + 3 * abs(h) + 1e-12, xtol=1e-15)
            R1 = math.sqrt(rest2 - rb**2)
            return an.sphere_energy(R1) + an.sphere_energy(ra) + an.sphere_energy(rb) + (n - 2) * an.sphere_energy(m.R2)

        E0 = energy(0.0)
        assert E0 == pytest.approx(m.energy, rel=1e-12)
        h = 1e-3 * m.R2
        first = (energy(h) - energy(-h)) / (2 * h)
        second = (energy(h) + energy(-h) - 2 * E0) / h**2
        k = 16 * PI * (1 - m.R2 / m.R1) / m.R2
        assert abs(first) < 1e-6 * k * m.R2
        assert second == pytest.approx(k, rel=1e-3)
        assert second > 0


@pytest.mark.parametrize("n", [1, 2, 3, 7])
def test_largest_multiplet_excess_area(n):
    # Fig. 3.4 caption: the largest Δ of S+ns is (n+1)^(1/3) − 1, all radii equal
    dmax = (n + 1) ** (1 / 3) - 1
    assert an.max_multiplet_excess_area(n) == pytest.approx(dmax, rel=1e-15)
    assert an.sphere_ellipse_boundary(n) == pytest.approx(dmax, rel=1e-15)
    for V in (V272, V2723):
        m = an.multiplet(V, dmax, n)
        assert m.R1 == pytest.approx(m.R2, rel=1e-12)
        assert m.R1 == pytest.approx(m.R_V / (n + 1) ** (1 / 3), rel=1e-12)
        # (S+ns)/(E+ns) boundary: the multiplet reaches the sphere parabola (3.30)
        assert m.p == pytest.approx((1 + 2 * m.sigma) ** 2 / 8, rel=1e-9)
        # slightly below the end the small spheres are smaller
        m2 = an.multiplet(V, 0.999 * dmax, n)
        assert m2.R2 < m2.R1
        with pytest.raises(ValueError, match="excess_area"):
            an.multiplet(V, dmax * (1 + 1e-6), n)


def test_vesiculation_point_at_V272():
    # Sec. 3.4: vesiculation (σ = 1/2, point 2 of Fig. 3.7) at Δ = 0.086 into
    # spheres R1 = 3.97 and R2 = 1.34 (thesis values, quoted to the digits given)
    assert an.volume_radius(V272) == pytest.approx(4.02, abs=0.005)
    pts = an.multiplet_special_points(V272, 1)["sigma_half"]
    assert len(pts) == 1
    m = pts[0]
    assert m.sigma == pytest.approx(0.5, abs=1e-12)
    assert an.kissing_bracket(m.R1, m.R2) == pytest.approx(0.0, abs=1e-12)
    assert m.excess_area == pytest.approx(0.086, abs=0.001)
    assert m.R1 == pytest.approx(3.97, abs=0.005)
    assert m.R2 == pytest.approx(1.34, abs=0.005)
    # p < 1/2 on this branch (Sec. 3.3.1 (ii))
    assert m.p < 0.5
    # the σ = 1/2 curve of Sec. 3.5 passes through it
    assert an.vesiculation_curve(m.excess_area) == pytest.approx(m.R_V, rel=1e-10)


@pytest.mark.parametrize("V", [V272, V2723])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_sigma_equals_p_points_are_helfrich_spheres(V, n):
    pts = an.multiplet_special_points(V, n)["sigma_eq_p"]
    assert pts  # R_V > 2 (n+1)^(1/3) for these volumes, so R2 = 2 occurs
    for m in pts:
        assert m.sigma == pytest.approx(m.p, rel=1e-12)
        assert min(abs(m.R1 - 2), abs(m.R2 - 2)) < 1e-12
    m = pts[0]
    assert m.R2 == pytest.approx(2.0, rel=1e-12)
    assert an.helfrich_vesiculation_curve(m.excess_area, n) == pytest.approx(m.R_V, rel=1e-10)


def test_energy_curves_gap_between_first_multiplets():
    # Fig. 3.4 / Sec. 3.3.1: at V = 272 the S+s and S+2s curves do not intersect
    # (a gap), at V = 2723 they do; "for V <= 420 a gap first occurs between
    # n = 1 and n = 2"
    d_end = an.max_multiplet_excess_area(1)

    def gap(V):
        return an.multiplet(V, d_end, 2).energy - an.multiplet(V, d_end, 1).energy

    assert gap(V272) > 0 and gap(V2723) < 0
    V_star = brentq(gap, V272, V2723)
    assert V_star == pytest.approx(420.0, rel=0.01)
    # the sampled curves agree with point evaluation
    for n in (1, 2):
        c = an.multiplet_energy_curve(V272, n, num=50)
        assert np.all(np.diff(c["excess_area"]) > 0)
        assert c["excess_area"][-1] == pytest.approx(an.max_multiplet_excess_area(n), rel=1e-12)
        m = an.multiplet(V272, c["excess_area"][17], n)
        assert c["energy"][17] == pytest.approx(m.energy, rel=1e-10)
        assert c["R2"][17] == pytest.approx(m.R2, rel=1e-8)


# ---------------------------------------------------------------------------
# perturbations about spheres (3.35)-(3.40), Appendix D
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("l", [1, 2, 3, 4, 5])
def test_quadratic_coefficient_against_quadrature(l):
    # C_l^(2) is the a_l² coefficient of Φ = E + σA − pV at fixed R (3.36)
    sigma, p, R = 0.3, 0.17, 2.7
    def phi(a):
        A, V, E = _functionals(R, {l: a})
        return E + sigma * A - p * V
    c = []
    for a in (2e-3, 1e-3):
        c.append((phi(a) + phi(-a) - 2 * phi(0.0)) / (2 * a * a))
    c_rich = (4 * c[1] - c[0]) / 3  # remove the O(a²) (quartic) remainder
    assert c_rich == pytest.approx(an.quadratic_coefficient(l, sigma, p, R), rel=1e-6, abs=1e-6)


@pytest.mark.parametrize("l", [2, 3, 4, 6])
def test_bifurcation_lines(l):
    for R0 in (0.8, 2.0, 4.02, 8.66, 30.0):
        s, p = an.bifurcation_line(l, R0)
        assert an.quadratic_coefficient(l, s, p, R0) == pytest.approx(0.0, abs=1e-9 * (1 + R0**3))
        assert an.sphere_pressure(s, R0) == pytest.approx(p, abs=1e-13)  # on the sphere line (3.28)
        # C_1 is the translation mode and vanishes on the whole sphere line
        assert an.quadratic_coefficient(1, s, p, R0) == pytest.approx(0.0, abs=1e-9 * (1 + R0**3))
    # Fig. 3.3 inset: all lines emerge from (−1/2, 0)
    s, p = an.bifurcation_line(l, 1e8)
    assert s == pytest.approx(-0.5, abs=1e-7) and p == pytest.approx(0.0, abs=1e-7)


def test_d26_a4_is_quadratic_in_a2():
    # (D.26) a4 = (R0 + 32)/(98√π) a2² to leading order, from ∂Φ/∂a4 = 0 with
    # (D.19), (D.21) — consistent with the (A, V)-ensemble coefficients (D.36), (D.37)
    for RV in (2.0, 4.02, 8.66):
        d = 1e-10
        _, a = an.ellipse_coefficients(RV, d)
        assert a[4] == pytest.approx((RV + 32) / (98 * math.sqrt(PI)) * a[2] ** 2, rel=1e-4)
        assert a[2] == pytest.approx(math.sqrt(2 * PI * d), rel=1e-4)  # (3.39)


def _check_order(deltas, err, order, lower_scale):
    """err(Δ) = O(Δ^order): fitted Δ^(order−½) coefficient negligible, error ratio on halving ≈ 2^order or better.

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
        R, a = an.ellipse_coefficients(RV, d)
        A, V, E = _functionals(R, a)
        eV.append(V / V0 - 1)
        eD.append(A / (4 * PI * RV**2) - 1 - d)
        eE.append(E - an.ellipse_energy(RV, d))
        eE1.append(E - an.ellipse_energy(RV, d, order=1))
    _check_order(ORDER_DELTAS, eV, 2.5, 1.0)
    _check_order(ORDER_DELTAS, eD, 2.5, 1.0)
    # scale: the Δ² coefficient of (D.39) times 2π
    c2 = 2 * PI * (27 * RV**2 + 76 * RV + 12612) / 1029
    _check_order(ORDER_DELTAS, eE, 2.5, c2)
    rates = np.diff(np.log(np.abs(eE1))) / np.diff(np.log(ORDER_DELTAS))
    assert rates == pytest.approx(1.5, abs=0.1)


def _min_energy_fixed_A_V(RV, d, modes=(4, 6)):
    """Minimum bending energy over R(θ) = R{1 + Σ a_l Y_l0}, l ∈ {2} ∪ modes, at V = 4πR_V³/3, A = 4πR_V²(1+Δ)."""
    def reduced(a2, rest):
        coeffs = {2: a2, **dict(zip(modes, rest))}
        A, V, _ = _functionals(1.0, coeffs)
        return A / (36 * PI) ** (1 / 3) / V ** (2 / 3) - 1.0, coeffs, V

    def energy(rest):
        a2c = math.sqrt(2 * PI * d)
        a2 = brentq(lambda x: reduced(x, rest)[0] - d, 0.8 * a2c, 1.2 * a2c, xtol=1e-15, rtol=1e-15)
        _, coeffs, Vu = reduced(a2, rest)
        R = RV * (4 * PI / (3 * Vu)) ** (1 / 3)
        return _functionals(R, coeffs)[2]

    x0 = np.zeros(len(modes))
    _, a = an.ellipse_coefficients(RV, d)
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
    err = Emin - np.array([an.ellipse_energy(RV, d) for d in ORDER_DELTAS])
    _check_order(ORDER_DELTAS, err, 2.5, c2)
    err15 = Emin - np.array([an.ellipse_energy(RV, d, order=1.5) for d in ORDER_DELTAS])
    assert err15 / ORDER_DELTAS**2 == pytest.approx(-c2, rel=0.1)
    assert np.all(err >= -1e-12)  # the series is only correct to O(Δ^(5/2)), but the truncated shape family is an upper bound


def test_ellipse_multipliers_are_legendre_conjugates():
    # (D.38): σ = −∂E/∂A|_V exactly for the truncated series, p = ∂E/∂V|_A up to O(Δ^(3/2))
    ds = ORDER_DELTAS
    for RV in (4.02, 8.66):
        errs_p = []
        for d in ds:
            V = 4 * PI * RV**3 / 3
            A = 4 * PI * RV**2 * (1 + d)

            def E(Aa, Vv):
                rv = an.volume_radius(Vv)
                return an.ellipse_energy(rv, Aa / (4 * PI * rv**2) - 1)

            hA, hV = 1e-6 * A, 1e-6 * V
            sig = -(E(A + hA, V) - E(A - hA, V)) / (2 * hA)
            p = (E(A, V + hV) - E(A, V - hV)) / (2 * hV)
            s_th, p_th = an.ellipse_multipliers(RV, d)
            assert sig == pytest.approx(s_th, abs=1e-7)
            errs_p.append(p - p_th)
        # scale: the O(Δ) coefficient of p in (D.38)
        _check_order(ds, errs_p, 1.5, 2 * (27 * RV**2 + 1105 * RV + 6438) / (1029 * RV**3))
        assert an.ellipse_multipliers(RV, 0.0) == pytest.approx(an.bifurcation_line(2, RV))


def test_perturbed_contour_geometry():
    th = np.linspace(0, PI, 9)
    r, z = an.perturbed_contour(3.0, {2: 0.1, 4: -0.02}, theta=th)
    rho = 3.0 * (1 + 0.1 * an.spherical_harmonic_y0(2, th) - 0.02 * an.spherical_harmonic_y0(4, th))
    assert np.allclose(r, rho * np.sin(th)) and np.allclose(z, rho * np.cos(th))
    r2, z2 = an.perturbed_contour(3.0, [0, 0, 0.1, 0, -0.02], n_points=9)
    assert np.allclose(r2, r) and np.allclose(z2, z)
    assert z[0] > 0 and r[0] == 0.0  # starts at the north pole
    # Y_l0 orthonormal on the sphere
    x, w = np.polynomial.legendre.leggauss(40)
    th = np.arccos(x)
    for l1 in range(5):
        for l2 in range(5):
            g = 2 * PI * np.sum(w * an.spherical_harmonic_y0(l1, th) * an.spherical_harmonic_y0(l2, th))
            assert g == pytest.approx(float(l1 == l2), abs=1e-13)


# ---------------------------------------------------------------------------
# large-volume asymptotics, Sec. 3.5 and Table 3.1
# ---------------------------------------------------------------------------
def test_helfrich_multiplet_points_table_3_1():
    table = {2: (0.260, 2.520), 3: (0.442, 2.884), 4: (0.587, 3.175)}  # Table 3.1, H_n
    for n, (d_t, rv_t) in table.items():
        d, rv = an.helfrich_multiplet_point(n)
        assert d == pytest.approx(d_t, abs=5e-4) and rv == pytest.approx(rv_t, abs=5e-4)
        # n Helfrich spheres (R0 = 2) carry exactly that volume and area
        assert n * 4 * PI * 8 / 3 == pytest.approx(4 * PI * rv**3 / 3, rel=1e-13)
        assert n * 16 * PI == pytest.approx(4 * PI * rv**2 * (1 + d), rel=1e-13)
        # ...and the S+(n−1)s multiplet there consists of n Helfrich spheres
        m = an.multiplet(4 * PI * rv**3 / 3, d, n - 1)
        assert m.R1 == pytest.approx(2.0, rel=1e-9) and m.R2 == pytest.approx(2.0, rel=1e-9)


def test_vesiculation_curves_end_at_helfrich_points():
    # σ = 1/2 curve ends at H_2: R_V = 2^(4/3) (Sec. 3.5, "V = 2 V_H")
    d2, rv2 = an.helfrich_multiplet_point(2)
    assert an.vesiculation_curve(d2) == pytest.approx(rv2, rel=1e-9)
    assert rv2 == pytest.approx(2 ** (4 / 3), rel=1e-14)
    for n in (1, 2, 3):
        dn, rvn = an.helfrich_multiplet_point(n + 1)
        assert an.helfrich_vesiculation_curve(dn, n) == pytest.approx(rvn, rel=1e-9)
    # on the curves the multiplet is at σ = 1/2, resp. σ = p with R2 = 2
    for d in (0.01, 0.1, 0.2):
        rv = an.vesiculation_curve(d)
        m = an.multiplet(4 * PI * rv**3 / 3, d, 1)
        assert m.sigma == pytest.approx(0.5, abs=1e-10)
        for n in (1, 3):
            rv = an.helfrich_vesiculation_curve(d, n)
            m = an.multiplet(4 * PI * rv**3 / 3, d, n)
            assert m.R2 == pytest.approx(2.0, rel=1e-10) and m.sigma == pytest.approx(m.p, rel=1e-9)


def test_necking_boundary():
    # Sec. 3.4: at R_V = 4.02 the (E) → (N) transition is at Δ = 0.07 (numerical Euler shapes);
    # Sec. 3.5: equating (3.40)+(D.39) to E_{S+s} is "an excellent approximation"
    assert an.necking_boundary(4.02) == pytest.approx(0.07, abs=0.005)
    # Sec. 3.5: Δ1 = 1/R_V² + O(1/R_V³); the 1/R_V³ coefficient 4/3 follows from
    # expanding both energies at Δ = c/R_V² (see necking_boundary's docstring)
    for RV in (200.0, 1000.0):
        d1 = an.necking_boundary(RV)
        assert d1 * RV**2 == pytest.approx(1.0, abs=2 / RV)
        assert (d1 * RV**2 - 1) * RV == pytest.approx(4 / 3, abs=5 / RV)
    assert an.necking_boundary_leading(10.0) == pytest.approx(0.01)


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: an.sphere_energy(-1.0), "R"),
        (lambda: an.sphere_pressure(0.1, 0.0), "R"),
        (lambda: an.sphere_pressure(float("nan"), 1.0), "sigma"),
        (lambda: an.sphere_radii(0.1, float("inf")), "p"),
        (lambda: an.two_sphere_partition(-3.0, 0.1), "volume"),
        (lambda: an.two_sphere_partition(272.0, float("nan")), "excess_area"),
        (lambda: an.coexistence_multipliers(2.0, -1.0), "R2"),
        (lambda: an.multiplet(272.0, 0.1, 0), "n"),
        (lambda: an.multiplet(272.0, 0.1, 1.5), "n"),
        (lambda: an.multiplet(272.0, 0.5, 1), "excess_area"),
        (lambda: an.quadratic_coefficient(0, 0.1, 0.1, 2.0), "l"),
        (lambda: an.bifurcation_line(1, 2.0), "l"),
        (lambda: an.bifurcation_line(2, -2.0), "R0"),
        (lambda: an.ellipse_energy(4.02, -0.01), "excess_area"),
        (lambda: an.ellipse_energy(0.0, 0.01), "R_V"),
        (lambda: an.ellipse_coefficients(float("inf"), 0.01), "R_V"),
        (lambda: an.perturbed_contour(-1.0, {2: 0.1}), "R"),
        (lambda: an.helfrich_multiplet_point(0), "n"),
        (lambda: an.helfrich_vesiculation_curve(0.7, 1), "excess_area"),
        (lambda: an.necking_boundary_leading(-4.0), "R_V"),
    ],
)
def test_bad_input_raises(call, name):
    with pytest.raises(ValueError, match=name):
        call()


@pytest.mark.parametrize("n", [1, 2, 3])
def test_vectorised_multiplet_energies_match_the_scalar_solution(n):
    d_max = an.max_multiplet_excess_area(n)
    deltas = np.concatenate([[0.0, 1e-10, 1e-6, d_max], np.linspace(0.0, d_max, 97)[1:-1]])
    exact = np.array([an.multiplet(272.0, d, n).energy for d in deltas])
    assert np.max(np.abs(an.multiplet_energies(272.0, deltas, n) - exact)) < 1e-9
