"""Tests of vesfem.viz.scene: off-screen PNGs, the gallery, HTML, the window.

The analytic test shapes come from tests/shapes.py.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests import shapes
from tests.viz.pixels import rgb, stats
from vesfem.viz import opengl, scene


def test_importing_vesfem_does_not_import_pyvista():
    """pyvista/vtk are lazy imports: loading every io and viz module leaves them out."""
    code = ("import sys, vesfem, vesfem.io.surface, vesfem.io.contour_mesh, vesfem.io.files, "
            "vesfem.viz.opengl, vesfem.viz.scene, vesfem.viz.plots\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('pyvista', 'vtk', "
            "'vtkmodules')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]"


def test_render_shape_checks_gl_first(tmp_path, monkeypatch):
    def no_gl(*a, **k):
        raise RuntimeError("no OpenGL library found")

    monkeypatch.setattr(opengl, "check_gl", no_gl)
    for call in (lambda: scene.render_shape(shapes.sphere_shape(), tmp_path / "x.png"),
                 lambda: scene.render_gallery([shapes.sphere_shape()], ["S"], tmp_path / "g.png")):
        with pytest.raises(RuntimeError, match="no OpenGL"):
            call()
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("name", ["prolate", "neck1e-4"])
def test_render_shape_png_not_blank(tmp_path, name):
    sh = shapes.SHAPES[name]()
    out = scene.render_shape(sh, tmp_path / "shape.png", window_size=(400, 500))
    img = rgb(out)
    assert img.shape == (500, 400, 3)
    bg_frac, n_colours, fg, bg = stats(img)
    assert np.all(bg == 255)                     # white background is the commonest colour
    assert 0.3 < bg_frac < 0.95                  # the shape covers a sensible part of the frame
    assert n_colours > 50                        # shading + colour map + bar + title
    # the shape itself sits in the middle: the central pixel is not background
    assert fg[250, 200]
    # the title is drawn near the top
    assert fg[:60].any()


def test_render_shape_fields_differ(tmp_path):
    sh = shapes.prolate_shape()
    a = rgb(scene.render_shape(sh, tmp_path / "h.png", window_size=(300, 300)))
    b = rgb(scene.render_shape(sh, tmp_path / "e.png", field="bending_energy_density",
                               window_size=(300, 300)))
    assert a.shape == b.shape and np.any(a != b)
    with pytest.raises(ValueError, match="unknown field"):
        scene.render_shape(sh, tmp_path / "x.png", field="gaussian")


def test_render_gallery(tmp_path):
    seq = [shapes.sphere_shape(), shapes.prolate_shape(), shapes.neck_shape(1e-3, R2=0.8),
           shapes.neck_shape(1e-4)]
    labels = ["S", "E", "N", "S+s"]
    out = scene.render_gallery(seq, labels, tmp_path / "gallery.png", panel_size=(200, 300))
    img = rgb(out)
    assert img.shape[0] == 300 and img.shape[1] > 4 * 200
    bg_frac, n_colours, fg, _ = stats(img)
    assert n_colours > 50 and 0.3 < bg_frac < 0.97
    for k in range(4):   # every panel has a shape in its middle third
        panel = fg[100:200, k * 200:(k + 1) * 200]
        assert panel.mean() > 0.2, k
    assert fg[:, 4 * 200:].any()   # the shared scalar bar
    with pytest.raises(ValueError, match="labels"):
        scene.render_gallery(seq, labels[:2], tmp_path / "g.png")


def test_export_html(tmp_path):
    import pyvista as pv

    sh = shapes.sphere_shape()
    pl = pv.Plotter(off_screen=True)
    have_trame = getattr(pl, "trame", None) is not None
    pl.close()
    if have_trame:
        out = scene.export_html(sh, tmp_path / "s.html")
        assert Path(out).stat().st_size > 1000
    else:
        with pytest.raises(ImportError, match="pip install trame-pyvista"):
            scene.export_html(sh, tmp_path / "s.html")


def test_show_without_display(monkeypatch):
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not opengl.has_display()
    with pytest.raises(RuntimeError, match="no display"):
        scene.show(shapes.sphere_shape())
