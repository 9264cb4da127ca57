"""The 1D arclength mesh of a shape's contour, as a meshio.Mesh of line cells.

Conventions: ``docs/CONVENTIONS.md`` (R_A = 1 units).  The mesh lies in the φ = 0
meridian of the revolved surface: a node (r, z) is the 3D point ``(r, 0, z)``, so the
contour overlays :func:`vesfem.io.surface.revolve`'s surface.
"""
from __future__ import annotations

import meshio
import numpy as np

from vesfem.core.shape import Shape

__all__ = ["contour_mesh", "POINT_FIELDS", "SCALAR_FIELDS"]

# point data of a contour mesh
POINT_FIELDS = ("s", "r", "z", "psi", "C_m", "C_p")
# the Shape's numeric scalars a contour mesh carries (enough to seed a solve)
SCALAR_FIELDS = (
    "v", "c0", "sigma", "pressure", "q", "energy", "bending_energy", "area",
    "volume", "mean_curvature_integral", "m0", "alpha",
)


def contour_mesh(shape: Shape) -> meshio.Mesh:
    """The shape's contour nodes joined by "line" cells.

    Point data: :data:`POINT_FIELDS` (s, r, z, psi, C_m, C_p).  Field data: the
    Shape's :data:`SCALAR_FIELDS` that are not None, each a length-1 array.
    """
    n = len(shape.s)
    pts = np.column_stack([shape.r, np.zeros(n), shape.z]).astype(float)
    lines = np.column_stack([np.arange(n - 1), np.arange(1, n)])
    pdata = {
        "s": np.asarray(shape.s, float),
        "r": np.asarray(shape.r, float),
        "z": np.asarray(shape.z, float),
        "psi": np.asarray(shape.psi, float),
        "C_m": np.asarray(shape.c_meridional, float),
        "C_p": np.asarray(shape.c_parallel, float),
    }
    fdata = {}
    for name in SCALAR_FIELDS:
        val = getattr(shape, name, None)
        if val is not None:
            fdata[name] = np.array([float(val)])
    return meshio.Mesh(pts, [("line", lines)], point_data=pdata, field_data=fdata)
