"""Synthetic microscope data made from solved shapes: outlines (posed, wiggled by
thermal-like modes, noised, with a missing arc) and images (phase contrast with its halo,
or fluorescence; blurred and noised), for the tests, the example and the benchmark.

The wiggle is a normal displacement δn(s) = Σ_q (a_q cos 2πqs/L + b_q sin 2πqs/L) with
Gaussian a_q, b_q of variance ∝ q⁻⁴ (q ≥ 3: a bending-dominated spectrum; q = 2 would
change the fitted state itself), scaled to the given rms.
"""
from __future__ import annotations

import numpy as np

from vesfem.fitting.geometry import full_section, signed_distances, to_image

__all__ = ["synthetic_outline", "render_image", "section_of_shape", "HALO"]

#: The phase-contrast halo outside the membrane: (distance, width) in line widths.
HALO = (5.0, 1.5)


def section_of_shape(shape) -> np.ndarray:
    """The (K, 2) half section of a solved shape, oriented as the families store theirs."""
    from vesfem.fitting.family import _bud_down, section_of

    flip = not shape.symmetric and _bud_down(shape.r, shape.z)
    return section_of(shape.r, shape.z, flip)


def _resampled(poly: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, float]:
    closed = np.vstack([poly, poly[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(closed, axis=0).T))])
    t = np.linspace(0.0, s[-1], n, endpoint=False)
    p = np.column_stack([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])])
    tangent = np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)
    tangent /= np.maximum(np.hypot(*tangent.T), 1e-300)[:, None]
    return p, np.column_stack([tangent[:, 1], -tangent[:, 0]]), float(s[-1])


def synthetic_outline(section: np.ndarray, *, centre=(0.0, 0.0), radius: float = 1.0,
                      angle: float = 0.0, n_points: int = 200, wiggle: float = 0.0,
                      noise: float = 0.0, missing: float = 0.0, rng=None) -> np.ndarray:
    """Points (n, 2) along the section's outline in the image plane: posed (centre, R_A =
    ``radius``, axis ``angle``), wiggled by thermal-like modes of rms ``wiggle`` (R_A units),
    noised by Gaussian ``noise`` (input units), a ``missing`` share of the perimeter left
    out, any start and direction."""
    rng = np.random.default_rng(rng)
    p, normal, length = _resampled(full_section(section), n_points)
    if wiggle > 0:
        s = np.arange(n_points) / n_points
        q = np.arange(3, 25)[:, None]
        amp = rng.normal(size=(2, len(q), 1)) / q**2
        dn = np.sum(amp[0] * np.cos(2 * np.pi * q * s) + amp[1] * np.sin(2 * np.pi * q * s), 0)
        p = p + (wiggle / np.sqrt(np.mean(dn**2)) * dn)[:, None] * normal
    pts = to_image(p, centre, radius, angle)
    pts += rng.normal(scale=noise, size=pts.shape) if noise > 0 else 0.0
    pts = np.roll(pts, int(rng.integers(n_points)), axis=0)
    if missing > 0:
        pts = pts[:int(round((1.0 - missing) * n_points))]
    return pts[::-1] if rng.random() < 0.5 else pts


def render_image(outline: np.ndarray, shape: tuple[int, int], *, kind: str = "phase",
                 width: float = 1.0, blur: float = 1.0, noise: float = 0.02,
                 background: float = 0.5, rng=None) -> np.ndarray:
    """A grey image (rows, columns) of the closed ``outline`` given in pixel coordinates
    (x = column, y = row): ``kind`` "phase" draws a dark membrane line with a bright halo
    outside (:data:`HALO`), "fluorescence" a bright line; then a Gaussian blur of ``blur``
    px and noise."""
    from scipy.ndimage import gaussian_filter

    rng = np.random.default_rng(rng)
    rows, cols = np.mgrid[0:shape[0], 0:shape[1]]
    grid = np.column_stack([cols.ravel(), rows.ravel()]).astype(float)
    d = signed_distances(grid, np.asarray(outline, float)).reshape(shape)
    line = np.exp(-0.5 * (d / width) ** 2)
    if kind == "phase":
        halo = np.exp(-0.5 * ((d - HALO[0] * width) / (HALO[1] * width)) ** 2)
        img = background - 0.35 * line + 0.15 * halo
    elif kind == "fluorescence":
        img = background * 0.2 + 0.6 * line
    else:
        raise ValueError(f"kind must be 'phase' or 'fluorescence', got {kind!r}")
    img = gaussian_filter(img, blur) if blur > 0 else img
    return img + rng.normal(scale=noise, size=shape)
