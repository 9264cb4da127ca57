"""Tests of vesfem.mesh: contour files, the revolved surface, its accuracy and quality.

Shapes are built here from analytic contours (sphere, prolate spheroid, two
spheres joined by a toroidal neck), with exact area and volume, so nothing
depends on the solver.  R_A = 1 units throughout.
"""
from __future__ import annotations


import numpy as np
import pytest

from vesfem import mesh as vm
from vesfem.shape import Shape


# --------------------------------------------------------------------------
# analytic shapes
# --------------------------------------------------------------------------
def _shape(s, r, z, psi, cm, cp, area, volume, c0=0.0, branch="test"):
    v = volume / (4 * np.pi / 3 * (area / (4 * np.pi)) ** 1.5)
    r = np.asarray(r, float).copy()
    r[[0, -1]] = 0.0
    return Shape(model="SC", branch=branch, v=float(v), c0=c0, s=np.asarray(s, float), r=r,
                 z=np.asarray(z, float), psi=np.asarray(psi, float),
                 c_meridional=np.asarray(cm, float), c_parallel=np.asarray(cp, float),
                 sigma=0.25, pressure=-0.5, q=0.0, energy=8 * np.pi, bending_energy=8 * np.pi,
                 area=float(area), volume=float(volume), mean_curvature_integral=4 * np.pi,
                 nodes=len(s), residual=0.0, hamiltonian_max=0.0)


def _scaled(s, r, z, psi, cm, cp, area, volume, **kw):
    """Rescale lengths so that A = 4π (R_A = 1)."""
    k = np.sqrt(4 * np.pi / area)
    return _shape(k * s, k * r, k * z, psi, cm / k, cp / k, area * k * k, volume * k ** 3, **kw)


def sphere_shape(n=21, c0=0.0):
    t = np.linspace(0.0, np.pi, n)
    one = np.ones(n)
    return _shape(t, np.sin(t), np.cos(t), t, one, one, 4 * np.pi, 4 * np.pi / 3, c0=c0, branch="S")


def prolate_shape(n=41, a=0.8, c=1.5):
    """Prolate spheroid r = a sin t, z = c cos t (c > a); arclength by Gauss-Legendre."""
    t = np.linspace(0.0, np.pi, n)
    speed = lambda u: np.sqrt(a * a * np.cos(u) ** 2 + c * c * np.sin(u) ** 2)  # noqa: E731
    x, w = np.polynomial.legendre.leggauss(40)
    seg = [0.5 * (t1 - t0) * np.sum(w * speed(0.5 * (t1 - t0) * x + 0.5 * (t1 + t0)))
           for t0, t1 in zip(t[:-1], t[1:])]
    s = np.concatenate([[0.0], np.cumsum(seg)])
    e = np.sqrt(1 - a * a / (c * c))
    area = 2 * np.pi * a * a * (1 + c / (a * e) * np.arcsin(e))
    volume = 4 * np.pi * a * a * c / 3
    psi = np.arctan2(c * np.sin(t), a * np.cos(t))
    return _scaled(s, a * np.sin(t), c * np.cos(t), psi, a * c / speed(t) ** 3,
                   c / (a * speed(t)), area, volume, branch="E")


def neck_geometry(a, R1=1.0, R2=0.6, rho=None):
    """Two spheres (radii R1 north, R2 south) joined by a toroidal arc of radius rho.

    The neck radius (waist) is a.  Returns (evaluate(s) -> r, z, psi, C_m, C_p;
    length; arclength of the waist; exact area; exact volume).
    """
    rho = a if rho is None else rho
    cn = a + rho                                   # distance of the torus centre from the axis
    z1 = np.sqrt((R1 + rho) ** 2 - cn ** 2)        # sphere centres on the axis
    z2 = -np.sqrt((R2 + rho) ** 2 - cn ** 2)
    th1 = np.arctan2(cn, -z1)                      # ψ where sphere 1 meets the neck arc
    th2 = np.arctan2(cn, -z2)                      # ψ where the neck arc meets sphere 2
    L1, Ln, L2 = R1 * th1, rho * (th1 - th2), R2 * (np.pi - th2)

    def evaluate(s):
        s = np.asarray(s, float)
        r, z, psi, cm, cp = (np.empty_like(s) for _ in range(5))
        m1, m3 = s <= L1, s >= L1 + Ln
        m2 = ~(m1 | m3)
        t = s[m1] / R1
        r[m1], z[m1], psi[m1], cm[m1], cp[m1] = R1 * np.sin(t), z1 + R1 * np.cos(t), t, 1 / R1, 1 / R1
        p = th1 - (s[m2] - L1) / rho               # ψ decreases along the neck: C_m = −1/ρ
        r[m2], z[m2], psi[m2], cm[m2] = cn - rho * np.sin(p), -rho * np.cos(p), p, -1 / rho
        cp[m2] = np.sin(p) / r[m2]
        p = th2 + (s[m3] - L1 - Ln) / R2
        r[m3], z[m3], psi[m3], cm[m3], cp[m3] = R2 * np.sin(p), z2 + R2 * np.cos(p), p, 1 / R2, 1 / R2
        return r, z, psi, cm, cp

    F3 = lambda u: -np.cos(u) + np.cos(u) ** 3 / 3       # ∫ sin³  # noqa: E731
    F2 = lambda u: u / 2 - np.sin(2 * u) / 4             # ∫ sin²  # noqa: E731
    area = (2 * np.pi * R1 ** 2 * (1 - np.cos(th1))
            + 2 * np.pi * rho * (cn * (th1 - th2) + rho * (np.cos(th1) - np.cos(th2)))
            + 2 * np.pi * R2 ** 2 * (1 + np.cos(th2)))
    volume = (np.pi * R1 ** 3 * (F3(th1) - F3(0.0))
              + np.pi * rho * (cn ** 2 * (np.cos(th2) - np.cos(th1))
                               - 2 * cn * rho * (F2(th1) - F2(th2))
                               + rho ** 2 * (F3(th1) - F3(th2)))
              + np.pi * R2 ** 3 * (F3(np.pi) - F3(th2)))
    return evaluate, L1 + Ln + L2, L1 + rho * (th1 - np.pi / 2), area, volume


def neck_shape(a=1e-4, R1=1.0, R2=0.6, growth=0.08, h_max=0.08):
    """The neck contour sampled with nodes graded towards the waist (spacing a/20 there)."""
    evaluate, L, s_waist, area, volume = neck_geometry(a, R1, R2)

    def side(length):
        x = [0.0]
        while x[-1] < length:
            x.append(x[-1] + min(h_max, 0.05 * a + growth * x[-1]))
        x = np.array(x)
        return x * length / x[-1]

    s = np.concatenate([s_waist - side(s_waist)[::-1], s_waist + side(L - s_waist)[1:]])
    s[0], s[-1] = 0.0, L
    return _scaled(s, *evaluate(s), area, volume, branch="N")


SHAPES = {
    "sphere": sphere_shape,
    "prolate": prolate_shape,
    "neck1e-3": lambda: neck_shape(1e-3),
    "neck1e-4": lambda: neck_shape(1e-4),
}


@pytest.fixture(scope="module", params=list(SHAPES))
def shape(request):
    return SHAPES[request.param]()


@pytest.fixture(scope="module")
def surface(shape):
    return vm.revolve(shape)


def test_neck_geometry_exact_area_volume_match_quadrature():
    """The closed-form A and V used as references agree with direct quadrature of the contour."""
    from scipy.integrate import quad

    evaluate, L, _, area, volume = neck_geometry(1e-3)
    one = lambda f: (lambda x: f(*[q[0] for q in evaluate(np.array([x]))]))  # noqa: E731
    breaks = [0.0, *np.sort(np.unique(np.r_[_breaks(1e-3)])), L]
    A = sum(quad(one(lambda r, z, p, cm, cp: 2 * np.pi * r), lo, hi, epsabs=1e-14, epsrel=1e-13)[0]
            for lo, hi in zip(breaks[:-1], breaks[1:]))
    V = sum(quad(one(lambda r, z, p, cm, cp: np.pi * r * r * np.sin(p)), lo, hi,
                 epsabs=1e-14, epsrel=1e-13)[0] for lo, hi in zip(breaks[:-1], breaks[1:]))
    assert A == pytest.approx(area, rel=1e-11)
    assert V == pytest.approx(volume, rel=1e-11)


def _breaks(a, R1=1.0, R2=0.6):
    rho = a
    cn = a + rho
    th1 = np.arctan2(cn, -np.sqrt((R1 + rho) ** 2 - cn ** 2))
    th2 = np.arctan2(cn, np.sqrt((R2 + rho) ** 2 - cn ** 2))
    return [R1 * th1, R1 * th1 + rho * (th1 - th2)]


def test_analytic_contours_are_consistent(shape):
    """dr/ds = cos ψ, dz/ds = −sin ψ, C_p = sin ψ / r on the test contours (sanity of the fixtures)."""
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
# contour mesh and files
# --------------------------------------------------------------------------
def test_contour_mesh_layout():
    sh = neck_shape(1e-3)
    m = vm.contour_mesh(sh)
    n = len(sh.s)
    assert m.points.shape == (n, 3)
    assert np.array_equal(m.points[:, 0], sh.r) and np.array_equal(m.points[:, 2], sh.z)
    assert np.all(m.points[:, 1] == 0.0)
    assert m.cells[0].type == "line" and m.cells[0].data.shape == (n - 1, 2)
    assert set(m.point_data) == {"s", "r", "z", "psi", "C_m", "C_p"}
    assert np.array_equal(m.point_data["C_m"], sh.c_meridional)


@pytest.mark.parametrize("ext", vm.CONTOUR_FORMATS)
def test_contour_round_trip(tmp_path, ext):
    sh = neck_shape(1e-4)
    path = tmp_path / f"contour{ext}"
    vm.write_contour(sh, path)
    c = vm.read_contour(path)
    for name in ("s", "r", "z", "psi", "c_meridional", "c_parallel"):
        assert np.array_equal(getattr(c, name), getattr(sh, name)), name
    for name in ("sigma", "pressure", "v", "c0", "area", "volume", "energy"):
        assert c.scalars[name] == getattr(sh, name), name
    assert set(c.as_dict()) == {"s", "r", "z", "psi", "C_m", "C_p"}


def test_contour_bad_inputs(tmp_path):
    sh = sphere_shape()
    with pytest.raises(ValueError, match="unsupported contour format"):
        vm.write_contour(sh, tmp_path / "c.ply")
    bad = tmp_path / "broken.vtu"
    bad.write_text("this is not a vtu file")
    with pytest.raises(ValueError, match="broken.vtu"):   # meshio would sys.exit here
        vm.read_contour(bad)
    with pytest.raises(FileNotFoundError):
        vm.read_contour(tmp_path / "missing.vtu")
    # a triangle surface is not a contour
    vm.write_surface(sh, tmp_path / "surf.vtu")
    with pytest.raises(ValueError, match="not a vesfem contour"):
        vm.read_contour(tmp_path / "surf.vtu")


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
    equator = np.abs(cen[:, 2] - surface.points[np.argmax(np.hypot(*surface.points[:, :2].T)), 2]) < 0.05
    radial = np.column_stack([cen[:, 0], cen[:, 1], np.zeros(len(cen))])
    assert np.all(np.einsum("ij,ij->i", nrm[equator], radial[equator]) > 0)


def test_vertices_lie_on_the_surface():
    sh = sphere_shape(n=11)
    surf = vm.revolve(sh)
    assert np.allclose(np.linalg.norm(surf.points, axis=1), 1.0, atol=1e-7)
    ev, L, _, _, _ = neck_geometry(1e-4)
    sh = neck_shape(1e-4)
    surf = vm.revolve(sh)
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
        surf = vm.revolve(sh, refine=k)
        eA.append(abs(surf.area() / sh.area - 1))
        eV.append(abs(surf.volume() / sh.volume - 1))
    for err in (eA, eV):
        orders = np.log(np.array(err[:-1]) / np.array(err[1:])) / np.log(2.0)
        assert np.all((orders > 1.7) & (orders < 2.5)), (name, err, orders)


def test_nested_refinement():
    sh = neck_shape(1e-3)
    s1 = vm.resample_contour(sh, 1)["s"]
    s2 = vm.resample_contour(sh, 2)["s"]
    assert len(s2) == 2 * len(s1) - 1
    assert np.allclose(s2[::2], s1, rtol=0, atol=1e-12)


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
    surf = vm.revolve(sh)
    worst = np.degrees(surf.min_angles().min())
    assert worst > 15.0
    # near the waist (|z − z_waist| < 10 a) the triangles are there and fine too
    iw = np.argmin(sh.r[1:-1]) + 1
    near = np.abs(surf.points[surf.triangles].mean(axis=1)[:, 2] - sh.z[iw]) < 10 * a
    assert near.sum() > 100
    assert np.degrees(surf.min_angles()[near].min()) > 15.0
    # the classic fixed-count revolution makes slivers at such a neck
    fixed = vm.revolve(sh, n_azimuth=256)
    assert np.degrees(fixed.min_angles().min()) < 15.0


def test_fixed_azimuth_count_closed():
    sh = prolate_shape()
    surf = vm.revolve(sh, n_azimuth=48)
    rings = (surf.points[1:-1, 2])
    _, counts = np.unique(rings, return_counts=True)
    assert np.all(counts == 48)
    assert surf.to_pyvista().n_open_edges == 0
    assert abs(surf.volume() / sh.volume - 1) < 1e-2


def test_point_data():
    c0 = 0.7
    sh = sphere_shape(c0=c0)
    surf = vm.revolve(sh)
    pd = surf.point_data
    assert set(pd) >= {"mean_curvature", "c_meridional", "c_parallel", "bending_energy_density"}
    assert np.allclose(pd["mean_curvature"], 1.0)
    assert np.allclose(pd["bending_energy_density"], 0.5 * (2.0 - c0) ** 2)
    nk = neck_shape(1e-3)
    s = vm.revolve(nk)
    pd = s.point_data
    assert np.allclose(pd["mean_curvature"], 0.5 * (pd["c_meridional"] + pd["c_parallel"]))
    assert pd["c_meridional"].min() < -100   # the saddle at the waist, C_m ≈ −1/ρ
    # integrated bending energy of the sphere: ½∮(2 − c0)² dA = 2π(2 − c0)²
    w = np.zeros(surf.n_points)
    for j in range(3):
        np.add.at(w, surf.triangles[:, j], surf.triangle_areas() / 3)
    E = np.sum(w * surf.point_data["bending_energy_density"])
    assert E == pytest.approx(2 * np.pi * (2 - c0) ** 2, rel=1e-3)


def test_surface_unpacks_and_meshio():
    sh = sphere_shape()
    points, triangles = vm.revolve(sh)
    assert points.shape[1] == 3 and triangles.shape[1] == 3
    m = vm.surface_mesh(sh)
    assert m.cells[0].type == "triangle"
    assert np.array_equal(m.cells[0].data, triangles)
    assert "mean_curvature" in m.point_data


def test_rejects_bad_contours():
    sh = sphere_shape()
    pinched = _shape(sh.s, np.where(np.arange(len(sh.s)) == 10, 0.0, sh.r), sh.z, sh.psi,
                     sh.c_meridional, sh.c_parallel, sh.area, sh.volume)
    with pytest.raises(ValueError, match="axis"):
        vm.revolve(pinched)
    open_ = _shape(sh.s[:-3], sh.r[:-3], sh.z[:-3], sh.psi[:-3], sh.c_meridional[:-3],
                   sh.c_parallel[:-3], sh.area, sh.volume)
    object.__setattr__(open_, "r", np.r_[sh.r[:-4], 0.5])  # does not end on the axis
    with pytest.raises(ValueError, match="poles"):
        vm.revolve(open_)


# --------------------------------------------------------------------------
# surface files
# --------------------------------------------------------------------------
def _match_points(a, b):
    """Permutation p with b[p] == a (within 0), for formats that reorder vertices."""
    ia = np.lexsort(a.T[::-1])
    ib = np.lexsort(b.T[::-1])
    perm = np.empty(len(a), dtype=np.int64)
    perm[ia] = ib
    return perm


@pytest.mark.parametrize("ext", vm.SURFACE_FORMATS)
def test_surface_round_trip(tmp_path, ext):
    sh = neck_shape(1e-3)
    surf = vm.revolve(sh)
    path = tmp_path / f"surface{ext}"
    vm.write_surface(surf, path)
    back = vm.read_surface(path)
    assert back.points.shape == surf.points.shape
    assert back.triangles.shape == surf.triangles.shape
    perm = _match_points(surf.points, back.points)
    assert np.array_equal(back.points[perm], surf.points)          # all formats keep doubles exactly
    inv = np.empty_like(perm)
    inv[perm] = np.arange(len(perm))
    tri_back = np.sort(inv[back.triangles], axis=1)
    assert np.array_equal(np.unique(tri_back, axis=0), np.unique(np.sort(surf.triangles, axis=1), axis=0))
    assert back.volume() == pytest.approx(surf.volume(), rel=1e-12)  # orientation kept
    if ext in (".vtu", ".xdmf", ".ply"):
        assert set(back.point_data) == set(surf.point_data)
        for k, v in surf.point_data.items():
            assert np.array_equal(np.asarray(back.point_data[k]).reshape(-1)[perm], v), k
    else:   # .stl and .obj carry geometry only
        assert not (set(back.point_data) & set(surf.point_data))


def test_write_surface_from_shape_and_bad_files(tmp_path):
    sh = sphere_shape()
    vm.write_surface(sh, tmp_path / "s.ply")
    assert vm.read_surface(tmp_path / "s.ply").n_triangles == vm.revolve(sh).n_triangles
    with pytest.raises(ValueError, match="unsupported surface format"):
        vm.write_surface(sh, tmp_path / "s.off3")
    bad = tmp_path / "trunc.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 3\n")   # meshio would hang here
    with pytest.raises(ValueError, match="trunc.ply"):
        vm.read_surface(bad)
    bad = tmp_path / "junk.vtu"
    bad.write_bytes(b"\x00\x01junk")
    with pytest.raises(ValueError, match="junk.vtu"):
        vm.read_surface(bad)
    vm.write_contour(sh, tmp_path / "c.vtu")
    with pytest.raises(ValueError, match="no triangle"):
        vm.read_surface(tmp_path / "c.vtu")
