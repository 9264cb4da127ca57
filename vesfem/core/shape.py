"""The one result record every face of vesfem consumes: a stationary axisymmetric shape.

Conventions (``docs/CONVENTIONS.md``): a Shape's numbers are in R_A = 1 units (area
4π), energies in units of κ, principal curvatures positive for a sphere.  The
contour runs from the north pole (s = 0) to the south pole (s = L) with tangent
angle ψ measured from the radial direction::

    dr/ds = cos ψ,   dz/ds = −sin ψ,   C_m = dψ/ds,   C_p = sin ψ / r.

ψ = Θ − π/2 with Θ the angle of the thesis's Fig. 3.1 (eq. 3.7).  The ``*_c0``
properties give the chapter-3 values in C0 = 1 units.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vesfem.core.contour import Contour
from vesfem.core.model import Model
from vesfem.core.state import SolverState
from vesfem.core.units import Units, excess_area_of_v


@dataclass(frozen=True)
class Shape:
    """A stationary shape with its model, multipliers and diagnostics.

    ``model`` is the model at the shape's own state point in R_A = 1 units (its v and
    c0 are those of the shape).  ``sigma`` and ``pressure`` are Σ R_A²/κ and P R_A³/κ,
    the Lagrange multipliers of Φ = E + ΣA − PV (3.1); ``q`` is the multiplier that
    couples to M in the shape equations (−2 c0 for SC, Q for ΔA, −2 c0 + α(m − m0)
    for ADE).  ``state`` is how the collocation solver got there (None for shapes
    that no collocation solve produced, such as analytic test shapes).
    """

    model: Model
    branch: str
    contour: Contour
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
    symmetric: bool = False
    state: SolverState | None = field(default=None, compare=False, repr=False)

    # --- the contour ----------------------------------------------------------
    @property
    def s(self) -> np.ndarray:
        return self.contour.s

    @property
    def r(self) -> np.ndarray:
        return self.contour.r

    @property
    def z(self) -> np.ndarray:
        return self.contour.z

    @property
    def psi(self) -> np.ndarray:
        return self.contour.psi

    @property
    def c_meridional(self) -> np.ndarray:
        return self.contour.c_meridional

    @property
    def c_parallel(self) -> np.ndarray:
        return self.contour.c_parallel

    @property
    def mean_curvature(self) -> np.ndarray:
        """H = (C_m + C_p)/2 along the contour (the surface field of the same name)."""
        return 0.5 * (self.c_meridional + self.c_parallel)

    @property
    def length(self) -> float:
        return self.contour.length

    # --- the model's state ----------------------------------------------------
    @property
    def v(self) -> float:
        return self.model.v

    @property
    def c0(self) -> float:
        return self.model.c0

    @property
    def m0(self) -> float | None:
        return self.model.m0

    @property
    def alpha(self) -> float | None:
        return self.model.alpha

    @property
    def units(self) -> Units:
        """The units the solve ran in (the Shape's numbers are always R_A = 1)."""
        return Units.R_A if self.state is None else self.state.units

    @property
    def converged(self) -> bool:
        """Whether a converged solve produced this shape (a finite residual; analytic
        shapes built without a solve carry residual = nan)."""
        return math.isfinite(self.residual)

    @property
    def reduced_area_difference(self) -> float:
        """Δa = M / (4π R_A) (4.6); 1 for a sphere."""
        return self.mean_curvature_integral / (4.0 * np.pi)

    @property
    def m(self) -> float:
        """m = M / R_A = 4π Δa."""
        return self.mean_curvature_integral

    @property
    def c0_bar(self) -> float:
        """c̄0 = −q/2, the multiplier of M in c0 form: G'(m) = 2c̄0 at fixed v (4.4);
        c0 itself for SC, −q/2 of the condition M = m for ΔA (R_A = 1 units)."""
        return -0.5 * self.q

    # --- C0 = 1 units of chapter 3 ----------------------------------------------
    @property
    def sigma_c0(self) -> float | None:
        """σ = Σ/(κ C0²) (3.2); None when C0 = 0 (or c0² underflows)."""
        scale = self.c0**2
        return None if scale == 0 else self.sigma / scale

    @property
    def pressure_c0(self) -> float | None:
        """p = P/(κ C0³) (3.2); None when C0 = 0 (or c0³ underflows)."""
        scale = self.c0**3
        return None if scale == 0 else self.pressure / scale

    @property
    def excess_area(self) -> float:
        """Δ with A = 4π R_V² (1 + Δ): Δ = v^(−2/3) − 1."""
        return excess_area_of_v(self.v)

    @property
    def volume_c0(self) -> float | None:
        """V in C0 = 1 units (lengths in 1/C0): V C0³ = (4π/3) v c0³."""
        return None if self.c0 == 0 else self.volume * self.c0**3

    # --- neck ---------------------------------------------------------------------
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
            "model": self.model.name,
            "branch": self.branch,
            "units": str(self.units),
            "v": f(self.v),
            "c0": f(self.c0),
            "m0": f(self.m0),
            "alpha": f(self.alpha),
            "excess_area": f(self.excess_area),
            "energy": f(self.energy),
            "energy_over_8pi": f(self.energy / (8 * np.pi)),
            "bending_energy": f(self.bending_energy),
            "reduced_area_difference": f(self.reduced_area_difference),
            "m": f(self.m),
            "c0_bar": f(self.c0_bar),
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
            "converged": self.converged,
        }
