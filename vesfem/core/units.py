"""The two unit systems of vesfem and every conversion between them.

``Units.R_A``: lengths in units of R_A = (A/4π)^½, so the area is 4π (chapter 4 of the
thesis).  The state is the reduced volume v = V/(4π/3) and the reduced spontaneous
curvature c0 = C0 R_A; σ = Σ R_A²/κ, p = P R_A³/κ, m = M/R_A.

``Units.C0``: lengths in units of 1/C0 (chapter 3, C0 > 0).  The state is the
volume V and the excess area Δ with A = 4π R_V² (1 + Δ), V = 4π R_V³/3;
σ = Σ/(κ C0²), p = P/(κ C0³).

R_A measured in units of 1/C0 is c0, so the two are related by (footnote 3 of ch. 4)
c0 = R_V (1 + Δ)^½ and v = (1 + Δ)^(−3/2).  A quantity of length dimension k
(k = 1 for M, −1 for q, −2 for σ, −3 for p) is multiplied by ``length**k`` when
it goes from R_A = 1 to units in which R_A has the length ``length``.
"""
from __future__ import annotations

import math
from enum import Enum

from vesfem.core.errors import ParameterError, finite

FOUR_PI = 4.0 * math.pi


class Units(Enum):
    """The length unit of a solve or a result: R_A (area 4π) or 1/C0."""

    R_A = "R_A = 1"
    C0 = "C0 = 1"

    def __str__(self) -> str:
        return self.value


def radius_of_volume(volume: float) -> float:
    """R_V with V = 4π R_V³/3."""
    return (3.0 * volume / FOUR_PI) ** (1.0 / 3.0)


def volume_of_radius(radius_v: float) -> float:
    """V = 4π R_V³/3."""
    return FOUR_PI * radius_v**3 / 3.0


def area_of(volume: float, excess_area: float) -> float:
    """A = 4π R_V² (1 + Δ) (C0 = 1 units)."""
    return FOUR_PI * radius_of_volume(volume) ** 2 * (1.0 + excess_area)


def excess_area_of(volume, area):
    """Δ = A / (4π R_V²) − 1 (C0 = 1 units): a float, or an array for array arguments."""
    delta = area / (FOUR_PI * radius_of_volume(volume) ** 2) - 1.0
    return float(delta) if getattr(delta, "ndim", 0) == 0 else delta


def excess_area_of_v(v: float) -> float:
    """Δ = v^(−2/3) − 1: the excess area depends on the reduced volume only."""
    return v ** (-2.0 / 3.0) - 1.0


def from_chapter3(volume: float, excess_area: float) -> tuple[float, float]:
    """(V, Δ) in C0 = 1 units → (v, c0) in R_A = 1 units."""
    volume = finite("volume", volume)
    excess_area = finite("excess_area", excess_area)
    if volume <= 0.0:
        raise ParameterError(f"volume must be > 0 (C0 = 1 units), got {volume}")
    if excess_area < 0.0:
        raise ParameterError(f"excess_area Δ must be >= 0, got {excess_area}")
    return (1.0 + excess_area) ** -1.5, radius_of_volume(volume) * math.sqrt(1.0 + excess_area)


def to_chapter3(v: float, c0: float) -> tuple[float, float]:
    """(v, c0) in R_A = 1 units → (V, Δ) in C0 = 1 units (needs c0 > 0)."""
    if not c0 > 0.0:
        raise ParameterError(f"c0 must be > 0 to use C0 = 1 units, got {c0}")
    return FOUR_PI * v * c0**3 / 3.0, excess_area_of_v(v)


def convert(value: float | None, dimension: int, length: float) -> float | None:
    """A quantity of length dimension ``dimension`` from R_A = 1 units into units where
    R_A has length ``length`` (None stays None)."""
    return None if value is None else value * length**dimension
