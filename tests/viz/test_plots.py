"""Tests of vesfem.viz.plots: matplotlib contours, curves and the E(Δ) phase sequence.

The analytic test shapes come from tests/shapes.py.
"""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from tests import shapes
from tests.viz.pixels import rgb, stats
from vesfem.viz import plots


def test_plot_contour(tmp_path):
    seq = [shapes.sphere_shape(), shapes.prolate_shape(), shapes.neck_shape(1e-4)]
    out = plots.plot_contour(seq, tmp_path / "contours.png", labels=["S", "E", "N"], dpi=80)
    img = rgb(out)
    bg_frac, n_colours, fg, bg = stats(img)
    assert np.all(bg == 255) and 0.5 < bg_frac < 0.995 and n_colours > 3
    # mirrored: the drawing (lines) is left-right symmetric about the r = 0 axis,
    # so the coloured (non-grey) pixel counts on either side of the plot centre balance
    col = (np.ptp(img.astype(int), axis=-1) > 60)
    xs = np.nonzero(col.any(axis=0))[0]
    centre = 0.5 * (xs.min() + xs.max())
    left, right = col[:, xs.min():int(centre)].sum(), col[:, int(centre) + 1:xs.max() + 1].sum()
    assert abs(left - right) < 0.35 * (left + right)
    with pytest.raises(ValueError, match="label"):
        plots.plot_contour(seq, tmp_path / "c.png", labels=["one"])


def test_plot_contour_of_one_shape(tmp_path):
    out = plots.plot_contour(shapes.sphere_shape(), tmp_path / "one.png", dpi=60)
    assert out == str(tmp_path / "one.png")
    bg_frac, n_colours, _, _ = stats(rgb(out))
    assert 0.5 < bg_frac < 0.999 and n_colours > 3


def test_plot_curve(tmp_path):
    d = np.linspace(0.0, 0.3, 30)
    out = plots.plot_curve([d, d], [1 + d, 1 + d ** 2], ["E", "N"], tmp_path / "e.png",
                           xlabel="Δ", ylabel="E/8π", marks=[(0.07, 1.07, "1")], dpi=80)
    bg_frac, n_colours, _, _ = stats(rgb(out))
    assert 0.5 < bg_frac < 0.999 and n_colours > 3
    out = plots.plot_curve(d, np.exp(d), None, tmp_path / "log.png", logy=True, styles="o-")
    assert Path(out).stat().st_size > 1000
    with pytest.raises(ValueError):
        plots.plot_curve([d, d], [d], None, tmp_path / "bad.png")
    with pytest.raises(ValueError):
        plots.plot_curve(d, d[:-1], None, tmp_path / "bad.png")
    with pytest.raises(ValueError, match="output path"):
        plots.plot_curve(d, d)


def test_plot_phase_sequence(tmp_path):
    """A made-up fixed-volume result with the fields fixed_volume_sequence returns."""
    def pts(delta, energy):
        return [SimpleNamespace(excess_area=x, energy=e)
                for x, e in zip(delta, energy, strict=True)]

    d = np.linspace(0.05, 0.35, 20)
    result = {
        "volume": 272.0, "radius_v": 4.02,
        "candidates": {"E": pts(d, 10 + 20 * d), "N": pts(d, 14 + 5 * d), "S": pts(d[:1], [9])},
        "points": pts(d, np.minimum(10 + 20 * d, 14 + 5 * d)),
        "transitions": [SimpleNamespace(delta=4 / 15, energy=10 + 80 / 15, order=1,
                                        before="E", after="N")],
    }
    out = plots.plot_phase_sequence(result, tmp_path / "seq.png", excess_area=(0.0, 0.4), dpi=60)
    assert out == str(tmp_path / "seq.png")
    img = rgb(out)
    assert img.shape[:2] == (300, 420)     # figsize (7, 5) at 60 dpi
    bg_frac, n_colours, _, bg = stats(img)
    assert np.all(bg == 255) and 0.5 < bg_frac < 0.999 and n_colours > 10
