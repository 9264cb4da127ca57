"""The one Contour record of an axisymmetric shape, and its quadratures: A, V, M, G.

A contour runs from the north pole to the south pole (r = 0 at both ends);
ψ is the tangent angle from the radial direction (r' = cos ψ, z' = −sin ψ),
C_m = ψ', C_p = sin ψ / r (3.7).  These routines evaluate integrals by
quadrature on sampled contours: they build initial guesses and check results,
while the solver integrates the same quantities alongside the shape equations.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Contour:
    """A sampled meridian, north pole → south pole: arclength s, r, z, tangent angle ψ,
    C_m = dψ/ds and C_p = sin ψ / r.

    ``c_parallel`` is computed from ψ and r when not given (with C_p = C_m at the poles,
    where r = 0).  This is the one contour record: solved shapes, FEM solutions, contour
    files and trial contours for guesses all hold one.
    """

    s: np.ndarray
    r: np.ndarray
    z: np.ndarray
    psi: np.ndarray
    c_meridional: np.ndarray
    c_parallel: np.ndarray | None = None

    def __post_init__(self):
        if self.c_parallel is None:
            object.__setattr__(self, "c_parallel",
                               parallel_curvature_of(self.psi, self.r, self.c_meridional))

    def scaled(self, factor: float) -> Contour:
        """All lengths multiplied by ``factor`` (curvatures divided by it)."""
        return Contour(self.s * factor, self.r * factor, self.z * factor, self.psi,
                       self.c_meridional / factor, self.c_parallel / factor)

    def with_radius(self, r: np.ndarray) -> Contour:
        """The same contour with radii ``r`` (C_p recomputed)."""
        return Contour(self.s, r, self.z, self.psi, self.c_meridional)

    @property
    def length(self) -> float:
        return float(self.s[-1])


def parallel_curvature_of(psi, r, c_meridional) -> np.ndarray:
    """C_p = sin ψ / r, and C_p = C_m where r = 0 (the poles)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        cp = np.sin(psi) / r
    return np.where(r > 0, cp, c_meridional)


def contour_from_curve(r, z, n: int = 401) -> Contour:
    """Resample a polyline (north pole → south pole) by arclength with splines."""
    from scipy.interpolate import CubicSpline

    r, z = np.asarray(r, float), np.asarray(z, float)
    seg = np.hypot(np.diff(r), np.diff(z))
    keep = np.concatenate([[True], seg > 0])
    r, z = r[keep], z[keep]
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r), np.diff(z)))])
    rs, zs = CubicSpline(s, r), CubicSpline(s, z)
    t = np.linspace(0.0, s[-1], n)
    psi = np.unwrap(np.arctan2(-zs(t, 1), rs(t, 1)))
    psi -= psi[0]
    u = CubicSpline(t, psi)(t, 1)
    rr = rs(t)
    rr[0] = rr[-1] = 0.0
    return Contour(t, rr, zs(t) - zs(t[0]), psi, u)


def contour_from_pieces(curvatures, lengths, n: int = 2001) -> Contour:
    """Contour of piecewise-constant meridional curvature, integrated from the pole.

    ψ is piecewise linear (exact); r' = cos ψ and z' = −sin ψ by the trapezoid rule.
    """
    from scipy.integrate import cumulative_trapezoid

    knots = np.concatenate([[0.0], np.cumsum(lengths)])
    psi_knots = np.concatenate([[0.0], np.cumsum(np.multiply(curvatures, lengths))])
    t = np.linspace(0.0, knots[-1], n)
    psi = np.interp(t, knots, psi_knots)
    piece = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(lengths) - 1)
    u = np.asarray(curvatures, float)[piece]
    r = cumulative_trapezoid(np.cos(psi), t, initial=0.0)
    z = cumulative_trapezoid(-np.sin(psi), t, initial=0.0)
    return Contour(t, r, z, psi, u)


def integrals(c: Contour) -> dict:
    """A, V, M = ½∮(C1+C2) dA and G = ½∮(C1+C2)² dA by trapezoidal quadrature."""
    cm, cp = c.c_meridional, c.c_parallel
    trap = np.trapezoid
    return {
        "area": 2 * np.pi * trap(c.r, c.s),
        "volume": np.pi * trap(c.r**2 * np.sin(c.psi), c.s),
        "mean_curvature_integral": np.pi * trap(c.r * cm + np.sin(c.psi), c.s),
        "bending": np.pi * trap(c.r * (cm + cp) ** 2, c.s),
    }


def unit_area(c: Contour) -> Contour:
    """Scale a contour to area 4π (R_A = 1)."""
    return c.scaled(np.sqrt(4 * np.pi / integrals(c)["area"]))


def reduced_volume(c: Contour) -> float:
    """v = V / (4π R_A³/3)."""
    ii = integrals(c)
    ra = np.sqrt(ii["area"] / (4 * np.pi))
    return ii["volume"] / (4 * np.pi * ra**3 / 3)


def self_intersects(r, z, block: int = 1 << 18) -> bool:
    """Whether the meridian polyline (r, z) crosses itself (non-adjacent segments).

    Two segments can cross only where their z-ranges overlap, so the segments are
    sorted by their lower z and each is tested against those whose lower z lies in its
    own z-range (widened by 1e-9 of the contour's size): O(n log n) for a meridian,
    which meets any height a few times, instead of all n² pairs.  A pair crosses when
    the crossing parameters of both segments lie strictly inside (0, 1).
    """
    r, z = np.asarray(r, float), np.asarray(z, float)
    p0 = np.stack([r[:-1], z[:-1]], axis=1)
    d = np.stack([np.diff(r), np.diff(z)], axis=1)
    n = len(d)
    lo = np.minimum(z[:-1], z[1:])
    hi = np.maximum(z[:-1], z[1:]) + 1e-9 * (np.ptp(z) + np.ptp(r)) if n else lo
    order = np.argsort(lo, kind="stable")
    # the k-th segment in z-order meets those from k + 1 up to stop[k] (exclusive)
    stop = np.searchsorted(lo[order], hi[order], side="right")
    counts = np.maximum(stop - np.arange(1, n + 1), 0)
    starts = np.cumsum(counts) - counts
    first = 0
    while first < n:   # about ``block`` pairs at a time
        last = max(first + 1, int(np.searchsorted(starts, starts[first] + block, "right")))
        k = np.repeat(np.arange(first, last), counts[first:last])
        partner = k + 1 + np.arange(k.size) - np.repeat(starts[first:last] - starts[first],
                                                         counts[first:last])
        if _crossing(p0, d, order[k], order[partner]):
            return True
        first = last
    return False


def _crossing(p0, d, i, j) -> bool:
    """Whether any segment pair (i, j), |i − j| > 1, crosses at interior points of both."""
    keep = np.abs(i - j) > 1
    i, j = i[keep], j[keep]
    da, db = d[i], d[j]
    rel = p0[j] - p0[i]
    denom = da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (rel[:, 0] * db[:, 1] - rel[:, 1] * db[:, 0]) / denom
        u = (rel[:, 0] * da[:, 1] - rel[:, 1] * da[:, 0]) / denom
    return bool(np.any((t > 0) & (t < 1) & (u > 0) & (u < 1) & (denom != 0)))
