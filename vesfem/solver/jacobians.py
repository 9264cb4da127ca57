"""Analytic Jacobians of the shape equations and of the collocation boundary conditions.

The rates are those of :func:`vesfem.solver.equations.core_rates` (per unit arclength),

    ψ' = (J − D)/2,
    J' = F = γ sin ψ / r − (p/2) r cos ψ,
    γ' = −½ D J + (q/4)(J − D) + σ̂ − p r sin ψ,
    r' = cos ψ,
    D' = −2 cos ψ D / r − F,

and the running integrals of :func:`~vesfem.solver.equations.integral_rates`,
z' = −sin ψ, A' = 2π r, V' = π r² sin ψ, M' = π(½ r (J − D) + sin ψ), G' = π r J².

At the pole (t = 0) ``core_rates`` replaces D/r and γ sin ψ / r by their regular limit 0,
so there the rates no longer depend on D and γ through these quotients: every 1/r of the
derivatives below is taken as 0 at t = 0, which is the exact derivative of the rates as
evaluated (and what a finite difference of them gives).  The equations are linear in
σ̂, p and q, so their columns are exact for any step.

The boundary-condition side needs two scalar gradients: the companion-sphere radius
R(σ̂, p, q), the chosen root of p R² − 2σ̂ R − q = 0 (3.28), and the model's condition
on q (:meth:`vesfem.core.model.Model.q_condition`).
"""
from __future__ import annotations

import numpy as np

from vesfem.core.model import Model
from vesfem.core.state import AREA, BENDING, MEANCURV, VOLUME, Z
from vesfem.core.units import FOUR_PI
from vesfem.solver.equations import inverse_radius


def core_jacobian(t, psi, j, gamma, r, d, p, q, out=None, columns=None):
    """∂(ψ', J', γ', r', D')/∂(ψ, J, γ, r, D) and ∂/∂(σ̂, p, q) of the same rates.

    Returns ``(out, columns)`` of shapes (5, 5) + psi.shape and (5, 3) + psi.shape;
    given, they must be zeroed (views into the caller's Jacobian, to save copies).
    ``t`` broadcasts against ``psi``.
    """
    sin, cos = np.sin(psi), np.cos(psi)
    inv_r = inverse_radius(t, r)
    shape = np.broadcast(psi, t).shape
    dy = np.zeros((5, 5) + shape) if out is None else out
    dc = np.zeros((5, 3) + shape) if columns is None else columns
    # F = γ sin ψ / r − (p/2) r cos ψ
    f_psi = gamma * cos * inv_r + 0.5 * p * r * sin
    f_gamma = sin * inv_r
    f_r = -gamma * sin * inv_r * inv_r - 0.5 * p * cos
    dy[0, 1], dy[0, 4] = 0.5, -0.5
    dy[1, 0], dy[1, 2], dy[1, 3] = f_psi, f_gamma, f_r
    dy[2, 0] = -p * r * cos
    dy[2, 1] = -0.5 * d + 0.25 * q
    dy[2, 3] = -p * sin
    dy[2, 4] = -0.5 * j - 0.25 * q
    dy[3, 0] = -sin
    d_over_r = d * inv_r
    dy[4, 0] = 2.0 * sin * d_over_r - f_psi
    dy[4, 2] = -f_gamma
    dy[4, 3] = 2.0 * cos * d_over_r * inv_r - f_r
    dy[4, 4] = -2.0 * cos * inv_r
    dc[2, 0] = 1.0                        # σ̂
    dc[1, 1] = -0.5 * r * cos             # p
    dc[2, 1] = -r * sin
    dc[4, 1] = -dc[1, 1]
    dc[2, 2] = 0.25 * (j - d)             # q
    return dy, dc


def integral_jacobian(row: int, psi, j, r, d, out=None) -> np.ndarray:
    """∂(rate of the running integral ``row``)/∂(ψ, J, γ, r, D), shape (5,) + psi.shape
    (``out``, if given, must be zeroed)."""
    out = np.zeros((5,) + np.shape(psi)) if out is None else out
    if row == Z:
        out[0] = -np.cos(psi)
    elif row == AREA:
        out[3] = 2.0 * np.pi
    elif row == VOLUME:
        out[0] = np.pi * r * r * np.cos(psi)
        out[3] = 2.0 * np.pi * r * np.sin(psi)
    elif row == MEANCURV:
        out[0] = np.pi * np.cos(psi)
        out[1] = 0.5 * np.pi * r
        out[3] = 0.5 * np.pi * (j - d)
        out[4] = -0.5 * np.pi * r
    elif row == BENDING:
        out[1] = 2.0 * np.pi * r * j
        out[3] = np.pi * j * j
    else:
        raise ValueError(f"row {row} is not a running integral")
    return out


def companion_radius_gradient(sigma_hat: float, p: float, q: float, root: int) -> np.ndarray:
    """∂R/∂(σ̂, p, q) of R = (σ̂ + root √(σ̂² + p q))/p (3.28); the √ term is held at 0
    where σ̂² + p q ≤ 0, as :meth:`~vesfem.core.state.Ensemble.companion_radius` does."""
    disc = sigma_hat * sigma_hat + p * q
    radius = (sigma_hat + root * np.sqrt(max(disc, 0.0))) / p
    if disc > 0.0:
        w = root / np.sqrt(disc)
        return np.array([(1.0 + w * sigma_hat) / p, (0.5 * w * q - radius) / p, 0.5 * w])
    return np.array([1.0 / p, -radius / p, 0.0])


def q_condition_gradient(model: Model, q: float, mint: float,
                         area: float | None) -> tuple[float, float, float]:
    """∂/∂(q, M, A) of :meth:`Model.q_condition` (ΔA: M − m; ADE:
    q + 2 c0 − 4π α (M − m0)/A)."""
    if model.name == "da":
        return 0.0, 1.0, 0.0
    if model.name == "ade":
        k = FOUR_PI * model.alpha / area
        return 1.0, -k, k * (mint - model.m0) / area
    raise AssertionError("SC fixes q")
