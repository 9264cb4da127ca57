"""Large-volume phase boundaries of the SC model, thesis Sec. 3.5 and Table 3.1.

Curves in the (Δ, R_V) plane of Fig. 3.11, from the sphere multiplets
(:mod:`vesfem.theory.multiplets`) and the perturbative ellipse
(:mod:`vesfem.theory.perturbation`).  C0 = 1 units (``docs/CONVENTIONS.md``).

The text prints the volume condition of the σ = p vesiculation curve for n small
spheres as r1³ + r2³ = 1; n spheres of radius r2 carry volume n r2³, so it is
r1³ + n r2³ = 1 here.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from vesfem.core.errors import ParameterError, finite, finite_array, integer
from vesfem.core.units import volume_of_radius
from vesfem.theory._arrays import scalar_or_array
from vesfem.theory.multiplets import (
    max_multiplet_excess_area,
    multiplet_energies,
    multiplet_reduced_radii,
)
from vesfem.theory.perturbation import ellipse_energy
from vesfem.theory.spheres import HELFRICH_RADIUS

__all__ = [
    "helfrich_multiplet_point",
    "helfrich_vesiculation_curve",
    "necking_boundary",
    "necking_boundary_leading",
    "sphere_ellipse_boundary",
    "vesiculation_curve",
]


def helfrich_multiplet_point(n) -> tuple[float, float]:
    """Point H_n of Table 3.1, (Δ, R_V) = (n^(1/3) − 1, 2 n^(1/3)): n Helfrich spheres."""
    n = integer("n", n, 1)
    c = n ** (1.0 / 3.0)
    return c - 1.0, HELFRICH_RADIUS * c


def vesiculation_curve(excess_area, n=1) -> float:
    """σ = 1/2 vesiculation (kissing) curve R_V(Δ) = 1/r1 + 1/r2, the (N) → (S+s) boundary.

    (r1, r2) of :func:`vesfem.theory.multiplets.multiplet_reduced_radii`.  For
    n = 1 it ends at H_2 = (2^(1/3) − 1, 2^(4/3)), both spheres Helfrich spheres.
    0 < Δ <= (n+1)^(1/3) − 1.
    """
    n = integer("n", n, 1)
    d = finite("excess_area", excess_area, minimum=0.0, strict=True)
    r1, r2 = multiplet_reduced_radii(d, n)
    return 1.0 / r1 + 1.0 / r2


def helfrich_vesiculation_curve(excess_area, n=1) -> float:
    """σ = p vesiculation curve (S+d_n) ↔ (S+ns), R_V(Δ) = 2/r2.

    The n small spheres are Helfrich spheres, R2 = R_V r2 = 2, with
    r1³ + n r2³ = 1 and r1² + n r2² = 1 + Δ.  0 < Δ <= (n+1)^(1/3) − 1; the
    curve ends at H_(n+1).
    """
    n = integer("n", n, 1)
    d = finite("excess_area", excess_area, minimum=0.0, strict=True)
    _, r2 = multiplet_reduced_radii(d, n)
    return HELFRICH_RADIUS / r2


def sphere_ellipse_boundary(n=1) -> float:
    """(S+ns)/(E+ns) boundary Δ = (n+1)^(1/3) − 1, independent of volume.

    The small spheres have grown to the radius of the large one; the
    multiplet reaches the sphere parabola (3.30).
    """
    return max_multiplet_excess_area(n)


def necking_boundary_leading(R_V):
    """Leading large-volume necking boundary (E) → (N), Δ1 = 1/R_V² + O(1/R_V³)."""
    r = finite_array("R_V", R_V, minimum=0.0, strict=True)
    return scalar_or_array(1.0 / r**2)


def necking_boundary(R_V, order=2) -> float:
    """(E) → (N) boundary: the smallest Δ where the ellipse energy equals that of S+s.

    The thesis approximates the necked-shape energy by the S+s multiplet energy
    and equates it with (3.40) + (D.39) (``order`` as in
    :func:`vesfem.theory.perturbation.ellipse_energy`).  The first sign change on
    a geometric grid of 600 points in (0, 2^(1/3) − 1] is refined by Brent's
    method.  Expanding both energies in 1/R_V at Δ = c/R_V² gives
    Δ1 = 1/R_V² + (4/3)/R_V³ + O(1/R_V⁴) (the thesis states 1/R_V² + O(1/R_V³);
    the 4/3 is derived here and checked numerically).  Raises ParameterError if
    the curves do not cross (small R_V, where the perturbative ellipse fails).
    """
    r = finite("R_V", R_V, minimum=0.0, strict=True)
    volume = volume_of_radius(r)

    def gap(d):
        return ellipse_energy(r, d, order) - multiplet_energies(volume, d, 1)

    # geometric grid: the crossing sits near 1/R_V² for large R_V
    grid = np.geomspace(min(1e-2 / r**2, 1e-6), max_multiplet_excess_area(1), 600)
    vals = gap(grid)
    change = np.flatnonzero(vals[:-1] * vals[1:] <= 0.0)
    if change.size == 0:
        raise ParameterError(f"R_V = {R_V!r}: the ellipse and S+s energy curves do not cross "
                             "for 0 < Δ <= 2^(1/3) - 1")
    i = change[0]
    return float(brentq(gap, grid[i], grid[i + 1], xtol=1e-15))
