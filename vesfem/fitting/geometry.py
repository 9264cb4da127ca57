"""Outline geometry: validation of a measured outline, its moments, the pose map between
the image plane and a model section, and point-to-outline distances.

A pose is (centre c, size s = R_A in input units, axis angle θ): the model's symmetry
axis +z points along (cos θ, sin θ) of the input coordinates, the section's r axis along
(sin θ, −cos θ), so a model point (r, z) lies at c + s (r (sin θ, −cos θ) + z (cos θ, sin θ)).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from vesfem.core.errors import ParameterError

__all__ = ["MIN_POINTS", "MAX_GAP", "Outline", "outline", "to_model_frame", "full_section",
           "polygon_area", "distances", "signed_distances", "segments_cross"]

MIN_POINTS = 20
#: The largest share of the perimeter a gap (a missing arc's chord) may take: beyond it the
#: outline is open, not partial.
MAX_GAP = 0.3


@dataclass(frozen=True)
class Outline:
    """A validated outline: ``points`` (n, 2) in order along it; ``gap`` the share of the
    closed perimeter taken by its largest gap (a missing arc when it is well above the
    point spacing); ``partial`` whether one was found."""

    points: np.ndarray
    gap: float
    partial: bool

    @property
    def centroid(self) -> np.ndarray:
        return polygon_centroid(self.points)

    @property
    def area(self) -> float:
        return abs(polygon_area(self.points))

    def principal_angle(self) -> float:
        """Angle of the long axis of the points' second moments (rad)."""
        d = self.points - self.centroid
        c = d.T @ d
        w, vec = np.linalg.eigh(c)
        return float(np.arctan2(vec[1, 1], vec[0, 1]))


def polygon_area(p: np.ndarray) -> float:
    """Signed shoelace area of the closed polygon ``p`` (positive counter-clockwise)."""
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def polygon_centroid(p: np.ndarray) -> np.ndarray:
    x, y = p[:, 0], p[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    a = 0.5 * np.sum(cross)
    if abs(a) < 1e-300:
        return p.mean(axis=0)
    return np.array([np.sum((x + np.roll(x, -1)) * cross), np.sum((y + np.roll(y, -1)) * cross)]) \
        / (6.0 * a)


def segments_cross(p: np.ndarray, closed: bool = True, block: int = 512) -> bool:
    """Whether two non-adjacent edges of the polyline ``p`` cross (closed: with the edge
    from the last point to the first)."""
    a = p if not closed else np.vstack([p, p[:1]])
    s0, d = a[:-1], np.diff(a, axis=0)
    n = len(d)
    for i0 in range(0, n, block):
        i = np.arange(i0, min(n, i0 + block))[:, None]
        j = np.arange(n)[None, :]
        keep = (j > i + 1) & ~(closed & (i == 0) & (j == n - 1))
        if not keep.any():
            continue
        pi, di, pj, dj = s0[i], d[i], s0[j], d[j]
        den = di[..., 0] * dj[..., 1] - di[..., 1] * dj[..., 0]
        w = pj - pi
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[..., 0] * dj[..., 1] - w[..., 1] * dj[..., 0]) / den
            u = (w[..., 0] * di[..., 1] - w[..., 1] * di[..., 0]) / den
        hit = keep & (den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
        if hit.any():
            return True
    return False


def outline(points, name: str = "outline") -> Outline:
    """Validate measured points ``(n, 2)`` given in order along a closed outline (any start,
    either direction): ParameterError naming ``name`` for fewer than :data:`MIN_POINTS`
    points, non-finite or repeated-only points, an open outline (a gap of more than
    :data:`MAX_GAP` of the perimeter) or a self-intersecting one."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ParameterError(f"{name}: points must be an (n, 2) array of x, y, got shape "
                             f"{p.shape}")
    if not np.all(np.isfinite(p)):
        raise ParameterError(f"{name}: points must be finite numbers (found NaN or inf)")
    keep = np.concatenate([[True], np.any(np.diff(p, axis=0) != 0, axis=1)])
    p = p[keep]
    if len(p) > 1 and np.all(p[-1] == p[0]):
        p = p[:-1]
    if len(p) < MIN_POINTS:
        raise ParameterError(f"{name}: an outline needs at least {MIN_POINTS} distinct points, "
                             f"got {len(p)}")
    steps = np.hypot(*np.diff(np.vstack([p, p[:1]]), axis=0).T)
    perimeter = float(steps.sum())
    spread = np.linalg.svd(p - p.mean(axis=0), compute_uv=False)
    if perimeter <= 0 or spread[1] <= 1e-9 * spread[0]:
        raise ParameterError(f"{name}: the points enclose no area (all on a line)")
    k = int(np.argmax(steps))
    gap = float(steps[k] / perimeter)
    if gap > MAX_GAP:
        raise ParameterError(f"{name}: the outline is open: its largest gap is {gap:.0%} of the "
                             f"perimeter (at most {MAX_GAP:.0%} for a partial outline)")
    partial = steps[k] > 8.0 * float(np.median(steps))
    if partial:   # start after the gap, so the polyline has no closing edge
        p = np.roll(p, -(k + 1), axis=0)
    if segments_cross(p, closed=not partial):
        raise ParameterError(f"{name}: the outline intersects itself (points must follow the "
                             "outline in order)")
    return Outline(p, gap, bool(partial))


def to_model_frame(points: np.ndarray, centre, size: float, angle: float) -> np.ndarray:
    """Image-plane points in the model frame (r, z) of the pose (R_A = 1 units)."""
    d = (points - np.asarray(centre)) / size
    c, s = np.cos(angle), np.sin(angle)
    return np.column_stack([d[:, 0] * s - d[:, 1] * c, d[:, 0] * c + d[:, 1] * s])


def to_image(section: np.ndarray, centre, size: float, angle: float) -> np.ndarray:
    """Model-frame points (r, z) in the image plane."""
    c, s = np.cos(angle), np.sin(angle)
    r, z = section[:, 0], section[:, 1]
    return np.asarray(centre) + size * np.column_stack([r * s + z * c, -r * c + z * s])


def full_section(half: np.ndarray) -> np.ndarray:
    """The closed meridian section (both sides, 2K − 2 points) from the half section
    (K, 2) running from the north pole to the south pole."""
    other = half[-2:0:-1] * np.array([-1.0, 1.0])
    return np.vstack([half, other])


def distances(q: np.ndarray, poly: np.ndarray, tree: cKDTree | None = None) -> np.ndarray:
    """Distance from each point of ``q`` to the closed polygon ``poly`` (to the nearer of
    the two edges at its nearest vertex)."""
    tree = cKDTree(poly) if tree is None else tree
    _, k = tree.query(q)
    n = len(poly)
    best = np.full(len(q), np.inf)
    for a, b in ((k, (k + 1) % n), ((k - 1) % n, k)):
        pa, ab = poly[a], poly[b] - poly[a]
        t = np.clip(np.einsum("ij,ij->i", q - pa, ab) / np.maximum(
            np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(q - pa - t[:, None] * ab).T))
    return best


def signed_distances(q: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """:func:`distances`, negative inside the polygon (even-odd rule)."""
    from matplotlib.path import Path

    d = distances(q, poly)
    inside = Path(poly).contains_points(q)
    return np.where(inside, -d, d)
