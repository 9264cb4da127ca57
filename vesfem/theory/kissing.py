"""The kissing condition: when a narrow neck between two bodies is stationary (Appendix C).

Two spheres R_A, R_B joined by a neck of radius a → 0 (C.13)–(C.19): the term
linear in a has the bracket 1 − 1/R_A − 1/R_B, zero on the kissing lines
σ = ½ (unequal spheres) and σ = p (Helfrich spheres) (3.24), (C.15), (C.16).
For two axisymmetric bodies with mean curvatures C_A, C_B at their osculating
poles the stationary neck obeys (C.52)

    B (a ln a) = 1 − (C_A + C_B),   B = σ + (C_A − ½)² + (C_B − ½)²   (C.53),

so the general kissing condition is C_A + C_B = 1 (C.1).  The far poles of a
necked shape carry misfits δ = C − C_limit linear in a (C.43), (C.45), with α
of (C.39) for a sphere.  (C.40) as printed has the wrong sign: with A + B = ½
(C.34), sin(πA) sin(πB) = ½ cos π(A − B) = +½ cos[(π/2)(1 + 4R − 2pR³)^½]; the
printed −½ gives δ α R²/a → −1 instead of the measured +1 and disagrees with
the connection formula (C.37).  C0 = 1 units (``docs/CONVENTIONS.md``); all
functions are vectorised.
"""
from __future__ import annotations

import numpy as np

from vesfem.core.errors import ParameterError, finite_array
from vesfem.theory._arrays import scalar_or_array

__all__ = ["kissing_bracket", "kissing_condition", "kissing_defect_prediction",
           "kissing_law_ratio", "kissing_neck_radius", "neck_coefficient", "sphere_alpha"]


def kissing_bracket(R_A, R_B):
    """Bracket 1 − 1/R_A − 1/R_B of the term linear in the neck radius, (C.13)/(C.19).

    Zero on the kissing boundary (3.24)/(C.15); positive: the vesiculated
    multiplet is stable against opening a small neck; negative: a small neck
    is stable.  Equal to −kissing_condition(1/R_A, 1/R_B).
    """
    a = finite_array("R_A", R_A, minimum=0.0, strict=True)
    b = finite_array("R_B", R_B, minimum=0.0, strict=True)
    return scalar_or_array(1.0 - 1.0 / a - 1.0 / b)


def kissing_law_ratio(neck, sigma, p):
    """[(1 + 2σ)² − 4p](−a ln a) / [4(σ − ½)]: (C.16) holds where this is 1.

    Necks on the σ = ½ line (two unequal spheres, C0 = 1 units); the ratio tends to 1
    as a → 0 with a relative correction O(1/ln a).
    """
    a = finite_array("neck", neck, minimum=0.0, strict=True)
    s, p = finite_array("sigma", sigma), finite_array("p", p)
    return scalar_or_array(((1 + 2 * s) ** 2 - 4 * p) * (-a * np.log(a)) / (4 * (s - 0.5)))


def kissing_neck_radius(sigma: float, p: float) -> float:
    """The neck radius a < 1/e that (C.16) gives at (σ, p), σ just above ½."""
    from scipy.optimize import brentq

    target = 4.0 * (sigma - 0.5) / ((1.0 + 2.0 * sigma) ** 2 - 4.0 * p)
    if not 0.0 < target < 1.0 / np.e:
        raise ParameterError(f"(C.16) has no neck at sigma = {sigma:.6g}, p = {p:.6g}: "
                         f"4(sigma - 1/2)/[(1 + 2 sigma)^2 - 4p] = {target:.3g} is not "
                         "in (0, 1/e)")
    # −a ln a = target, on the branch a < 1/e, solved in ln a
    return float(np.exp(brentq(lambda x: -np.exp(x) * x - target, -745.0, -1.0, xtol=1e-14)))


def kissing_condition(C_A, C_B):
    """General kissing function C_A + C_B − 1 (C.1), zero on the kissing boundary.

    C_A, C_B: mean curvatures of the two bodies at their osculating poles (C.52).
    """
    a = finite_array("C_A", C_A)
    b = finite_array("C_B", C_B)
    return scalar_or_array(a + b - 1.0)


def neck_coefficient(sigma, c_a, c_b):
    """B = σ + (C_A − ½)² + (C_B − ½)² of (C.53).

    For two spheres at coexistence it is (1 + 2σ)²/4 − p, a quarter of the
    bracket of (C.16), and D/2 of (C.12).
    """
    return sigma + (c_a - 0.5) ** 2 + (c_b - 0.5) ** 2


def kissing_defect_prediction(neck, sigma, c_a, c_b):
    """C_A + C_B − 1 = −B a ln a, the stationary-neck condition (C.52) to order a ln a."""
    return -neck_coefficient(sigma, c_a, c_b) * neck * np.log(neck)


def sphere_alpha(radius, p):
    """α of (C.39) for an Euler sphere of radius R at pressure p.

    α = −2 sin(πA) sin(πB) / [π (1 − A)(1 − B)] with A + B = ½,
    AB = R(pR² − 2)/8 (C.34), so (1 − A)(1 − B) = (pR³ − 2R + 4)/8 and
    sin(πA) sin(πB) = +½ cos[(π/2)(1 + 4R − 2pR³)^½] ((C.40) with its sign
    corrected; a cosh where 1 + 4R − 2pR³ < 0).  The misfit of the sphere's far
    pole on a necked shape is δ = a / (α R²) (C.45).
    """
    radius = np.asarray(radius, dtype=float)
    arg = 1.0 + 4.0 * radius - 2.0 * p * radius**3
    half = 0.5 * np.pi * np.sqrt(np.abs(arg))
    sin_sin = 0.5 * np.where(arg >= 0, np.cos(half), np.cosh(half))
    return scalar_or_array(-2.0 * sin_sin / (np.pi * (p * radius**3 - 2.0 * radius + 4.0) / 8.0))
