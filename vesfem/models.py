"""Curvature models (SC, ΔA, ADE), their parameters and the two unit systems.

Reduced variables follow ``CONVENTIONS.md``: lengths in units of R_A
(A = 4π), v = V / (4π/3), c0 = C0 R_A, m = M / R_A, m0 = ΔA0 / (2 D R_A),
α = κ̄/κ.  Chapter 3 of the thesis uses lengths in units of 1/C0 with a state
(V, Δ); :func:`from_chapter3` converts it (footnote 3 of ch. 4):
c0 = R_V (1 + Δ)^½ and v = (1 + Δ)^(−3/2).

All three models lead to the same shape equations with a multiplier q coupled
to M (equations.py): SC fixes q = −2 c0; ΔA fixes M = m and leaves q free;
ADE has q = −2 c0 + α (m − m0), the derivative of (4.14) with respect to m.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

MODELS = ("sc", "da", "ade")


class ParameterError(ValueError):
    """A parameter outside its allowed range; the message names both."""


def _finite(name: str, value: float) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite, got {value}")
    return value


@dataclass(frozen=True)
class Model:
    """A model and its reduced parameters at one state point (R_A = 1 units).

    ``m`` is the prescribed reduced area difference M/R_A (ΔA model only),
    ``m0`` and ``alpha`` are the ADE parameters of (4.14).
    """

    name: str
    v: float
    c0: float = 0.0
    m: float | None = None
    m0: float | None = None
    alpha: float | None = None

    def __post_init__(self):
        if self.name not in MODELS:
            raise ParameterError(f"model must be one of {', '.join(MODELS)}, got {self.name!r}")
        v = _finite("v", self.v)
        if not 0.0 < v <= 1.0:
            raise ParameterError(f"v (reduced volume) must lie in (0, 1], got {v}")
        _finite("c0", self.c0)
        if self.name == "da":
            if self.m is None:
                raise ParameterError("the ΔA model needs m (reduced area difference M/R_A)")
            _finite("m", self.m)
            if self.c0 != 0.0:
                raise ParameterError("the ΔA model has no spontaneous curvature: c0 must be 0")
        if self.name == "ade":
            if self.m0 is None or self.alpha is None:
                raise ParameterError("the ADE model needs m0 and alpha")
            _finite("m0", self.m0)
            if not _finite("alpha", self.alpha) > 0.0:
                raise ParameterError(f"alpha must be > 0, got {self.alpha}")

    @property
    def q_fixed(self) -> float | None:
        """The M-multiplier q when the model fixes it (SC), else None."""
        return -2.0 * self.c0 if self.name == "sc" else None

    @property
    def area(self) -> float:
        return 4.0 * math.pi

    @property
    def volume(self) -> float:
        return 4.0 * math.pi * self.v / 3.0

    def sigma_from_hat(self, sigma_hat: float) -> float:
        """Σ R_A²/κ from the shape-equation tension σ̂ = σ + c0²/2."""
        return sigma_hat - 0.5 * self.c0**2

    def sigma_hat(self, sigma: float) -> float:
        return sigma + 0.5 * self.c0**2

    def q_condition(self, q: float, mean_curvature_integral: float) -> float:
        """Residual of the model's condition on q (ΔA: M = m; ADE: (4.14))."""
        if self.name == "da":
            return mean_curvature_integral - self.m
        if self.name == "ade":
            return q + 2.0 * self.c0 - self.alpha * (mean_curvature_integral - self.m0)
        raise AssertionError("SC fixes q")

    def energy(self, bending: float, mean_curvature_integral: float, area: float) -> float:
        """The model energy: E (2.29), G (2.30) or W (4.14), in κ units."""
        if self.name == "da":
            return bending
        e = bending - 2.0 * self.c0 * mean_curvature_integral + 0.5 * self.c0**2 * area
        if self.name == "ade":
            e += 0.5 * self.alpha * (mean_curvature_integral - self.m0) ** 2
        return e


def from_chapter3(volume: float, excess_area: float) -> tuple[float, float]:
    """(V, Δ) in C0 = 1 units → (v, c0) in R_A = 1 units."""
    volume = _finite("volume", volume)
    excess_area = _finite("excess_area", excess_area)
    if volume <= 0.0:
        raise ParameterError(f"volume must be > 0 (C0 = 1 units), got {volume}")
    if excess_area < 0.0:
        raise ParameterError(f"excess_area Δ must be >= 0, got {excess_area}")
    radius_v = (3.0 * volume / (4.0 * math.pi)) ** (1.0 / 3.0)
    return (1.0 + excess_area) ** -1.5, radius_v * math.sqrt(1.0 + excess_area)


def to_chapter3(v: float, c0: float) -> tuple[float, float]:
    """(v, c0) → (V, Δ) in C0 = 1 units (needs c0 > 0)."""
    if c0 <= 0.0:
        raise ParameterError(f"c0 must be > 0 to use C0 = 1 units, got {c0}")
    return 4.0 * math.pi * v * c0**3 / 3.0, v ** (-2.0 / 3.0) - 1.0
