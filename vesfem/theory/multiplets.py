"""Sphere multiplets S+ns: one large and n equal small spheres at common (σ, p).

Thesis Secs. 3.2.3, 3.3.1, Fig. 3.4 and Appendix C.  Stationarity (3.27) of the
total sphere energy (3.32) under fixed total A and V makes all members share
(σ, p), so they lie on one sphere line (3.28) and take at most two radii: R1
and R2 <= R1 with R1³ + n R2³ = R_V³, R1² + n R2² = R_V²(1 + Δ).  The reduced
radii are r_i = R_i/R_V.  C0 = 1 units (``docs/CONVENTIONS.md``); a state is
(V, Δ) with V = 4π R_V³/3, A = 4π R_V²(1 + Δ).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from vesfem.core.errors import ParameterError, finite, finite_array, integer
from vesfem.core.units import FOUR_PI, radius_of_volume
from vesfem.theory._arrays import scalar_or_array
from vesfem.theory.spheres import HELFRICH_RADIUS

__all__ = [
    "Multiplet",
    "coexistence_multipliers",
    "max_multiplet_excess_area",
    "multiplet",
    "multiplet_energies",
    "multiplet_energy_curve",
    "multiplet_excess_area",
    "multiplet_reduced_radii",
    "multiplet_special_points",
    "two_sphere_partition",
]

_EPS = np.finfo(float).eps


def _radius_v(volume) -> float:
    return float(radius_of_volume(finite("volume", volume, minimum=0.0, strict=True)))


def _small_radius_max(n: int) -> float:
    """r2 where all n + 1 radii are equal, (n+1)^(−1/3)."""
    return (n + 1.0) ** (-1.0 / 3.0)


def _large_radius(r2, n: int):
    """r1 = (1 − n r2³)^(1/3), the volume condition."""
    return np.cbrt(np.maximum(1.0 - n * np.asarray(r2, dtype=float) ** 3, 0.0))


def _excess_area(r2, n: int):
    """Δ(r2) = r1² + n r2² − 1, without cancellation for small r2 (no checks)."""
    return np.expm1((2.0 / 3.0) * np.log1p(-n * r2**3)) + n * r2 * r2


def _energy(R1, R2, n: int):
    """2π[(2 − R1)² + n(2 − R2)²] (3.25), (3.32)."""
    return 2.0 * math.pi * ((HELFRICH_RADIUS - R1) ** 2 + n * (HELFRICH_RADIUS - R2) ** 2)


def max_multiplet_excess_area(n=1) -> float:
    """Largest Δ of an S+ns multiplet, (n+1)^(1/3) − 1 (Fig. 3.4): all n+1 radii equal."""
    n = integer("n", n, 1)
    return (n + 1.0) ** (1.0 / 3.0) - 1.0


def multiplet_excess_area(r2, n=1):
    """Δ(r2) = r1² + n r2² − 1 of S+ns with small reduced radius r2 (Fig. 3.4).

    r1 = (1 − n r2³)^(1/3); written without cancellation for small r2.  Δ
    increases from 0 (r2 = 0) to (n+1)^(1/3) − 1 (r2 = (n+1)^(−1/3)).
    Vectorised in r2, 0 <= n r2³ <= 1.
    """
    n = integer("n", n, 1)
    x = finite_array("r2", r2, minimum=0.0)
    if np.any(n * x**3 > 1.0):
        raise ParameterError(f"r2 must satisfy n r2^3 <= 1 (n = {n}), got {r2!r}")
    return scalar_or_array(_excess_area(x, n))


def multiplet_reduced_radii(excess_area, n=1) -> tuple[float, float]:
    """Reduced radii (r1, r2) = (R1, R2)/R_V of one large and n small spheres.

    Solves r1³ + n r2³ = 1, r1² + n r2² = 1 + Δ with r2 <= r1 (Sec. 3.5 with
    the n-sphere volume condition; Fig. 3.4); Δ(r2) is monotonic, so the
    solution is unique.  0 <= Δ <= (n+1)^(1/3) − 1.
    """
    n = integer("n", n, 1)
    d = finite("excess_area", excess_area)
    dmax = max_multiplet_excess_area(n)
    if d < -1e-12 or d > dmax + 1e-12:
        raise ParameterError(f"excess_area must lie in [0, (n+1)^(1/3) - 1] = [0, {dmax:.12g}] "
                             f"for n = {n}, got {excess_area!r}")
    r2max = _small_radius_max(n)
    if d <= 0.0:
        return 1.0, 0.0
    if d >= dmax:
        return r2max, r2max

    def f(r2):
        return multiplet_excess_area(r2, n) - d

    if f(r2max) <= 0.0:  # rounding right at the end point
        return r2max, r2max
    r2 = brentq(f, 0.0, r2max, xtol=1e-300, rtol=4.0 * _EPS, maxiter=500)
    return (1.0 - n * r2**3) ** (1.0 / 3.0), r2


def two_sphere_partition(volume, excess_area) -> tuple[float, float]:
    """Radii (R1, R2), R1 >= R2, of the two-sphere multiplet S+s of given V and Δ (Sec. 3.3.1).

    R1³ + R2³ = R_V³, R1² + R2² = R_V²(1 + Δ); unique for 0 <= Δ <= 2^(1/3) − 1.
    """
    R_V = _radius_v(volume)
    r1, r2 = multiplet_reduced_radii(excess_area, 1)
    return R_V * r1, R_V * r2


def coexistence_multipliers(R1, R2):
    """(σ, p) at which spheres of radii R1 and R2 coexist, eq. (3.34).

    σ = 1/R1 + 1/R2 − 1/2, p = 2/(R1 R2): the intersection of their sphere
    lines (3.28).  Vectorised.
    """
    a = finite_array("R1", R1, minimum=0.0, strict=True)
    b = finite_array("R2", R2, minimum=0.0, strict=True)
    return scalar_or_array(1.0 / a + 1.0 / b - 0.5), scalar_or_array(2.0 / (a * b))


@dataclass(frozen=True)
class Multiplet:
    """One large sphere (R1) plus n small spheres (R2) at common (σ, p), eq. (3.27).

    ``energy`` = 2π(2 − R1)² + n·2π(2 − R2)² (3.25), (3.32); ``sigma``, ``p``
    from (3.34) (infinite at Δ = 0, where R2 = 0).
    """

    volume: float
    excess_area: float
    n: int
    R1: float
    R2: float
    energy: float
    sigma: float
    p: float

    @property
    def R_V(self) -> float:
        return radius_of_volume(self.volume)

    @property
    def area(self) -> float:
        return FOUR_PI * (self.R1**2 + self.n * self.R2**2)


def _build_multiplet(volume, d, n, R1, R2) -> Multiplet:
    if R2 > 0.0:
        sigma, p = coexistence_multipliers(R1, R2)
    else:
        sigma, p = math.inf, math.inf
    return Multiplet(float(volume), float(d), int(n), float(R1), float(R2),
                     float(_energy(R1, R2, n)), float(sigma), float(p))


def _multiplet_from_r2(volume, R_V, r2, n) -> Multiplet:
    r1 = (1.0 - n * r2**3) ** (1.0 / 3.0)
    return _build_multiplet(volume, multiplet_excess_area(r2, n), n, R_V * r1, R_V * r2)


def multiplet(volume, excess_area, n=1) -> Multiplet:
    """The S+ns multiplet of volume V and excess area Δ (Sec. 3.3.1, Fig. 3.4).

    0 <= Δ <= (n+1)^(1/3) − 1 (all radii equal at the upper end).
    """
    n = integer("n", n, 1)
    R_V = _radius_v(volume)
    r1, r2 = multiplet_reduced_radii(excess_area, n)
    d = min(max(float(excess_area), 0.0), max_multiplet_excess_area(n))
    return _build_multiplet(float(volume), d, n, R_V * r1, R_V * r2)


def multiplet_energies(volume, excess_area, n=1):
    """Energy of S+ns (3.25), (3.32) at many Δ at once (vectorised in Δ).

    r2(Δ) by bisection (64 halvings, exact to rounding) on the monotonic
    :func:`multiplet_excess_area`; agrees with :func:`multiplet` to round-off.
    Δ is clipped to [0, (n+1)^(1/3) − 1].
    """
    n = integer("n", n, 1)
    R_V = _radius_v(volume)
    d = np.clip(finite_array("excess_area", excess_area), 0.0, max_multiplet_excess_area(n))
    lo = np.zeros_like(d)
    hi = np.full_like(d, _small_radius_max(n))
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        below = _excess_area(mid, n) < d
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    r2 = 0.5 * (lo + hi)
    return scalar_or_array(_energy(R_V * _large_radius(r2, n), R_V * r2, n))


def multiplet_energy_curve(volume, n=1, num=201, excess_area=None) -> dict:
    """Energy curve E(Δ) of S+ns at fixed volume (Fig. 3.4).

    Sampled uniformly in r2 ∈ (0, (n+1)^(−1/3)] (dense near Δ = 0, where
    Δ ≈ n r2²) unless an array ``excess_area`` is given.  Returns a dict of
    arrays: excess_area, energy, sigma, p, R1, R2.  Fig. 3.4 uses V = 272
    (R_V = 4.02) and V = 2723 (R_V = 8.66).
    """
    n = integer("n", n, 1)
    R_V = _radius_v(volume)
    if excess_area is None:
        num = integer("num", num, 2)
        r2max = _small_radius_max(n)
        ms = [_multiplet_from_r2(volume, R_V, r2, n)
              for r2 in np.linspace(r2max / num, r2max, num)]
    else:
        ms = [multiplet(volume, d, n) for d in np.atleast_1d(np.asarray(excess_area, float))]
    keys = ("excess_area", "energy", "sigma", "p", "R1", "R2")
    return {k: np.array([getattr(m, k) for m in ms]) for k in keys}


def multiplet_special_points(volume, n=1, num_scan=4001) -> dict[str, list[Multiplet]]:
    """Points of the S+ns curve on the kissing lines (Fig. 3.4, 3.5).

    * ``"sigma_half"``: σ = 1/2, i.e. 1/R1 + 1/R2 = 1, the kissing condition
      (3.24), (C.15) for unequal spheres (vesiculation point of S+s);
    * ``"sigma_eq_p"``: σ = p, i.e. (R1 − 2)(R2 − 2) = 0: a member is a
      Helfrich sphere (R2 = 2 for the small ones, or R1 = 2 at small volume).

    Returns a dict of two lists of :class:`Multiplet`, sorted by Δ (empty
    where the curve has no such point).
    """
    n = integer("n", n, 1)
    num_scan = integer("num_scan", num_scan, 10)
    R_V = _radius_v(volume)
    r2max = _small_radius_max(n)

    def g(r2):
        r1 = (1.0 - n * r2**3) ** (1.0 / 3.0)
        return 1.0 / (R_V * r1) + 1.0 / (R_V * r2) - 1.0

    half = []
    grid = np.linspace(r2max * 1e-9, r2max, num_scan)
    vals = np.array([g(x) for x in grid])
    for i in range(len(grid) - 1):
        if vals[i] == 0.0:
            half.append(grid[i])
        elif vals[i] * vals[i + 1] < 0.0:
            half.append(brentq(g, grid[i], grid[i + 1], xtol=1e-300, rtol=4.0 * _EPS))
    if vals[-1] == 0.0:
        half.append(grid[-1])

    eqp = []
    if HELFRICH_RADIUS / R_V <= r2max:  # the small spheres are Helfrich spheres
        eqp.append(HELFRICH_RADIUS / R_V)
    r1 = HELFRICH_RADIUS / R_V
    if r2max <= r1 <= 1.0:  # the large sphere is a Helfrich sphere
        r2 = ((1.0 - r1**3) / n) ** (1.0 / 3.0)
        if not eqp or abs(r2 - eqp[0]) > 1e-14:
            eqp.append(r2)

    def members(xs):
        return sorted((_multiplet_from_r2(volume, R_V, x, n) for x in xs),
                      key=lambda m: m.excess_area)

    return {"sigma_half": members(half), "sigma_eq_p": members(eqp)}
