"""The m ≥ 1 verdict of what the diagrams print, and their non-axisymmetric onset lines.

Every diagram of vesfem is assembled from a few kinds of solved branches
(:mod:`vesfem.fem.onsets` has the physics): the ΔA pear branch and the SC symmetric
branch of one v (:class:`~vesfem.phases.budding.EnergyBranch`: Figs. 4.1, 4.2 and the
SC sections, whose m ≥ 1 spectra are shared because they depend only on the contour and
the multipliers), and the candidate phases of one volume (:class:`~vesfem.phases.
candidates.PhasePoint` samples in Δ: chapter 3).  Here those branches are scanned
once each and the verdict is attached to the JSON entries:

* a phase point, branch point or row: ``stable_all_m`` (no negative eigenvalue for any
  m = 1 … 6) and ``lowest_nonaxisymmetric`` ``{"m", "eigenvalue"}`` (λ normalised by
  ∫ δn² dA/R_A⁴ of the body; a sphere: C_l^(2) of (3.37) with its own radius);
* a transition: the same for the phases on either side (``…_from``, ``…_to``) and
  ``stable_all_m`` of both;
* ``nonaxisymmetric_onsets``: where a branch first loses (or regains) stability to
  some m ≥ 1.

Values between computed shapes are interpolated per m (linear in the branch
coordinate), as the diagrams' own lines are.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vesfem.fem.onsets import M_MAX, BranchScan, Verdict, scan_branch, verdict_fields

__all__ = ["branch_scan", "interpolated", "transition_fields", "onset_rows", "mapped_onsets",
           "lines_of"]

FOUR_PI = 4.0 * math.pi


def branch_scan(branch, parameter: str, refine: bool = True, m_max: int = M_MAX
                ) -> BranchScan:
    """:func:`~vesfem.fem.onsets.scan_branch` of an EnergyBranch (``parameter`` "m" for
    the ΔA pear branch, "c0" for the SC symmetric branch), refined on the chord."""
    values = branch.m if parameter == "m" else [float(getattr(s, parameter))
                                                for s in branch.shapes]
    return scan_branch(branch.shapes, parameter, branch=branch.name, values=list(values),
                       refine=refine, m_max=m_max)


def interpolated(lowest: Sequence[Verdict], coordinate, x: float, weight=None
                 ) -> Verdict | None:
    """The verdict at ``x`` of a branch whose shapes have ``lowest`` verdicts at
    ``coordinate`` values: per m linear in the coordinate on the segment that
    contains x (the lowest ``weight``, e.g. the energy, where several do: a branch
    folded in that coordinate); None when no segment contains x."""
    c = np.asarray(coordinate, float)
    best = None
    for k in range(len(c) - 1):
        a, b = c[k], c[k + 1]
        if not (min(a, b) <= x <= max(a, b)) or not (np.isfinite(a) and np.isfinite(b)):
            continue
        t = 0.0 if a == b else (x - a) / (b - a)
        w = 0.0 if weight is None else (1 - t) * weight[k] + t * weight[k + 1]
        if best is None or w < best[0]:
            best = (w, k, t)
    if best is None:
        return None
    _, k, t = best
    va, vb = lowest[k], lowest[k + 1]
    return Verdict(tuple((m, (1 - t) * x_a + t * vb.of(m)) for m, x_a in va.lowest),
                   note="interpolated")


def transition_fields(before: Verdict | None, after: Verdict | None) -> dict:
    """The verdict keys of a transition entry: of each side and ``stable_all_m`` of both
    (None when a side has none)."""
    a, b = verdict_fields(before), verdict_fields(after)
    both = None if a["stable_all_m"] is None or b["stable_all_m"] is None else \
        bool(a["stable_all_m"] and b["stable_all_m"])
    return {"stable_all_m": both,
            "stable_all_m_from": a["stable_all_m"],
            "lowest_nonaxisymmetric_from": a["lowest_nonaxisymmetric"],
            "stable_all_m_to": b["stable_all_m"],
            "lowest_nonaxisymmetric_to": b["lowest_nonaxisymmetric"]}


def mapped_onsets(scan: BranchScan, mapping) -> list[dict]:
    """Every onset of ``scan`` as a dict: its summary plus ``mapping(shape)`` (the onset
    in other coordinates: Δa, c̄0, m0) where the onset shape was solved."""
    out = []
    for o in scan.onsets:
        d = o.summary()
        if o.shape is not None:
            d.update(mapping(o.shape))
        out.append(d)
    return out


def onset_rows(values, verdict_rows: Sequence[Verdict | None], branch: str,
               parameter: str = "v") -> list[dict]:
    """Sign changes of λ_min(m) between neighbouring diagram volumes of one branch,
    linearly interpolated: ``{"branch", "m", "kind", parameter, "located"}``."""
    out = []
    for k in range(len(values) - 1):
        a, b = verdict_rows[k], verdict_rows[k + 1]
        if a is None or b is None:
            continue
        for m, la in a.lowest:
            lb = b.of(m)
            if np.sign(la) != np.sign(lb):
                t = la / (la - lb)
                out.append({"branch": branch, "m": int(m),
                            "kind": "loses" if la > lb else "regains",
                            parameter: float(values[k] + t * (values[k + 1] - values[k])),
                            "located": "interpolated"})
    return out


def lines_of(rows: Sequence[dict], key: str = "m0") -> list[dict]:
    """The per-v onsets of ``rows`` (each with ``v`` and ``nonaxisymmetric_onsets``)
    joined into lines ``{"branch", "m", "kind", "points": [[v, key], ...]}``: one line
    per branch, m, kind and order of appearance along the branch."""
    lines: dict[tuple, list] = {}
    for r in rows:
        seen: dict[tuple, int] = {}
        for o in r.get("nonaxisymmetric_onsets", []):
            if o.get(key) is None:
                continue
            base = (o["branch"], o["m"], o["kind"])
            i = seen.get(base, 0)
            seen[base] = i + 1
            lines.setdefault(base + (i,), []).append([r["v"], o[key]])
    return [{"branch": b, "m": m, "kind": k, "points": pts}
            for (b, m, k, _), pts in lines.items()]


def verdict_of_lowest(lowest) -> Verdict | None:
    """A Verdict from its stored ``[[m, λ], …]`` (None for None)."""
    return None if lowest is None else Verdict(tuple((int(m), float(x)) for m, x in lowest))


# ---------------------------------------------------------------------------
# the diagrams of chapter 4: one ΔA pear branch and one symmetric branch per v
# ---------------------------------------------------------------------------
def budding_verdicts(row: dict, pear, prolate, alpha: float, c0: float) -> dict:
    """Add to a row of :func:`vesfem.phases.ade_diagram.budding_row` the onsets along its
    pear branch (in m) and its symmetric branch (in c0), each with m0 of (4.13) at
    (α, c0), Δa and c̄0 (``nonaxisymmetric_onsets``), and the verdict at C (the
    symmetric branch at c̄0_C), at D^pear (prolate → pear), at M^pear (the pear branch
    at its cusp) and at the narrowest neck computed (toward L^pear)."""
    from vesfem.solver.area_difference import mapped_m0

    ps, ss = branch_scan(pear, "m"), branch_scan(prolate, "c0")

    def mapping(shape):
        return {"m0": float(mapped_m0(shape, alpha, c0)), "delta_a": shape.m / FOUR_PI,
                "c0_bar": float(shape.c0_bar)}

    row["nonaxisymmetric_onsets"] = mapped_onsets(ps, mapping) + mapped_onsets(ss, mapping)
    m0_p, w_p = pear.mapped(alpha, c0)
    m0_s, _ = prolate.mapped(alpha, c0)
    c0s = [s.c0 for s in prolate.shapes]
    row["verdict_C"] = verdict_fields(interpolated(ss.verdicts, c0s, row["c0_bar_C"]))
    d, spin = row.get("D"), row.get("M_pear")
    row["verdict_D"] = None if d is None else transition_fields(
        interpolated(ss.verdicts, m0_s, d), interpolated(ps.verdicts, m0_p, d, w_p))
    row["verdict_M_pear"] = None if spin is None else verdict_fields(
        interpolated(ps.verdicts, m0_p, spin, w_p))
    row["verdict_L"] = verdict_fields(ps.verdicts[-1])
    return row


def oblate_verdicts(onset) -> dict:
    """The m ≥ 1 verdict of the oblate at C^sto (an :class:`~vesfem.fem.stability.
    Instability` of :func:`~vesfem.fem.stability.stomatocyte_instability`) and the onsets
    along the oblates: its branch (c0 from 0 down) continued to c0 = 2 (larger Δa,
    toward the prolates), in increasing c0, each with Δa and c̄0 (Fig. 4.1)."""
    from vesfem.fem.onsets import verdict
    from vesfem.solver.continuation import follow

    lower = [st.shape for st in onset.branch][::-1]
    start = lower[-1]                                  # c0 = 0
    upper = list(follow(start, start.model, "c0", list(np.arange(0.5, 2.01, 0.5)),
                        on_failure="stop"))
    scan = scan_branch(lower + upper, "c0", branch="oblate")
    return {**verdict_fields(verdict(onset.shape)),
            "nonaxisymmetric_onsets": mapped_onsets(
                scan, lambda s: {"delta_a": s.m / FOUR_PI, "c0_bar": float(s.c0_bar)})}


def section_verdicts(point: dict, shapes: dict) -> None:
    """The verdict of every shape of a :func:`vesfem.phases.section.section_point`:
    ``shapes`` maps (c0, "prolate") or (c0, root index) to the solved shape; each gets
    ``stable_all_m``, ``lowest_nonaxisymmetric`` and ``nonaxisymmetric_lowest`` (λ_min
    of every m, for interpolation in v)."""
    from vesfem.fem.onsets import verdict

    for (c0, which), shape in shapes.items():
        v = verdict(shape)
        fields = dict(verdict_fields(v), nonaxisymmetric_lowest=[list(x) for x in v.lowest])
        sec = point["sections"][c0]
        if which == "prolate":
            sec["prolate_verdict"] = fields
        else:
            sec["roots"][which].update(fields)


# ---------------------------------------------------------------------------
# chapter 3: the candidate phases of one volume (C0 = 1 units)
# ---------------------------------------------------------------------------
def point_verdict(q) -> Verdict | None:
    """The verdict of a :class:`~vesfem.phases.candidates.PhasePoint`: stored, or of
    its Euler body (FEM) and every sphere of radius R in ``radii`` (C_l^(2)(σ, p; R) of
    (3.37)), per m the lowest; None for an Euler phase without its shape (loaded from the
    results database before verdicts were stored)."""
    from vesfem.fem.onsets import combined, sphere_verdict, verdict
    from vesfem.phases.crossings import multiplet_spheres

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
    from vesfem.phases.candidates import multiplet_points
    from vesfem.phases.crossings import multiplet_spheres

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
    method on solves of the phase (:func:`vesfem.phases.crossings._at_delta`,
    ``_at_neck``) where the samples carry their shapes, else interpolated.  Each:
    ``branch``, ``m``, ``kind``, ``delta``, ``energy``, ``neck_radius`` (C0 = 1)."""
    from vesfem.phases.candidates import from_shape
    from vesfem.phases.crossings import _at_delta, _at_neck, multiplet_spheres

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
