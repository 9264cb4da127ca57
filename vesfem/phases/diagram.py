"""The large-volume phase diagram of the SC model, thesis Fig. 3.11 and Table 3.1.

Chapter-3 "C0 = 1 units" (``CONVENTIONS.md``): a state is (R_V, Δ) with
V = 4π R_V³/3 and A = 4π R_V² (1 + Δ); energies in units of κ.

:func:`phase_diagram` returns a :class:`PhaseDiagram` with

* the quasi-analytic phase boundaries of Section 3.5 as curves Δ(R_V)
  (:class:`Boundary`, ``order`` 1 = first order, drawn dashed in Fig. 3.11;
  2 = second order, solid):

  - (E) → (N), first order: the perturbative ellipse energy (3.40) + (D.39)
    equals the S+s energy (:func:`vesfem.theory.analytic.necking_boundary`);
  - (N) → (S+s), second order: the σ = 1/2 kissing curve
    R_V = 1/r1 + 1/r2 (:func:`vesfem.theory.analytic.vesiculation_curve`), from H_2 up;
  - (S+ns) → (E+ns), first order: Δ = (n+1)^(1/3) − 1 from H_(n+1) up to
    E_(n+1) (:func:`vesfem.theory.analytic.sphere_ellipse_boundary`);
  - (S+d_n) → (S+ns), second order: the σ = p curve R_V = 2/r2
    (:func:`vesfem.theory.analytic.helfrich_vesiculation_curve`) from H_(n+1) up,
    left out where the dumbbell phase does not occur (between D_n^(l) and
    D_n^(u));
  - (S+(n−1)s) / (E+(n−1)s) → (S+d_n), or → (S+ns) directly where there is
    no dumbbell phase, first order: the (n−1)- and n-sphere energies cross
    (the dumbbell energy is approximated by the S+ns multiplet, Sec. 3.5);
    the E+(n−1)s energy is perturbative (see below), used from N_n up to E_n;
  - the E+(n−1)s kissing boundary C_E + C_s = 1, from H_n up to N_n
    (drawn in Fig. 3.11 without a claim about the phases beyond it);

* the special points of Table 3.1 (:class:`SpecialPoint`): H_n exactly; E_n,
  D_n^(u), D_n^(l), N_n from the same quasi-analytic energies, each with the
  thesis's value for comparison;
* the grey region Δ ≳ R_V/2 − 1 of Fig. 3.11 (areas of N = V/V_H Helfrich
  spheres and more), where these arguments do not apply;
* numerical transition points from :func:`vesfem.phases.sequence.fixed_volume_sequence`
  at the volumes asked for (:class:`NumericVolume`); a volume whose sweep
  fails is recorded as failed with the error message, never replaced by an
  estimate.

The E+ns energy is the minimum over the radius R_s of the n spheres of
``ellipse_energy(R_VE, Δ_E) + n·2π(2 − R_s)²`` (3.40) + (D.39), (3.32) at fixed
total A and V, the local minimum continued from the equal-sphere point
Δ = (n+1)^(1/3) − 1 where the ellipse grows out of a sphere.  The ellipse's
pole curvature C_E comes from its perturbative contour
(:func:`vesfem.theory.analytic.ellipse_coefficients`).  The perturbation series is
used only while the ellipse's own excess area stays below
``ELLIPSE_DELTA_CAP``; beyond that (or where the local minimum disappears)
the E+ns curves stop.  At V = 272 this E+s energy crosses S+2s at
Δ = 0.28660, the value 0.2866 of Sec. 3.4.

Nothing here imports the CLI or rendering; the numerical part uses
:mod:`vesfem.phases.sequence` and :mod:`vesfem.phases.candidates`.

    from vesfem.phases.diagram import phase_diagram
    d = phase_diagram(np.linspace(2 ** (4 / 3), 10, 200), 0.7, volumes_numeric=[272.0])
    json.dumps(d.summary())
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from vesfem.core.errors import ConvergenceError
from vesfem.phases import candidates as landscape
from vesfem.phases.candidates import phase_label
from vesfem.theory import analytic

__all__ = [
    "ELLIPSE_DELTA_CAP",
    "THESIS_TABLE_3_1",
    "Boundary",
    "EllipseMultiplet",
    "NumericTransition",
    "NumericVolume",
    "PhaseDiagram",
    "SpecialPoint",
    "ellipse_multiplet",
    "ellipse_pole_curvature",
    "first_order_crossing",
    "kissing_delta",
    "multiplet_crossing",
    "necking_delta",
    "phase_diagram",
    "sigma_eq_p_delta",
    "sigma_half_delta",
]

FOUR_PI = 4.0 * math.pi
HELFRICH_RADIUS = 2.0
R_V_MIN = 2.0 ** (4.0 / 3.0)  # V = 2 V_H, the lowest volume of Fig. 3.11 (Sec. 3.5)

# Largest excess area of the ellipse of an E+ns multiplet at which the
# perturbative energy (3.40) + (D.39) is trusted: at R_VE ≈ 3 and Δ_E = 0.15
# the O(Δ^(3/2)) and O(Δ²) terms already cancel three quarters of the linear one.
ELLIPSE_DELTA_CAP = 0.15

# Table 3.1 of the thesis: name -> (Δ, R_V, uncertainty of Δ, uncertainty of R_V);
# the H_n are exact (uncertainty 0).
THESIS_TABLE_3_1 = {
    "H_2": (2 ** (1 / 3) - 1, 2 * 2 ** (1 / 3), 0.0, 0.0),
    "H_3": (3 ** (1 / 3) - 1, 2 * 3 ** (1 / 3), 0.0, 0.0),
    "H_4": (4 ** (1 / 3) - 1, 2 * 4 ** (1 / 3), 0.0, 0.0),
    "E_2": (2 ** (1 / 3) - 1, 4.65, 0.0, 0.02),
    "E_3": (3 ** (1 / 3) - 1, 4.71, 0.0, 0.01),
    "E_4": (4 ** (1 / 3) - 1, 4.91, 0.0, 0.01),
    "D_3^(u)": (0.187, 7.22, 0.005, 0.05),
    "D_4^(u)": (0.140, 9.95, 0.005, 0.05),
    "D_3^(l)": (0.472, 4.06, 0.005, 0.02),
    "D_4^(l)": (0.623, 4.04, 0.005, 0.02),
    "N_2": (0.318, 3.52, 0.005, 0.05),
    "N_3": (0.476, 3.92, 0.005, 0.05),
    "N_4": (0.613, 4.30, 0.005, 0.05),
}


def _volume(R_V: float) -> float:
    return FOUR_PI * R_V**3 / 3.0


# ---------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------
@dataclass
class Boundary:
    """One phase boundary as a curve Δ(R_V) (C0 = 1 units).

    ``before`` is the phase on the small-Δ side, ``after`` on the large-Δ
    side (a boundary that separates several phase pairs along its length is
    split into several :class:`Boundary` records).  ``order`` is 1 (first
    order, dashed in Fig. 3.11) or 2 (second order, solid); ``order`` 0 marks
    a line that is drawn but is not claimed to be a phase transition (the
    E+ns kissing boundaries).  ``method`` says how it was computed.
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
class SpecialPoint:
    """A special point of Table 3.1 at (Δ, R_V).

    ``kind`` is "analytic" (closed form, H_n) or "quasi-analytic" (from the
    multiplet and perturbative energies of this module); ``thesis`` the
    Table 3.1 entry (Δ, R_V, ±Δ, ±R_V) or None.
    """

    name: str
    delta: float
    radius_v: float
    kind: str
    description: str
    thesis: tuple[float, float, float, float] | None = None

    def summary(self) -> dict:
        out = {"name": self.name, "delta": float(self.delta), "radius_v": float(self.radius_v),
               "volume": float(_volume(self.radius_v)), "kind": self.kind,
               "description": self.description}
        if self.thesis is not None:
            d, r, ed, er = self.thesis
            out["thesis"] = {"delta": d, "radius_v": r, "delta_uncertainty": ed,
                             "radius_v_uncertainty": er}
        return out


@dataclass(frozen=True)
class NumericTransition:
    """A transition of a numerical fixed-volume sweep, a dot in the (Δ, R_V) plane."""

    radius_v: float
    volume: float
    delta: float
    before: str
    after: str
    order: int
    energy: float

    def summary(self) -> dict:
        return {"radius_v": self.radius_v, "volume": self.volume, "delta": self.delta,
                "from": self.before, "to": self.after, "order": self.order,
                "energy": self.energy}


@dataclass
class NumericVolume:
    """The outcome of :func:`vesfem.phases.sequence.fixed_volume_sequence` at one volume.

    ``status`` is "ok", "partial" (some candidate phases did not converge,
    ``message`` names them and ``warnings`` gives their errors; the
    transitions are those among the remaining candidates, so a missing phase
    can make them wrong) or "failed" (the sweep raised: ``message`` holds the
    error and ``transitions`` is empty).  Transitions at Δ = 0 (S → E) and those within
    half a sweep step of the sweep's upper end (artefacts of a candidate's
    samples ending there) are not kept as dots; the latter are listed in
    ``dropped``.  ``warnings`` lists necked candidates that do not close onto
    their kissing limits (:func:`_closure_warnings`); the transitions are kept
    as computed, but those next to such a phase are suspect.
    """

    volume: float
    radius_v: float
    delta_max: float
    status: str
    message: str = ""
    transitions: list[NumericTransition] = field(default_factory=list)
    dropped: list[NumericTransition] = field(default_factory=list)
    seconds: float = 0.0
    warnings: list[str] = field(default_factory=list)

    def summary(self) -> dict:
        finite = lambda x: x if math.isfinite(x) else None
        return {"volume": finite(self.volume), "radius_v": finite(self.radius_v),
                "delta_max": self.delta_max,
                "status": self.status, "message": self.message, "seconds": self.seconds,
                "transitions": [t.summary() for t in self.transitions],
                "dropped": [t.summary() for t in self.dropped], "warnings": list(self.warnings)}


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
        return {"units": "C0 = 1 (thesis chapter 3); V = 4 pi R_V^3 / 3, A = 4 pi R_V^2 (1 + Delta)",
                "radius_v_range": [float(self.radii_v.min()), float(self.radii_v.max())],
                "delta_max": float(self.delta_max), "n_max": self.n_max,
                "boundaries": [b.summary() for b in self.boundaries],
                "special_points": [p.summary() for p in self.points],
                "grey_region": {k: [float(x) for x in v] if isinstance(v, np.ndarray) else v
                                for k, v in self.grey.items()},
                "numeric": [nv.summary() for nv in self.numeric]}


# ---------------------------------------------------------------------------
# fast sphere multiplets and the perturbative ellipse (vectorised; the ellipse
# is the formula of vesfem.theory.analytic, tests/phases/test_diagram.py checks it against it)
# ---------------------------------------------------------------------------
def _multiplet_energy(R_V, d, n):
    """Energy 2π[(2 − R1)² + n(2 − R2)²] of S+ns at (R_V, Δ) (3.25), (3.32); vectorised in Δ."""
    return analytic.multiplet_energies(_volume(R_V), d, n)


def _ellipse_energy_vec(R_V, d):
    """analytic.ellipse_energy (order 2, (3.40) + (D.39)), vectorised (same formula)."""
    bracket = ((R_V * R_V - 4.0 * R_V + 12.0) * d
               - 4.0 * math.sqrt(10.0) / 21.0 * (5.0 * R_V + 6.0) * d**1.5
               - (27.0 * R_V * R_V + 76.0 * R_V + 12612.0) / 1029.0 * d * d)
    return 2.0 * math.pi * ((2.0 - R_V) ** 2 + bracket)


def _first_change(xs, vals):
    """Index i of the first sign change vals[i]·vals[i+1] <= 0 (NaN ends the scan), or None."""
    for i in range(len(xs) - 1):
        a, b = vals[i], vals[i + 1]
        if not (math.isfinite(a) and math.isfinite(b)):
            return None
        if a * b <= 0.0:
            return i
    return None


def _refine(f, lo, hi, xtol):
    """Brent's method on f over [lo, hi]; f may return None (treated as no root)."""
    def g(x):
        v = f(x)
        return math.nan if v is None else v

    fa, fb = g(lo), g(hi)
    if fa == 0.0:
        return float(lo)
    if fb == 0.0:
        return float(hi)
    if not (math.isfinite(fa) and math.isfinite(fb)) or fa * fb > 0.0:
        return None
    try:
        return float(brentq(g, lo, hi, xtol=xtol))
    except ValueError:  # NaN met inside the bracket
        return None


def _scan_root(f, grid, xtol, depth=3):
    """First root of f along ``grid`` (ascending); f returns None where undefined.

    A sign change between consecutive defined values is refined by Brent's
    method.  Where f becomes undefined the last interval is subdivided
    (``depth`` times, 8 parts each) so that a root just before the end of f's
    domain is not missed.  Returns None if no root is found before f ends.
    """
    prev_x, prev_f = None, None
    for x in grid:
        fx = f(x)
        if fx is None:
            if prev_x is None or depth == 0:
                return None
            return _scan_root(f, np.linspace(prev_x, x, 9), xtol, depth - 1)
        if prev_f is not None and prev_f * fx <= 0.0:
            return _refine(f, prev_x, x, xtol)
        prev_x, prev_f = x, fx
    return None


def necking_delta(R_V: float) -> float | None:
    """Δ of the (E) → (N) boundary at R_V: ellipse (3.40)+(D.39) = S+s energy (Sec. 3.5).

    The same equation and root (the smallest Δ in (0, 2^(1/3) − 1)) as
    :func:`vesfem.theory.analytic.necking_boundary`, bracketed on a coarser grid with
    vectorised energies (about 50 times faster); None where the curves do not cross.
    """
    R = float(R_V)
    grid = np.geomspace(min(1e-2 / R**2, 1e-6), analytic.max_multiplet_excess_area(1), 600)
    vals = _ellipse_energy_vec(R, grid) - _multiplet_energy(R, grid, 1)
    i = _first_change(grid, vals)
    if i is None:
        return None
    f = lambda d: analytic.ellipse_energy(R, d) - _multiplet_energy(R, d, 1)
    return _refine(f, grid[i], grid[i + 1], 1e-15)


# ---------------------------------------------------------------------------
# the E+ns multiplet with a perturbative ellipse
# ---------------------------------------------------------------------------
def ellipse_pole_curvature(R_V: float, excess_area: float) -> float:
    """Curvature at the pole of the perturbative prolate ellipse of volume radius R_V.

    The contour R(θ) = R{1 + a2 Y20 + a4 Y40} of
    :func:`vesfem.theory.analytic.ellipse_coefficients`; at the pole R'(0) = 0, so
    both principal curvatures equal (ρ − ρ'')/ρ² with ρ = R(0),
    ρ'' = R''(0) and d²P_l(cos θ)/dθ² = −l(l+1)/2 at θ = 0.
    """
    R, coeffs = analytic.ellipse_coefficients(R_V, excess_area)
    u0 = u2 = 0.0
    for l, a in coeffs.items():
        y = math.sqrt((2 * l + 1) / FOUR_PI)
        u0 += a * y
        u2 -= a * y * l * (l + 1) / 2.0
    rho, rho2 = R * (1.0 + u0), R * u2
    return (rho - rho2) / rho**2


@dataclass(frozen=True)
class EllipseMultiplet:
    """E+ns at (V, Δ): a perturbative ellipse (R_VE, Δ_E) and n spheres of radius R_s."""

    volume: float
    excess_area: float
    n: int
    energy: float
    sphere_radius: float
    ellipse_radius_v: float
    ellipse_excess_area: float
    pole_curvature: float

    @property
    def kissing(self) -> float:
        """C_E + C_s − 1 (C.1): negative before the kissing boundary, zero on it."""
        return self.pole_curvature + 1.0 / self.sphere_radius - 1.0


def ellipse_multiplet(volume: float, excess_area: float, n: int = 1,
                      cap: float = ELLIPSE_DELTA_CAP) -> EllipseMultiplet | None:
    """The E+ns multiplet of volume V and excess area Δ with a perturbative ellipse.

    Minimises E(R_s) = ellipse_energy(R_VE, Δ_E) + n·2π(2 − R_s)² over the
    radius R_s of the n spheres, with the ellipse taking the rest of A and V
    ((3.40) + (D.39), (3.32)); stationarity in R_s is the sharing of (σ, p)
    (3.22), (3.28).  The local minimum taken is the one whose ellipse is
    closest to a sphere (continued from Δ = (n+1)^(1/3) − 1, where all n + 1
    bodies are equal spheres).  Returns None when there is no such minimum
    with Δ_E <= ``cap`` (the perturbative energy is unbounded below at large
    Δ_E, so there is always a spurious far-away minimum to avoid).
    Valid for Δ >= (n+1)^(1/3) − 1.
    """
    n = int(n)
    R_V = float(analytic.volume_radius(volume))
    A = FOUR_PI * R_V**2 * (1.0 + excess_area)
    r_equal = R_V * (n + 1.0) ** (-1.0 / 3.0)
    r_top = (3.0 * volume / (n * FOUR_PI)) ** (1.0 / 3.0)

    def parts(Rs):
        VE = volume - n * FOUR_PI * Rs**3 / 3.0
        AE = A - n * FOUR_PI * Rs**2
        RVE = np.cbrt(3.0 * VE / FOUR_PI)
        return RVE, AE / (FOUR_PI * RVE**2) - 1.0

    def energy(Rs):
        RVE, dE = parts(Rs)
        return _ellipse_energy_vec(RVE, np.maximum(dE, 0.0)) + n * 2.0 * math.pi * (2.0 - Rs) ** 2

    rs = np.linspace(0.5 * r_equal, min(1.3 * r_equal, 0.999 * r_top), 121)
    es = energy(rs)
    des = parts(rs)[1]
    local = [i for i in range(1, rs.size - 1)
             if es[i] <= es[i - 1] and es[i] <= es[i + 1] and des[i] <= cap]
    if not local:
        return None
    i = min(local, key=lambda k: des[k])
    res = minimize_scalar(lambda x: float(energy(x)), bounds=(rs[i - 1], rs[i + 1]),
                          method="bounded", options={"xatol": 1e-10})
    Rs = float(res.x)
    RVE, dE = (float(x) for x in parts(Rs))
    if dE > cap or dE < 0.0:
        return None
    E = float(analytic.ellipse_energy(RVE, dE)) + n * float(analytic.sphere_energy(Rs))
    return EllipseMultiplet(float(volume), float(excess_area), n, E, Rs, RVE, dE,
                            ellipse_pole_curvature(RVE, dE))


# ---------------------------------------------------------------------------
# curves Δ(R_V)
# ---------------------------------------------------------------------------
def sigma_half_delta(R_V: float) -> float | None:
    """Δ of the σ = 1/2 curve (N) → (S+s) at R_V (inverse of analytic.vesiculation_curve).

    None below H_2 (R_V < 2^(4/3)), where the curve ends.
    """
    d_h2, r_h2 = analytic.helfrich_multiplet_point(2)
    if R_V < r_h2:
        return None
    f = lambda d: analytic.vesiculation_curve(d, 1) - R_V
    if f(d_h2) >= 0.0:
        return float(d_h2)
    return float(brentq(f, 1e-12, d_h2, xtol=1e-14, rtol=1e-13))


def sigma_eq_p_delta(R_V: float, n: int) -> float | None:
    """Δ of the σ = p curve (S+d_n) ↔ (S+ns) at R_V: the n small spheres have R = 2.

    r2 = 2/R_V, r1 = (1 − n r2³)^(1/3), Δ = r1² + n r2² − 1 (Sec. 3.5 with the
    n-sphere volume condition; the inverse of
    :func:`vesfem.theory.analytic.helfrich_vesiculation_curve`); None below H_(n+1)
    (R_V < 2(n+1)^(1/3)).
    """
    r2 = HELFRICH_RADIUS / R_V
    if r2 > (n + 1.0) ** (-1.0 / 3.0) * (1.0 + 1e-12):
        return None
    r1 = max(1.0 - n * r2**3, 0.0) ** (1.0 / 3.0)
    return float(min(r1 * r1 + n * r2 * r2 - 1.0, analytic.max_multiplet_excess_area(n)))


def multiplet_crossing(R_V: float, n: int, num: int = 300) -> float | None:
    """Smallest Δ where the S+(n−1)s and S+ns multiplet energies cross (n >= 2).

    None if they do not cross while S+(n−1)s exists (Δ <= n^(1/3) − 1), i.e.
    for R_V below E_n (Fig. 3.4(a)).
    """
    R = float(R_V)
    top = analytic.max_multiplet_excess_area(n - 1)
    grid = np.linspace(1e-6, top, num)
    vals = _multiplet_energy(R, grid, n - 1) - _multiplet_energy(R, grid, n)
    i = _first_change(grid, vals)
    if i is None:
        return None
    f = lambda d: _multiplet_energy(R, d, n - 1) - _multiplet_energy(R, d, n)
    return _refine(f, grid[i], grid[i + 1], 1e-13)


def first_order_crossing(R_V: float, n: int, step: float = 0.005) -> float | None:
    """Δ of the first-order boundary into (S+d_n) (or directly into S+ns), n >= 2.

    The first crossing of the lower of S+(n−1)s / E+(n−1)s (the perturbative
    :func:`ellipse_multiplet`) with the S+ns energy: Sec. 3.5 approximates the
    dumbbell energy by that of S+ns.  None if the E+(n−1)s curve leaves its
    range of validity first.
    """
    cross = multiplet_crossing(R_V, n)
    if cross is not None:
        return cross
    V = _volume(R_V)
    lo = analytic.max_multiplet_excess_area(n - 1)
    hi = analytic.max_multiplet_excess_area(n)

    def f(d):
        em = ellipse_multiplet(V, d, n - 1)
        return None if em is None else em.energy - _multiplet_energy(R_V, min(d, hi), n)

    grid = np.linspace(lo + 1e-9, hi, max(math.ceil((hi - lo) / step), 4) + 1)
    return _scan_root(f, grid, 1e-9)


def kissing_delta(R_V: float, n_small: int, step: float = 0.008, span: float = 0.3) -> float | None:
    """Δ where the E+ns multiplet (n = ``n_small``) reaches C_E + C_s = 1, or None.

    Scanned upwards from Δ = (n+1)^(1/3) − 1 (where C_E + C_s − 1 = 2/R − 1 < 0
    above H_(n+1)); None when the perturbative E+ns stops being valid first.
    """
    V = _volume(R_V)
    lo = analytic.max_multiplet_excess_area(n_small) + 1e-9

    def f(d):
        em = ellipse_multiplet(V, d, n_small)
        return None if em is None else em.kissing

    return _scan_root(f, np.arange(lo, lo + span, step), 1e-9)


# ---------------------------------------------------------------------------
# special points
# ---------------------------------------------------------------------------
def _roots(g, xs, xtol=1e-9):
    """All roots of g on the sorted grid xs (None values skipped), by Brent's method."""
    vals = [g(x) for x in xs]
    roots = []
    for i in range(len(xs) - 1):
        a, b = vals[i], vals[i + 1]
        if a is None or b is None:
            continue
        if a == 0.0:
            roots.append(float(xs[i]))
        elif a * b < 0.0:
            r = _refine(g, xs[i], xs[i + 1], xtol)
            if r is not None:
                roots.append(r)
    return roots


def _special_points(n_max: int, r_top: float) -> tuple[list[SpecialPoint], dict]:
    pts: list[SpecialPoint] = []
    extra: dict = {}
    for n in range(2, n_max + 1):
        d, r = analytic.helfrich_multiplet_point(n)
        pts.append(SpecialPoint(f"H_{n}", d, r, "analytic",
                                f"{n} coexisting Helfrich spheres (R = 2); (S+{n - 1}s) does not occur below it",
                                THESIS_TABLE_3_1.get(f"H_{n}")))
    for n in range(2, n_max + 1):
        # E_n: the S+(n-1)s end point Δ = n^(1/3) − 1 has the S+ns energy
        top = analytic.max_multiplet_excess_area(n - 1)
        def g(R, n=n, top=top):
            return _multiplet_energy(R, top, n - 1) - _multiplet_energy(R, top, n)

        roots = _roots(g, np.linspace(analytic.helfrich_multiplet_point(n)[1] + 1e-6,
                                      max(r_top, 12.0), 200), xtol=1e-12)
        if roots:
            extra[f"E_{n}"] = roots[0]
            pts.append(SpecialPoint(f"E_{n}", top, roots[0], "quasi-analytic",
                                    f"largest volume of ({phase_label(n - 1, 'E')}): the {phase_label(n - 1)} "
                                    f"and {phase_label(n)} energies meet at Δ = {n}^(1/3) − 1",
                                    THESIS_TABLE_3_1.get(f"E_{n}")))
    for n in range(2, n_max + 1):
        # N_n: the E+(n-1)s kissing boundary meets the first-order E+(n-1)s -> S+d_n line
        r_lo = analytic.helfrich_multiplet_point(n)[1]
        r_hi = extra.get(f"E_{n}")
        if r_hi is None:
            continue

        def gap(R, n=n):
            # C_E + C_s − 1 of E+(n-1)s where it crosses S+ns: < 0 above N_n (the
            # crossing comes first); where E+(n-1)s ends before crossing, +1 if it
            # reached the kissing boundary on the way
            c = first_order_crossing(R, n)
            if c is None:
                return None if kissing_delta(R, n - 1) is None else 1.0
            em = ellipse_multiplet(_volume(R), c, n - 1)
            return None if em is None else em.kissing

        roots = _roots(gap, np.linspace(r_lo + 0.05, r_hi - 1e-6, 12), xtol=1e-5)
        if roots:
            R = roots[-1]
            extra[f"N_{n}"] = R
            pts.append(SpecialPoint(f"N_{n}", first_order_crossing(R, n), R, "quasi-analytic",
                                    f"the ({phase_label(n - 1, 'E')}) kissing boundary meets the first-order "
                                    f"({phase_label(n - 1, 'E')}) -> (S+d{n}) line (perturbative ellipse)",
                                    THESIS_TABLE_3_1.get(f"N_{n}")))
    for n in range(3, n_max + 1):
        # D_n: the first-order crossing into S+ns sits on the σ = p point of S+ns
        def h(R, n=n):
            p = sigma_eq_p_delta(R, n)
            if p is None:
                return None
            c = first_order_crossing(R, n)
            return None if c is None else p - c

        r_lo = analytic.helfrich_multiplet_point(n + 1)[1] + 0.02
        r_mid = extra.get(f"E_{n}", 6.0)
        grid = np.concatenate([np.linspace(r_lo, r_mid, 24), np.linspace(r_mid, max(r_top, 14.0), 40)[1:]])
        for R in _roots(h, grid, xtol=1e-6):
            label = "l" if R < r_mid else "u"
            extra[f"D_{n}^({label})"] = R
            pts.append(SpecialPoint(f"D_{n}^({label})", sigma_eq_p_delta(R, n), R, "quasi-analytic",
                                    f"(S+d{n}) occurs {'below' if label == 'l' else 'above'} this volume: "
                                    f"the first-order crossing into S+{n}s reaches the σ = p point",
                                    THESIS_TABLE_3_1.get(f"D_{n}^({label})")))
    return pts, extra


# ---------------------------------------------------------------------------
# the diagram
# ---------------------------------------------------------------------------
def _curve(name, before, after, order, method, pairs):
    pairs = [(d, r) for d, r in pairs if d is not None and math.isfinite(d)]
    pairs.sort(key=lambda x: x[1])
    return Boundary(name, before, after, order, np.array([p[0] for p in pairs]),
                    np.array([p[1] for p in pairs]), method)


def _within(r, lo, hi):
    return [x for x in r if lo - 1e-12 <= x <= hi + 1e-12]


def _boundaries(radii: np.ndarray, delta_max: float, n_max: int, extra: dict,
                n_perturbative: int) -> list[Boundary]:
    r_lo, r_hi = float(radii.min()), float(radii.max())
    out: list[Boundary] = []
    # (E) -> (N): ellipse (3.40)+(D.39) = S+s
    en = [(necking_delta(R), float(R)) for R in radii]
    out.append(_curve("E-N", "E", "N", 1,
                      "ellipse energy (3.40)+(D.39) = S+s energy (as analytic.necking_boundary)", en))
    # (N) -> (S+s): σ = 1/2 from H_2 up
    d_h2, r_h2 = analytic.helfrich_multiplet_point(2)
    rs = _within(radii, max(r_h2, r_lo), r_hi)
    pairs = [(sigma_half_delta(R), R) for R in rs]
    if r_lo <= r_h2 <= r_hi:
        pairs.append((d_h2, r_h2))
    out.append(_curve("N-S+s", "N", "S+s", 2, "σ = 1/2 kissing curve R_V = 1/r1 + 1/r2", pairs))
    for n in range(1, n_max):
        d = analytic.sphere_ellipse_boundary(n)
        if d > delta_max:
            continue
        r_a = analytic.helfrich_multiplet_point(n + 1)[1]
        r_b = extra.get(f"E_{n + 1}", r_hi)
        lo, hi = max(r_a, r_lo), min(r_b, r_hi)
        if lo < hi:
            out.append(Boundary(f"{phase_label(n)}-{phase_label(n, 'E')}", phase_label(n), phase_label(n, "E"), 1,
                                np.array([d, d]), np.array([lo, hi]),
                                f"sphere boundary (3.30): Δ = {n + 1}^(1/3) − 1, from H_{n + 1} to E_{n + 1}"))
    for n in range(2, n_max + 1):
        # σ = p curve, second order, where the dumbbell phase occurs
        r_a = analytic.helfrich_multiplet_point(n + 1)[1]
        d_l, d_u = extra.get(f"D_{n}^(l)"), extra.get(f"D_{n}^(u)")
        spans = []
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
                out.append(_curve(f"S+d{n}-{phase_label(n)}" + ("" if len(spans) == 1 else f" ({'lower' if k == 0 else 'upper'})"),
                                  f"S+d{n}", phase_label(n), 2,
                                  "σ = p curve R_V = 2/r2 (n small Helfrich spheres)", pairs))
        # first-order crossing into S+d_n (or S+ns where there is no dumbbell phase)
        r_e = extra.get(f"E_{n}")
        r_n = extra.get(f"N_{n}")
        if r_e is not None:
            ds = {x for x in (extra.get(f"D_{n}^(l)"), extra.get(f"D_{n}^(u)"), r_e)
                  if x is not None and max(r_e, r_lo) <= x <= r_hi}
            rs = sorted(set(_within(radii, max(r_e, r_lo), r_hi)) | ds)
            pairs = [(multiplet_crossing(R, n) if R > r_e + 1e-9 else analytic.max_multiplet_excess_area(n - 1), R)
                     for R in rs]
            _split_dumbbell(out, pairs, n, extra, phase_label(n - 1),
                            f"S+{n - 1}s and S+{n}s multiplet energies cross (dumbbell ≈ multiplet)"
                            .replace("S+1s", "S+s"))
            if r_n is not None:
                a, b = max(r_n, r_lo), min(r_e, r_hi)
                ds = {x for x in (extra.get(f"D_{n}^(l)"),) if x is not None and a < x < b}
                rs = sorted(set(np.linspace(a, b, n_perturbative)) | ds)
                pairs = [(first_order_crossing(R, n), R) for R in rs]
                _split_dumbbell(out, pairs, n, extra, phase_label(n - 1, "E"),
                                f"perturbative {phase_label(n - 1, 'E')} energy = S+{n}s energy")
        # E+(n-1)s kissing boundary, H_n to N_n
        r_h = analytic.helfrich_multiplet_point(n)[1]
        top = r_n if r_n is not None else r_e
        if top is not None and n - 1 >= 1:
            rs = np.linspace(max(r_h, r_lo), min(top, r_hi), n_perturbative)
            pairs = [(analytic.max_multiplet_excess_area(n - 1) if abs(R - r_h) < 1e-12
                      else kissing_delta(R, n - 1), R) for R in rs]
            pairs = [(d, R) for d, R in pairs if d is not None and d <= delta_max + 1e-12]
            if len(pairs) > 1:
                out.append(_curve(f"kissing {phase_label(n - 1, 'E')}", phase_label(n - 1, "E"), "kissing", 0,
                                  "C_E + C_s = 1 on the perturbative E+ns multiplet", pairs))
    return out


def _split_dumbbell(out, pairs, n, extra, before, method):
    """Split a first-order crossing line into → S+d_n and → S+ns (no dumbbell) pieces.

    The dumbbell phase is absent strictly between D_n^(l) and D_n^(u); a D
    point itself ends one piece and starts the next.
    """
    d_l, d_u = extra.get(f"D_{n}^(l)"), extra.get(f"D_{n}^(u)")
    marks = [x for x in (d_l, d_u) if x is not None]

    def has_dumbbell(R):
        if d_u is None:
            return True
        lo = d_l if d_l is not None else -math.inf
        return not (lo < R < d_u)

    groups: list[tuple[bool, list]] = []
    for d, R in sorted([p for p in pairs if p[0] is not None], key=lambda p: p[1]):
        at_mark = any(abs(R - m) < 1e-12 for m in marks)
        flag = has_dumbbell(R) if not at_mark else (groups[-1][0] if groups else has_dumbbell(R + 1e-9))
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


def _closure_warnings(candidates: dict) -> list[str]:
    """Necked candidates (N, S+d2) that do not close onto the multiplet at their
    kissing point (:func:`vesfem.phases.candidates.closes_onto`): a sign that the
    continuation followed another family, so the phase sequence next to it is
    suspect.  Fresh sweeps refuse such families; a checkpoint may still hold one.
    """
    out = []
    for label, n in (("N", 1), ("S+d2", 2)):
        necked = [q for q in candidates.get(label, []) if q.neck_radius]
        if not necked:
            continue
        try:
            landscape.closes_onto(necked, landscape.kissing_point(necked[0].volume, n))
        except ConvergenceError as e:
            out.append(f"{label}: {e}")
    return out


def _numeric(volumes: Iterable, delta_max: float, sweep_options: dict,
             progress: Callable[[str], None] | None, checkpoint_dir) -> list[NumericVolume]:
    from vesfem.phases.sequence import fixed_volume_sequence

    out = []
    step = float(sweep_options.get("step", 0.005))
    for item in volumes:
        ck = None
        if isinstance(item, (tuple, list)):
            V, dmax = float(item[0]), float(item[1])
            if len(item) > 2 and item[2] is not None:
                ck = Path(item[2])
        else:
            V, dmax = float(item), delta_max
        R = float(np.cbrt(3.0 * V / FOUR_PI)) if math.isfinite(V) else math.nan
        if ck is None and checkpoint_dir is not None:
            Path(checkpoint_dir).mkdir(parents=True, exist_ok=True)
            necks = sweep_options.get("necks")
            tag = f"s{step:.4g}" + ("" if necks is None else f"_n{len(necks)}")
            ck = Path(checkpoint_dir) / f"phase_diagram_V{V:.6g}_d{dmax:.4g}_{tag}.json"
        t0 = time.perf_counter()
        say = (lambda label, pts, V=V, R=R, t0=t0: progress(
            f"V = {V:g} (R_V = {R:.3f}): {label} done, {len(pts)} points, "
            f"{time.perf_counter() - t0:.1f} s")) if progress is not None else None
        try:
            res = fixed_volume_sequence(V, dmax, progress=say, checkpoint=ck, **sweep_options)
        except Exception as exc:  # noqa: BLE001 -- any failure of a sweep is recorded, not hidden
            out.append(NumericVolume(V, R, dmax, "failed", f"{type(exc).__name__}: {exc}",
                                     seconds=time.perf_counter() - t0))
            if progress is not None:
                progress(f"V = {V:g} (R_V = {R:.3f}): failed: {type(exc).__name__}: {exc}")
            continue
        keep, dropped = [], []
        missing = dict(res.get("failed") or {})
        notes = [f"{label} did not converge: {msg}" for label, msg in missing.items()]
        notes += _closure_warnings(res.get("candidates", {}))
        if progress is not None:
            for w in notes:
                progress(f"V = {V:g} (R_V = {R:.3f}): warning: {w}")
        for t in res["transitions"]:
            nt = NumericTransition(R, V, float(t.delta), t.before, t.after, int(t.order), float(t.energy))
            if t.delta <= 0.0:
                continue
            (dropped if t.delta > dmax - 0.5 * step else keep).append(nt)
        status = "partial" if missing else "ok"
        message = f"candidates not computed: {', '.join(missing)}" if missing else ""
        out.append(NumericVolume(V, R, dmax, status, message, keep, dropped,
                                 time.perf_counter() - t0, notes))
    return out


def phase_diagram(radii_v: Sequence[float] | np.ndarray | None = None, delta_max: float = 0.7, *,
                  n_max: int = 4, volumes_numeric: Iterable[float | tuple[float, float]] = (),
                  numeric_delta_max: float | None = None, sweep_options: dict | None = None,
                  n_perturbative: int = 16, progress: Callable[[str], None] | None = None,
                  checkpoint_dir=None) -> PhaseDiagram:
    """The large-volume SC phase diagram of Fig. 3.11 (C0 = 1 units).

    ``radii_v``: volume radii R_V at which the boundaries Δ(R_V) are sampled
    (default 200 points from 2^(4/3), V = 2V_H, to 10); their range is the
    diagram's.  ``delta_max``: largest Δ drawn (Fig. 3.11: about 0.7).
    ``n_max``: boundaries and special points through the n_max-th vesiculation
    (Fig. 3.11: 4).  ``n_perturbative``: samples of each curve that needs the
    perturbative E+ns energy (these are the slow ones).

    ``volumes_numeric``: volumes V, or tuples (V, Δ_max) or (V, Δ_max,
    checkpoint path), at which :func:`vesfem.phases.sequence.fixed_volume_sequence` is
    run up to Δ_max (default ``numeric_delta_max``, itself by default
    min(delta_max, 0.35)) with ``sweep_options`` (``step``, ``necks``); each
    becomes a :class:`NumericVolume`, failed ones with their error message.
    ``checkpoint_dir``: where the sweeps keep their JSON checkpoints (a rerun
    resumes), named after V, Δ_max, the step and the number of necks, unless a
    volume names its own checkpoint file (e.g. one shared with another script,
    which must then have been made with the same Δ_max and ``sweep_options``).  ``progress(message)`` is called with a line of text as each
    candidate phase of a sweep is finished.

    Returns a :class:`PhaseDiagram`; ``.summary()`` is JSON-serialisable.
    """
    if radii_v is None:
        radii_v = np.linspace(R_V_MIN, 10.0, 200)
    radii = np.unique(np.asarray(radii_v, dtype=float))
    if radii.size < 2 or not np.all(np.isfinite(radii)) or radii.min() <= 0:
        raise ValueError("radii_v must hold at least two finite positive volume radii")
    delta_max = float(delta_max)
    if not (0.0 < delta_max <= 2.0):
        raise ValueError(f"delta_max must be in (0, 2], got {delta_max}")
    n_max = int(n_max)
    if n_max < 1:
        raise ValueError(f"n_max must be >= 1, got {n_max}")
    points, extra = _special_points(n_max, float(radii.max()))
    boundaries = _boundaries(radii, delta_max, n_max, extra, int(n_perturbative))
    boundaries = [b for b in boundaries if b.delta.size]
    nd = min(delta_max, 0.35) if numeric_delta_max is None else float(numeric_delta_max)
    numeric = _numeric(list(volumes_numeric), nd, dict(sweep_options or {}), progress, checkpoint_dir)
    return PhaseDiagram(radii, delta_max, n_max, boundaries, points,
                        _grey_region(float(radii.min()), float(radii.max()), delta_max), numeric)
