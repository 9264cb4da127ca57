"""Tests of vesfem.io.surface: resampling the contour and the revolved surface, its
accuracy, quality and point data.

The analytic shapes of tests/shapes.py (sphere, prolate spheroid, two spheres joined
by a toroidal neck) have exact area and volume, so nothing depends on the solver.
R_A = 1 units throughout.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from tests.shapes import (
    SHAPES,
    analytic_shape,
    neck_geometry,
    neck_shape,
    prolate_shape,
    sphere_shape,
)
from vesfem.io.surface import Surface, resample_contour, revolve, surface_mesh


@pytest.fixture(scope="module", params=list(SHAPES))
def shape(request):
    return SHAPES[request.param]()


@pytest.fixture(scope="module")
def surface(shape):
    return revolve(shape)


# --------------------------------------------------------------------------
# the analytic test shapes the references come from
# --------------------------------------------------------------------------
def test_neck_geometry_exact_area_volume_match_quadrature():
    """The closed-form A and V used as references agree with direct quadrature of the contour."""
    from scipy.integrate import quad

    evaluate, L, _, area, volume = neck_geometry(1e-3)
    one = lambda f: (lambda x: f(*[q[0] for q in evaluate(np.array([x]))]))  # noqa: E731
    breaks = [0.0, *np.sort(np.unique(np.r_[_breaks(1e-3)])), L]
    pieces = list(zip(breaks[:-1], breaks[1:], strict=True))
    A = sum(quad(one(lambda r, z, p, cm, cp: 2 * np.pi * r), lo, hi, epsabs=1e-14, epsrel=1e-13)[0]
            for lo, hi in pieces)
    V = sum(quad(one(lambda r, z, p, cm, cp: np.pi * r * r * np.sin(p)), lo, hi,
                 epsabs=1e-14, epsrel=1e-13)[0] for lo, hi in pieces)
    assert A == pytest.approx(area, rel=1e-11)
    assert V == pytest.approx(volume, rel=1e-11)


def _breaks(a, R1=1.0, R2=0.6):
    rho = a
    cn = a + rho
    th1 = np.arctan2(cn, -np.sqrt((R1 + rho) ** 2 - cn ** 2))
    th2 = np.arctan2(cn, np.sqrt((R2 + rho) ** 2 - cn ** 2))
    return [R1 * th1, R1 * th1 + rho * (th1 - th2)]


def test_analytic_contours_are_consistent(shape):
    """dr/ds = cos ψ, dz/ds = −sin ψ, C_p = sin ψ / r on the test contours (fixture sanity)."""
    s, r, z, psi = shape.s, shape.r, shape.z, shape.psi
    mid = 0.5 * (psi[1:] + psi[:-1])
    chord = np.arctan2(-np.diff(z), np.diff(r))   # direction of each chord
    # a chord is parallel to the tangent at the arc's middle (exact on circles,
    # O(Δψ²) on the spheroid); intervals straddling an arc junction are left out
    cm = shape.c_meridional
    ok = (np.abs(np.diff(psi)) < 0.3) & (np.sign(cm[1:]) == np.sign(cm[:-1]))
    assert ok.mean() > 0.9
    assert np.allclose(np.angle(np.exp(1j * (chord - mid)))[ok], 0.0, atol=2e-2)
    assert np.all(np.diff(s) > 0)
    inner = slice(1, -1)
    assert np.allclose(shape.c_parallel[inner] * r[inner], np.sin(psi[inner]), atol=1e-9)
    assert shape.area == pytest.approx(4 * np.pi, rel=1e-13)


# --------------------------------------------------------------------------
# resampling the contour
# --------------------------------------------------------------------------
def test_nested_refinement():
    sh = neck_shape(1e-3)
    s1 = resample_contour(sh, 1)["s"]
    s2 = resample_contour(sh, 2)["s"]
    assert len(s2) == 2 * len(s1) - 1
    assert np.allclose(s2[::2], s1, rtol=0, atol=1e-12)


def test_resample_keeps_the_poles_and_interpolates_curvatures(shape):
    c = resample_contour(shape)
    assert set(c) == {"s", "r", "z", "psi", "C_m", "C_p", "H"}
    assert c["s"][0] == shape.s[0] and c["s"][-1] == shape.s[-1]
    assert c["r"][0] == 0.0 and c["r"][-1] == 0.0 and np.all(c["r"][1:-1] > 0)
    for key, nodal in (("C_m", shape.c_meridional), ("C_p", shape.c_parallel),
                       ("H", shape.mean_curvature)):
        assert c[key][0] == nodal[0] and c[key][-1] == nodal[-1], key   # nodes kept exact
        scale = np.max(np.abs(nodal))
        np.testing.assert_allclose(c[key], np.interp(c["s"], shape.s, nodal),
                                   rtol=1e-12, atol=1e-12 * scale, err_msg=key)


def test_resample_bad_arguments():
    sh = sphere_shape()
    with pytest.raises(ValueError, match="refine"):
        resample_contour(sh, 0)
    with pytest.raises(ValueError, match="positive"):
        resample_contour(sh, max_angle=0.0)


# --------------------------------------------------------------------------
# the revolved surface
# --------------------------------------------------------------------------
def test_surface_closed_manifold(surface):
    poly = surface.to_pyvista()     # pyvista.PolyData
    assert poly.n_open_edges == 0
    assert poly.is_manifold
    # Euler characteristic of a sphere-topology surface: V − E + F = 2
    edges = np.sort(surface.triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    n_edges = len(np.unique(edges, axis=0))
    assert surface.n_points - n_edges + surface.n_triangles == 2
    assert len(np.unique(surface.triangles)) == surface.n_points   # no stray vertices


def test_surface_consistently_oriented_outward(surface):
    t = surface.triangles
    directed = t[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    # every directed edge once, and its reverse once: consistent orientation
    uniq = np.unique(directed, axis=0)
    assert len(uniq) == len(directed)
    rev = {tuple(e) for e in directed[:, ::-1]}
    assert rev == {tuple(e) for e in directed}
    # outward: positive signed volume, and normals point away from the centroid side
    assert surface.volume() > 0
    p = surface.points[t]
    nrm = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    cen = p.mean(axis=1)
    z_equator = surface.points[np.argmax(np.hypot(*surface.points[:, :2].T)), 2]
    equator = np.abs(cen[:, 2] - z_equator) < 0.05
    radial = np.column_stack([cen[:, 0], cen[:, 1], np.zeros(len(cen))])
    assert np.all(np.einsum("ij,ij->i", nrm[equator], radial[equator]) > 0)


def test_vertices_lie_on_the_surface():
    sh = sphere_shape(n=11)
    surf = revolve(sh)
    assert np.allclose(np.linalg.norm(surf.points, axis=1), 1.0, atol=1e-7)
    ev, L, _, _, _ = neck_geometry(1e-4)
    sh = neck_shape(1e-4)
    surf = revolve(sh)
    k = np.sqrt(4 * np.pi / neck_geometry(1e-4)[3])
    s = surf.point_data["s"] / k
    r, z, *_ = ev(s)
    # quintic Hermite is O(h⁶) on smooth contours, but C_m jumps where the test
    # contour's arcs meet (by 1/ρ = 1e4), which leaves O(h³·[C_m]) ~ 1e-8 there
    assert np.allclose(np.hypot(surf.points[:, 0], surf.points[:, 1]) / k, r, rtol=0, atol=1e-7)
    assert np.allclose(surf.points[:, 2] / k, z, rtol=0, atol=1e-7)


def test_area_volume_at_default_resolution(shape, surface):
    assert abs(surface.area() / shape.area - 1) < 1e-3
    assert abs(surface.volume() / shape.volume - 1) < 1e-3


@pytest.mark.parametrize("name", ["sphere", "prolate", "neck1e-4"])
def test_second_order_convergence(name):
    sh = SHAPES[name]()
    refs = (1, 2, 4)
    eA, eV = [], []
    for k in refs:
        surf = revolve(sh, refine=k)
        eA.append(abs(surf.area() / sh.area - 1))
        eV.append(abs(surf.volume() / sh.volume - 1))
    for err in (eA, eV):
        orders = np.log(np.array(err[:-1]) / np.array(err[1:])) / np.log(2.0)
        assert np.all((orders > 1.7) & (orders < 2.5)), (name, err, orders)


@pytest.mark.parametrize("a", [1e-3, 1e-4])
def test_no_slivers_at_narrow_neck(a):
    """Minimum triangle angle above 15°.

    Bound: rings get n = round(2πr/h) points, so the azimuthal spacing w is
    within a factor 1 ± 1/12 (n ≥ 6) of the meridional spacing h, and the
    zipper puts a triangle's apex at most one spacing behind its base.  The
    worst such triangle, (0,0), (w,0), (−w,h) with w = h, has a smallest angle
    of 45° − atan(½) ≈ 18.4°; 15° leaves room for the rounding of n and the
    grading of h.  Revolving with a fixed number of points per ring fails it.
    """
    sh = neck_shape(a)
    surf = revolve(sh)
    worst = np.degrees(surf.min_angles().min())
    assert worst > 15.0
    # near the waist (|z − z_waist| < 10 a) the triangles are there and fine too
    iw = np.argmin(sh.r[1:-1]) + 1
    near = np.abs(surf.points[surf.triangles].mean(axis=1)[:, 2] - sh.z[iw]) < 10 * a
    assert near.sum() > 100
    assert np.degrees(surf.min_angles()[near].min()) > 15.0
    # the classic fixed-count revolution makes slivers at such a neck
    fixed = revolve(sh, n_azimuth=256)
    assert np.degrees(fixed.min_angles().min()) < 15.0


def test_fixed_azimuth_count_closed():
    sh = prolate_shape()
    surf = revolve(sh, n_azimuth=48)
    rings = (surf.points[1:-1, 2])
    _, counts = np.unique(rings, return_counts=True)
    assert np.all(counts == 48)
    assert surf.to_pyvista().n_open_edges == 0
    assert abs(surf.volume() / sh.volume - 1) < 1e-2
    with pytest.raises(ValueError, match="n_azimuth"):
        revolve(sh, n_azimuth=2)


def test_point_data():
    c0 = 0.7
    sh = sphere_shape(c0=c0)
    surf = revolve(sh)
    pd = surf.point_data
    assert set(pd) >= {"mean_curvature", "c_meridional", "c_parallel", "bending_energy_density"}
    assert np.allclose(pd["mean_curvature"], 1.0)
    assert np.allclose(pd["bending_energy_density"], 0.5 * (2.0 - c0) ** 2)
    nk = neck_shape(1e-3)
    s = revolve(nk)
    pd = s.point_data
    assert np.allclose(pd["mean_curvature"], 0.5 * (pd["c_meridional"] + pd["c_parallel"]))
    assert pd["c_meridional"].min() < -100   # the saddle at the waist, C_m ≈ −1/ρ
    # integrated bending energy of the sphere: ½∮(2 − c0)² dA = 2π(2 − c0)²
    w = np.zeros(surf.n_points)
    for j in range(3):
        np.add.at(w, surf.triangles[:, j], surf.triangle_areas() / 3)
    E = np.sum(w * surf.point_data["bending_energy_density"])
    assert E == pytest.approx(2 * np.pi * (2 - c0) ** 2, rel=1e-3)


def test_mean_curvature_field_is_the_shapes_mean_curvature(shape, surface):
    """The surface field is Shape.mean_curvature = H = (C_m + C_p)/2 (not C_m + C_p),
    linearly interpolated at each vertex's arclength, and equal to it at the poles."""
    pd = surface.point_data
    h = shape.mean_curvature
    assert np.array_equal(h, 0.5 * (shape.c_meridional + shape.c_parallel))
    np.testing.assert_allclose(pd["mean_curvature"], np.interp(pd["s"], shape.s, h),
                               rtol=1e-12, atol=1e-12 * np.max(np.abs(h)))
    north, south = 0, surface.n_points - 1
    assert pd["s"][north] == shape.s[0] and pd["s"][south] == shape.s[-1]
    assert pd["mean_curvature"][north] == h[0]
    assert pd["mean_curvature"][south] == h[-1]
    # and the energy density is the SC integrand ½(2H − c0)²
    np.testing.assert_allclose(pd["bending_energy_density"],
                               0.5 * (2 * pd["mean_curvature"] - shape.c0) ** 2,
                               rtol=1e-12, atol=1e-12 * np.max(h) ** 2)


def test_surface_unpacks_and_meshio():
    sh = sphere_shape()
    surf = revolve(sh)
    assert isinstance(surf, Surface)
    points, triangles = surf
    assert points.shape[1] == 3 and triangles.shape[1] == 3
    m = surface_mesh(sh)
    assert m.cells[0].type == "triangle"
    assert np.array_equal(m.cells[0].data, triangles)
    assert "mean_curvature" in m.point_data
    assert np.array_equal(m.points, points)
    for k, v in surf.point_data.items():
        assert np.array_equal(m.point_data[k], v), k


def test_rejects_bad_contours():
    sh = sphere_shape()
    pinched = analytic_shape(sh.s, np.where(np.arange(len(sh.s)) == 10, 0.0, sh.r), sh.z,
                             sh.psi, sh.c_meridional, sh.c_parallel, sh.area, sh.volume)
    with pytest.raises(ValueError, match="axis"):
        revolve(pinched)
    open_ = analytic_shape(sh.s[:-3], sh.r[:-3], sh.z[:-3], sh.psi[:-3], sh.c_meridional[:-3],
                           sh.c_parallel[:-3], sh.area, sh.volume)
    open_ = replace(open_, contour=replace(open_.contour, r=np.r_[sh.r[:-4], 0.5]))  # off axis
    with pytest.raises(ValueError, match="poles"):
        revolve(open_)
