"""Microscope images: frames from a TIFF stack or a folder / glob of PNG and TIFF files,
and the vesicle's membrane outline found in each with sub-pixel accuracy.

The outline (:func:`find_outline`): the image minus its median background, signed so the
membrane is positive (dark in phase contrast, whose bright halo is then dropped; bright in
fluorescence; ``contrast="auto"`` takes the stronger extreme), smoothed by a Gaussian, and
its iso-contours at half the peak (scikit-image ``find_contours``, marching squares,
linear interpolation between pixels).  The vesicle is the largest closed contour; when a
closed contour lies inside it (the inner edge of the membrane line) the outline is their
midline, else the contour itself (the edge of a filled body).  Points are (x, y) = (column,
row) times the pixel size.
"""
from __future__ import annotations

import glob
from pathlib import Path

import numpy as np

from vesfem.core.errors import ParameterError

__all__ = ["IMAGE_SUFFIXES", "read_frames", "find_outline", "is_image_path"]

IMAGE_SUFFIXES = (".tif", ".tiff", ".png")
CONTRASTS = ("auto", "dark", "bright")


def is_image_path(path: str) -> bool:
    """Whether ``path`` names images: a folder, a glob pattern or an image file."""
    p = Path(path)
    return p.is_dir() or any(c in str(path) for c in "*?[") or p.suffix.lower() in IMAGE_SUFFIXES


def _read(path: Path) -> list[np.ndarray]:
    try:
        if path.suffix.lower() in (".tif", ".tiff"):
            import tifffile

            a = np.asarray(tifffile.imread(path), float)
        else:
            from skimage.io import imread

            a = np.asarray(imread(path), float)
    except Exception as e:   # noqa: BLE001 - every reader failure is an unreadable file
        raise ParameterError(f"{path}: unreadable image ({type(e).__name__}: "
                             f"{' '.join(str(e).split())[:200]})") from None
    if a.ndim == 3 and a.shape[-1] in (3, 4) and min(a.shape[:2]) > 4:   # RGB(A): grey
        a = a[..., :3].mean(axis=-1)
    if a.ndim == 2:
        return [a]
    if a.ndim == 3:
        return list(a)
    raise ParameterError(f"{path}: an image must be 2D or a stack of 2D frames, got shape "
                         f"{a.shape}")


def read_frames(path) -> list[tuple[str, np.ndarray]]:
    """[(label, 2D float image)] of a TIFF stack, an image file, a folder (its PNG/TIFF files,
    sorted) or a glob pattern; ParameterError when none is found or one is unreadable."""
    text = str(path)
    p = Path(text)
    if p.is_dir():
        files = sorted(f for f in p.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES)
    elif any(c in text for c in "*?["):
        files = sorted(Path(f) for f in glob.glob(text) if Path(f).suffix.lower()
                       in IMAGE_SUFFIXES)
    elif p.is_file():
        files = [p]
    else:
        raise ParameterError(f"{path}: no such file or folder")
    if not files:
        raise ParameterError(f"{path}: no {', '.join(IMAGE_SUFFIXES)} images found")
    out = []
    for f in files:
        if f.stat().st_size == 0:
            raise ParameterError(f"{f}: the file is empty")
        frames = _read(f)
        out += [(f.stem if len(frames) == 1 else f"{f.stem}:{k}", a) for k, a in enumerate(frames)]
    return out


def _closed(contours, min_points: int = 20) -> list[np.ndarray]:
    return [c for c in contours if len(c) >= min_points and np.allclose(c[0], c[-1])]


def _area(c: np.ndarray) -> float:
    x, y = c[:, 1], c[:, 0]
    return 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))


def find_outline(image: np.ndarray, pixel_size: float = 1.0, *, contrast: str = "auto",
                 smoothing: float = 1.0, name: str = "image") -> np.ndarray:
    """The vesicle outline (n, 2) of ``image`` in (x, y) = (column, row) × ``pixel_size``;
    ParameterError naming ``name`` when the image holds no closed outline."""
    from matplotlib.path import Path as MplPath
    from scipy.ndimage import gaussian_filter
    from scipy.spatial import cKDTree
    from skimage.measure import find_contours

    if contrast not in CONTRASTS:
        raise ParameterError(f"contrast must be one of {', '.join(CONTRASTS)}, got {contrast!r}")
    img = np.asarray(image, float)
    if img.ndim != 2 or min(img.shape) < 8 or not np.all(np.isfinite(img)):
        raise ParameterError(f"{name}: an image must be a finite 2D array of at least 8 x 8 "
                             f"pixels, got shape {img.shape}")
    dev = img - np.median(img)
    if contrast == "auto":
        contrast = "dark" if -np.percentile(dev, 0.2) > np.percentile(dev, 99.8) else "bright"
    signal = gaussian_filter(np.clip(-dev if contrast == "dark" else dev, 0.0, None), smoothing)
    peak = float(np.percentile(signal, 99.9))
    if not peak > 0:
        raise ParameterError(f"{name}: no closed outline in the image (it is flat)")
    closed = sorted(_closed(find_contours(signal, 0.5 * peak)), key=_area, reverse=True)
    if not closed:
        raise ParameterError(f"{name}: no closed outline in the image (the {contrast} "
                             "membrane line does not close inside the frame)")
    outer = closed[0]
    edge = MplPath(outer)
    inner = next((c for c in closed[1:] if _area(c) > 0.3 * _area(outer)
                  and edge.contains_points(c).all()), None)
    if inner is not None:
        _, k = cKDTree(inner).query(outer)
        outer = 0.5 * (outer + inner[k])
    return outer[:-1, ::-1] * pixel_size
