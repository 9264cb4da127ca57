"""Axisymmetric Euler–Lagrange shape equations in arclength form.

Derived from the Lagrangian (per 2π, κ = 1; cf. Peterson's form (3.6))

    ℒ = ½ r (ψ' + sin ψ / r)² + (q/2)(r ψ' + sin ψ) + σ̂ r − (p/2) r² sin ψ
        + γ (r' − cos ψ),

whose three integrals are G/2π, q M/2π, σ̂ A/2π and −p V/2π.  ψ is the tangent
angle from the radial direction, ψ = Θ − π/2 with the thesis's Θ, so that
r' = cos ψ, z' = −sin ψ, C_m = ψ', C_p = sin ψ / r (3.7).  The SC energy
E = G − 2 c0 M + ½ c0² A (2.29) gives q = −2 c0 and σ̂ = σ + c0²/2; the
ΔA and ADE models differ only in how q is fixed (models.py).

Euler–Lagrange equations (the ψ, γ and r equations replace (3.10)–(3.12)):

    ψ' = u
    u' = [cos ψ (sin ψ / r − u) + γ sin ψ] / r − (p/2) r cos ψ
    γ' = ½ u² − ½ (sin ψ / r)² + (q/2) u + σ̂ − p r sin ψ
    r' = cos ψ

and the conserved Hamiltonian (the analogue of (3.13)), zero on a closed shape,

    H = (r/2)(u² − sin²ψ / r²) − (q/2) sin ψ − σ̂ r + (p/2) r² sin ψ + γ cos ψ.

A sphere of radius R (ψ = s/R, γ = (p/2) R² sin ψ cos ψ) solves them when
p R² = 2 σ̂ R + q, which is (3.28) in C0 = 1 units.

Each contour segment starts at a pole (r = 0, ψ = 0); at t = 0 the regular
limits sin ψ / r → u, u' → 0 are used, so nothing is evaluated at r = 0.
The state vector of one segment, on t ∈ [0, 1] with s = ℓ t, is
(ψ, u, γ, r, z, A, V, M, G) with A, V, M, G the running integrals.
"""
from __future__ import annotations

import numpy as np

PSI, U, GAMMA, R, Z, AREA, VOLUME, MEANCURV, BENDING = range(9)
NSTATE = 9


def _parallel_curvature(psi, u, r, at_pole):
    """sin ψ / r with its pole limit u (C_p = C_m at a pole)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        cp = np.sin(psi) / r
    return np.where(at_pole, u, cp)


def segment_rhs(t, y, length, sigma_hat, p, q):
    """d/dt of one segment's state; ``t`` is the segment coordinate, s = ℓ t."""
    psi, u, gamma, r = y[PSI], y[U], y[GAMMA], y[R]
    at_pole = t == 0.0
    sin, cos = np.sin(psi), np.cos(psi)
    cp = _parallel_curvature(psi, u, r, at_pole)
    with np.errstate(divide="ignore", invalid="ignore"):
        du = (cos * (cp - u) + gamma * sin) / r - 0.5 * p * r * cos
    du = np.where(at_pole, 0.0, du)
    dgamma = 0.5 * u * u - 0.5 * cp * cp + 0.5 * q * u + sigma_hat - p * r * sin
    dy = np.empty_like(y)
    dy[PSI] = u
    dy[U] = du
    dy[GAMMA] = dgamma
    dy[R] = cos
    dy[Z] = -sin
    dy[AREA] = 2.0 * np.pi * r
    dy[VOLUME] = np.pi * r * r * sin
    dy[MEANCURV] = np.pi * (r * u + sin)
    dy[BENDING] = np.pi * r * (u + cp) ** 2
    return dy * length


def hamiltonian(y, sigma_hat, p, q, at_pole=None):
    """Conserved quantity H of the shape equations (analogue of (3.13))."""
    psi, u, gamma, r = y[PSI], y[U], y[GAMMA], y[R]
    if at_pole is None:
        at_pole = r == 0.0
    cp = _parallel_curvature(psi, u, r, at_pole)
    sin = np.sin(psi)
    return (0.5 * r * (u * u - cp * cp) - 0.5 * q * sin - sigma_hat * r
            + 0.5 * p * r * r * sin + gamma * np.cos(psi))


def sphere_pressure(radius, sigma_hat, q):
    """p on the sphere line, p R² = 2 σ̂ R + q ((3.28) in general units)."""
    return (2.0 * sigma_hat * radius + q) / radius**2
