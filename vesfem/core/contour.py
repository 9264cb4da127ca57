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
            with np.errstate(divide="ignore", invalid="ignore"):
                cp = np.sin(self.psi) / self.r
            object.__setattr__(self, "c_parallel", np.where(self.r > 0, cp, self.c_meridional))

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


def self_intersects(r, z, chunk: int = 512) -> bool:
    """Whether the meridian polyline (r, z) crosses itself (non-adjacent segments)."""
    p0 = np.stack([r[:-1], z[:-1]], axis=1)
    d = np.stack([np.diff(r), np.diff(z)], axis=1)
    n = len(d)
    for start in range(0, n, chunk):
        a0, da = p0[start:start + chunk, None, :], d[start:start + chunk, None, :]
        rel = p0[None, :, :] - a0
        denom = da[..., 0] * d[None, :, 1] - da[..., 1] * d[None, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (rel[..., 0] * d[None, :, 1] - rel[..., 1] * d[None, :, 0]) / denom
            u = (rel[..., 0] * da[..., 1] - rel[..., 1] * da[..., 0]) / denom
        i = np.arange(start, min(start + chunk, n))[:, None]
        j = np.arange(n)[None, :]
        hit = (np.abs(i - j) > 1) & (t > 0) & (t < 1) & (u > 0) & (u < 1) & (denom != 0)
        if np.any(hit):
            return True
    return False
