"""Numerical branches against perturbation theory about spheres (Sec. 3.3.2, Appendix D).

C0 = 1 units of chapter 3 throughout (docs/CONVENTIONS.md): a state is (V, Δ) with
V = 4π R_V³/3, A = 4π R_V² (1 + Δ); σ = Σ/(κC0²), p = P/(κC0³).  Every branch is
swept at fixed volume V = 4π R0³/3 toward the sphere of radius R0 = R_V, i.e. in
R_A = 1 units along v = (1 + Δ)^(−3/2), c0 = R0 (1 + Δ)^½ = R0 v^(−1/3)
(``from_chapter3``), for Δ from 0.02 down to 0.002 (``sweep``).

How orders are asserted.  The perturbative solutions are series in Δ^½ (Sec. 3.3.2,
(D.32)), so the error of a series truncated by theory is c Δ^q (1 + O(Δ^½)) with q a
multiple of ½.  ``assert_order`` fits q by least squares to log|error| against log Δ
and requires |q − q_theory| < ¼, the half-way point to the neighbouring possible
orders q ± ½: the fit then identifies the order uniquely, no more and no less.  The
error must also keep one sign (a sign change would make the fit meaningless).  Where
the last coefficient kept is itself under test, a three-term fit also bounds the
error's Δ^(q−½) component to 1 % of that coefficient (``assert_order(scale=...)``).

Parity.  The prolate (a2 > 0) and oblate (a2 < 0) ellipses are the two roots of one
series in s = ±Δ^½ (Fig. D.1; a2 = √(2π) s + ..., (D.36)), so the oblate values are
the prolate series with Δ^½ → −Δ^½.  The odd and even parts in s of (3.40)+(D.39) and
(D.38) are taken from ``vesfem.theory.perturbation`` itself (see ``_energy_parts``,
``_multiplier_parts``).

The l = 3 Landau coefficient K of (D.44), printed only symbolically, is computed here
from the spherical-harmonic free energy Φ(σ_3, p_3; R, {a_l}) by Gauss quadrature
(``l3_landau_coefficient``), independently of the shape solver.

Literal numbers: V = 272 and 2723 (Sec. 3.4, Fig. 3.4) and the sphere radii of the
sweep (chosen, not results); every expected value comes from ``vesfem.theory`` or a
formula of the thesis named at its use.
"""
import math
from functools import cache

import numpy as np
import pytest
from scipy.optimize import brentq

from vesfem.core.contour import contour_from_curve, reduced_volume, unit_area
from vesfem.core.model import Model
from vesfem.core.units import from_chapter3, radius_of_volume, volume_of_radius
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.guesses import guess_from_contour
from vesfem.theory.perturbation import (
    bifurcation_line,
    ellipse_energy,
    ellipse_multipliers,
    spherical_harmonic_y0,
)
from vesfem.theory.spheres import sphere_energy, sphere_free_energy, sphere_radii

PI = math.pi
V272 = 272.0    # Sec. 3.4: V = 272, R_V = 4.02 (C0 = 1 units)
V2723 = 2723.0  # Fig. 3.4(b): V = 2723, R_V = 8.66
R272 = radius_of_volume(V272)
# sphere radii R0 (C0 = 1 units) of the sweeps toward the sphere: below, near and
# above the Helfrich radius 2 and the radius R0 = 6 where p_2 changes sign (3.38)
RADII = (1.5, 3.0, R272, 8.0)
DELTAS = np.geomspace(0.02, 0.002, 5)  # swept from large to small Δ
TOL = 1e-8  # solve_bvp tolerance: asserted errors change by < 1e-3 relative at 1e-10
BAND = 0.25  # see the module docstring


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
def fitted_exponent(x, err):
    err = np.asarray(err, float)
    assert np.all(err != 0) and np.all(np.sign(err) == np.sign(err[0])), err
    return float(np.polyfit(np.log(x), np.log(np.abs(err)), 1)[0])


def assert_order(x, err, order, what="", scale=None):
    """Fitted exponent of err within BAND of ``order``.

    With ``scale`` (the size of the series coefficient one half-order below, i.e. the
    last term the comparison tests), also fit err = c₋ Δ^{order−½} + c₀ Δ^order
    + c₊ Δ^{order+½} and require |c₋| < 1 % of it: the tested coefficient is right to 1 %.
    (The exponent alone cannot see a few-per-cent error in that coefficient over
    0.002 ≤ Δ ≤ 0.02, where Δ^½ changes only by √10.)
    """
    q = fitted_exponent(x, err)
    assert abs(q - order) < BAND, f"{what}: fitted exponent {q:.3f}, theory {order}; errors {err}"
    if scale is not None:
        x, err = np.asarray(x), np.asarray(err)
        basis = np.vstack([x**-0.5, np.ones_like(x), x**0.5]).T
        c = np.linalg.lstsq(basis, err / x**order, rcond=None)[0]
        assert abs(c[0]) < 0.01 * abs(scale), \
            f"{what}: Δ^{order - 0.5} coefficient {c[0]:.3g} vs {scale:.3g}"
    return q


def l3_contour(v, n=401):
    """R(θ) ∝ 1 + a3 Y30(θ) (3.35) of reduced volume v, scaled to R_A = 1."""
    th = np.linspace(0.0, PI, 2 * n)
    y3 = spherical_harmonic_y0(3, th)

    def contour(a):
        rad = 1.0 + a * y3
        return contour_from_curve(rad * np.sin(th), rad * np.cos(th), n)

    a3 = brentq(lambda a: reduced_volume(contour(a)) - v, 1e-6, 0.5)
    return unit_area(contour(a3))


@cache
def sweep(R0, branch):
    """Shapes of ``branch`` at V = 4πR0³/3 for Δ in DELTAS (toward the sphere).

    Each Δ is solved from the branch's own guess rather than warm-started from the
    previous Δ: a chain of warm starts only ever adds mesh nodes (solve_bvp does not
    coarsen) and at TOL runs past max_nodes after a few steps.  ``"l3"`` is the
    up/down-asymmetric l = 3 sheet, solved as a ``"pear"`` (full contour) from a pure
    l = 3 deformation of the sphere (3.35); the solver's own pear guess lands on the
    l = 2 prolate this close to the sphere.
    """
    V = volume_of_radius(R0)
    shapes = []
    for d in DELTAS:
        v, c0 = from_chapter3(V, d)
        model = Model("sc", v=v, c0=c0)
        if branch == "l3":
            guess = guess_from_contour(l3_contour(v), symmetric=False, q=model.q_fixed)
            s = solve(model, guess, branch="pear", tol=TOL)
        else:
            s = solve_shape(model, branch, tol=TOL)
        # at the requested state to the solver tolerance (Δ = v^(−2/3) − 1 to 1.5 TOL in v)
        assert s.volume_c0 == pytest.approx(V, rel=TOL)
        assert s.excess_area == pytest.approx(d, abs=TOL)
        shapes.append(s)
    return tuple(shapes)


def values(shapes):
    """(E, σ, p) along a sweep in C0 = 1 units (E is scale free)."""
    return tuple(np.array([getattr(s, k) for s in shapes])
                 for k in ("energy", "sigma_c0", "pressure_c0"))


def _energy_parts(R_V, d):
    """(3.40)+(D.39) split by parity in s = Δ^½: (even, odd) = (E0 + e1Δ + e2Δ², e3/2 Δ^{3/2})."""
    e1 = ellipse_energy(R_V, d, order=1)
    odd = ellipse_energy(R_V, d, order=1.5) - e1
    return ellipse_energy(R_V, d, order=2) - odd, odd


def _multiplier_parts(R_V, d):
    """(D.38) = f0 + f1 Δ^½ + f2 Δ (exactly, for σ and for p): returns (f0 + f2 Δ, f1 Δ^½).

    f0 = (σ_2, p_2) is the value at Δ = 0; with g(Δ) = f − f0 = f1 Δ^½ + f2 Δ,
    f1 Δ^½ = 2 g(Δ) − g(4Δ)/2.
    """
    f0 = np.array(ellipse_multipliers(R_V, 0.0))
    g1 = np.array(ellipse_multipliers(R_V, d)) - f0
    g4 = np.array(ellipse_multipliers(R_V, 4.0 * d)) - f0
    odd = 2.0 * g1 - 0.5 * g4
    return f0 + g1 - odd, odd


def _sphere_separation(shape, l):
    """(ε, Φ_l − Φ_S) at the shape's (σ, p), the variables of the Landau functions (D.27), (D.44).

    The sphere stationary at (σ, p) has radius R_s (3.29, the root near R_V); the
    shape sits at ε = σ − σ_l(R_s) along that sphere's line (D.9)/(D.40);
    Φ = E + σA − pV (3.1) is compared with Φ_0(σ, p; R_s) (3.33).
    """
    sig, p = shape.sigma_c0, shape.pressure_c0
    R_V = radius_of_volume(shape.volume_c0)
    R_s = min(sphere_radii(sig, p), key=lambda r: abs(r - R_V))
    area = shape.area * shape.c0**2
    phi = shape.energy + sig * area - p * shape.volume_c0
    return sig - bifurcation_line(l, R_s)[0], phi - sphere_free_energy(sig, p, R_s)


def _height_over_width(shape):
    return (shape.z.max() - shape.z.min()) / (2.0 * shape.r.max())


# ---------------------------------------------------------------------------
# 1. the prolate ellipse E at V = 272 and V = 2723 against (3.40) + (D.39), (D.38)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("V", [V272, V2723])
def test_ellipse_energy_converges_at_the_orders_of_the_series(V):
    """E_num − [(3.40) + (D.39)] = O(Δ^{5/2}); dropping Δ² leaves O(Δ²); (3.40) alone O(Δ^{3/2})."""
    R_V = radius_of_volume(V)
    E, _, _ = values(sweep(R_V, "prolate"))
    d = DELTAS[-1]
    previous = sphere_energy(R_V)
    for order in (1, 1.5, 2):
        series = np.array([ellipse_energy(R_V, x, order=order) for x in DELTAS])
        # coefficient of the last term kept, [E(order) − E(order − ½)]/Δ^order
        last = (ellipse_energy(R_V, d, order=order) - previous) / d**order
        previous = ellipse_energy(R_V, d, order=order)
        assert_order(DELTAS, E - series, order + 0.5, f"E vs order {order}", scale=last)


@pytest.mark.parametrize("V", [V272, V2723])
def test_ellipse_energy_parity_of_prolate_and_oblate(V):
    """The oblate is the same series with Δ^½ → −Δ^½: its error against the mirrored
    (3.40)+(D.39) is O(Δ^{5/2}); the odd part (E_pro − E_obl)/2 has error O(Δ^{5/2}),
    the even part (E_pro + E_obl)/2 error O(Δ³) (the Δ^{3/2}, Δ^{5/2} terms cancel)."""
    R_V = radius_of_volume(V)
    E_pro, _, _ = values(sweep(R_V, "prolate"))
    E_obl, _, _ = values(sweep(R_V, "oblate"))
    even, odd = np.array([_energy_parts(R_V, d) for d in DELTAS]).T
    assert_order(DELTAS, E_obl - (even - odd), 2.5, "oblate E")
    assert_order(DELTAS, 0.5 * (E_pro - E_obl) - odd, 2.5, "odd part of E")
    assert_order(DELTAS, 0.5 * (E_pro + E_obl) - even, 3.0, "even part of E")


@pytest.mark.parametrize("V", [V272, V2723])
def test_ellipse_multipliers_against_d38(V):
    """σ, p of the ellipses against (D.38) (through O(Δ)): odd part in Δ^½ off by
    O(Δ^{3/2}) (next odd term), even part off by O(Δ²); the prolate σ itself by O(Δ^{3/2}).
    The prolate p alone is not fitted: at R_V = 8.66 its Δ^{3/2} error coefficient is
    small against the Δ² one, so no single power describes it over this range; the
    parity split separates the two."""
    R_V = radius_of_volume(V)
    _, s_pro, p_pro = values(sweep(R_V, "prolate"))
    _, s_obl, p_obl = values(sweep(R_V, "oblate"))
    parts = np.array([_multiplier_parts(R_V, d) for d in DELTAS])  # (Δ, even/odd, σ/p)
    even, odd = parts[:, 0], parts[:, 1]
    f0 = np.array(bifurcation_line(2, R_V))
    assert_order(DELTAS, s_pro - (even[:, 0] + odd[:, 0]), 1.5, "prolate σ",
                 scale=(even[-1, 0] - f0[0]) / DELTAS[-1])  # the O(Δ) coefficient of σ in (D.38)
    for k, (pro, obl) in enumerate(((s_pro, s_obl), (p_pro, p_obl))):
        name = "σp"[k]
        assert_order(DELTAS, 0.5 * (pro - obl) - odd[:, k], 1.5, f"odd part of {name}")
        assert_order(DELTAS, 0.5 * (pro + obl) - even[:, k], 2.0, f"even part of {name}")


# ---------------------------------------------------------------------------
# 2. the l = 2 sheet leaves the sphere sheet on the line (3.38)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("R0", RADII)
def test_l2_sheet_leaves_the_sphere_on_the_bifurcation_line(R0):
    """As Δ → 0 at V = 4πR0³/3, prolate and oblate (σ, p) → (σ_2, p_2)(R0) (3.38) like
    Δ^½, from opposite sides along the sphere line: (σ, p) − (σ_2, p_2) = ±(k_σ, k_p)Δ^½
    + O(Δ) with (k_σ, k_p) of (D.38), k_p/k_σ = 2/R0."""
    s2, p2 = bifurcation_line(2, R0)
    odd = np.array([_multiplier_parts(R0, d)[1] for d in DELTAS])  # (k_σ, k_p) Δ^½
    for branch, sign in (("prolate", 1.0), ("oblate", -1.0)):
        shapes = sweep(R0, branch)
        hw = np.array([_height_over_width(s) for s in shapes])
        assert np.all(hw > 1.0) if branch == "prolate" else np.all(hw < 1.0), hw
        _, sig, p = values(shapes)
        assert_order(DELTAS, np.hypot(sig - s2, p - p2), 0.5, f"{branch} distance to (σ_2, p_2)")
        assert_order(DELTAS, sig - s2 - sign * odd[:, 0], 1.0, f"{branch} σ − σ_2 − k_σ Δ^½")
        assert_order(DELTAS, p - p2 - sign * odd[:, 1], 1.0, f"{branch} p − p_2 − k_p Δ^½")


@pytest.mark.parametrize("R0", RADII)
def test_l2_sheet_separation_is_cubic(R0):
    """Φ_E − Φ_S = 4α³/(27β²) with α = C_2^(2) = 2R0²ε, β = −C^(3)_222 = (4/21)√(5/π)(5R0 + 6)
    (D.27), (D.18): the Landau function αa2² − βa2³ at its stationary point a2 = 2α/3β
    (D.28), i.e. (98π/15) R0⁶ ε³/(5R0 + 6)², on both sides (prolate ε > 0, oblate ε < 0,
    Fig. D.1).  The relative correction is odd in a2: O(Δ^½) on each branch, of
    opposite signs on the two."""
    coef = 98.0 * PI / 15.0 * R0**6 / (5.0 * R0 + 6.0) ** 2
    dev = {}
    for branch, sign in (("prolate", 1.0), ("oblate", -1.0)):
        eps, sep = np.array([_sphere_separation(s, 2) for s in sweep(R0, branch)]).T
        assert np.all(sign * eps > 0) and np.all(sign * sep > 0), (eps, sep)
        dev[branch] = sep / eps**3 / coef - 1.0
        assert_order(DELTAS, dev[branch], 0.5, f"{branch} (Φ_E − Φ_S)/ε³")
    assert np.all(dev["prolate"] * dev["oblate"] < 0), dev


# ---------------------------------------------------------------------------
# 3. the up/down-asymmetric l = 3 sheet (Appendix D.2)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("R0", RADII)
def test_l3_sheet_leaves_the_sphere_at_sigma3_p3(R0):
    """The l = 3 quasi-sphere at V = 4πR0³/3.  Φ is even in a3 (no a3³ term, (D.41)),
    so its series runs in Δ ∝ a3²: (σ, p) → (σ_3, p_3)(R0) (3.38) like Δ; the energy
    slope is −4πR0²σ_3 = 2π(R0² − 4R0 + 24) (Legendre relation (3.22) at (3.38); the
    l = 2 value is (3.40)), error O(Δ²); and, from p = ∂E/∂V|_A with E − E0 = O(Δ),
    p − p_3 − (2/R0)(σ − σ_3) = p_3 Δ + O(Δ²).  The asymmetry grows like a3 ∝ Δ^½."""
    s3, p3 = bifurcation_line(3, R0)
    shapes = sweep(R0, "l3")
    E, sig, p = values(shapes)
    # up/down asymmetry: area centroid against the middle of the axis
    asym = np.array([np.trapezoid(s.r * s.z, s.s) / np.trapezoid(s.r, s.s)
                     - 0.5 * (s.z[0] + s.z[-1]) for s in shapes])
    assert_order(DELTAS, asym, 0.5, "asymmetry")
    assert_order(DELTAS, np.hypot(sig - s3, p - p3), 1.0, "distance to (σ_3, p_3)")
    slope = R0**2 - 4.0 * R0 + 24.0
    assert_order(DELTAS, (E - sphere_energy(R0)) / (2 * PI) - slope * DELTAS, 2.0,
                 "E − E0 − slope Δ")
    assert_order(DELTAS, p - p3 - 2.0 / R0 * (sig - s3) - p3 * DELTAS, 2.0,
                 "p − p_3 − (2/R0)(σ − σ_3)")


@cache
def _harmonic_basis(l, n=96):
    """Gauss–Legendre nodes θ, weights on (0, π) and Y_l0, dY_l0/dθ, d²Y_l0/dθ² there (3.35)."""
    x, w = np.polynomial.legendre.leggauss(n)
    th = 0.5 * PI * (x + 1.0)
    c = np.zeros(l + 1)
    c[l] = math.sqrt((2 * l + 1) / (4 * PI))
    L = np.polynomial.legendre
    ct, st = np.cos(th), np.sin(th)
    d1, d2 = L.legval(ct, L.legder(c)), L.legval(ct, L.legder(c, 2))
    return th, 0.5 * PI * w, L.legval(ct, c), -st * d1, st**2 * d2 - ct * d1


def _harmonic_free_energy(R, coeffs, sigma, p):
    """Φ = E + σA − pV (3.1) of R(θ) = R{1 + Σ a_l Y_l0(θ)} (D.1), C0 = 1, by Gauss quadrature in θ.

    r = ρ sin θ, z = ρ cos θ with ρ(θ) and its θ-derivatives from the harmonics;
    C_m = (z'r'' − r'z'')/t³, C_p = −z'/(r t), t = (ρ² + ρ'²)^½ (positive on spheres).
    """
    th, w = _harmonic_basis(0)[:2]
    u, u1, u2 = 1.0, 0.0, 0.0
    for l, a in coeffs.items():
        y, y1, y2 = _harmonic_basis(l)[2:]
        u, u1, u2 = u + a * y, u1 + a * y1, u2 + a * y2
    rho, rho1, rho2 = R * u, R * u1, R * u2
    x, sn = np.cos(th), np.sin(th)
    r, r1 = rho * sn, rho1 * sn + rho * x
    z1 = rho1 * x - rho * sn
    r2 = rho2 * sn + 2 * rho1 * x - rho * sn
    z2 = rho2 * x - 2 * rho1 * sn - rho * x
    t = np.hypot(rho, rho1)
    cm, cp = (z1 * r2 - r1 * z2) / t**3, -z1 / (r * t)
    area = np.sum(w * 2 * PI * r * t)
    volume = np.sum(w * -PI * r**2 * z1)
    energy = np.sum(w * 0.5 * (cm + cp - 1.0) ** 2 * 2 * PI * r * t)
    return energy + sigma * area - p * volume


def _l3_landau(R0, a3):
    """Stationary Φ(σ_3, p_3; R, {a_l}) at fixed a3 (D.41): returns ((Φ − Φ_S)/a3⁴, δ_R).

    Stationary in R = R0(1 + δ_R), a2, a4, a6 (the modes of (D.42), (D.43); a8 and
    higher have no C^(3)_{l,3,3} and enter only at a3⁶); Φ_S = Φ_0(σ_3, p_3; R0) (D.44).
    """
    s3, p3 = bifurcation_line(3, R0)

    def phi(y):
        return _harmonic_free_energy(R0 * (1 + y[0]), {3: a3, 2: y[1], 4: y[2], 6: y[3]}, s3, p3)

    # the stationary point is a saddle (a2 is unstable at (σ_3, p_3): C_2^(2) < 0), so
    # solve ∇Φ = 0: chord iteration with the central-difference Hessian at the sphere
    h = 1e-4
    steps = h * np.eye(4)
    zero = np.zeros(4)
    H = np.array([[(phi(zero + ei + ej) - phi(zero + ei - ej)
                    - phi(zero - ei + ej) + phi(zero - ei - ej)) / (4 * h * h)
                   for ej in steps] for ei in steps])
    y = zero
    for _ in range(6):
        g = np.array([(phi(y + e) - phi(y - e)) / (2 * h) for e in steps])
        y = y - np.linalg.solve(H, g)
    return (phi(y) - sphere_free_energy(s3, p3, R0)) / a3**4, y[0]


def l3_landau_coefficient(R0):
    """K of (D.44), Φ_3 − Φ_S = C3 a3² + K a3⁴ + O(a3⁶) at (σ_3, p_3).

    The thesis gives K only symbolically (C^(4)_3333 and C^(3)_{2n,3,3} are not
    printed), so it is evaluated here: (Φ − Φ_S)/a3⁴ = K + k6 a3² + k8 a3⁴ + ... at
    a3 = h, 2h, 4h and extrapolated to a3 = 0 (exact for the three terms shown).  The
    stationary δ_R/a3², extrapolated likewise, must match (D.42) to 1e-3 (the
    finite-difference stationary point is good to about 1e-4).
    """
    ks, cs = [], []
    for a3 in (0.01, 0.02, 0.04):
        k, dR = _l3_landau(R0, a3)
        ks.append(k)
        cs.append(dR / a3**2)

    def extrapolate(f):
        return (64 * f[0] - 20 * f[1] + f[2]) / 45

    assert extrapolate(cs) == pytest.approx(-(5 * R0 - 48) / (48 * PI), rel=1e-3)  # (D.42)
    return extrapolate(ks)


@pytest.mark.parametrize("R0", RADII)
def test_l3_sheet_separation_is_quadratic(R0):
    """Landau function (D.44): Φ_3 − Φ_S = C3 a3² + K a3⁴ at a3² = −C3/2K with
    C3 = C_3^(2) = 5R0²ε, so Φ_3 − Φ_S = −25R0⁴ε²/(4K) (Fig. 3.6: separation ∝ (σ − σ_3)²),
    up to a relative correction that is a series in Δ (Φ even in a3).  The sheet exists on
    one side only, sign ε = −sign K.  The thesis says ε > 0 (below (D.45)), which assumes K < 0; the
    computed K changes sign between R0 = 4.02 and R0 = 8, and the numerical sheet follows
    K, not the sentence."""
    K = l3_landau_coefficient(R0)
    eps, sep = np.array([_sphere_separation(s, 3) for s in sweep(R0, "l3")]).T
    assert np.all(np.sign(eps) == -np.sign(K)), (K, eps)
    assert np.all(np.sign(sep) == np.sign(eps)), (eps, sep)
    ratio = sep / eps**2 / (-25.0 * R0**4 / (4.0 * K))
    # ratio = 1 + r1 Δ + r2 Δ² + ...: extrapolate to Δ = 0 and require 1 to 1 % (K from
    # the quadrature is good to ~1e-4; the extrapolation to ~1e-3 at R0 = 8, where K is
    # small).  No exponent fit here: r1 happens to be small near R0 = 4, so r2 Δ² is
    # not negligible over this range.
    basis = np.vstack([np.ones_like(DELTAS), DELTAS, DELTAS**2]).T
    r0 = np.linalg.lstsq(basis, ratio, rcond=None)[0][0]
    assert r0 == pytest.approx(1.0, abs=0.01), (r0, ratio)
