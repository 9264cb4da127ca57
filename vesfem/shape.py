"""The one result type every face of vesfem consumes: a solved axisymmetric shape.

Conventions (``../shared/docs/CONVENTIONS.md``): lengths in units of R_A (the
shape has area 4π), energies in units of κ, principal curvatures positive for a
sphere.  The contour runs from the north pole (s = 0) to the south pole (s = L)
with tangent angle ψ measured from the radial direction::

    dr/ds = cos ψ,   dz/ds = −sin ψ,   C_m = dψ/ds,   C_p = sin ψ / r.

ψ = Θ − π/2 with Θ the angle of the thesis's Fig. 3.1 (eq. 3.7).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Shape:
    """A converged stationary shape with its multipliers and diagnostics.

    All arrays sample the whole contour, north pole to south pole, in R_A = 1
    units.  ``sigma`` and ``pressure`` are Σ R_A²/κ and P R_A³/κ, the Lagrange
    multipliers of Φ = E + ΣA − PV (3.1); ``q`` is the multiplier that couples
    to M in the shape equations (−2 c0 for SC, Q for ΔA, −2 c0 + α(m − m0) for ADE).
    """

    model: str
    branch: str
    v: float
    c0: float
    s: np.ndarray
    r: np.ndarray
    z: np.ndarray
    psi: np.ndarray
    c_meridional: np.ndarray
    c_parallel: np.ndarray
    sigma: float
    pressure: float
    q: float
    energy: float
    bending_energy: float
    area: float
    volume: float
    mean_curvature_integral: float
    nodes: int
    residual: float
    hamiltonian_max: float
    m0: float | None = None
    alpha: float | None = None
    symmetric: bool = False
    extras: dict = field(default_factory=dict, compare=False, repr=False)

    # --- reduced quantities -------------------------------------------------
    @property
    def reduced_area_difference(self) -> float:
        """Δa = M / (4π R_A) (4.6); 1 for a sphere."""
        return self.mean_curvature_integral / (4.0 * np.pi)

    @property
    def m(self) -> float:
        """m = M / R_A = 4π Δa."""
        return self.mean_curvature_integral

    @property
    def mean_curvature(self) -> np.ndarray:
        """C_m + C_p along the contour (twice the mean curvature)."""
        return self.c_meridional + self.c_parallel

    @property
    def length(self) -> float:
        return float(self.s[-1])

    # --- C0 = 1 units of chapter 3 ------------------------------------------
    @property
    def sigma_c0(self) -> float | None:
        """σ = Σ/(κ C0²) (3.2); None when C0 = 0."""
        return None if self.c0 == 0 else self.sigma / self.c0**2

    @property
    def pressure_c0(self) -> float | None:
        """p = P/(κ C0³) (3.2); None when C0 = 0."""
        return None if self.c0 == 0 else self.pressure / self.c0**3

    @property
    def excess_area(self) -> float:
        """Δ with A = 4π R_V² (1 + Δ): Δ = v^(−2/3) − 1."""
        return self.v ** (-2.0 / 3.0) - 1.0

    @property
    def volume_c0(self) -> float | None:
        """V in C0 = 1 units (lengths in 1/C0): V C0³ = (4π/3) v c0³."""
        return None if self.c0 == 0 else self.volume * self.c0**3

    # --- neck ----------------------------------------------------------------
    @property
    def neck_index(self) -> int | None:
        """Index of the smallest interior local minimum of r, None without a neck."""
        inner = self.r[1:-1]
        is_min = (inner < self.r[:-2]) & (inner <= self.r[2:])
        if not np.any(is_min):
            return None
        return int(1 + np.flatnonzero(is_min)[np.argmin(inner[is_min])])

    @property
    def neck_radius(self) -> float | None:
        """Smallest interior local minimum of r (R_A units), None without a neck."""
        i = self.neck_index
        return None if i is None else float(self.r[i])

    @property
    def neck_radius_c0(self) -> float | None:
        a = self.neck_radius
        return None if a is None or self.c0 == 0 else a * self.c0

    def summary(self) -> dict:
        """Plain-number summary used by the CLI's ``--json``."""
        def f(x):
            return None if x is None else float(x)

        return {
            "model": self.model,
            "branch": self.branch,
            "v": f(self.v),
            "c0": f(self.c0),
            "m0": f(self.m0),
            "alpha": f(self.alpha),
            "excess_area": f(self.excess_area),
            "energy": f(self.energy),
            "energy_over_8pi": f(self.energy / (8 * np.pi)),
            "bending_energy": f(self.bending_energy),
            "reduced_area_difference": f(self.reduced_area_difference),
            "sigma": f(self.sigma),
            "pressure": f(self.pressure),
            "sigma_c0": f(self.sigma_c0),
            "pressure_c0": f(self.pressure_c0),
            "volume_c0": f(self.volume_c0),
            "area": f(self.area),
            "volume": f(self.volume),
            "mean_curvature_integral": f(self.mean_curvature_integral),
            "length": f(self.length),
            "neck_radius": f(self.neck_radius),
            "neck_radius_c0": f(self.neck_radius_c0),
            "symmetric": self.symmetric,
            "nodes": int(self.nodes),
            "residual": f(self.residual),
            "hamiltonian_max": f(self.hamiltonian_max),
            "converged": True,
        }
