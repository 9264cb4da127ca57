"""Tests of vesfem.io.files: contour and surface files round trips, and bad files.

The analytic shapes come from tests/shapes.py (R_A = 1 units).
"""
from __future__ import annotations

import numpy as np
import pytest

from tests.shapes import neck_shape, sphere_shape
from vesfem.core.contour import Contour
from vesfem.io.contour_mesh import SCALAR_FIELDS
from vesfem.io.files import (
    CONTOUR_FORMATS,
    SURFACE_FORMATS,
    read_contour,
    read_surface,
    write_contour,
    write_surface,
)
from vesfem.io.surface import Surface, revolve


# --------------------------------------------------------------------------
# contour files
# --------------------------------------------------------------------------
@pytest.mark.parametrize("ext", CONTOUR_FORMATS)
def test_contour_round_trip(tmp_path, ext):
    sh = neck_shape(1e-4)
    path = tmp_path / f"contour{ext}"
    write_contour(sh, path)
    c, scalars = read_contour(path)
    assert isinstance(c, Contour) and isinstance(scalars, dict)
    for name in ("s", "r", "z", "psi", "c_meridional", "c_parallel"):
        assert np.array_equal(getattr(c, name), getattr(sh, name)), name
    for name in ("sigma", "pressure", "v", "c0", "area", "volume", "energy"):
        assert scalars[name] == getattr(sh, name), name
    assert set(scalars) == {k for k in SCALAR_FIELDS if getattr(sh, k) is not None}
    for name, value in scalars.items():
        assert value == getattr(sh, name), name


def test_contour_bad_inputs(tmp_path):
    sh = sphere_shape()
    with pytest.raises(ValueError, match="unsupported contour format"):
        write_contour(sh, tmp_path / "c.ply")
    bad = tmp_path / "broken.vtu"
    bad.write_text("this is not a vtu file")
    with pytest.raises(ValueError, match="broken.vtu"):   # meshio would sys.exit here
        read_contour(bad)
    with pytest.raises(FileNotFoundError):
        read_contour(tmp_path / "missing.vtu")
    # a triangle surface is not a contour
    write_surface(sh, tmp_path / "surf.vtu")
    with pytest.raises(ValueError, match="not a vesfem contour"):
        read_contour(tmp_path / "surf.vtu")


def test_a_spent_time_budget_while_reading_is_not_a_bad_file(tmp_path, monkeypatch):
    """The CLI's watchdog may interrupt meshio: that stays BudgetExceeded (exit 1)."""
    import meshio

    from vesfem.core.budget import BudgetExceeded

    write_contour(sphere_shape(), tmp_path / "c.vtu")

    def slow(*a, **k):
        raise BudgetExceeded("time budget of 1 s exceeded")

    monkeypatch.setattr(meshio, "read", slow)
    with pytest.raises(BudgetExceeded):
        read_contour(tmp_path / "c.vtu")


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


@pytest.mark.parametrize("ext", SURFACE_FORMATS)
def test_surface_round_trip(tmp_path, ext):
    sh = neck_shape(1e-3)
    surf = revolve(sh)
    path = tmp_path / f"surface{ext}"
    write_surface(surf, path)
    back = read_surface(path)
    assert isinstance(back, Surface)
    assert back.points.shape == surf.points.shape
    assert back.triangles.shape == surf.triangles.shape
    perm = _match_points(surf.points, back.points)
    assert np.array_equal(back.points[perm], surf.points)   # all formats keep doubles exactly
    inv = np.empty_like(perm)
    inv[perm] = np.arange(len(perm))
    tri_back = np.sort(inv[back.triangles], axis=1)
    assert np.array_equal(np.unique(tri_back, axis=0),
                          np.unique(np.sort(surf.triangles, axis=1), axis=0))
    assert back.volume() == pytest.approx(surf.volume(), rel=1e-12)  # orientation kept
    if ext in (".vtu", ".xdmf", ".ply"):
        assert set(back.point_data) == set(surf.point_data)
        for k, v in surf.point_data.items():
            assert np.array_equal(np.asarray(back.point_data[k]).reshape(-1)[perm], v), k
    else:   # .stl and .obj carry geometry only
        assert not (set(back.point_data) & set(surf.point_data))


def test_write_surface_from_shape_and_bad_files(tmp_path):
    sh = sphere_shape()
    write_surface(sh, tmp_path / "s.ply")
    assert read_surface(tmp_path / "s.ply").n_triangles == revolve(sh).n_triangles
    with pytest.raises(ValueError, match="unsupported surface format"):
        write_surface(sh, tmp_path / "s.off3")
    bad = tmp_path / "trunc.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 3\n")   # meshio would hang here
    with pytest.raises(ValueError, match="trunc.ply"):
        read_surface(bad)
    bad = tmp_path / "junk.vtu"
    bad.write_bytes(b"\x00\x01junk")
    with pytest.raises(ValueError, match="junk.vtu"):
        read_surface(bad)
    write_contour(sh, tmp_path / "c.vtu")
    with pytest.raises(ValueError, match="no triangle"):
        read_surface(tmp_path / "c.vtu")
    with pytest.raises(FileNotFoundError):
        read_surface(tmp_path / "missing.ply")


def test_write_surface_passes_mesh_options_to_revolve(tmp_path):
    sh = sphere_shape()
    write_surface(sh, tmp_path / "s.vtu", 12, max_angle=0.2)
    back = read_surface(tmp_path / "s.vtu")
    ref = revolve(sh, 12, max_angle=0.2)
    assert back.n_triangles == ref.n_triangles and np.array_equal(back.triangles, ref.triangles)
