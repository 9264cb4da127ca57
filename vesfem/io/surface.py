"""The closed triangle surface of revolution of a solved shape.

Conventions: ``docs/CONVENTIONS.md`` (R_A = 1 units, principal curvatures positive
for a sphere).  A contour point (r, z) at azimuth φ is the 3D point
``(r cos φ, r sin φ, z)``: the revolution axis is z.

Surface point data (per vertex, from the vertex's meridional node):

* ``mean_curvature``: H = (C_m + C_p)/2, the same as ``Shape.mean_curvature``.
* ``c_meridional``, ``c_parallel``: C_m = dψ/ds and C_p = sin ψ / r.
* ``bending_energy_density``: ½(C_m + C_p − c0)², the SC integrand of (2.29) in
  units of κ/R_A² (c0 = 0 gives the ΔA integrand of (2.30)).
* ``s``: arclength of the vertex's ring from the north pole.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from vesfem.core.defaults import DEFAULT_MAX_ANGLE
from vesfem.core.shape import Shape

if TYPE_CHECKING:  # meshio is imported where a mesh is made
    import meshio

__all__ = [
    "Surface",
    "resample_contour",
    "revolve",
    "surface_mesh",
    "DEFAULT_MAX_ANGLE",
    "DEFAULT_MAX_EDGE",
    "DEFAULT_N_MIN",
    "DEFAULT_N_MAX",
    "DEFAULT_GRADING",
]

# default mesh-quality parameters of :func:`revolve` (DEFAULT_MAX_ANGLE: vesfem.core.defaults)
DEFAULT_MAX_EDGE = 0.1     # R_A units: longest meridional edge
DEFAULT_N_MIN = 6          # azimuthal points on the smallest rings (pole fan)
DEFAULT_N_MAX = 1 << 15    # sanity cap on points per ring
DEFAULT_GRADING = 0.3      # max |dh/ds| of the meridional spacing h(s)


# --------------------------------------------------------------------------
# resampling the contour (Hermite in s, from dr/ds = cos ψ, dz/ds = −sin ψ)
# --------------------------------------------------------------------------
def _hermite(s0, s1, y0, y1, d0, d1, s):
    """Cubic Hermite interpolant from values and first derivatives."""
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
    """The contour at arclengths ``s_new`` (nodes of ``shape`` among them stay exact).

    r and z are quintic Hermite (r' = cos ψ, z' = −sin ψ, r'' = −C_m sin ψ,
    z'' = −C_m cos ψ: O(h⁶)), ψ cubic Hermite (ψ' = C_m); C_m, C_p and
    H = ``shape.mean_curvature`` are linear in s.
    """
    s = np.asarray(shape.s, float)
    r = np.asarray(shape.r, float)
    z = np.asarray(shape.z, float)
    psi = np.asarray(shape.psi, float)
    cm = np.asarray(shape.c_meridional, float)
    cp = np.asarray(shape.c_parallel, float)
    mh = np.asarray(shape.mean_curvature, float)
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
    nodal = {"r": r, "z": z, "psi": psi, "C_m": cm, "C_p": cp, "H": mh}
    for k in ("C_m", "C_p", "H"):
        out[k] = (1 - w) * nodal[k][i] + w * nodal[k][i + 1]
    # keep nodes that coincide with input nodes exact
    for hit, j in ((s_new == s0, i), (s_new == s1, i + 1)):
        for k, arr in nodal.items():
            out[k] = np.where(hit, arr[j], out[k])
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
            raise ValueError(
                f"shape.{name} has {len(getattr(shape, name))} entries, s has {len(s)}")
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
    """Meridional nodes of the surface mesh: a dict of arrays s, r, z, psi, C_m, C_p, H.

    Target edge length h*(s) = min(max_angle / max(|C_m|, |C_p|), max_edge), so the
    normal turns by at most ``max_angle`` across an edge (at a neck of radius a,
    h* ≈ max_angle·a); h* may grow by at most ``grading`` per unit arclength, and
    nodes are equidistant in ∫ ds / h*(s).  ``refine`` multiplies the node count,
    nested (the refine = 1 nodes are among the refine = 2 nodes).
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
        step = np.where(flat[i], h0[i] * mu,
                        h0[i] * np.expm1(lam[i] * mu) / np.where(flat[i], 1.0, lam[i]))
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
        """Enclosed volume, Σ p0·(p1 × p2)/6 (> 0 for outward normals)."""
        p = self.points[self.triangles]
        return float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0)

    def min_angles(self) -> np.ndarray:
        """Smallest interior angle of each triangle (radians)."""
        p = self.points[self.triangles]
        ang = []
        for i in range(3):
            u = p[:, (i + 1) % 3] - p[:, i]
            w = p[:, (i + 2) % 3] - p[:, i]
            c = np.einsum("ij,ij->i", u, w) / (np.linalg.norm(u, axis=1)
                                               * np.linalg.norm(w, axis=1))
            ang.append(np.arccos(np.clip(c, -1.0, 1.0)))
        return np.min(ang, axis=0)

    def to_meshio(self) -> meshio.Mesh:
        import meshio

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

    ``ia``/``ib`` are vertex indices, ``pa``/``pb`` their increasing azimuths,
    starting in [0, 2π/n).  A zipper advances on the ring whose next vertex comes
    first: n_a + n_b triangles, outward oriented (∂_s × ∂_φ points outward).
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

    Meridional nodes come from :func:`resample_contour` (area and volume errors fall
    as refine⁻²); a triangle fan closes each pole.  With ``n_azimuth=None`` the ring
    at radius r_i gets round(2π r_i / h_i) points (h_i the meridional spacing),
    clamped to [n_min, n_max], so triangles stay near-isotropic even at a neck of
    radius 1e-4; rings of different counts are zipped together (no holes, no
    T-junctions).  An integer ``n_azimuth`` puts that many points on every ring
    (slivers at narrow necks).  Alternate rings are rotated by half a step.

    Returns a :class:`Surface` (unpacks as ``points, triangles``) with the point
    data of the module docstring.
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
    triangles = np.concatenate(tris).astype(np.int64, copy=False)   # int64 already: no copy

    cm, cpar = c["C_m"][ring_of], c["C_p"][ring_of]
    pdata = {
        "mean_curvature": c["H"][ring_of],
        "c_meridional": cm,
        "c_parallel": cpar,
        "bending_energy_density": 0.5 * (cm + cpar - float(shape.c0)) ** 2,
        "s": s[ring_of],
    }
    return Surface(pts, triangles, pdata)


def surface_mesh(shape: Shape, n_azimuth: int | None = None, **kwargs) -> meshio.Mesh:
    """The revolved surface (:func:`revolve`) as a meshio.Mesh of triangles with point data."""
    return revolve(shape, n_azimuth, **kwargs).to_meshio()
