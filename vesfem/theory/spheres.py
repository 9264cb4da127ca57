"""Single spheres of the SC model, thesis Sec. 3.3.1, (3.28)–(3.33).

C0 = 1 units (``docs/CONVENTIONS.md``): lengths in 1/C0, energies in κ,
σ = Σ/(κC0²), p = P/(κC0³).  Every function is vectorised over its arguments.

Two remarks on the text: Sec. 3.5 gives the energy of a sphere of volume N V_H
as 8π(N^(1/3) − 1)² with the square missing; footnote 20 of Sec. 3.3 says R_−
of (3.29) becomes negative for p < 0, while with (3.29) as printed it is R_+.
We follow (3.29).
"""
from __future__ import annotations

import math

import numpy as np

from vesfem.core.errors import ParameterError, finite_array
from vesfem.core.units import FOUR_PI
from vesfem.theory._arrays import scalar_or_array

__all__ = ["HELFRICH_RADIUS", "sphere_line_pressure", "sphere_pressure", "sphere_radii",
           "sphere_energy", "sphere_free_energy"]

HELFRICH_RADIUS = 2.0  # R0 = 2/C0, the sphere of zero bending energy (3.32)


def sphere_line_pressure(radius, sigma_hat, q):
    """The sphere line in any units and for any model: p R² = 2 σ̂ R + q.

    A sphere of radius R solves the shape equations (:mod:`vesfem.solver.equations`,
    tension σ̂, M-multiplier q) at this pressure; (3.28) is the case σ̂ = σ + 1/2,
    q = −2 of C0 = 1 units, and R = R_A = 1 with σ̂ = σ + c0²/2, q = −2 c0 gives the
    R_A = 1 form P = 2Σ + c0² − 2 c0.
    """
    return (2.0 * sigma_hat * radius + q) / radius**2


def sphere_pressure(sigma, R):
    """Pressure at which a sphere of radius R is stationary, p = (1+2σ)/R − 2/R² (3.28).

    The sphere line in C0 = 1 units: dΦ0/dR = 0 with Φ0 of (3.33).  R > 0.
    """
    s = finite_array("sigma", sigma)
    r = finite_array("R", R, minimum=0.0, strict=True)
    return scalar_or_array(sphere_line_pressure(r, s + 0.5, -2.0))


def sphere_radii(sigma, p):
    """The two stationary sphere radii (R_+, R_-) at (σ, p), eq. (3.29).

    R_± = [(1+2σ) ± √((1+2σ)² − 8p)] / (2p), the roots of p R² − (1+2σ) R + 2 = 0,
    evaluated without cancellation (one root q/p, the other 2/q): p → 0 gives
    R_- → 2/(1+2σ) and R_+ → ±inf.  For p > 0, σ > −1/2 both are positive with
    R_+ >= R_-; for p < 0, R_+ < 0.  Raises ParameterError above the parabola
    p = (1+2σ)²/8 (3.30), where no sphere exists.
    """
    s = finite_array("sigma", sigma)
    pp = finite_array("p", p)
    b = 1.0 + 2.0 * s
    disc = b * b - 8.0 * pp
    if np.any(disc < 0):
        raise ParameterError(
            f"no stationary sphere: (sigma, p) = ({sigma!r}, {p!r}) lies above the parabola "
            "p = (1 + 2 sigma)^2 / 8 (3.30); need p <= (1 + 2 sigma)^2 / 8"
        )
    sq = np.sqrt(disc)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.where(b >= 0, 0.5 * (b + sq), 0.5 * (b - sq))
        root_a = np.where(pp != 0, q / np.where(pp != 0, pp, 1.0), np.sign(q) * np.inf)
        root_b = np.where(q != 0, 2.0 / np.where(q != 0, q, 1.0), np.inf)
    # for b >= 0: R_+ = q/p, R_- = 2/q; for b < 0 the roles swap
    r_plus = np.where(b >= 0, root_a, root_b)
    r_minus = np.where(b >= 0, root_b, root_a)
    both_zero = (pp == 0) & (b == 0)
    r_plus = np.where(both_zero, np.inf, r_plus)
    r_minus = np.where(both_zero, np.inf, r_minus)
    return scalar_or_array(r_plus), scalar_or_array(r_minus)


def sphere_energy(R):
    """Bending energy of a sphere of radius R, E0(R) = 2π(2 − R)² (3.32).  R >= 0."""
    r = finite_array("R", R, minimum=0.0)
    return scalar_or_array(2.0 * math.pi * (HELFRICH_RADIUS - r) ** 2)


def sphere_free_energy(sigma, p, R):
    """Free energy Φ0(σ, p; R) = E0(R) + 4πσR² − 4πpR³/3 of a sphere (3.33).  R >= 0."""
    s = finite_array("sigma", sigma)
    pp = finite_array("p", p)
    r = finite_array("R", R, minimum=0.0)
    return scalar_or_array(sphere_energy(r) + FOUR_PI * s * r**2 - FOUR_PI * pp * r**3 / 3.0)
