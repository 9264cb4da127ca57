"""Analytic initial guesses for :func:`vesfem.fem.newton.fem_solve`: the unit sphere and
spheroids of given reduced volume, as SC :class:`~vesfem.core.shape.Shape` records.

The contours are the solver's (:mod:`vesfem.solver.guesses`); the multipliers are
rough, by default on the sphere line (3.28), P = 2Σ + c0² − 2c0 in R_A = 1 units
(``docs/CONVENTIONS.md``): Newton fixes them.
"""
from __future__ import annotations

import numpy as np

from vesfem.core.contour import Contour, integrals
from vesfem.core.errors import ParameterError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.solver.guesses import spheroid, spheroid_with_volume
from vesfem.theory.spheres import sphere_line_pressure

__all__ = ["sphere_shape", "spheroid_shape"]


def _guess(contour: Contour, model: Model, sigma: float, pressure: float | None,
           branch: str) -> Shape:
    if pressure is None:
        pressure = sphere_line_pressure(1.0, model.sigma_hat(sigma), model.q_fixed)
    ii = integrals(contour)
    G, M, A = ii["bending"], ii["mean_curvature_integral"], ii["area"]
    return Shape(model=model, branch=branch, contour=contour, sigma=float(sigma),
                 pressure=float(pressure), q=model.q_fixed, energy=model.energy(G, M, A),
                 bending_energy=float(G), area=float(A), volume=float(ii["volume"]),
                 mean_curvature_integral=float(M), nodes=len(contour.s), residual=np.nan,
                 hamiltonian_max=np.nan, symmetric=True)


def sphere_shape(sigma: float = 0.0, c0: float = 0.0, pressure: float | None = None,
                 n: int = 401) -> Shape:
    """The unit sphere (R = R_A = 1), by default with P on its sphere line (3.28)."""
    return _guess(spheroid(1.0, n), Model("sc", v=1.0, c0=c0), sigma, pressure, "S")


def spheroid_shape(v: float, kind: str = "prolate", c0: float = 0.0, sigma: float = 0.0,
                   pressure: float | None = None, n: int = 401) -> Shape:
    """Spheroid of reduced volume v and area 4π, ``kind`` "prolate" (polar axis
    longer) or "oblate"; by default with P on the unit sphere's line (3.28)."""
    if kind not in ("prolate", "oblate"):
        raise ParameterError(f"kind must be 'prolate' or 'oblate', got {kind!r}")
    model = Model("sc", v=v, c0=c0)
    contour = spheroid_with_volume(model.v, prolate=kind == "prolate", n=n)
    return _guess(contour, model, sigma, pressure, kind)
