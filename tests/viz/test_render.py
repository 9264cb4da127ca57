"""Tests of vesfem.viz.render: GL detection, off-screen PNGs, gallery, matplotlib plots.

The analytic test shapes come from tests/shapes.py.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from tests import shapes
from vesfem.viz import render


def _rgb(path):
    img = imread(os.fspath(path))
    if img.dtype != np.uint8:
        img = np.round(img * 255).astype(np.uint8)
    return img[..., :3]


def _stats(img):
    """(fraction of background pixels, number of distinct colours, foreground mask)."""
    flat = img.reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    bg = colours[np.argmax(counts)]
    fg = np.any(img != bg, axis=-1)
    return 1.0 - fg.mean(), len(colours), fg, bg


# --------------------------------------------------------------------------
def test_check_gl_passes_here():
    info = render.check_gl()
    assert any(info["libraries"].values())
    assert info["probe"].startswith("GLPROBE 1 1")
    assert render.check_gl() == info   # cached


def test_check_gl_without_libraries(monkeypatch):
    monkeypatch.setattr(render, "_GL_STATE", None)
    monkeypatch.setattr(render.ctypes.util, "find_library", lambda name: None)
    with pytest.raises(RuntimeError, match="libgl1 libegl1"):
        render.check_gl()


def test_check_gl_probe_crash_is_an_error_not_a_segfault(monkeypatch):
    """A crashing probe (as vtk does with no GL) must become a RuntimeError here."""
    monkeypatch.setattr(render, "_GL_STATE", None)
    monkeypatch.setattr(render, "_PROBE", "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)")
    with pytest.raises(RuntimeError, match="segmentation fault.*libgl1 libegl1"):
        render.check_gl()
    monkeypatch.setattr(render, "_PROBE", "raise SystemExit(3)")
    with pytest.raises(RuntimeError, match="exit status 3"):
        render.check_gl()


# --------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["prolate", "neck1e-4"])
def test_render_shape_png_not_blank(tmp_path, name):
    sh = shapes.SHAPES[name]()
    out = render.render_shape(sh, tmp_path / "shape.png", window_size=(400, 500))
    img = _rgb(out)
    assert img.shape == (500, 400, 3)
    bg_frac, n_colours, fg, bg = _stats(img)
    assert np.all(bg == 255)                     # white background is the commonest colour
    assert 0.3 < bg_frac < 0.95                  # the shape covers a sensible part of the frame
    assert n_colours > 50                        # shading + colour map + bar + title
    # the shape itself sits in the middle: the central pixel is not background
    assert fg[250, 200]
    # the title is drawn near the top
    assert fg[:60].any()


def test_render_shape_fields_differ(tmp_path):
    sh = shapes.prolate_shape()
    a = _rgb(render.render_shape(sh, tmp_path / "h.png", window_size=(300, 300)))
    b = _rgb(render.render_shape(sh, tmp_path / "e.png", field="bending_energy_density",
                                 window_size=(300, 300)))
    assert a.shape == b.shape and np.any(a != b)
    with pytest.raises(ValueError, match="unknown field"):
        render.render_shape(sh, tmp_path / "x.png", field="gaussian")


def test_render_gallery(tmp_path):
    seq = [shapes.sphere_shape(), shapes.prolate_shape(), shapes.neck_shape(1e-3, R2=0.8),
           shapes.neck_shape(1e-4)]
    labels = ["S", "E", "N", "S+s"]
    out = render.render_gallery(seq, labels, tmp_path / "gallery.png", panel_size=(200, 300))
    img = _rgb(out)
    assert img.shape[0] == 300 and img.shape[1] > 4 * 200
    bg_frac, n_colours, fg, _ = _stats(img)
    assert n_colours > 50 and 0.3 < bg_frac < 0.97
    for k in range(4):   # every panel has a shape in its middle third
        panel = fg[100:200, k * 200:(k + 1) * 200]
        assert panel.mean() > 0.2, k
    assert fg[:, 4 * 200:].any()   # the shared scalar bar
    with pytest.raises(ValueError, match="labels"):
        render.render_gallery(seq, labels[:2], tmp_path / "g.png")


def test_export_html(tmp_path):
    import pyvista as pv

    sh = shapes.sphere_shape()
    pl = pv.Plotter(off_screen=True)
    have_trame = getattr(pl, "trame", None) is not None
    pl.close()
    if have_trame:
        out = render.export_html(sh, tmp_path / "s.html")
        assert Path(out).stat().st_size > 1000
    else:
        with pytest.raises(ImportError, match="pip install trame-pyvista"):
            render.export_html(sh, tmp_path / "s.html")


def test_show_without_display(monkeypatch):
    monkeypatch.setattr(render.sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not render.has_display()
    with pytest.raises(RuntimeError, match="no display"):
        render.show(shapes.sphere_shape())


# --------------------------------------------------------------------------
def test_plot_contour(tmp_path):
    seq = [shapes.sphere_shape(), shapes.prolate_shape(), shapes.neck_shape(1e-4)]
    out = render.plot_contour(seq, tmp_path / "contours.png", labels=["S", "E", "N"], dpi=80)
    img = _rgb(out)
    bg_frac, n_colours, fg, bg = _stats(img)
    assert np.all(bg == 255) and 0.5 < bg_frac < 0.995 and n_colours > 3
    # mirrored: the drawing (lines) is left-right symmetric about the r = 0 axis,
    # so the coloured (non-grey) pixel counts on either side of the plot centre balance
    col = (np.ptp(img.astype(int), axis=-1) > 60)
    xs = np.nonzero(col.any(axis=0))[0]
    centre = 0.5 * (xs.min() + xs.max())
    left, right = col[:, xs.min():int(centre)].sum(), col[:, int(centre) + 1:xs.max() + 1].sum()
    assert abs(left - right) < 0.35 * (left + right)
    with pytest.raises(ValueError, match="label"):
        render.plot_contour(seq, tmp_path / "c.png", labels=["one"])


def test_plot_curve(tmp_path):
    d = np.linspace(0.0, 0.3, 30)
    out = render.plot_curve([d, d], [1 + d, 1 + d ** 2], ["E", "N"], tmp_path / "e.png",
                            xlabel="Δ", ylabel="E/8π", marks=[(0.07, 1.07, "1")], dpi=80)
    bg_frac, n_colours, _, _ = _stats(_rgb(out))
    assert 0.5 < bg_frac < 0.999 and n_colours > 3
    out = render.plot_curve(d, np.exp(d), None, tmp_path / "log.png", logy=True, styles="o-")
    assert Path(out).stat().st_size > 1000
    with pytest.raises(ValueError):
        render.plot_curve([d, d], [d], None, tmp_path / "bad.png")
    with pytest.raises(ValueError):
        render.plot_curve(d, d[:-1], None, tmp_path / "bad.png")
