"""Axisymmetric Euler–Lagrange shape equations in arclength form.

Derived from the Lagrangian (per 2π, κ = 1; cf. Peterson's form (3.6))

    ℒ = ½ r (ψ' + sin ψ / r)² + (q/2)(r ψ' + sin ψ) + σ̂ r − (p/2) r² sin ψ
        + γ (r' − cos ψ),

whose three integrals are G/2π, q M/2π, σ̂ A/2π and −p V/2π.  ψ is the tangent
angle from the radial direction, ψ = Θ − π/2 with the thesis's Θ, so that
r' = cos ψ, z' = −sin ψ, C_m = ψ', C_p = sin ψ / r (3.7).  The SC energy
E = G − 2 c0 M + ½ c0² A (2.29) gives q = −2 c0 and σ̂ = σ + c0²/2; the
ΔA and ADE models differ only in how q is fixed (:mod:`vesfem.core.model`).

Euler–Lagrange equations (the ψ, γ and r equations replace (3.10)–(3.12)):

    ψ' = u
    u' = [cos ψ (sin ψ / r − u) + γ sin ψ] / r − (p/2) r cos ψ
    γ' = ½ u² − ½ (sin ψ / r)² + (q/2) u + σ̂ − p r sin ψ
    r' = cos ψ

and the conserved Hamiltonian (the analogue of (3.13)), zero on a closed shape,

    H = (r/2)(u² − sin²ψ / r²) − (q/2) sin ψ − σ̂ r + (p/2) r² sin ψ + γ cos ψ.

A sphere of radius R (ψ = s/R, γ = (p/2) R² sin ψ cos ψ) solves them when
p R² = 2 σ̂ R + q, which is (3.28) in C0 = 1 units.

Each contour segment starts at a pole (r = 0, ψ = 0, D = 0); at t = 0 the
regular limits D/r → 0, γ sin ψ / r → 0 are used, so nothing is evaluated at r = 0.
The state vector of one segment, on t ∈ [0, 1] with s = ℓ t, is
(ψ, J, γ, r, z, A, V, M, G, D) with J = C_m + C_p, D = C_p − C_m and z, A, V,
M, G the running integrals; the solver carries only those its boundary
conditions need (collocation.py).  In these variables
½(u² − sin²ψ/r²) = −½ D J and H = −(r/2) D J − (q/2) sin ψ − σ̂ r + (p/2) r² sin ψ + γ cos ψ.
"""
from __future__ import annotations

import numpy as np

from vesfem.core.state import AREA, BENDING, DIFF, GAMMA, MEANCURV, PSI, VOLUME, J, R, Z

#: The running integrals, in the order of :func:`integral_rates`.
INTEGRALS = (Z, AREA, VOLUME, MEANCURV, BENDING)


def inverse_radius(t, r):
    """1/r, and 0 at the pole t = 0, where it multiplies D and γ sin ψ: their quotients
    by r take their regular limit 0 there.  Only a mesh's first node is at the pole."""
    at_pole = np.asarray(t) == 0.0
    if not at_pole.any():
        return 1.0 / r
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(at_pole, 0.0, 1.0 / r)


def core_rates(t, psi, j, gamma, r, d, sigma_hat, p, q, sin=None, cos=None):
    """dψ/ds, dJ/ds, dγ/ds, dr/ds, dD/ds (pole limits at t = 0); ``sin``, ``cos`` are
    sin ψ and cos ψ where the caller has them.

    The curvatures are carried as J = C_m + C_p and D = C_p − C_m rather than
    as u = ψ' = (J − D)/2.  With C_p' = −cos ψ D / r and the u' equation,

        J' = γ sin ψ / r − (p/2) r cos ψ,
        D' = −2 cos ψ D / r − γ sin ψ / r + (p/2) r cos ψ,
        γ' = −½ D J + (q/2) u + σ̂ − p r sin ψ,

    so no difference of nearly equal curvatures is formed: near a pole D ∝ s²,
    and at a narrow neck of radius a the bounded J is not the difference of
    C_m ≈ −1/a and C_p ≈ 1/a.
    """
    sin = np.sin(psi) if sin is None else sin
    cos = np.cos(psi) if cos is None else cos
    inv_r = inverse_radius(t, r)
    force = gamma * sin * inv_r - 0.5 * p * r * cos
    u = 0.5 * (j - d)
    dgamma = -0.5 * d * j + 0.5 * q * u + sigma_hat - p * r * sin
    return u, force, dgamma, cos, -2.0 * cos * d * inv_r - force


def integral_rate(row: int, psi, j, r, d, sin):
    """d/ds of the running integral ``row`` (z, A, V, M or G) of (ψ, J, r, D)."""
    if row == Z:
        return -sin
    if row == AREA:
        return 2.0 * np.pi * r
    if row == VOLUME:
        return np.pi * r * r * sin
    if row == MEANCURV:
        return np.pi * (0.5 * r * (j - d) + sin)
    if row == BENDING:
        return np.pi * r * j * j
    raise ValueError(f"row {row} is not a running integral")


def integral_rates(psi, j, r, d, rows=INTEGRALS, sin=None):
    """d/ds of the running integrals ``rows`` (all five: z, A, V, M, G); they depend on
    ψ, J, r, D only."""
    sin = np.sin(psi) if sin is None else sin
    return tuple(integral_rate(row, psi, j, r, d, sin) for row in rows)


def segment_rhs(t, y, length, sigma_hat, p, q):
    """d/dt of one segment's full state; ``t`` is the segment coordinate, s = ℓ t."""
    dy = np.empty_like(y)
    dy[[PSI, J, GAMMA, R, DIFF]] = core_rates(t, y[PSI], y[J], y[GAMMA], y[R], y[DIFF],
                                              sigma_hat, p, q)
    dy[[Z, AREA, VOLUME, MEANCURV, BENDING]] = integral_rates(y[PSI], y[J], y[R], y[DIFF])
    return dy * length


def hamiltonian(y, sigma_hat, p, q):
    """Conserved quantity H of the shape equations (analogue of (3.13))."""
    psi, j, gamma, r, d = y[PSI], y[J], y[GAMMA], y[R], y[DIFF]
    sin = np.sin(psi)
    return (-0.5 * r * d * j - 0.5 * q * sin - sigma_hat * r
            + 0.5 * p * r * r * sin + gamma * np.cos(psi))


def meridional_curvature(y):
    """C_m = ψ' = (J − D)/2 of a state array."""
    return 0.5 * (y[J] - y[DIFF])


def parallel_curvature(y):
    """C_p = sin ψ / r = (J + D)/2 of a state array (regular at the poles)."""
    return 0.5 * (y[J] + y[DIFF])
