"""Perturbation theory about spheres, thesis Sec. 3.3.2 and Appendix D.

Shapes R(θ) = R{1 + Σ_l a_l Y_l0(θ)} (3.35), (D.1): the quadratic coefficients
(3.37), the bifurcation lines (3.38) where the l-th mode leaves the sphere line,
and the quasi-spherical prolate "ellipse" (l = 2) at fixed volume: its energy
(3.40) + (D.39), multipliers (D.38) and shape (3.39), (D.35)–(D.37).  C0 = 1
units (``docs/CONVENTIONS.md``); R_V is the volume radius, V = 4π R_V³/3.

Misprints found in the text and corrected here (each checked numerically):

* (D.30): the cubic term of the volume constraint is δ_R³/3, not δ_R³
  (irrelevant at the order used).
* (D.20): C^(4)_2222(σ2, p2; R0) = +15(2R0 + 3)/(14π); the printed sign is
  wrong (it follows from (D.8), which is right).
* (D.23): the label should be C^(3)_{2,3,3} (C^(3)_{2,2,3} vanishes by
  parity); the printed value −(4/9)√(5/π)(5R0 + 12) is that of C_{2,3,3}.
* (D.24)–(D.28): the trajectory is ε_σ ≡ ε, ε_p = 2ε/R0 (as in (D.40)), so the
  quadratic term of (D.27) is 2R0² ε a2² (not 2R0 ε a2²) and (D.28) reads
  a2 = √(π/5) 7R0² ε/(5R0 + 6) (no extra factor 1/5).

(3.37), (3.38), (3.40), (D.2), (D.4)–(D.6), (D.8), (D.25), (D.26),
(D.35)–(D.39) were re-derived (symbolic expansion of E, A, V) and agree.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from scipy.special import eval_legendre

from vesfem.core.errors import ParameterError, finite, finite_array, integer
from vesfem.core.units import FOUR_PI
from vesfem.theory._arrays import scalar_or_array
from vesfem.theory.spheres import HELFRICH_RADIUS

__all__ = [
    "bifurcation_line",
    "ellipse_coefficients",
    "ellipse_energy",
    "ellipse_multipliers",
    "ellipse_pole_curvature",
    "perturbed_contour",
    "quadratic_coefficient",
    "spherical_harmonic_y0",
]


def quadratic_coefficient(l, sigma, p, R):
    """C_l^(2)(σ, p; R) of the expansion (3.36), eq. (3.37).

    C_l = ½(l−1)l(l+1)(l+2) − R l(l+1) + R²(½ + σ)[1 + l(l+1)/2] − p R³:
    B_l^(2) of (D.4) plus σ and p times the O(a_l²) parts of A and V (D.2).
    On the sphere line (3.28) C_1 ≡ 0 (translation mode).  l >= 1.
    """
    l = integer("l", l, 1)
    s = finite_array("sigma", sigma)
    pp = finite_array("p", p)
    r = finite_array("R", R, minimum=0.0, strict=True)
    L = l * (l + 1.0)
    return scalar_or_array(0.5 * (L - 2.0) * L - r * L + r**2 * (0.5 + s) * (1.0 + 0.5 * L)
                           - pp * r**3)


def bifurcation_line(l, R0):
    """Point (σ_l, p_l) of the l-th bifurcation line from a sphere of radius R0 (3.38).

    σ_l = −½ + 2/R0 − l(l+1)/R0², p_l = −2[l(l+1) − R0]/R0³: C_l^(2)(σ, p; R0) = 0
    on the sphere line (3.28).  l >= 2.
    """
    l = integer("l", l, 2)
    r = finite_array("R0", R0, minimum=0.0, strict=True)
    L = l * (l + 1.0)
    return scalar_or_array(-0.5 + 2.0 / r - L / r**2), scalar_or_array(-2.0 * (L - r) / r**3)


def _ellipse_args(R_V, excess_area):
    return (finite_array("R_V", R_V, minimum=0.0, strict=True),
            finite_array("excess_area", excess_area, minimum=0.0))


def ellipse_energy(R_V, excess_area, order=2):
    """Energy of the quasi-spherical prolate ellipse (l = 2) at fixed volume, (3.40) + (D.39).

    [E − E0(R_V)]/2π = (R_V² − 4R_V + 12) Δ − (4√10/21)(5R_V + 6) Δ^(3/2)
                       − (27R_V² + 76R_V + 12612)/1029 Δ² + O(Δ^(5/2)),
    E0 = 2π(2 − R_V)².  ``order`` ∈ {1, 1.5, 2} keeps the terms through Δ^order.
    Valid for Δ ≪ 1; vectorised in R_V and Δ.
    """
    r, d = _ellipse_args(R_V, excess_area)
    if order not in (1, 1.5, 2):
        raise ParameterError(f"order must be one of 1, 1.5, 2, got {order!r}")
    bracket = (r * r - 4.0 * r + 12.0) * d
    if order >= 1.5:
        bracket = bracket - 4.0 * math.sqrt(10.0) / 21.0 * (5.0 * r + 6.0) * d**1.5
    if order >= 2:
        bracket = bracket - (27.0 * r * r + 76.0 * r + 12612.0) / 1029.0 * d * d
    return scalar_or_array(2.0 * math.pi * ((HELFRICH_RADIUS - r) ** 2 + bracket))


def ellipse_multipliers(R_V, excess_area):
    """(σ, p) of the quasi-spherical ellipse through O(Δ), eq. (D.38).

    σ = σ_2(R_V) + √10(5R_V+6)/(7R_V²) Δ^½ + (27R_V² + 76R_V + 12612)/(1029R_V²) Δ,
    p = p_2(R_V) + 2√10(5R_V+6)/(7R_V³) Δ^½ + 2(27R_V² + 1105R_V + 6438)/(1029R_V³) Δ,
    (σ_2, p_2) of (3.38): −∂E/∂A|_V and ∂E/∂V|_A of :func:`ellipse_energy`.
    Vectorised.
    """
    r, d = _ellipse_args(R_V, excess_area)
    s2, p2 = bifurcation_line(2, r)
    k = math.sqrt(10.0) * (5.0 * r + 6.0) / 7.0
    sd = np.sqrt(d)
    sigma = s2 + k / r**2 * sd + (27.0 * r * r + 76.0 * r + 12612.0) / (1029.0 * r**2) * d
    p = p2 + 2.0 * k / r**3 * sd + 2.0 * (27.0 * r * r + 1105.0 * r + 6438.0) / (1029.0 * r**3) * d
    return scalar_or_array(sigma), scalar_or_array(p)


def ellipse_coefficients(R_V, excess_area) -> tuple[float, dict[int, float]]:
    """Shape of the prolate ellipse at fixed volume, (3.39), (D.32), (D.35)–(D.37).

    Returns (R, {2: a2, 4: a4}) for R(θ) = R{1 + a2 Y20(θ) + a4 Y40(θ)}:

    * R  = R_V [1 − Δ/2 − (√10/21) Δ^(3/2) + (3R_V² + 120R_V − 5098)/(24·7³) Δ²],
    * a2 = √(2π) Δ^½ + (√(5π)/21) Δ − √(π/2)(81R_V² + 4428R_V − 147440)/(36·7⁴) Δ^(3/2),
    * a4 = (√π/49)(R_V + 32) Δ   [= (R_V + 32)/(98√π) a2², (D.26)].

    The contour's V and Δ are then exact to O(Δ^(5/2)) and its bending energy
    is :func:`ellipse_energy` to O(Δ^(5/2)).
    """
    r = finite("R_V", R_V, minimum=0.0, strict=True)
    d = finite("excess_area", excess_area, minimum=0.0)
    sd = math.sqrt(d)
    beta0, gamma0 = -0.5, -math.sqrt(10.0) / 21.0
    mu0 = (3.0 * r * r + 120.0 * r - 5098.0) / (24.0 * 7.0**3)
    R = r * (1.0 + beta0 * d + gamma0 * d * sd + mu0 * d * d)
    alpha2 = math.sqrt(2.0 * math.pi)
    beta2 = math.sqrt(5.0 * math.pi) / 21.0
    gamma2 = -math.sqrt(math.pi / 2.0) * (81.0 * r * r + 4428.0 * r - 147440.0) / (36.0 * 7.0**4)
    a2 = alpha2 * sd + beta2 * d + gamma2 * d * sd
    a4 = math.sqrt(math.pi) / 49.0 * (r + 32.0) * d
    return R, {2: a2, 4: a4}


def ellipse_pole_curvature(R_V, excess_area) -> float:
    """Curvature at the pole of the perturbative ellipse of :func:`ellipse_coefficients`.

    At the pole R'(0) = 0, so both principal curvatures are (ρ − ρ'')/ρ² with
    ρ = R(0), ρ'' = R''(0), and d²P_l(cos θ)/dθ² = −l(l+1)/2 at θ = 0.
    """
    R, coeffs = ellipse_coefficients(R_V, excess_area)
    u0 = u2 = 0.0
    for l, a in coeffs.items():
        y = _y0_norm(l)
        u0 += a * y
        u2 -= a * y * l * (l + 1) / 2.0
    rho, rho2 = R * (1.0 + u0), R * u2
    return (rho - rho2) / rho**2


def _y0_norm(l: int) -> float:
    """√((2l+1)/4π), the normalisation of Y_l0."""
    return math.sqrt((2 * l + 1) / FOUR_PI)


def spherical_harmonic_y0(l, theta):
    """Orthonormal axisymmetric spherical harmonic Y_l0(θ) = √((2l+1)/4π) P_l(cos θ) (3.35)."""
    l = integer("l", l, 0)
    th = finite_array("theta", theta)
    return scalar_or_array(_y0_norm(l) * eval_legendre(l, np.cos(th)))


def perturbed_contour(R, coeffs, n_points=129, theta=None):
    """Contour (r, z) of R(θ) = R{1 + Σ_l a_l Y_l0(θ)} (3.35), (D.1).

    ``coeffs``: a mapping {l: a_l} (as from :func:`ellipse_coefficients`) or a
    sequence indexed by l.  Sampled at θ = linspace(0, π, n_points) (north pole
    first) unless ``theta`` is given; r = R(θ) sin θ, z = R(θ) cos θ.
    """
    R = finite("R", R, minimum=0.0, strict=True)
    if isinstance(coeffs, Mapping):
        items = list(coeffs.items())
    elif isinstance(coeffs, (Sequence, np.ndarray)):
        items = list(enumerate(coeffs))
    else:
        raise ParameterError(
            f"coeffs must be a mapping {{l: a_l}} or a sequence indexed by l, got {coeffs!r}")
    if theta is None:
        th = np.linspace(0.0, math.pi, integer("n_points", n_points, 2))
    else:
        th = np.atleast_1d(finite_array("theta", theta))
    u = np.zeros_like(th)
    for key, value in items:
        l = integer("l (key of coeffs)", key, 0)
        a = finite(f"a_{l}", value)
        if a != 0.0:
            u += a * _y0_norm(l) * eval_legendre(l, np.cos(th))
    rho = R * (1.0 + u)
    if np.any(rho <= 0):
        raise ParameterError("coeffs give R(θ) <= 0 somewhere; the perturbation must be small "
                             "(|Σ a_l Y_l0| < 1)")
    return rho * np.sin(th), rho * np.cos(th)
