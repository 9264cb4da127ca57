"""Contour and surface mesh files, read and written with meshio.

Conventions: ``docs/CONVENTIONS.md`` (R_A = 1 units).  Contours
(:mod:`vesfem.io.contour_mesh`) go to :data:`CONTOUR_FORMATS`, revolved surfaces
(:mod:`vesfem.io.surface`) to :data:`SURFACE_FORMATS`; the extension picks the format.
Every read failure is a ValueError (or FileNotFoundError) naming the file.
"""
from __future__ import annotations

import contextlib
import io
import os

import meshio
import numpy as np

from vesfem.core.budget import BudgetExceeded
from vesfem.core.contour import Contour
from vesfem.core.shape import Shape
from vesfem.io.contour_mesh import POINT_FIELDS, SCALAR_FIELDS, contour_mesh
from vesfem.io.surface import Surface, revolve

__all__ = [
    "write_contour",
    "read_contour",
    "write_surface",
    "read_surface",
    "CONTOUR_FORMATS",
    "SURFACE_FORMATS",
]

CONTOUR_FORMATS = (".vtu", ".xdmf", ".vtk")
SURFACE_FORMATS = (".vtu", ".xdmf", ".ply", ".stl", ".obj")

# prefix of the constant point-data arrays that carry a contour's scalars
_SCALAR_PREFIX = "scalar:"


def _ext(path) -> str:
    return os.path.splitext(os.fspath(path))[1].lower()


def _check_ext(path, formats, what: str) -> str:
    ext = _ext(path)
    if ext not in formats:
        raise ValueError(f"unsupported {what} format {ext!r} for {os.fspath(path)!r}; "
                         f"use one of {', '.join(formats)}")
    return ext


def _safe_read(path) -> meshio.Mesh:
    """meshio.read, turning every failure (it may even sys.exit) into ValueError; what
    meshio prints meanwhile (often the only reason given) goes into the message."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such mesh file: {path!r}")
    if _ext(path) == ".ply":
        # meshio's PLY reader loops forever on a header without "end_header"
        with open(path, "rb") as f:
            head = f.read(1 << 16)
        if not head.startswith(b"ply") or b"end_header" not in head:
            raise ValueError(
                f"could not read mesh file {path!r}: not a PLY file or truncated header")
    chatter = io.StringIO()
    try:
        # np.errstate: meshio's STL binary/ASCII sniffing overflows a uint32 on ASCII files
        with np.errstate(over="ignore"), contextlib.redirect_stdout(chatter), \
                contextlib.redirect_stderr(chatter):
            return meshio.read(path)
    except BaseException as exc:  # noqa: BLE001 - meshio may raise SystemExit
        if isinstance(exc, (KeyboardInterrupt, BudgetExceeded)):   # not the file's fault
            raise
        said = " ".join(chatter.getvalue().split())
        raise ValueError(f"could not read mesh file {path!r}: {type(exc).__name__}: {exc}"
                         + (f" ({said})" if said else "")) from None


# --------------------------------------------------------------------------
# contours
# --------------------------------------------------------------------------
def write_contour(shape: Shape, path) -> None:
    """Write the contour mesh: .vtu, .xdmf (arrays in a sibling .h5) or legacy .vtk.

    Point data s, r, z, psi, C_m, C_p, and the Shape's numeric scalars as constant
    arrays "scalar:<name>" (meshio writes no field data to these formats).
    """
    _check_ext(path, CONTOUR_FORMATS, "contour")
    mesh = contour_mesh(shape)
    n = len(mesh.points)
    for k, v in mesh.field_data.items():
        mesh.point_data[_SCALAR_PREFIX + k] = np.full(n, float(v[0]))
    mesh.field_data = {}
    meshio.write(os.fspath(path), mesh)


def read_contour(path) -> tuple[Contour, dict]:
    """Read a contour written by :func:`write_contour` (R_A = 1 units).

    Returns the :class:`vesfem.core.contour.Contour` and a dict of the Shape's
    numeric scalars the file carried (v, c0, sigma, pressure, …): enough to seed a solve.
    """
    mesh = _safe_read(path)
    missing = [k for k in POINT_FIELDS if k not in mesh.point_data]
    if missing:
        raise ValueError(
            f"{os.fspath(path)!r} is not a vesfem contour: missing point data {missing}")
    pd = {k: np.asarray(v, float).reshape(-1) for k, v in mesh.point_data.items()}
    order = np.argsort(pd["s"], kind="stable")
    scalars = {}
    for k, v in mesh.field_data.items():
        v = np.asarray(v).reshape(-1)
        if k in SCALAR_FIELDS and v.size:
            scalars[k] = float(v[0])
    for k, v in pd.items():
        if k.startswith(_SCALAR_PREFIX):
            scalars[k[len(_SCALAR_PREFIX):]] = float(v[0])
    contour = Contour(s=pd["s"][order], r=pd["r"][order], z=pd["z"][order],
                      psi=pd["psi"][order], c_meridional=pd["C_m"][order],
                      c_parallel=pd["C_p"][order])
    return contour, scalars


# --------------------------------------------------------------------------
# surfaces
# --------------------------------------------------------------------------
def write_surface(shape: Shape | Surface, path, n_azimuth: int | None = None, **kwargs) -> None:
    """Write a Surface, or the one :func:`~vesfem.io.surface.revolve` makes of a Shape.

    .vtu, .xdmf and .ply keep the point data; .stl (ASCII, full double precision)
    and .obj keep the geometry only.  ``n_azimuth`` and ``kwargs`` go to revolve.
    """
    ext = _check_ext(path, SURFACE_FORMATS, "surface")
    surf = shape if isinstance(shape, Surface) else revolve(shape, n_azimuth, **kwargs)
    mesh = surf.to_meshio()
    if ext in (".stl", ".obj"):
        mesh.point_data = {}
    if ext == ".ply":  # PLY has no 64-bit integers
        mesh = meshio.Mesh(mesh.points, [("triangle", surf.triangles.astype(np.int32))],
                           point_data=mesh.point_data)
    if ext == ".stl":
        meshio.write(os.fspath(path), mesh, file_format="stl", binary=False)
    else:
        meshio.write(os.fspath(path), mesh)


def read_surface(path) -> Surface:
    """Read a triangle surface (any of :data:`SURFACE_FORMATS`) into a Surface.

    STL stores facets, not shared vertices: meshio merges identical coordinates,
    so the vertex order differs from the written mesh.
    """
    mesh = _safe_read(path)
    tris = [cb.data for cb in mesh.cells if cb.type == "triangle"]
    if not tris:
        raise ValueError(f"{os.fspath(path)!r} holds no triangle cells")
    pdata = {k: np.asarray(v) for k, v in mesh.point_data.items()}
    pts = np.asarray(mesh.points, float)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    return Surface(pts, np.concatenate(tris).astype(np.int64), pdata)
