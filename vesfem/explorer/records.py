"""One stored shape as what the explorer page draws: its meridian pieces (r, z and the
mean curvature H along them), its numbers, its m ≥ 1 stability and the command that
solves it again.

A record is plain JSON: ``pieces`` (each ``r``, ``z``, ``h``: the body's contour from
pole to pole, thinned to at most :data:`POINTS` nodes with the neck kept, and one
piece per companion sphere, H = 1/R), ``units``, ``energy`` (κ units) and
``energy_name``, ``numbers`` ([label, value] rows), ``stability`` ([[m, λ], ...] or
None) and ``command``.  H = (C_m + C_p)/2 (docs/CONVENTIONS.md); a contour known only
as (r, z) gets C_m = dψ/ds and C_p = sin ψ / r from the polyline.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["POINTS", "shape_record", "outline_record", "contour_record", "number"]

#: Contour nodes kept per shape (the page revolves each one on the fly).
POINTS = 96
_SIGNIFICANT = 6


def number(x) -> float | None:
    """A finite float rounded to 10 significant digits for the page, else None."""
    if x is None:
        return None
    x = float(x)
    return float(f"{x:.10g}") if math.isfinite(x) else None


def _thin(n: int, keep: int | None) -> np.ndarray:
    """At most :data:`POINTS` indices of ``n`` nodes, both ends and ``keep`` included."""
    idx = np.unique(np.linspace(0, n - 1, min(n, POINTS)).round().astype(int))
    if keep is not None:
        idx = np.unique(np.append(idx, keep))
    return idx


def _piece(r, z, h, keep: int | None = None) -> dict:
    idx = _thin(len(r), keep)
    return {key: [round(float(x), _SIGNIFICANT) for x in np.asarray(a)[idx]]
            for key, a in (("r", r), ("z", z), ("h", h))}


def _spheres(radii, top: float) -> list[dict]:
    """Meridians of companion spheres (radius R, H = 1/R) stacked above ``top``."""
    out, theta = [], np.linspace(0.0, math.pi, 25)
    for radius in radii:
        centre = top + radius * 1.1
        out.append(_piece(radius * np.sin(theta), centre + radius * np.cos(theta),
                          np.full(theta.size, 1.0 / radius)))
        top = centre + radius
    return out


def _rows(pairs) -> list[list]:
    return [[label, number(x)] for label, x in pairs if number(x) is not None]


def shape_record(shape, energy: float, energy_name: str, command: str, *,
                 numbers=(), stability=None, note: str = "") -> dict:
    """The record of a solved :class:`~vesfem.core.shape.Shape` (R_A = 1 units), its
    ``energy`` (the diagram's energy of it, named ``energy_name``) first among its
    numbers."""
    pieces = [_piece(shape.r, shape.z, shape.mean_curvature, shape.neck_index)]
    rows = _rows([("v", shape.v), ("c0", shape.c0), ("m0", shape.m0), ("α", shape.alpha),
                  ("G (bending)", shape.bending_energy), ("σ", shape.sigma),
                  ("p", shape.pressure), ("c̄0 = −q/2", shape.c0_bar),
                  ("Δa", shape.reduced_area_difference), ("m = 4πΔa", shape.m),
                  ("neck radius", shape.neck_radius), *numbers])
    return {"pieces": pieces, "units": "R_A = 1", "energy": number(energy),
            "energy_name": energy_name, "numbers": rows,
            "stability": None if stability is None else [[int(m), number(x)]
                                                         for m, x in stability],
            "command": command, "note": note}


def _curvatures(r: np.ndarray, z: np.ndarray) -> np.ndarray:
    """H along a polyline meridian from pole to pole (ψ from the chords, dr/ds = cos ψ,
    dz/ds = −sin ψ)."""
    dr, dz = np.diff(r), np.diff(z)
    ds = np.hypot(dr, dz)
    s = np.concatenate([[0.0], np.cumsum(ds)])
    mid = 0.5 * (s[1:] + s[:-1])
    psi = np.unwrap(np.arctan2(-dz, dr))
    psi = np.interp(s, mid, psi)
    c_m = np.gradient(psi, s)
    with np.errstate(divide="ignore", invalid="ignore"):
        c_p = np.where(r > 1e-9 * s[-1], np.sin(psi) / r, c_m)
    h = 0.5 * (c_m + c_p)
    h[0], h[-1] = h[1], h[-2]     # the one-sided differences at the poles
    return h


def outline_record(point, command: str) -> dict:
    """The record of a :class:`~vesfem.phases.fixed_volume.candidates.PhasePoint`
    (C0 = 1 units): its body's stored outline (H from the polyline) and its spheres; a
    pure multiplet is its spheres alone."""
    pieces, top = [], None
    if point.outline is not None:
        r, z = (np.asarray(a, float) for a in point.outline)
        neck = None if point.neck_radius is None else int(np.argmin(
            np.where((np.arange(r.size) > 0) & (np.arange(r.size) < r.size - 1), r, np.inf)))
        pieces.append(_piece(r, z, _curvatures(r, z), neck))
        top = float(z.max())
    radii = list(point.radii)
    if radii:
        pieces += _spheres(radii, top if top is not None else -radii[0] * 1.1)
    rows = _rows([("V", point.volume), ("Δ", point.excess_area), ("σ", point.sigma),
                  ("p", point.pressure), ("neck radius", point.neck_radius),
                  *((f"sphere {i + 1} radius", x) for i, x in enumerate(radii))])
    return {"pieces": pieces, "units": "C0 = 1", "energy": number(point.energy),
            "energy_name": "E", "numbers": rows,
            "stability": None if point.nonaxisymmetric is None else
            [[int(m), number(x)] for m, x in point.nonaxisymmetric],
            "command": command, "note": ""}


def contour_record(contour, row, command: str) -> dict:
    """The record of a sweep point: its stored ``contour`` (R_A = 1 units) and the
    numbers of its ``row`` (a mapping of the points table's columns)."""
    psi, r = np.asarray(contour.psi), np.asarray(contour.r)
    with np.errstate(divide="ignore", invalid="ignore"):
        c_p = np.where(r > 1e-12, np.sin(psi) / r, contour.c_meridional)
    h = 0.5 * (np.asarray(contour.c_meridional) + c_p)
    interior = r[1:-1]
    neck = None if row.get("neck_radius") is None or interior.size == 0 else \
        1 + int(np.argmin(interior))
    rows = _rows([(c, row.get(c)) for c in ("v", "c0", "m", "m0", "alpha", "volume",
                                            "excess_area")] +
                 [("σ", row.get("sigma")), ("p", row.get("pressure")),
                  ("Δa", row.get("reduced_area_difference")),
                  ("neck radius", row.get("neck_radius"))])
    return {"pieces": [_piece(r, contour.z, h, neck)], "units": "R_A = 1",
            "energy": number(row.get("energy")), "energy_name": "E", "numbers": rows,
            "stability": None, "command": command, "note": ""}
