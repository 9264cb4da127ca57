"""The m ≥ 1 verdicts of chapter 3: the candidate phases of one volume (C0 = 1 units;
:mod:`vesfem.phases.verdicts` has the keys they add)."""
from __future__ import annotations

import math

from vesfem.fem.onsets import Verdict, scan_branch
from vesfem.phases.verdicts import interpolated, verdict_of_lowest

__all__ = ["point_verdict", "with_verdict", "phase_at", "sequence_onsets"]


def point_verdict(q) -> Verdict | None:
    """The verdict of a :class:`~vesfem.phases.fixed_volume.candidates.PhasePoint`: stored, or of
    its Euler body (FEM) and every sphere of radius R in ``radii`` (C_l^(2)(σ, p; R) of
    (3.37)), per m the lowest; None for an Euler phase without its shape (loaded from the
    results database before verdicts were stored)."""
    from vesfem.fem.onsets import combined, sphere_verdict, verdict
    from vesfem.phases.fixed_volume.crossings import multiplet_spheres

    if q.nonaxisymmetric is not None:
        return verdict_of_lowest(q.nonaxisymmetric)
    parts = []
    if q.shape is not None:
        parts.append(verdict(q.shape))
    elif q.phase != "S" and multiplet_spheres(q.phase) is None and q.neck_radius != 0.0:
        return None
    parts += [sphere_verdict(q.sigma, q.pressure, r) for r in sorted(set(q.radii))]
    if not parts:
        return None
    return parts[0] if len(parts) == 1 else combined(parts)


def with_verdict(q):
    """``q`` carrying its verdict (``nonaxisymmetric``: λ_min of every m)."""
    from dataclasses import replace

    if q.nonaxisymmetric is not None:
        return q
    v = point_verdict(q)
    return q if v is None else replace(q, nonaxisymmetric=tuple(v.lowest))


def phase_at(volume: float, label: str, points, delta: float) -> Verdict | None:
    """The verdict of phase ``label`` at Δ: analytic for the sphere and a multiplet, a
    stored sample within 1e-7, else interpolated between the samples around Δ."""
    from vesfem.phases.fixed_volume.candidates import multiplet_points
    from vesfem.phases.fixed_volume.crossings import multiplet_spheres

    n = multiplet_spheres(label)
    if n is not None:
        return point_verdict(multiplet_points(volume, [delta], n)[0])
    known = [(q, point_verdict(q)) for q in points]
    known = [(q, v) for q, v in known if v is not None]
    if not known:
        return None
    if label == "S":
        return known[0][1]
    close = [v for q, v in known if abs(q.excess_area - delta) < 1e-7]
    if close:
        return close[0]
    inside = interpolated([v for _, v in known], [q.excess_area for q, _ in known], delta,
                          [q.energy for q, _ in known])
    if inside is not None:
        return inside
    # Δ just outside the samples (E at Δ = 0 starts at its first sample): the nearest
    return min(known, key=lambda item: abs(item[0].excess_area - delta))[1]


def sequence_onsets(volume: float, candidates: dict, xtol: float = 1e-4) -> list[dict]:
    """The onsets along every Euler candidate (E, E+ns in Δ; the necked families N,
    S+d_n in ln a): each sign change of λ_min(m) between samples, refined by Brent's
    method on solves of the phase (:func:`vesfem.phases.fixed_volume.crossings._at_delta`,
    ``_at_neck``) where the samples carry their shapes, else interpolated.  Each:
    ``branch``, ``m``, ``kind``, ``delta``, ``energy``, ``neck_radius`` (C0 = 1)."""
    from vesfem.phases.fixed_volume.candidates import from_shape
    from vesfem.phases.fixed_volume.crossings import _at_delta, _at_neck, multiplet_spheres

    out = []
    for label, pts in candidates.items():
        if label == "S" or multiplet_spheres(label) is not None:
            continue
        samples = [(q, point_verdict(q)) for q in pts]
        samples = [(q, v) for q, v in samples if v is not None]
        solved = [(q, v) for q, v in samples if q.shape is not None]
        refine = len(solved) >= 2         # else loaded from the database: interpolate
        if refine:                        # the analytic ends (kissing limit, onset) out
            samples = solved
        necked = refine and all(q.shape.state.ensemble.kind == "neck_V" and q.neck_radius
                                for q, _ in samples)
        if len(samples) < 2:
            continue
        qs = [q for q, _ in samples]
        values = [math.log(q.neck_radius) if necked else q.excess_area for q in qs]
        by_id = {id(q.shape): q for q in qs if q.shape is not None}

        def solve_at(x, near, label=label, necked=necked, by_id=by_id):
            q = by_id[id(near)]
            return (_at_neck if necked else _at_delta)(label, volume, [q], x).shape

        def also(shape, label=label):
            p = from_shape(label, volume, shape)
            return {"delta": p.excess_area, "energy": p.energy, "neck_radius": p.neck_radius}

        scan = scan_branch([q.shape for q in qs], "ln_neck_radius" if necked else "delta",
                           branch=label, values=values, known=[v for _, v in samples],
                           refine=refine, xtol=xtol, solve_at=solve_at, also=also)
        for o in scan.onsets:
            d = o.summary()
            if o.shape is None:     # interpolated: Δ and E linear between the samples
                k = values.index(o.bracket[0])
                t = (o.value - o.bracket[0]) / (o.bracket[1] - o.bracket[0])
                a, b = qs[k], qs[k + 1]
                d.update({"delta": a.excess_area + t * (b.excess_area - a.excess_area),
                          "energy": a.energy + t * (b.energy - a.energy),
                          "neck_radius": None})
            out.append(d)
    return out
