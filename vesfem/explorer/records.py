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
from types import SimpleNamespace

import numpy as np

from vesfem.core.contour import parallel_curvature_of
from vesfem.core.shape import Shape

__all__ = ["POINTS", "shape_record", "outline_record", "contour_record", "number"]

#: Contour nodes kept per shape (the page revolves each one on the fly).
POINTS = 96
_DIGITS = 7   # significant digits of the drawn r, z, H


def number(x) -> float | None:
    """A finite float rounded to 10 significant digits for the page, else None."""
    if x is None:
        return None
    x = float(x)
    return float(f"{x:.10g}") if math.isfinite(x) else None


def _thin(r, z, keep: int | None) -> np.ndarray:
    """At most :data:`POINTS` indices of the nodes (r, z), nearly evenly spaced in arc
    length, both ends and ``keep`` included."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r), np.diff(z)))])
    idx = np.unique(np.searchsorted(s, np.linspace(0.0, s[-1], min(s.size, POINTS)))
                    .clip(0, s.size - 1))
    if keep is not None:
        idx = np.unique(np.append(idx, keep))
    return idx


def _neck(r: np.ndarray) -> int | None:
    """The node of the neck of a meridian's radii ``r``, as for a solved shape."""
    return Shape.neck_index.fget(SimpleNamespace(r=r))


def _piece(r, z, h, keep: int | None = None) -> dict:
    idx = _thin(np.asarray(r, float), np.asarray(z, float), keep)
    return {key: [float(f"{x:.{_DIGITS}g}") for x in np.asarray(a, float)[idx]]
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
    """H along a polyline meridian from pole to pole: ψ of the chords (dr/ds = cos ψ,
    dz/ds = −sin ψ) at their midpoints, interpolated to the nodes (extrapolated to the
    end nodes), C_m = dψ/ds, C_p = sin ψ / r (C_m on the axis)."""
    dr, dz = np.diff(r), np.diff(z)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(dr, dz))])
    mid = 0.5 * (s[1:] + s[:-1])
    chord = np.unwrap(np.arctan2(-dz, dr))
    psi = np.interp(s, mid, chord)
    if mid.size > 1:
        slope = np.diff(chord)[[0, -1]] / np.diff(mid)[[0, -1]]
        psi[[0, -1]] = chord[[0, -1]] + slope * (s[[0, -1]] - mid[[0, -1]])
    c_m = np.gradient(psi, s)
    return 0.5 * (c_m + parallel_curvature_of(psi, r, c_m))


def outline_record(point, command: str) -> dict:
    """The record of a :class:`~vesfem.phases.fixed_volume.candidates.PhasePoint`
    (C0 = 1 units): its body's stored outline (H from the polyline) and its spheres; a
    pure multiplet is its spheres alone."""
    pieces, top = [], None
    if point.outline is not None:
        r, z = (np.asarray(a, float) for a in point.outline)
        pieces.append(_piece(r, z, _curvatures(r, z), _neck(r)))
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
    r = np.asarray(contour.r)
    h = 0.5 * (np.asarray(contour.c_meridional) + np.asarray(contour.c_parallel))
    rows = _rows([(c, row.get(c)) for c in ("v", "c0", "m", "m0", "alpha", "volume",
                                            "excess_area")] +
                 [("σ", row.get("sigma")), ("p", row.get("pressure")),
                  ("Δa", row.get("reduced_area_difference")),
                  ("neck radius", row.get("neck_radius"))])
    return {"pieces": [_piece(r, contour.z, h, _neck(r))], "units": "R_A = 1",
            "energy": number(row.get("energy")), "energy_name": "E", "numbers": rows,
            "stability": None, "command": command, "note": ""}
