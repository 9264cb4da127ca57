"""Meshes of a solved shape: the 1D arclength contour and the revolved 3D surface.

Conventions (``../shared/docs/CONVENTIONS.md``): lengths in R_A = 1 units,
principal curvatures positive for a sphere.  The revolution axis is the 3D
``z`` axis; a contour point (r, z) at azimuth φ is the 3D point
``(r cos φ, r sin φ, z)``.  The 1D contour mesh lies in the φ = 0 meridian,
i.e. its points are padded to 3D as ``(r, 0, z)``, so it overlays the surface.

Only numpy and meshio are imported here (no pyvista / vtk).

Surface point data (all per vertex):

* ``mean_curvature``: H = (C_m + C_p)/2.  NB: ``Shape.mean_curvature`` is
  C_m + C_p (twice H); the surface field is the textbook H.
* ``c_meridional``, ``c_parallel``: C_m = dψ/ds and C_p = sin ψ / r.
* ``bending_energy_density``: ½(C_m + C_p − c0)², the SC integrand of (2.29)
  in units of κ / R_A²  (for ΔA shapes c0 = 0 gives the integrand of (2.30)).
* ``s``: arclength of the vertex's ring from the north pole.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import meshio
import numpy as np

from vesfem.core.contour import Contour
from vesfem.core.shape import Shape

__all__ = [
    "Surface",
    "contour_mesh",
    "write_contour",
    "read_contour",
    "resample_contour",
    "revolve",
    "surface_mesh",
    "write_surface",
    "read_surface",
    "CONTOUR_FORMATS",
    "SURFACE_FORMATS",
]

CONTOUR_FORMATS = (".vtu", ".xdmf", ".vtk")
SURFACE_FORMATS = (".vtu", ".xdmf", ".ply", ".stl", ".obj")

_CONTOUR_FIELDS = ("s", "r", "z", "psi", "C_m", "C_p")
# Scalars of the Shape stored as field data of a contour file (so that a solve
# can be seeded with the multipliers too); only numeric ones.
_SCALAR_FIELDS = (
    "v", "c0", "sigma", "pressure", "q", "energy", "bending_energy", "area",
    "volume", "mean_curvature_integral", "m0", "alpha",
)

# default mesh-quality parameters of :func:`revolve`
DEFAULT_MAX_ANGLE = 0.035  # rad: max turn of the normal across one edge
DEFAULT_MAX_EDGE = 0.1     # R_A units: longest meridional edge
DEFAULT_N_MIN = 6          # azimuthal points on the smallest rings (pole fan)
DEFAULT_N_MAX = 1 << 15    # sanity cap on points per ring
DEFAULT_GRADING = 0.3      # max |dh/ds| of the meridional spacing h(s)


# --------------------------------------------------------------------------
# contour
# --------------------------------------------------------------------------
def _ext(path) -> str:
    return os.path.splitext(os.fspath(path))[1].lower()


def _safe_read(path) -> meshio.Mesh:
    """meshio.read, turning every failure (it may even sys.exit) into ValueError."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such mesh file: {path!r}")
    if _ext(path) == ".ply":
        # meshio's PLY reader loops forever on a header without "end_header"
        with open(path, "rb") as f:
            head = f.read(1 << 16)
        if not head.startswith(b"ply") or b"end_header" not in head:
            raise ValueError(f"could not read mesh file {path!r}: not a PLY file or truncated header")
    try:
        # np.errstate: meshio's STL binary/ASCII sniffing overflows a uint32 on ASCII files
        with np.errstate(over="ignore"):
            return meshio.read(path)
    except BaseException as exc:  # noqa: BLE001 - meshio may raise SystemExit
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise ValueError(f"could not read mesh file {path!r}: {type(exc).__name__}: {exc}") from None


def contour_mesh(shape: Shape) -> meshio.Mesh:
    """The shape's 1D arclength mesh as a meshio.Mesh of "line" cells.

    Points are the contour nodes padded to 3D as (r, 0, z) (the φ = 0
    meridian of the revolved surface).  Point data: s, r, z, psi, C_m, C_p.
    Field data: the Shape's numeric scalars (each a length-1 array).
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
    for name in _SCALAR_FIELDS:
        val = getattr(shape, name, None)
        if val is not None:
            fdata[name] = np.array([float(val)])
    return meshio.Mesh(pts, [("line", lines)], point_data=pdata, field_data=fdata)


def write_contour(shape: Shape, path) -> None:
    """Write the contour mesh (.vtu, .xdmf or legacy .vtk, chosen by extension).

    Point data s, r, z, psi, C_m, C_p plus the Shape's numeric scalars as
    constant arrays "scalar:<name>".  .xdmf writes its arrays to a sibling .h5.
    """
    ext = _ext(path)
    if ext not in CONTOUR_FORMATS:
        raise ValueError(
            f"unsupported contour format {ext!r} for {os.fspath(path)!r}; "
            f"use one of {', '.join(CONTOUR_FORMATS)}")
    mesh = contour_mesh(shape)
    if mesh.field_data:
        # meshio writes no field data to .vtu/.vtk/.xdmf: store the scalars as
        # constant point-data arrays named "scalar:<name>" instead
        n = len(mesh.points)
        for k, v in mesh.field_data.items():
            mesh.point_data["scalar:" + k] = np.full(n, float(v[0]))
        mesh.field_data = {}
    meshio.write(os.fspath(path), mesh)


def read_contour(path) -> tuple[Contour, dict]:
    """Read a contour written by :func:`write_contour` back (R_A = 1 units).

    Returns the :class:`vesfem.core.contour.Contour` and the Shape's numeric scalars
    (v, c0, sigma, pressure, …) that the file carried, enough to seed a solve.
    """
    mesh = _safe_read(path)
    missing = [k for k in _CONTOUR_FIELDS if k not in mesh.point_data]
    if missing:
        raise ValueError(f"{os.fspath(path)!r} is not a vesfem contour: missing point data {missing}")
    pd = {k: np.asarray(v, float).reshape(-1) for k, v in mesh.point_data.items()}
    order = np.argsort(pd["s"], kind="stable")
    scalars = {}
    for k, v in mesh.field_data.items():
        v = np.asarray(v).reshape(-1)
        if k in _SCALAR_FIELDS and v.size:
            scalars[k] = float(v[0])
    for k, v in pd.items():
        if k.startswith("scalar:"):
            scalars[k[len("scalar:"):]] = float(v[0])
    contour = Contour(s=pd["s"][order], r=pd["r"][order], z=pd["z"][order],
                      psi=pd["psi"][order], c_meridional=pd["C_m"][order],
                      c_parallel=pd["C_p"][order])
    return contour, scalars


# --------------------------------------------------------------------------
# resampling the contour (cubic Hermite in s, using dr/ds = cos ψ, dz/ds = −sin ψ)
# --------------------------------------------------------------------------
def _hermite(s0, s1, y0, y1, d0, d1, s):
    h = s1 - s0
    t = (s - s0) / h
    t2, t3 = t * t, t * t * t
    return ((2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * h * d0
            + (-2 * t3 + 3 * t2) * y1 + (t3 - t2) * h * d1)


def _hermite5(s0, s1, y0, y1, d0, d1, e0, e1, s):
    """Quintic Hermite interpolant from values, first and second derivatives."""
    h = s1 - s0
    t = (s - s0) / h
    t2, t3, t4, t5 = t * t, t ** 3, t ** 4, t ** 5
    return ((1 - 10 * t3 + 15 * t4 - 6 * t5) * y0 + (t - 6 * t3 + 8 * t4 - 3 * t5) * h * d0
            + 0.5 * (t2 - 3 * t3 + 3 * t4 - t5) * h * h * e0
            + (10 * t3 - 15 * t4 + 6 * t5) * y1 + (-4 * t3 + 7 * t4 - 3 * t5) * h * d1
            + 0.5 * (t3 - 2 * t4 + t5) * h * h * e1)


def _interp_contour(shape: Shape, s_new: np.ndarray) -> dict:
    """Evaluate the contour at arclengths s_new.

    r and z are quintic Hermite interpolants from the arclength form of the
    shape (thesis (3.8)-(3.9) with ψ = Θ − π/2): r' = cos ψ, z' = −sin ψ,
    r'' = −C_m sin ψ, z'' = −C_m cos ψ, so positions are O(h⁶) accurate;
    ψ is cubic Hermite (ψ' = C_m); C_m and C_p are interpolated linearly.
    """
    s = np.asarray(shape.s, float)
    r = np.asarray(shape.r, float)
    z = np.asarray(shape.z, float)
    psi = np.asarray(shape.psi, float)
    cm = np.asarray(shape.c_meridional, float)
    cp = np.asarray(shape.c_parallel, float)
    i = np.clip(np.searchsorted(s, s_new, side="right") - 1, 0, len(s) - 2)
    s0, s1 = s[i], s[i + 1]
    out = {
        "r": _hermite5(s0, s1, r[i], r[i + 1], np.cos(psi[i]), np.cos(psi[i + 1]),
                       -cm[i] * np.sin(psi[i]), -cm[i + 1] * np.sin(psi[i + 1]), s_new),
        "z": _hermite5(s0, s1, z[i], z[i + 1], -np.sin(psi[i]), -np.sin(psi[i + 1]),
                       -cm[i] * np.cos(psi[i]), -cm[i + 1] * np.cos(psi[i + 1]), s_new),
        "psi": _hermite(s0, s1, psi[i], psi[i + 1], cm[i], cm[i + 1], s_new),
    }
    w = (s_new - s0) / (s1 - s0)
    out["C_m"] = (1 - w) * cm[i] + w * cm[i + 1]
    out["C_p"] = (1 - w) * cp[i] + w * cp[i + 1]
    # keep nodes that coincide with input nodes exact
    hit = s_new == s0
    for k, arr in (("r", r), ("z", z), ("psi", psi), ("C_m", cm), ("C_p", cp)):
        out[k] = np.where(hit, arr[i], out[k])
    hit1 = s_new == s1
    for k, arr in (("r", r), ("z", z), ("psi", psi), ("C_m", cm), ("C_p", cp)):
        out[k] = np.where(hit1, arr[i + 1], out[k])
    out["s"] = s_new
    return out


def _check_shape(shape: Shape) -> None:
    s = np.asarray(shape.s, float)
    r = np.asarray(shape.r, float)
    if s.ndim != 1 or len(s) < 3:
        raise ValueError("a shape needs at least 3 contour nodes")
    if np.any(np.diff(s) <= 0):
        raise ValueError("contour arclength s must be strictly increasing")
    for name in ("r", "z", "psi", "c_meridional", "c_parallel"):
        if len(getattr(shape, name)) != len(s):
            raise ValueError(f"shape.{name} has {len(getattr(shape, name))} entries, s has {len(s)}")
    scale = max(float(np.max(np.abs(r))), 1e-300)
    if abs(r[0]) > 1e-8 * scale or abs(r[-1]) > 1e-8 * scale:
        raise ValueError("contour must start and end on the axis (r = 0 at both poles)")
    if np.any(r[1:-1] <= 0):
        raise ValueError(
            "contour touches or crosses the axis between the poles (r <= 0 at an interior "
            "node): a pinched-off multiplet is not one closed surface; revolve its parts")


def resample_contour(
    shape: Shape,
    refine: int = 1,
    *,
    max_angle: float = DEFAULT_MAX_ANGLE,
    max_edge: float = DEFAULT_MAX_EDGE,
    grading: float = DEFAULT_GRADING,
) -> dict:
    """Meridional nodes for the surface mesh (dict of arrays s, r, z, psi, C_m, C_p).

    A target edge length is set at each contour node,
    h*(s) = min(max_angle / max(|C_m|, |C_p|), max_edge), so that the surface
    normal turns by at most ``max_angle`` across an edge in either principal
    direction (at a neck of radius a, |C_p| ≈ 1/a gives h* ≈ max_angle·a).
    h* is then limited to grow by at most ``grading`` per unit arclength
    (|dh*/ds| ≤ grading: spacing ratio ≈ 1 + grading between neighbours), and
    nodes are placed equidistantly in the metric ∫ ds / h*(s), with h*
    linear between contour nodes.  ``refine`` multiplies the node count
    (nested: the refine = 1 nodes are among the refine = 2 nodes).
    """
    _check_shape(shape)
    refine = int(refine)
    if refine < 1:
        raise ValueError("refine must be a positive integer")
    if not (max_angle > 0 and max_edge > 0 and grading > 0):
        raise ValueError("max_angle, max_edge and grading must be positive")
    s = np.asarray(shape.s, float)
    kappa = np.maximum(np.abs(np.asarray(shape.c_meridional, float)),
                       np.abs(np.asarray(shape.c_parallel, float)))
    h = np.minimum(max_edge, max_angle / np.maximum(kappa, 1e-300))
    ds = np.diff(s)
    for i in range(1, len(h)):                 # forward and backward sweeps:
        h[i] = min(h[i], h[i - 1] + grading * ds[i - 1])
    for i in range(len(h) - 2, -1, -1):        # |dh/ds| <= grading
        h[i] = min(h[i], h[i + 1] + grading * ds[i])
    h0, h1 = h[:-1], h[1:]
    lam = (h1 - h0) / ds
    flat = np.abs(h1 - h0) <= 1e-12 * np.maximum(h0, h1)
    with np.errstate(divide="ignore", invalid="ignore"):
        dm = np.where(flat, ds / h0, np.log(h1 / h0) / np.where(flat, 1.0, lam))
    m = np.concatenate([[0.0], np.cumsum(dm)])
    n_edges = max(int(np.ceil(m[-1] - 1e-9)), 2) * refine
    targets = m[-1] * np.arange(1, n_edges) / n_edges
    i = np.clip(np.searchsorted(m, targets, side="right") - 1, 0, len(ds) - 1)
    mu = targets - m[i]
    with np.errstate(over="ignore", invalid="ignore"):
        step = np.where(flat[i], h0[i] * mu, h0[i] * np.expm1(lam[i] * mu) / np.where(flat[i], 1.0, lam[i]))
    s_new = np.concatenate([[s[0]], np.minimum(s[i] + step, s[i + 1]), [s[-1]]])
    out = _interp_contour(shape, s_new)
    out["r"][0] = 0.0
    out["r"][-1] = 0.0
    if np.any(out["r"][1:-1] <= 0) or np.any(np.diff(s_new) <= 0):
        raise ValueError("resampled contour reaches the axis between the poles; "
                         "the shape's nodes are too coarse near a pole or neck")
    return out


# --------------------------------------------------------------------------
# the surface of revolution
# --------------------------------------------------------------------------
@dataclass
class Surface:
    """A closed triangle surface: ``points`` (n, 3), ``triangles`` (m, 3) int, ``point_data``.

    Triangles are oriented counter-clockwise seen from outside (outward normals).
    """

    points: np.ndarray
    triangles: np.ndarray
    point_data: dict = field(default_factory=dict)

    def __iter__(self):
        # allows ``points, triangles = revolve(shape)``
        yield self.points
        yield self.triangles

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def n_triangles(self) -> int:
        return len(self.triangles)

    def triangle_areas(self) -> np.ndarray:
        p = self.points[self.triangles]
        return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)

    def area(self) -> float:
        """Total area of the triangles."""
        return float(self.triangle_areas().sum())

    def volume(self) -> float:
        """Enclosed volume by the divergence theorem, Σ p0·(p1 × p2)/6 (> 0 for outward normals)."""
        p = self.points[self.triangles]
        return float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0)

    def min_angles(self) -> np.ndarray:
        """Smallest interior angle of each triangle (radians)."""
        p = self.points[self.triangles]
        ang = []
        for i in range(3):
            u = p[:, (i + 1) % 3] - p[:, i]
            w = p[:, (i + 2) % 3] - p[:, i]
            c = np.einsum("ij,ij->i", u, w) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
            ang.append(np.arccos(np.clip(c, -1.0, 1.0)))
        return np.min(ang, axis=0)

    def to_meshio(self) -> meshio.Mesh:
        return meshio.Mesh(self.points, [("triangle", self.triangles)],
                           point_data=dict(self.point_data))

    def to_pyvista(self):
        """A pyvista.PolyData with the point data attached (imports pyvista lazily)."""
        import pyvista as pv

        faces = np.column_stack([np.full(len(self.triangles), 3), self.triangles]).ravel()
        poly = pv.PolyData(np.asarray(self.points, float), faces)
        for k, v in self.point_data.items():
            poly.point_data[k] = np.asarray(v)
        return poly


def _stitch(ia: np.ndarray, pa: np.ndarray, ib: np.ndarray, pb: np.ndarray) -> np.ndarray:
    """Triangulate the band between ring a (north) and ring b (south).

    ``ia``/``ib`` are vertex indices, ``pa``/``pb`` their azimuths, increasing,
    starting in [0, 2π/n).  A zipper walks both rings in order of azimuth,
    always advancing on the ring whose next vertex comes first; the band gets
    n_a + n_b triangles, outward oriented (∂_s × ∂_φ points outward).
    """
    na, nb = len(ia), len(ib)
    na_next = np.append(pa[1:], pa[0] + 2 * np.pi)
    nb_next = np.append(pb[1:], pb[0] + 2 * np.pi)
    ev = np.concatenate([na_next, nb_next])
    is_a = np.concatenate([np.ones(na, bool), np.zeros(nb, bool)])
    order = np.argsort(ev, kind="stable")
    is_a = is_a[order]
    i = np.cumsum(is_a) - is_a            # a-events before this one
    j = np.cumsum(~is_a) - (~is_a)        # b-events before this one
    a_i = ia[i % na]
    a_n = ia[(i + 1) % na]
    b_j = ib[j % nb]
    b_n = ib[(j + 1) % nb]
    return np.column_stack([a_i, b_j, np.where(is_a, a_n, b_n)])


def revolve(
    shape: Shape,
    n_azimuth: int | None = None,
    *,
    refine: int = 1,
    max_angle: float = DEFAULT_MAX_ANGLE,
    max_edge: float = DEFAULT_MAX_EDGE,
    n_min: int = DEFAULT_N_MIN,
    n_max: int = DEFAULT_N_MAX,
    grading: float = DEFAULT_GRADING,
) -> Surface:
    """Closed, outward-oriented triangle surface of revolution of ``shape`` about z.

    Meridional nodes come from :func:`resample_contour` (``refine`` multiplies
    their number, nested; area and volume errors fall as refine⁻²).  One vertex sits at each pole with a triangle fan;
    every interior node carries a ring.  With ``n_azimuth=None`` the ring at
    radius r_i gets n_i = round(2π r_i / h_i) points (h_i the local meridional
    spacing), clamped to [n_min, n_max], so triangles are near-isotropic even at
    a neck of radius 1e-4; neighbouring rings with different counts are
    stitched by a zipper (no holes, no T-junctions).  An integer ``n_azimuth``
    puts that many points on every ring instead (classic revolution; gives
    slivers at narrow necks).  Alternate rings are rotated by half a step.

    Returns a :class:`Surface` (unpacks as ``points, triangles``); point data
    as in the module docstring.
    """
    c = resample_contour(shape, refine, max_angle=max_angle, max_edge=max_edge,
                         grading=grading)
    s, r, z = c["s"], c["r"], c["z"]
    nr = len(s) - 2  # rings
    ds = np.diff(s)
    if n_azimuth is None:
        h = 0.5 * (ds[:-1] + ds[1:])
        counts = np.clip(np.rint(2 * np.pi * r[1:-1] / h), n_min, n_max).astype(np.int64)
    else:
        if int(n_azimuth) < 3:
            raise ValueError("n_azimuth must be at least 3")
        counts = np.full(nr, int(n_azimuth), dtype=np.int64)
    offsets = np.concatenate([[1], 1 + np.cumsum(counts)])  # vertex 0: north pole
    n_pts = int(offsets[-1]) + 1
    south = n_pts - 1
    pts = np.empty((n_pts, 3))
    ring_of = np.empty(n_pts, dtype=np.int64)  # contour node of each vertex
    pts[0] = (0.0, 0.0, z[0])
    ring_of[0] = 0
    pts[south] = (0.0, 0.0, z[-1])
    ring_of[south] = len(s) - 1
    idx, phis = [], []
    for k in range(nr):
        n = int(counts[k])
        phi = 2 * np.pi * (np.arange(n) + 0.5 * (k % 2)) / n
        ii = np.arange(offsets[k], offsets[k] + n)
        pts[ii, 0] = r[k + 1] * np.cos(phi)
        pts[ii, 1] = r[k + 1] * np.sin(phi)
        pts[ii, 2] = z[k + 1]
        ring_of[ii] = k + 1
        idx.append(ii)
        phis.append(phi)
    tris = []
    i0 = idx[0]
    tris.append(np.column_stack([np.zeros(len(i0), np.int64), i0, np.roll(i0, -1)]))
    for k in range(nr - 1):
        tris.append(_stitch(idx[k], phis[k], idx[k + 1], phis[k + 1]))
    il = idx[-1]
    tris.append(np.column_stack([il, np.full(len(il), south, np.int64), np.roll(il, -1)]))
    triangles = np.concatenate(tris).astype(np.int64)

    cm, cpar = c["C_m"][ring_of], c["C_p"][ring_of]
    pdata = {
        "mean_curvature": 0.5 * (cm + cpar),
        "c_meridional": cm,
        "c_parallel": cpar,
        "bending_energy_density": 0.5 * (cm + cpar - float(shape.c0)) ** 2,
        "s": s[ring_of],
    }
    return Surface(pts, triangles, pdata)


def surface_mesh(shape: Shape, n_azimuth: int | None = None, **kwargs) -> meshio.Mesh:
    """The revolved surface (see :func:`revolve`) as a meshio.Mesh of triangles with point data."""
    return revolve(shape, n_azimuth, **kwargs).to_meshio()


def write_surface(shape: Shape | Surface, path, n_azimuth: int | None = None, **kwargs) -> None:
    """Write the revolved surface; format by extension: .vtu, .xdmf, .ply, .stl, .obj.

    .vtu/.xdmf/.ply keep the point data; .stl and .obj keep geometry only
    (STL is written as ASCII with full double precision).
    """
    ext = _ext(path)
    if ext not in SURFACE_FORMATS:
        raise ValueError(
            f"unsupported surface format {ext!r} for {os.fspath(path)!r}; "
            f"use one of {', '.join(SURFACE_FORMATS)}")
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
    """Read a triangle surface (any of SURFACE_FORMATS) into a :class:`Surface`.

    STL stores facets, not shared vertices: meshio merges identical
    coordinates, so vertex order differs from the written mesh.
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
