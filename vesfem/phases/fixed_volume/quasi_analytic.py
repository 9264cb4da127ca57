"""Quasi-analytic phase boundaries and special points of Fig. 3.11 (Sec. 3.5, Table 3.1).

Curves Δ(R_V) and the points E_n, D_n^(u), D_n^(l), N_n from the sphere
multiplets (:mod:`vesfem.theory.multiplets`) and the perturbative ellipse
(:mod:`vesfem.theory.perturbation`); no shape is solved.  C0 = 1 units
(``docs/CONVENTIONS.md``).  Curves return None where they do not exist.

The E+ns energy (:func:`ellipse_multiplet`) is the minimum over the radius R_s
of the n spheres of ellipse_energy(R_VE, Δ_E) + n·2π(2 − R_s)² ((3.40) + (D.39),
(3.32)) at fixed total A and V, the local minimum continued from the
equal-sphere point Δ = (n+1)^(1/3) − 1 where the ellipse grows out of a
sphere.  It is used only while the ellipse's own excess area stays below
``ELLIPSE_DELTA_CAP``.  At V = 272 this E+s energy crosses S+2s at Δ = 0.28660,
the value 0.2866 of Sec. 3.4.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from vesfem.core.units import FOUR_PI, area_of, excess_area_of, radius_of_volume, volume_of_radius
from vesfem.phases.fixed_volume.candidates import phase_label
from vesfem.theory.boundaries import helfrich_multiplet_point, vesiculation_curve
from vesfem.theory.multiplets import (
    max_multiplet_excess_area,
    multiplet_energies,
    multiplet_excess_area,
)
from vesfem.theory.perturbation import ellipse_energy, ellipse_pole_curvature
from vesfem.theory.spheres import HELFRICH_RADIUS, sphere_energy

__all__ = [
    "ELLIPSE_DELTA_CAP",
    "THESIS_TABLE_3_1",
    "EllipseMultiplet",
    "SpecialPoint",
    "ellipse_multiplet",
    "first_order_crossing",
    "kissing_delta",
    "multiplet_crossing",
    "sigma_eq_p_delta",
    "sigma_half_delta",
    "special_points",
]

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


# --- roots of functions that may be undefined (None) ------------------------------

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
    """First root of f along the ascending ``grid``; f returns None where undefined.

    Where f becomes undefined the last interval is subdivided (``depth`` times,
    8 parts each), so that a root just before the end of f's domain is not missed.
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


# --- the E+ns multiplet with a perturbative ellipse ------------------------------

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
    """The E+ns multiplet of volume V and excess area Δ >= (n+1)^(1/3) − 1.

    Minimises ellipse_energy(R_VE, Δ_E) + n·2π(2 − R_s)² over R_s, the ellipse
    taking the rest of A and V; stationarity in R_s is the sharing of (σ, p)
    (3.22), (3.28).  The local minimum whose ellipse is closest to a sphere is
    taken.  None when there is no such minimum with Δ_E <= ``cap`` (the
    perturbative energy is unbounded below at large Δ_E, so there is always a
    spurious far-away minimum to avoid).
    """
    n = int(n)
    area = area_of(volume, excess_area)
    r_equal = radius_of_volume(volume) * (n + 1.0) ** (-1.0 / 3.0)
    r_top = radius_of_volume(volume / n)

    def parts(Rs):
        ellipse_volume = volume - n * volume_of_radius(Rs)
        ellipse_area = area - n * FOUR_PI * Rs**2
        return (radius_of_volume(ellipse_volume),
                excess_area_of(ellipse_volume, ellipse_area))

    def energy(Rs):
        RVE, dE = parts(Rs)
        return ellipse_energy(RVE, np.maximum(dE, 0.0)) + n * sphere_energy(Rs)

    rs = np.linspace(0.5 * r_equal, min(1.3 * r_equal, 0.999 * r_top), 121)
    es = energy(rs)
    des = parts(rs)[1]
    local = [i for i in range(1, rs.size - 1)
             if es[i] <= es[i - 1] and es[i] <= es[i + 1] and des[i] <= cap]
    if not local:
        return None
    i = min(local, key=lambda k: des[k])
    res = minimize_scalar(energy, bounds=(rs[i - 1], rs[i + 1]), method="bounded",
                          options={"xatol": 1e-10})
    Rs = float(res.x)
    RVE, dE = (float(x) for x in parts(Rs))
    if dE > cap or dE < 0.0:
        return None
    return EllipseMultiplet(float(volume), float(excess_area), n, float(energy(Rs)), Rs, RVE, dE,
                            ellipse_pole_curvature(RVE, dE))


# --- curves Δ(R_V) ----------------------------------------------------------------

def sigma_half_delta(R_V: float) -> float | None:
    """Δ of the σ = 1/2 curve (N) → (S+s): the inverse of
    :func:`vesfem.theory.boundaries.vesiculation_curve`; None below H_2 (R_V < 2^(4/3))."""
    d_h2, r_h2 = helfrich_multiplet_point(2)
    if R_V < r_h2:
        return None

    def f(d):
        return vesiculation_curve(d, 1) - R_V

    if f(d_h2) >= 0.0:
        return float(d_h2)
    return float(brentq(f, 1e-12, d_h2, xtol=1e-14, rtol=1e-13))


def sigma_eq_p_delta(R_V: float, n: int) -> float | None:
    """Δ of the σ = p curve (S+d_n) ↔ (S+ns): the n small spheres have R = 2.

    Δ(r2 = 2/R_V) of :func:`vesfem.theory.multiplets.multiplet_excess_area`, the
    inverse of :func:`vesfem.theory.boundaries.helfrich_vesiculation_curve`; None
    below H_(n+1) (R_V < 2(n+1)^(1/3)).
    """
    r2 = HELFRICH_RADIUS / R_V
    if r2 > (n + 1.0) ** (-1.0 / 3.0) * (1.0 + 1e-12):
        return None
    return float(min(multiplet_excess_area(r2, n), max_multiplet_excess_area(n)))


def multiplet_crossing(R_V: float, n: int, num: int = 300) -> float | None:
    """Smallest Δ where the S+(n−1)s and S+ns energies cross (n >= 2).

    None if they do not cross while S+(n−1)s exists (Δ <= n^(1/3) − 1), i.e.
    for R_V below E_n (Fig. 3.4(a)).
    """
    volume = volume_of_radius(float(R_V))

    def gap(d):
        return multiplet_energies(volume, d, n - 1) - multiplet_energies(volume, d, n)

    grid = np.linspace(1e-6, max_multiplet_excess_area(n - 1), num)
    i = _first_change(grid, gap(grid))
    return None if i is None else _refine(gap, grid[i], grid[i + 1], 1e-13)


def first_order_crossing(R_V: float, n: int, step: float = 0.005) -> float | None:
    """Δ of the first-order boundary into (S+d_n) (or directly into S+ns), n >= 2.

    The first crossing of the lower of S+(n−1)s / E+(n−1)s (:func:`ellipse_multiplet`)
    with S+ns: Sec. 3.5 approximates the dumbbell energy by that of S+ns.  None
    if the E+(n−1)s curve leaves its range of validity first.
    """
    cross = multiplet_crossing(R_V, n)
    if cross is not None:
        return cross
    volume = volume_of_radius(R_V)
    lo, hi = max_multiplet_excess_area(n - 1), max_multiplet_excess_area(n)

    def f(d):
        em = ellipse_multiplet(volume, d, n - 1)
        return None if em is None else em.energy - multiplet_energies(volume, min(d, hi), n)

    grid = np.linspace(lo + 1e-9, hi, max(math.ceil((hi - lo) / step), 4) + 1)
    return _scan_root(f, grid, 1e-9)


def kissing_delta(R_V: float, n_small: int, step: float = 0.008, span: float = 0.3
                  ) -> float | None:
    """Δ where the E+ns multiplet (n = ``n_small``) reaches C_E + C_s = 1 (C.1), or None.

    Scanned upwards from Δ = (n+1)^(1/3) − 1 (where C_E + C_s − 1 = 2/R − 1 < 0
    above H_(n+1)); None when the perturbative E+ns stops being valid first.
    """
    volume = volume_of_radius(R_V)
    lo = max_multiplet_excess_area(n_small) + 1e-9

    def f(d):
        em = ellipse_multiplet(volume, d, n_small)
        return None if em is None else em.kissing

    return _scan_root(f, np.arange(lo, lo + span, step), 1e-9)


# --- special points -----------------------------------------------------------------

@dataclass
class SpecialPoint:
    """A special point of Table 3.1 at (Δ, R_V).

    ``kind``: "analytic" (closed form, H_n) or "quasi-analytic" (from the
    multiplet and perturbative energies); ``thesis``: the Table 3.1 entry
    (Δ, R_V, ±Δ, ±R_V) or None.
    """

    name: str
    delta: float
    radius_v: float
    kind: str
    description: str
    thesis: tuple[float, float, float, float] | None = None

    def summary(self) -> dict:
        out = {"name": self.name, "delta": float(self.delta), "radius_v": float(self.radius_v),
               "volume": float(volume_of_radius(self.radius_v)), "kind": self.kind,
               "description": self.description}
        if self.thesis is not None:
            d, r, ed, er = self.thesis
            out["thesis"] = {"delta": d, "radius_v": r, "delta_uncertainty": ed,
                             "radius_v_uncertainty": er}
        return out


def _point(name, delta, radius_v, kind, description):
    return SpecialPoint(name, delta, radius_v, kind, description, THESIS_TABLE_3_1.get(name))


def _end_of_multiplet_gap(R, n):
    """S+(n−1)s minus S+ns energy at the end Δ = n^(1/3) − 1 of S+(n−1)s; zero at E_n."""
    volume, top = volume_of_radius(R), max_multiplet_excess_area(n - 1)
    return multiplet_energies(volume, top, n - 1) - multiplet_energies(volume, top, n)


def _kissing_gap(R, n):
    """C_E + C_s − 1 of E+(n−1)s where it crosses S+ns; < 0 above N_n (the crossing
    comes first).  Where E+(n−1)s ends before crossing: +1 if it reached the kissing
    boundary on the way, else None."""
    c = first_order_crossing(R, n)
    if c is None:
        return None if kissing_delta(R, n - 1) is None else 1.0
    em = ellipse_multiplet(volume_of_radius(R), c, n - 1)
    return None if em is None else em.kissing


def _dumbbell_gap(R, n):
    """σ = p point of S+ns minus the first-order crossing into it; zero at D_n."""
    p = sigma_eq_p_delta(R, n)
    if p is None:
        return None
    c = first_order_crossing(R, n)
    return None if c is None else p - c


def special_points(n_max: int, r_top: float) -> tuple[list[SpecialPoint], dict[str, float]]:
    """H_n, E_n, N_n and D_n^(l/u) for n <= ``n_max`` (Table 3.1) and their R_V by name.

    ``r_top``: the largest R_V of the diagram (the scans reach at least 12 and 14).
    """
    pts: list[SpecialPoint] = []
    where: dict[str, float] = {}
    for n in range(2, n_max + 1):
        d, r = helfrich_multiplet_point(n)
        pts.append(_point(f"H_{n}", d, r, "analytic",
                          f"{n} coexisting Helfrich spheres (R = 2); "
                          f"(S+{n - 1}s) does not occur below it"))
    for n in range(2, n_max + 1):
        grid = np.linspace(helfrich_multiplet_point(n)[1] + 1e-6, max(r_top, 12.0), 200)
        roots = _roots(lambda R, n=n: _end_of_multiplet_gap(R, n), grid, xtol=1e-12)
        if roots:
            where[f"E_{n}"] = roots[0]
            pts.append(_point(f"E_{n}", max_multiplet_excess_area(n - 1), roots[0],
                              "quasi-analytic",
                              f"largest volume of ({phase_label(n - 1, 'E')}): the "
                              f"{phase_label(n - 1)} and {phase_label(n)} energies meet at "
                              f"Δ = {n}^(1/3) − 1"))
    for n in range(2, n_max + 1):
        if f"E_{n}" not in where:
            continue
        grid = np.linspace(helfrich_multiplet_point(n)[1] + 0.05, where[f"E_{n}"] - 1e-6, 12)
        roots = _roots(lambda R, n=n: _kissing_gap(R, n), grid, xtol=1e-5)
        if roots:
            R = where[f"N_{n}"] = roots[-1]
            e_label = phase_label(n - 1, "E")
            pts.append(_point(f"N_{n}", first_order_crossing(R, n), R, "quasi-analytic",
                              f"the ({e_label}) kissing boundary meets the first-order "
                              f"({e_label}) -> (S+d{n}) line (perturbative ellipse)"))
    for n in range(3, n_max + 1):
        r_lo = helfrich_multiplet_point(n + 1)[1] + 0.02
        r_mid = where.get(f"E_{n}", 6.0)
        grid = np.concatenate([np.linspace(r_lo, r_mid, 24),
                               np.linspace(r_mid, max(r_top, 14.0), 40)[1:]])
        for R in _roots(lambda R, n=n: _dumbbell_gap(R, n), grid, xtol=1e-6):
            label = "l" if R < r_mid else "u"
            where[f"D_{n}^({label})"] = R
            pts.append(_point(f"D_{n}^({label})", sigma_eq_p_delta(R, n), R, "quasi-analytic",
                              f"(S+d{n}) occurs {'below' if label == 'l' else 'above'} this "
                              f"volume: the first-order crossing into S+{n}s reaches the "
                              "σ = p point"))
    return pts, where
