"""The large-volume phase diagram of the SC model, thesis Fig. 3.11 and Table 3.1.

C0 = 1 units (``docs/CONVENTIONS.md``): a state is (R_V, Δ) with V = 4π R_V³/3
and A = 4π R_V²(1 + Δ); energies in units of κ.  :func:`phase_diagram` returns a
:class:`PhaseDiagram` with

* the quasi-analytic boundaries of Sec. 3.5 as curves Δ(R_V) (:class:`Boundary`;
  ``order`` 1 = first order, dashed in Fig. 3.11, 2 = second order, solid):

  - (E) → (N), first order: the ellipse energy (3.40) + (D.39) equals the S+s
    energy (:func:`vesfem.theory.boundaries.necking_boundary`);
  - (N) → (S+s), second order: the σ = 1/2 kissing curve from H_2 up;
  - (S+ns) → (E+ns), first order: Δ = (n+1)^(1/3) − 1 from H_(n+1) to E_(n+1);
  - (S+d_n) → (S+ns), second order: the σ = p curve from H_(n+1) up, left out
    between D_n^(l) and D_n^(u), where there is no dumbbell phase;
  - (S+(n−1)s) / (E+(n−1)s) → (S+d_n), or → (S+ns) where there is no dumbbell
    phase, first order: the energies cross (the dumbbell energy approximated
    by S+ns, Sec. 3.5; the E+(n−1)s energy perturbative, from N_n up to E_n);
  - the E+(n−1)s kissing boundary C_E + C_s = 1 (C.1) from H_n up to N_n
    (drawn without a claim about the phases beyond it);

  computed in :mod:`vesfem.phases.fixed_volume.quasi_analytic`;
* the special points of Table 3.1
  (:class:`~vesfem.phases.fixed_volume.quasi_analytic.SpecialPoint`);
* the grey region Δ ≳ R_V/2 − 1 (areas of N = V/V_H Helfrich spheres and
  more), where these arguments do not apply;
* numerical transition dots from fixed-volume sweeps (:mod:`vesfem.phases.fixed_volume.numeric`),
  each with the m ≥ 1 verdict of the phases on either side, and the dots where a swept
  Euler phase loses or regains stability to some m ≥ 1 (``nonaxisymmetric_onsets``,
  :mod:`vesfem.phases.fixed_volume.verdicts`; the quasi-analytic boundaries carry no shapes and no
  verdict).

    from vesfem.phases.fixed_volume.diagram import phase_diagram
    d = phase_diagram(np.linspace(2 ** (4 / 3), 10, 200), 0.7, volumes_numeric=[272.0])
    json.dumps(d.summary())
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from vesfem.core.errors import ParameterError
from vesfem.phases.fixed_volume.candidates import phase_label
from vesfem.phases.fixed_volume.numeric import NumericVolume, numeric_volumes
from vesfem.phases.fixed_volume.quasi_analytic import (
    SpecialPoint,
    first_order_crossing,
    kissing_delta,
    multiplet_crossing,
    sigma_eq_p_delta,
    sigma_half_delta,
    special_points,
)
from vesfem.theory.boundaries import (
    helfrich_multiplet_point,
    necking_boundary,
    sphere_ellipse_boundary,
)
from vesfem.theory.multiplets import max_multiplet_excess_area

__all__ = ["R_V_MIN", "Boundary", "PhaseDiagram", "phase_diagram"]

R_V_MIN = 2.0 ** (4.0 / 3.0)  # V = 2 V_H, the lowest volume of Fig. 3.11 (Sec. 3.5)


@dataclass
class Boundary:
    """One phase boundary as a curve Δ(R_V) (C0 = 1 units).

    ``before`` is the phase on the small-Δ side, ``after`` on the large-Δ side
    (a boundary between several phase pairs along its length is split into
    several records).  ``order`` is 1 (first order, dashed in Fig. 3.11), 2
    (second order, solid) or 0 (a line drawn without a claim of a phase
    transition: the E+ns kissing boundaries).  ``method`` says how it was computed.
    """

    name: str
    before: str
    after: str
    order: int
    delta: np.ndarray
    radius_v: np.ndarray
    method: str

    def summary(self) -> dict:
        return {"name": self.name, "from": self.before, "to": self.after, "order": self.order,
                "delta": [float(x) for x in self.delta],
                "radius_v": [float(x) for x in self.radius_v], "method": self.method}


@dataclass
class PhaseDiagram:
    """Fig. 3.11: boundaries, special points, grey region and numerical dots."""

    radii_v: np.ndarray
    delta_max: float
    n_max: int
    boundaries: list[Boundary]
    points: list[SpecialPoint]
    grey: dict
    numeric: list[NumericVolume]

    def boundary(self, name: str) -> Boundary:
        for b in self.boundaries:
            if b.name == name:
                return b
        raise KeyError(f"no boundary {name!r}; have {[b.name for b in self.boundaries]}")

    def point(self, name: str) -> SpecialPoint:
        for p in self.points:
            if p.name == name:
                return p
        raise KeyError(f"no special point {name!r}; have {[p.name for p in self.points]}")

    def dots(self) -> list[tuple[float, float, str, str, int]]:
        """All numerical transitions as (R_V, Δ, from, to, order)."""
        return [(t.radius_v, t.delta, t.before, t.after, t.order)
                for nv in self.numeric for t in nv.transitions]

    def summary(self) -> dict:
        """Plain numbers and strings only (``json.dumps`` works on it)."""
        return {"units": "C0 = 1 (thesis chapter 3); V = 4 pi R_V^3 / 3, "
                         "A = 4 pi R_V^2 (1 + Delta)",
                "radius_v_range": [float(self.radii_v.min()), float(self.radii_v.max())],
                "delta_max": float(self.delta_max), "n_max": self.n_max,
                "boundaries": [b.summary() for b in self.boundaries],
                "special_points": [p.summary() for p in self.points],
                "grey_region": {k: [float(x) for x in v] if isinstance(v, np.ndarray) else v
                                for k, v in self.grey.items()},
                "numeric": [nv.summary() for nv in self.numeric],
                "nonaxisymmetric_onsets": [o for nv in self.numeric
                                           for o in nv.summary()["nonaxisymmetric_onsets"]]}


# --- the boundaries -------------------------------------------------------------

def _curve(name, before, after, order, method, pairs) -> Boundary:
    pairs = sorted(((d, r) for d, r in pairs if d is not None and math.isfinite(d)),
                   key=lambda x: x[1])
    return Boundary(name, before, after, order, np.array([p[0] for p in pairs]),
                    np.array([p[1] for p in pairs]), method)


def _within(r, lo, hi):
    return [x for x in r if lo - 1e-12 <= x <= hi + 1e-12]


def _necking_delta(R_V: float) -> float | None:
    try:
        return necking_boundary(R_V)
    except ParameterError:  # the curves do not cross at this volume
        return None


def _sigma_eq_p_curves(out, n, radii, r_lo, r_hi, delta_max, where):
    """The σ = p curve (S+d_n) → (S+ns), second order, where the dumbbell phase occurs."""
    r_a = helfrich_multiplet_point(n + 1)[1]
    d_l, d_u = where.get(f"D_{n}^(l)"), where.get(f"D_{n}^(u)")
    if d_l is not None and d_u is not None:
        spans = [(r_a, d_l), (d_u, r_hi)]
    elif d_u is not None:
        spans = [(d_u, r_hi)]
    else:
        spans = [(r_a, r_hi)]
    for k, (a, b) in enumerate(spans):
        a, b = max(a, r_lo), min(b, r_hi)
        if a >= b:
            continue
        rs = sorted(set(_within(radii, a, b)) | {a, b})
        pairs = [(sigma_eq_p_delta(R, n), R) for R in rs]
        pairs = [(d, R) for d, R in pairs if d is not None and d <= delta_max + 1e-12]
        if len(pairs) > 1:
            part = "" if len(spans) == 1 else f" ({'lower' if k == 0 else 'upper'})"
            out.append(_curve(f"S+d{n}-{phase_label(n)}{part}", f"S+d{n}", phase_label(n), 2,
                              "σ = p curve R_V = 2/r2 (n small Helfrich spheres)", pairs))


def _first_order_curves(out, n, radii, r_lo, r_hi, where, n_perturbative):
    """The first-order crossings into S+d_n (or S+ns where there is no dumbbell phase)."""
    r_e, r_n = where.get(f"E_{n}"), where.get(f"N_{n}")
    if r_e is None:
        return
    ds = {x for x in (where.get(f"D_{n}^(l)"), where.get(f"D_{n}^(u)"), r_e)
          if x is not None and max(r_e, r_lo) <= x <= r_hi}
    rs = sorted(set(_within(radii, max(r_e, r_lo), r_hi)) | ds)
    pairs = [(multiplet_crossing(R, n) if R > r_e + 1e-9 else max_multiplet_excess_area(n - 1),
              R) for R in rs]
    _split_dumbbell(out, pairs, n, where, phase_label(n - 1),
                    f"S+{n - 1}s and S+{n}s multiplet energies cross (dumbbell ≈ multiplet)"
                    .replace("S+1s", "S+s"))
    if r_n is not None:
        a, b = max(r_n, r_lo), min(r_e, r_hi)
        ds = {x for x in (where.get(f"D_{n}^(l)"),) if x is not None and a < x < b}
        rs = sorted(set(np.linspace(a, b, n_perturbative)) | ds)
        pairs = [(first_order_crossing(R, n), R) for R in rs]
        _split_dumbbell(out, pairs, n, where, phase_label(n - 1, "E"),
                        f"perturbative {phase_label(n - 1, 'E')} energy = S+{n}s energy")


def _kissing_curve(out, n, r_lo, r_hi, delta_max, where, n_perturbative):
    """The E+(n−1)s kissing boundary C_E + C_s = 1 (C.1), from H_n to N_n."""
    r_h = helfrich_multiplet_point(n)[1]
    top = where.get(f"N_{n}", where.get(f"E_{n}"))
    if top is None:
        return
    rs = np.linspace(max(r_h, r_lo), min(top, r_hi), n_perturbative)
    pairs = [(max_multiplet_excess_area(n - 1) if abs(R - r_h) < 1e-12
              else kissing_delta(R, n - 1), R) for R in rs]
    pairs = [(d, R) for d, R in pairs if d is not None and d <= delta_max + 1e-12]
    if len(pairs) > 1:
        label = phase_label(n - 1, "E")
        out.append(_curve(f"kissing {label}", label, "kissing", 0,
                          "C_E + C_s = 1 on the perturbative E+ns multiplet", pairs))


def _boundaries(radii: np.ndarray, delta_max: float, n_max: int, where: dict,
                n_perturbative: int) -> list[Boundary]:
    r_lo, r_hi = float(radii.min()), float(radii.max())
    out = [_curve("E-N", "E", "N", 1,
                  "ellipse energy (3.40)+(D.39) = S+s energy (theory.boundaries.necking_boundary)",
                  [(_necking_delta(float(R)), float(R)) for R in radii])]
    d_h2, r_h2 = helfrich_multiplet_point(2)
    pairs = [(sigma_half_delta(R), R) for R in _within(radii, max(r_h2, r_lo), r_hi)]
    if r_lo <= r_h2 <= r_hi:
        pairs.append((d_h2, r_h2))
    out.append(_curve("N-S+s", "N", "S+s", 2, "σ = 1/2 kissing curve R_V = 1/r1 + 1/r2", pairs))
    for n in range(1, n_max):
        d = sphere_ellipse_boundary(n)
        if d > delta_max:
            continue
        lo = max(helfrich_multiplet_point(n + 1)[1], r_lo)
        hi = min(where.get(f"E_{n + 1}", r_hi), r_hi)
        if lo < hi:
            out.append(Boundary(f"{phase_label(n)}-{phase_label(n, 'E')}", phase_label(n),
                                phase_label(n, "E"), 1, np.array([d, d]), np.array([lo, hi]),
                                f"sphere boundary (3.30): Δ = {n + 1}^(1/3) − 1, "
                                f"from H_{n + 1} to E_{n + 1}"))
    for n in range(2, n_max + 1):
        _sigma_eq_p_curves(out, n, radii, r_lo, r_hi, delta_max, where)
        _first_order_curves(out, n, radii, r_lo, r_hi, where, n_perturbative)
        _kissing_curve(out, n, r_lo, r_hi, delta_max, where, n_perturbative)
    return out


def _split_dumbbell(out, pairs, n, where, before, method):
    """Split a first-order crossing line into → S+d_n and → S+ns (no dumbbell) pieces.

    The dumbbell phase is absent strictly between D_n^(l) and D_n^(u); a D
    point itself ends one piece and starts the next.
    """
    d_l, d_u = where.get(f"D_{n}^(l)"), where.get(f"D_{n}^(u)")
    marks = [x for x in (d_l, d_u) if x is not None]

    def has_dumbbell(R):
        if d_u is None:
            return True
        lo = d_l if d_l is not None else -math.inf
        return not (lo < R < d_u)

    groups: list[tuple[bool, list]] = []
    for d, R in sorted([p for p in pairs if p[0] is not None], key=lambda p: p[1]):
        at_mark = any(abs(R - m) < 1e-12 for m in marks)
        if at_mark:
            flag = groups[-1][0] if groups else has_dumbbell(R + 1e-9)
        else:
            flag = has_dumbbell(R)
        if not groups or groups[-1][0] != flag:
            groups.append((flag, []))
        groups[-1][1].append((d, R))
        if at_mark:  # the D point also starts the next piece
            groups.append((not flag, [(d, R)]))
    for flag, g in groups:
        if len(g) < 2:
            continue
        after = f"S+d{n}" if flag else phase_label(n)
        name = f"{before}-{after}"
        i = 2
        while any(b.name == name for b in out):
            name = f"{before}-{after} ({i})"
            i += 1
        out.append(_curve(name, before, after, 1, method, g))


def _grey_region(r_lo: float, r_hi: float, delta_max: float) -> dict:
    """Δ >= R_V/2 − 1 (areas of N = V/V_H Helfrich spheres or more), as a polygon."""
    rs = np.linspace(r_lo, min(r_hi, 2.0 * (1.0 + delta_max)), 50)
    d = rs / 2.0 - 1.0
    poly_d = np.concatenate([d, [delta_max, delta_max]])
    poly_r = np.concatenate([rs, [rs[-1], r_lo]])
    return {"description": "Delta >~ R_V/2 - 1: area of N = V/V_H Helfrich spheres or more",
            "delta": poly_d, "radius_v": poly_r}


def phase_diagram(radii_v: Sequence[float] | np.ndarray | None = None, delta_max: float = 0.7, *,
                  n_max: int = 4, volumes_numeric: Iterable[float | tuple[float, float]] = (),
                  numeric_delta_max: float | None = None, sweep_options: dict | None = None,
                  n_perturbative: int = 16, progress: Callable[[str], None] | None = None,
                  db=None) -> PhaseDiagram:
    """The large-volume SC phase diagram of Fig. 3.11 (C0 = 1 units).

    ``radii_v``: volume radii R_V at which the boundaries Δ(R_V) are sampled
    (default 200 points from 2^(4/3), V = 2V_H, to 10); their range is the
    diagram's.  ``delta_max``: largest Δ drawn (Fig. 3.11: about 0.7).
    ``n_max``: boundaries and special points through the n_max-th vesiculation
    (Fig. 3.11: 4).  ``n_perturbative``: samples of each curve that needs the
    perturbative E+ns energy (the slow ones).

    ``volumes_numeric``: volumes V, or tuples (V, Δ_max), swept with
    :func:`vesfem.phases.fixed_volume.sequence.fixed_volume_sequence` up to Δ_max (default
    ``numeric_delta_max``, itself by default min(delta_max, 0.35)) with
    ``sweep_options`` (``step``, ``necks``); each
    becomes a :class:`~vesfem.phases.fixed_volume.numeric.NumericVolume`, failed ones with
    their error message.  ``db``: the results database (:mod:`vesfem.phases.fixed_volume.store`)
    where the sweeps commit their candidates as they finish, keyed by V, Δ_max, the
    step and the necks, so that a rerun resumes and another script's sweep of the same
    volume and settings is reused.
    ``progress(message)`` is called with a line of text as each candidate
    phase of a sweep is finished.

    Returns a :class:`PhaseDiagram`; ``.summary()`` is JSON-serialisable.
    """
    if radii_v is None:
        radii_v = np.linspace(R_V_MIN, 10.0, 200)
    radii = np.unique(np.asarray(radii_v, dtype=float))
    if radii.size < 2 or not np.all(np.isfinite(radii)) or radii.min() <= 0:
        raise ParameterError("radii_v must hold at least two finite positive volume radii")
    delta_max = float(delta_max)
    if not (0.0 < delta_max <= 2.0):
        raise ParameterError(f"delta_max must be in (0, 2], got {delta_max}")
    n_max = int(n_max)
    if n_max < 1:
        raise ParameterError(f"n_max must be >= 1, got {n_max}")
    points, where = special_points(n_max, float(radii.max()))
    boundaries = _boundaries(radii, delta_max, n_max, where, int(n_perturbative))
    boundaries = [b for b in boundaries if b.delta.size]
    nd = min(delta_max, 0.35) if numeric_delta_max is None else float(numeric_delta_max)
    numeric = numeric_volumes(list(volumes_numeric), nd, dict(sweep_options or {}), progress,
                              db)
    return PhaseDiagram(radii, delta_max, n_max, boundaries, points,
                        _grey_region(float(radii.min()), float(radii.max()), delta_max), numeric)
