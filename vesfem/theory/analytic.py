"""Analytic results of the thesis for the spontaneous-curvature (SC) model.

Everything here is in the thesis's chapter-3 "C0 = 1 units"
(``../shared/docs/CONVENTIONS.md``): lengths in units of 1/C0 (the Helfrich
sphere has radius R0 = 2 and zero energy), energies in units of κ,
σ = Σ/(κC0²), p = P/(κC0³).  A state is (V, Δ) or (R_V, Δ) with
V = 4π R_V³/3 and A = 4π R_V² (1 + Δ).  Principal curvatures are positive for
a sphere.

Contents (thesis equation numbers):

* spheres: (3.28)-(3.33);
* sphere multiplets S+ns and their kissing points: (3.24), (3.27), (3.34),
  (C.1), (C.13)-(C.15), Fig. 3.4 / 3.5;
* perturbation theory about spheres: (3.35)-(3.40), Appendix D
  (D.25), (D.26), (D.32)-(D.39);
* the large-volume asymptotics of Section 3.5 and Table 3.1.

Misprints found in the scanned text and corrected here (each checked
numerically; see the comments at the functions concerned and
``tests/theory/test_analytic.py``):

* Section 3.5, σ = p vesiculation curve for n small spheres: the volume
  condition is r1³ + n r2³ = 1, not r1³ + r2³ = 1.
* Section 3.5: the energy of a sphere of volume N V_H is 8π(N^(1/3) − 1)²
  (the square is missing in the text).
* (D.30): the cubic term of the volume constraint is δ_R³/3, not δ_R³
  (irrelevant at the order used).
* (D.20): C^(4)_2222(σ2, p2; R0) = +15(2R0 + 3)/(14π); the printed sign is
  wrong (follows from (D.8), which is right).
* (D.23): the label should be C^(3)_{2,3,3} (C^(3)_{2,2,3} vanishes by
  parity); the printed value −(4/9)√(5/π)(5R0 + 12) is that of C_{2,3,3}.
* (D.24)-(D.28): the trajectory is ε_σ ≡ ε, ε_p = 2ε/R0 (as in (D.40)),
  so the quadratic term of (D.27) is 2R0² ε a2² (not 2R0 ε a2²) and
  (D.28) reads a2 = √(π/5) 7R0² ε/(5R0 + 6) (no extra factor 1/5).
* Footnote 20 of Sec. 3.3 says R_−(σ, p) becomes negative for p < 0; with
  the formula (3.29) as printed it is R_+ that is negative.  We follow (3.29).

Everything else used here -- (3.28), (3.29), (3.34), (3.37), (3.38), (3.40),
(D.2), (D.4)-(D.6), (D.8), (D.25), (D.26), (D.35)-(D.39) -- was re-derived
(symbolic expansion of E, A, V for R(θ) = R{1 + a2 Y20 + a4 Y40}) and
agrees with the thesis.

Only numpy and scipy are used; no other vesfem module is imported.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Mapping, Sequence

import numpy as np
from scipy.optimize import brentq
from scipy.special import eval_legendre

__all__ = [
    "volume_radius",
    "volume_from_radius",
    "sphere_pressure",
    "sphere_radii",
    "sphere_energy",
    "sphere_free_energy",
    "two_sphere_partition",
    "coexistence_multipliers",
    "kissing_bracket",
    "kissing_condition",
    "Multiplet",
    "max_multiplet_excess_area",
    "multiplet_reduced_radii",
    "multiplet",
    "multiplet_energy_curve",
    "multiplet_special_points",
    "quadratic_coefficient",
    "bifurcation_line",
    "ellipse_energy",
    "ellipse_multipliers",
    "ellipse_coefficients",
    "spherical_harmonic_y0",
    "perturbed_contour",
    "helfrich_multiplet_point",
    "vesiculation_curve",
    "helfrich_vesiculation_curve",
    "sphere_ellipse_boundary",
    "necking_boundary_leading",
    "necking_boundary",
]

FOUR_PI = 4.0 * math.pi
HELFRICH_RADIUS = 2.0  # R0 = 2/C0, the zero-energy sphere (3.32)


# ---------------------------------------------------------------------------
# input checking
# ---------------------------------------------------------------------------
def _finite(name, x):
    a = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {x!r}")
    return a


def _positive(name, x):
    a = _finite(name, x)
    if np.any(a <= 0):
        raise ValueError(f"{name} must be > 0, got {x!r}")
    return a


def _nonnegative(name, x):
    a = _finite(name, x)
    if np.any(a < 0):
        raise ValueError(f"{name} must be >= 0, got {x!r}")
    return a


def _scalar(name, x, lo=None, lo_open=False):
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (Real, np.floating, np.integer)):
        try:
            x = float(np.asarray(x, dtype=float).item())
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a finite real number, got {x!r}") from None
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x!r}")
    if lo is not None and (x < lo or (lo_open and x == lo)):
        op = ">" if lo_open else ">="
        raise ValueError(f"{name} must be {op} {lo}, got {x!r}")
    return x


def _int(name, n, lo):
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (Integral, np.integer)):
        if isinstance(n, (float, np.floating)) and math.isfinite(n) and float(n).is_integer():
            n = int(n)
        else:
            raise ValueError(f"{name} must be an integer >= {lo}, got {n!r}")
    n = int(n)
    if n < lo:
        raise ValueError(f"{name} must be an integer >= {lo}, got {n!r}")
    return n


def _out(a):
    a = np.asarray(a)
    return float(a) if a.ndim == 0 else a


def volume_radius(volume):
    """R_V = (3V/4π)^(1/3), the radius of the sphere of volume V (CONVENTIONS.md)."""
    v = _positive("volume", volume)
    return _out(np.cbrt(3.0 * v / FOUR_PI))


def volume_from_radius(R_V):
    """V = 4π R_V³/3 (CONVENTIONS.md)."""
    r = _positive("R_V", R_V)
    return _out(FOUR_PI * r**3 / 3.0)


# ---------------------------------------------------------------------------
# spheres, Section 3.3.1
# ---------------------------------------------------------------------------
def sphere_pressure(sigma, R):
    """Pressure at which a sphere of radius R is stationary, p = (1+2σ)/R − 2/R² (3.28).

    Follows from dΦ0/dR = 0 with Φ0 of (3.33).  Vectorised over sigma, R (R > 0).
    """
    s = _finite("sigma", sigma)
    r = _positive("R", R)
    return _out((1.0 + 2.0 * s) / r - 2.0 / r**2)


def sphere_radii(sigma, p):
    """The two stationary sphere radii (R_+, R_-) at given (σ, p), eq. (3.29).

    R_± = [(1+2σ) ± √((1+2σ)² − 8p)] / (2p), the roots of p R² − (1+2σ) R + 2 = 0.
    Evaluated in the cancellation-free form (one root q/p, the other 2/q), so
    p → 0 gives R_- → 2/(1+2σ) and R_+ → ±inf.  For p > 0 and σ > −1/2 both
    are positive with R_+ ≥ R_-; for p < 0 the formula (3.29) gives R_+ < 0
    (an "invagination", Sec. 3.3 footnote 20, which names R_- instead).
    Raises ValueError above the parabola p = (1+2σ)²/8 (3.30), where no
    sphere exists.
    """
    s = _finite("sigma", sigma)
    pp = _finite("p", p)
    b = 1.0 + 2.0 * s
    disc = b * b - 8.0 * pp
    if np.any(disc < 0):
        raise ValueError(
            f"no stationary sphere: (sigma, p) = ({sigma!r}, {p!r}) lies above the parabola "
            "p = (1 + 2 sigma)^2 / 8 (3.30); need p <= (1 + 2 sigma)^2 / 8"
        )
    sq = np.sqrt(disc)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.where(b >= 0, 0.5 * (b + sq), 0.5 * (b - sq))
        root_a = np.where(pp != 0, q / np.where(pp != 0, pp, 1.0), np.sign(q) * np.inf)
        root_b = np.where(q != 0, 2.0 / np.where(q != 0, q, 1.0), np.inf)
    # for b >= 0: R_+ = q/p, R_- = 2/q ; for b < 0 the roles swap
    r_plus = np.where(b >= 0, root_a, root_b)
    r_minus = np.where(b >= 0, root_b, root_a)
    both_zero = (pp == 0) & (b == 0)
    r_plus = np.where(both_zero, np.inf, r_plus)
    r_minus = np.where(both_zero, np.inf, r_minus)
    return _out(r_plus), _out(r_minus)


def sphere_energy(R):
    """Bending energy of a sphere of radius R, E0(R) = 2π(2 − R)² (3.32).  R >= 0."""
    r = _nonnegative("R", R)
    return _out(2.0 * math.pi * (2.0 - r) ** 2)


def sphere_free_energy(sigma, p, R):
    """Variational free energy Φ0(σ, p; R) = E0(R) + 4πσR² − 4πpR³/3 (3.33)."""
    s = _finite("sigma", sigma)
    pp = _finite("p", p)
    r = _nonnegative("R", R)
    return _out(2.0 * math.pi * (2.0 - r) ** 2 + FOUR_PI * s * r**2 - FOUR_PI * pp * r**3 / 3.0)


# ---------------------------------------------------------------------------
# sphere multiplets S+ns, Sections 3.2.3, 3.3.1, Fig. 3.4, Appendix C
# ---------------------------------------------------------------------------
def max_multiplet_excess_area(n=1):
    """Largest Δ of an S+ns multiplet, (n+1)^(1/3) − 1 (Fig. 3.4): all n+1 radii equal."""
    n = _int("n", n, 1)
    return (n + 1.0) ** (1.0 / 3.0) - 1.0


def _delta_of_r2(r2, n):
    # Δ(r2) = r1² + n r2² − 1 with r1 = (1 − n r2³)^(1/3), written without
    # cancellation for small r2.
    return math.expm1((2.0 / 3.0) * math.log1p(-n * r2**3)) + n * r2 * r2


def multiplet_reduced_radii(excess_area, n=1):
    """Reduced radii (r1, r2) = (R1, R2)/R_V of one large and n small spheres.

    Solves r1³ + n r2³ = 1, r1² + n r2² = 1 + Δ with r2 <= r1 (Sec. 3.5 with
    the n-sphere volume condition; Fig. 3.4).  Δ(r2) increases monotonically
    from 0 (r2 = 0) to (n+1)^(1/3) − 1 (r2 = r1), so the solution is unique.
    Valid for 0 <= Δ <= (n+1)^(1/3) − 1.
    """
    n = _int("n", n, 1)
    d = _scalar("excess_area", excess_area)
    dmax = max_multiplet_excess_area(n)
    tol = 1e-12
    if d < -tol or d > dmax + tol:
        raise ValueError(
            f"excess_area must lie in [0, (n+1)^(1/3) - 1] = [0, {dmax:.12g}] for n = {n}, got {excess_area!r}"
        )
    r2max = (n + 1.0) ** (-1.0 / 3.0)
    if d <= 0.0:
        return 1.0, 0.0
    if d >= dmax:
        return r2max, r2max
    f = lambda r2: _delta_of_r2(r2, n) - d  # noqa: E731
    if f(r2max) <= 0.0:  # rounding right at the end point
        return r2max, r2max
    r2 = brentq(f, 0.0, r2max, xtol=1e-300, rtol=4.0 * np.finfo(float).eps, maxiter=500)
    r1 = (1.0 - n * r2**3) ** (1.0 / 3.0)
    return r1, r2


def two_sphere_partition(volume, excess_area):
    """Radii (R1, R2), R1 >= R2, of the two-sphere multiplet S+s of given V and Δ (Sec. 3.3.1).

    R1³ + R2³ = R_V³ and R1² + R2² = R_V²(1 + Δ), unique for
    0 <= Δ <= 2^(1/3) − 1.
    """
    R_V = volume_radius(volume)
    d = _scalar("excess_area", excess_area)
    dmax = max_multiplet_excess_area(1)
    if d < -1e-12 or d > dmax + 1e-12:
        raise ValueError(
            f"excess_area must lie in [0, 2^(1/3) - 1] = [0, {dmax:.12g}] for two spheres, got {excess_area!r}"
        )
    r1, r2 = multiplet_reduced_radii(d, 1)
    return R_V * r1, R_V * r2


def coexistence_multipliers(R1, R2):
    """(σ, p) at which spheres of radii R1 and R2 coexist, eq. (3.34).

    σ = 1/R1 + 1/R2 − 1/2, p = 2/(R1 R2): the intersection of the two
    sphere lines (3.28) (R1, R2 are the two roots of p R² − (1+2σ) R + 2 = 0).
    """
    a = _positive("R1", R1)
    b = _positive("R2", R2)
    return _out(1.0 / a + 1.0 / b - 0.5), _out(2.0 / (a * b))


def kissing_bracket(R_A, R_B):
    """Bracket 1 − 1/R_A − 1/R_B of the term linear in the neck radius, (C.13)/(C.19).

    Zero on the kissing boundary (3.24)/(C.15); positive: the vesiculated
    multiplet is stable against opening a small neck; negative: a small neck
    is stable.  Equal to −kissing_condition(1/R_A, 1/R_B).
    """
    a = _positive("R_A", R_A)
    b = _positive("R_B", R_B)
    return _out(1.0 - 1.0 / a - 1.0 / b)


def kissing_condition(C_A, C_B):
    """General kissing function C_A + C_B − 1 (C.1), zero on the kissing boundary.

    C_A, C_B are the local curvatures of two axisymmetric Euler shapes at their
    osculating point (C.52): a stationary small neck has B (a ln a) = −(C_A + C_B − 1).
    """
    a = _finite("C_A", C_A)
    b = _finite("C_B", C_B)
    return _out(a + b - 1.0)


@dataclass(frozen=True)
class Multiplet:
    """One large sphere (R1) plus n small spheres (R2) at common (σ, p), eq. (3.27).

    ``energy`` = 2π(2 − R1)² + n·2π(2 − R2)² (3.25), (3.32); ``sigma``,
    ``p`` from (3.34) (infinite at Δ = 0, where R2 = 0).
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
        return (3.0 * self.volume / FOUR_PI) ** (1.0 / 3.0)

    @property
    def area(self) -> float:
        return FOUR_PI * (self.R1**2 + self.n * self.R2**2)


def _multiplet_from_r2(volume, R_V, r2, n):
    r1 = (1.0 - n * r2**3) ** (1.0 / 3.0)
    d = _delta_of_r2(r2, n)
    R1, R2 = R_V * r1, R_V * r2
    return _build_multiplet(volume, d, n, R1, R2)


def _build_multiplet(volume, d, n, R1, R2):
    E = 2.0 * math.pi * ((2.0 - R1) ** 2 + n * (2.0 - R2) ** 2)
    if R2 > 0.0:
        sigma, p = coexistence_multipliers(R1, R2)
    else:
        sigma, p = math.inf, math.inf
    return Multiplet(float(volume), float(d), int(n), float(R1), float(R2), float(E), float(sigma), float(p))


def multiplet(volume, excess_area, n=1):
    """Sphere multiplet S+ns of volume V and excess area Δ (Sec. 3.3.1, Fig. 3.4).

    Stationarity (3.27) of Σ E0(R_i) under fixed total A and V makes all
    members share (σ, p), so they satisfy (3.28) at one (σ, p) and take at most
    two radii; here one large sphere R1 and n equal small ones R2 <= R1 with
    R1³ + n R2³ = R_V³, R1² + n R2² = R_V²(1 + Δ).  Valid for
    0 <= Δ <= (n+1)^(1/3) − 1 (all radii equal at the upper end).
    Returns a :class:`Multiplet`.
    """
    n = _int("n", n, 1)
    R_V = volume_radius(volume)
    r1, r2 = multiplet_reduced_radii(excess_area, n)
    d = float(excess_area)
    return _build_multiplet(float(volume), min(max(d, 0.0), max_multiplet_excess_area(n)), n, R_V * r1, R_V * r2)


def multiplet_energies(volume, excess_area, n=1):
    """E of the S+ns multiplet (3.32) at many Δ at once, vectorised.

    The small reduced radius r2(Δ) is found by bisection (64 halvings, exact
    to rounding) on Δ(r2) = r1² + n r2² − 1, r1 = (1 − n r2³)^(1/3), which
    increases on 0 <= r2 <= (n+1)^(−1/3) (Fig. 3.4); the energies agree with
    :func:`multiplet` to round-off.  Δ is clipped to [0, (n+1)^(1/3) − 1].
    """
    n = _int("n", n, 1)
    R_V = volume_radius(volume)
    d = np.clip(np.asarray(excess_area, dtype=float), 0.0, max_multiplet_excess_area(n))
    lo = np.zeros_like(d)
    hi = np.full_like(d, (n + 1.0) ** (-1.0 / 3.0))
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        below = np.expm1((2.0 / 3.0) * np.log1p(-n * mid**3)) + n * mid * mid < d
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    r2 = 0.5 * (lo + hi)
    r1 = np.cbrt(np.maximum(1.0 - n * r2**3, 0.0))
    return _out(2.0 * math.pi * ((2.0 - R_V * r1) ** 2 + n * (2.0 - R_V * r2) ** 2))


def multiplet_energy_curve(volume, n=1, num=201, excess_area=None):
    """Energy curve E(Δ) of the S+ns multiplet at fixed volume (Fig. 3.4).

    Samples uniformly in the small reduced radius r2 ∈ (0, (n+1)^(−1/3)]
    (dense near Δ = 0, where Δ ≈ n r2²) unless an array ``excess_area`` is
    given.  Returns a dict of arrays: excess_area, energy, sigma, p, R1, R2.
    Fig. 3.4 uses V = 272 (R_V = 4.02) and V = 2723 (R_V = 8.66).
    """
    n = _int("n", n, 1)
    R_V = volume_radius(volume)
    if excess_area is None:
        num = _int("num", num, 2)
        r2max = (n + 1.0) ** (-1.0 / 3.0)
        ms = [_multiplet_from_r2(volume, R_V, r2, n) for r2 in np.linspace(r2max / num, r2max, num)]
    else:
        ms = [multiplet(volume, d, n) for d in np.atleast_1d(np.asarray(excess_area, dtype=float))]
    keys = ("excess_area", "energy", "sigma", "p", "R1", "R2")
    return {k: np.array([getattr(m, k) for m in ms]) for k in keys}


def multiplet_special_points(volume, n=1, num_scan=4001):
    """Points of the S+ns curve where the kissing condition holds (Fig. 3.4, 3.5).

    * ``"sigma_half"``: σ = 1/2, i.e. 1/R1 + 1/R2 = 1, the kissing condition
      (3.24) for unequal spheres (vesiculation point of S+s);
    * ``"sigma_eq_p"``: σ = p, i.e. (R1 − 2)(R2 − 2) = 0: a member is a
      Helfrich sphere (R2 = 2 for the small ones, or R1 = 2 at small volume).

    Returns a dict of two lists of :class:`Multiplet` (sorted by Δ; empty where
    the curve has no such point).
    """
    n = _int("n", n, 1)
    num_scan = _int("num_scan", num_scan, 10)
    R_V = volume_radius(volume)
    r2max = (n + 1.0) ** (-1.0 / 3.0)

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
            half.append(brentq(g, grid[i], grid[i + 1], xtol=1e-300, rtol=4.0 * np.finfo(float).eps))
    if vals[-1] == 0.0:
        half.append(grid[-1])

    eqp = []
    if 2.0 / R_V <= r2max:  # small spheres are Helfrich spheres
        eqp.append(2.0 / R_V)
    r1 = 2.0 / R_V
    if r2max <= r1 <= 1.0:  # large sphere is a Helfrich sphere
        r2 = ((1.0 - r1**3) / n) ** (1.0 / 3.0)
        if not eqp or abs(r2 - eqp[0]) > 1e-14:
            eqp.append(r2)
    mk = lambda xs: sorted((_multiplet_from_r2(volume, R_V, x, n) for x in xs), key=lambda m: m.excess_area)  # noqa: E731
    return {"sigma_half": mk(half), "sigma_eq_p": mk(eqp)}


# ---------------------------------------------------------------------------
# perturbations about spheres, Section 3.3.2 and Appendix D
# ---------------------------------------------------------------------------
def quadratic_coefficient(l, sigma, p, R):
    """C_l^(2)(σ, p; R) of the expansion (3.36), eq. (3.37).

    C_l = ½(l−1)l(l+1)(l+2) − R l(l+1) + R²(½ + σ)[1 + l(l+1)/2] − p R³;
    B_l^(2) of (D.4) plus σ and p times the O(a_l²) parts of A and V (D.2).
    On the sphere line (3.28) C_1 ≡ 0 (translation mode).  l >= 1.
    """
    l = _int("l", l, 1)
    s = _finite("sigma", sigma)
    pp = _finite("p", p)
    r = _positive("R", R)
    L = l * (l + 1.0)
    return _out(0.5 * (L - 2.0) * L - r * L + r**2 * (0.5 + s) * (1.0 + 0.5 * L) - pp * r**3)


def bifurcation_line(l, R0):
    """Point (σ_l, p_l) of the l-th bifurcation line from a sphere of radius R0 (3.38).

    σ_l = −½ + 2/R0 − l(l+1)/R0², p_l = −2[l(l+1) − R0]/R0³: the solution of
    C_l^(2)(σ, p; R0) = 0 together with the sphere line (3.28).  l >= 2.
    """
    l = _int("l", l, 2)
    r = _positive("R0", R0)
    L = l * (l + 1.0)
    return _out(-0.5 + 2.0 / r - L / r**2), _out(-2.0 * (L - r) / r**3)


def _ellipse_args(R_V, excess_area):
    r = _scalar("R_V", R_V, 0.0, lo_open=True)
    d = _scalar("excess_area", excess_area, 0.0)
    return r, d


def ellipse_energy(R_V, excess_area, order=2):
    """Energy of the quasi-spherical prolate "ellipse" (l = 2) at fixed volume, (3.40) + (D.39).

    [E − E0(R_V)]/2π = (R_V² − 4R_V + 12) Δ − (4√10/21)(5R_V + 6) Δ^(3/2)
                       − (27R_V² + 76R_V + 12612)/1029 Δ² + O(Δ^(5/2)),
    with E0 = 2π(2 − R_V)².  The Appendix-D terms (D.39) extend the bracket
    [E − E0]/2π of (3.40) (re-derived; also consistent with (D.38) through the
    Legendre relations σ = −∂E/∂A, p = ∂E/∂V).  ``R_V`` is the volume radius
    (V = 4π R_V³/3, see :func:`volume_radius`); ``order`` ∈ {1, 1.5, 2} keeps
    terms through Δ^order.  Valid for Δ ≪ 1.
    """
    r, d = _ellipse_args(R_V, excess_area)
    if order not in (1, 1.5, 2):
        raise ValueError(f"order must be one of 1, 1.5, 2, got {order!r}")
    bracket = (r * r - 4.0 * r + 12.0) * d
    if order >= 1.5:
        bracket -= 4.0 * math.sqrt(10.0) / 21.0 * (5.0 * r + 6.0) * d**1.5
    if order >= 2:
        bracket -= (27.0 * r * r + 76.0 * r + 12612.0) / 1029.0 * d * d
    return 2.0 * math.pi * ((2.0 - r) ** 2 + bracket)


def ellipse_multipliers(R_V, excess_area):
    """(σ, p) of the quasi-spherical ellipse through O(Δ), eq. (D.38).

    σ = σ_2(R_V) + √10(5R_V+6)/(7R_V²) Δ^½ + (27R_V² + 76R_V + 12612)/(1029R_V²) Δ,
    p = p_2(R_V) + 2√10(5R_V+6)/(7R_V³) Δ^½ + 2(27R_V² + 1105R_V + 6438)/(1029R_V³) Δ,
    with (σ_2, p_2) of (3.38).  Checked: equal to −∂E/∂A|_V and ∂E/∂V|_A of
    :func:`ellipse_energy` to this order.
    """
    r, d = _ellipse_args(R_V, excess_area)
    s2, p2 = bifurcation_line(2, r)
    k = math.sqrt(10.0) * (5.0 * r + 6.0) / 7.0
    sigma = s2 + k / r**2 * math.sqrt(d) + (27.0 * r * r + 76.0 * r + 12612.0) / (1029.0 * r**2) * d
    p = p2 + 2.0 * k / r**3 * math.sqrt(d) + 2.0 * (27.0 * r * r + 1105.0 * r + 6438.0) / (1029.0 * r**3) * d
    return sigma, p


def ellipse_coefficients(R_V, excess_area):
    """Perturbative shape of the prolate ellipse at fixed volume, (3.39), (D.32), (D.35)-(D.37).

    Returns (R, {2: a2, 4: a4}) for R(θ) = R{1 + a2 Y20(θ) + a4 Y40(θ)}
    (orthonormal Y_l0, odd a_l = 0), with R_0 ≡ R_V:

    * R  = R_V [1 − Δ/2 − (√10/21) Δ^(3/2) + (3R_V² + 120R_V − 5098)/(24·7³) Δ²],
    * a2 = √(2π) Δ^½ + (√(5π)/21) Δ − √(π/2)(81R_V² + 4428R_V − 147440)/(36·7⁴) Δ^(3/2),
    * a4 = (√π/49)(R_V + 32) Δ   [= (R_V + 32)/(98√π) a2², (D.26)].

    The omitted terms are O(Δ^(5/2)) in R, O(Δ²) in a2, O(Δ^(3/2)) in a4 and
    a6 = O(Δ^(3/2)); the contour's V and Δ are then exact to O(Δ^(5/2)), and
    its bending energy equals :func:`ellipse_energy` to O(Δ^(5/2)).
    All printed coefficients were re-derived and agree with the thesis.
    """
    r, d = _ellipse_args(R_V, excess_area)
    sd = math.sqrt(d)
    beta0, gamma0 = -0.5, -math.sqrt(10.0) / 21.0
    mu0 = (3.0 * r * r + 120.0 * r - 5098.0) / (24.0 * 7.0**3)
    R = r * (1.0 + beta0 * d + gamma0 * d * sd + mu0 * d * d)
    alpha2 = math.sqrt(2.0 * math.pi)
    beta2 = math.sqrt(5.0 * math.pi) / 21.0
    gamma2 = -math.sqrt(math.pi / 2.0) * (81.0 * r * r + 4428.0 * r - 147440.0) / (36.0 * 7.0**4)
    a2 = alpha2 * sd + beta2 * d + gamma2 * d * sd
    a4 = math.sqrt(math.pi) / 49.0 * (r + 32.0) * d
    return R, {2: a2, 4: a4}


def spherical_harmonic_y0(l, theta):
    """Orthonormal axisymmetric spherical harmonic Y_l0(θ) = √((2l+1)/4π) P_l(cos θ) (3.35)."""
    l = _int("l", l, 0)
    th = _finite("theta", theta)
    return _out(math.sqrt((2 * l + 1) / FOUR_PI) * eval_legendre(l, np.cos(th)))


def perturbed_contour(R, coeffs, n_points=129, theta=None):
    """Contour (r, z) of R(θ) = R{1 + Σ_l a_l Y_l0(θ)} (3.35)/(D.1).

    ``coeffs`` is a mapping {l: a_l} (as returned by
    :func:`ellipse_coefficients`) or a sequence indexed by l.  Sampled at
    θ = linspace(0, π, n_points) (north pole z > 0 first) unless an array
    ``theta`` is given; r = R(θ) sin θ, z = R(θ) cos θ.  Same length unit as R.
    """
    R = _scalar("R", R, 0.0, lo_open=True)
    if isinstance(coeffs, Mapping):
        items = list(coeffs.items())
    elif isinstance(coeffs, Sequence) or isinstance(coeffs, np.ndarray):
        items = list(enumerate(coeffs))
    else:
        raise ValueError(f"coeffs must be a mapping {{l: a_l}} or a sequence indexed by l, got {coeffs!r}")
    if theta is None:
        n_points = _int("n_points", n_points, 2)
        th = np.linspace(0.0, math.pi, n_points)
    else:
        th = np.atleast_1d(_finite("theta", theta))
    u = np.zeros_like(th)
    for l, a in items:
        l = _int("l (key of coeffs)", l, 0)
        a = _scalar(f"a_{l}", a)
        if a != 0.0:
            u += a * math.sqrt((2 * l + 1) / FOUR_PI) * eval_legendre(l, np.cos(th))
    rho = R * (1.0 + u)
    if np.any(rho <= 0):
        raise ValueError("coeffs give R(θ) <= 0 somewhere; the perturbation must be small (|Σ a_l Y_l0| < 1)")
    return rho * np.sin(th), rho * np.cos(th)


# ---------------------------------------------------------------------------
# large-volume asymptotics, Section 3.5 and Table 3.1
# ---------------------------------------------------------------------------
def helfrich_multiplet_point(n):
    """Point H_n of Table 3.1, (Δ, R_V) = (n^(1/3) − 1, 2 n^(1/3)): n coexisting Helfrich spheres."""
    n = _int("n", n, 1)
    c = n ** (1.0 / 3.0)
    return c - 1.0, 2.0 * c


def vesiculation_curve(excess_area, n=1):
    """σ = 1/2 vesiculation (kissing) curve R_V(Δ) = 1/r1 + 1/r2 (Sec. 3.5).

    r1, r2 from :func:`multiplet_reduced_radii` (n = 1: r1³ + r2³ = 1,
    r1² + r2² = 1 + Δ); this is the (N) → (S+s) boundary.  For n = 1 it ends
    at H_2 = (2^(1/3) − 1, 2^(4/3)), where both spheres are Helfrich spheres.
    0 < Δ <= (n+1)^(1/3) − 1.
    """
    n = _int("n", n, 1)
    d = _scalar("excess_area", excess_area, 0.0, lo_open=True)
    r1, r2 = multiplet_reduced_radii(d, n)
    return 1.0 / r1 + 1.0 / r2


def helfrich_vesiculation_curve(excess_area, n=1):
    """σ = p vesiculation curve (S + d_n) ↔ (S+ns), R_V(Δ) = 2/r2 (Sec. 3.5).

    The n small spheres are Helfrich spheres, R2 = R_V r2 = 2, with
    r1³ + n r2³ = 1 and r1² + n r2² = 1 + Δ.  (The text prints the volume
    condition as r1³ + r2³ = 1; n spheres of radius r2 carry volume n r2³.)
    0 < Δ <= (n+1)^(1/3) − 1; the curve ends at H_(n+1).
    """
    n = _int("n", n, 1)
    d = _scalar("excess_area", excess_area, 0.0, lo_open=True)
    _, r2 = multiplet_reduced_radii(d, n)
    return 2.0 / r2


def sphere_ellipse_boundary(n=1):
    """(S+ns)/(E+ns) boundary Δ = (n+1)^(1/3) − 1, independent of volume (Sec. 3.5).

    The small spheres have grown to the radius of the large one; the
    multiplet reaches the sphere parabola (3.30).
    """
    return max_multiplet_excess_area(n)


def necking_boundary_leading(R_V):
    """Leading large-volume necking boundary (E) → (N), Δ1 = 1/R_V² + O(1/R_V³) (Sec. 3.5)."""
    r = _positive("R_V", R_V)
    return _out(1.0 / r**2)


def necking_boundary(R_V, order=2):
    """Approximate (E) → (N) boundary: Δ where ellipse_energy = energy of S+s (Sec. 3.5).

    The thesis approximates the necked-shape energy by the S+s multiplet energy
    and equates it with (3.40) + (D.39).  Returns the smallest Δ in
    (0, 2^(1/3) − 1) where the two cross.  Expanding both energies in 1/R_V at
    Δ = c/R_V² gives Δ1 = 1/R_V² + (4/3)/R_V³ + O(1/R_V⁴) (the thesis states
    1/R_V² + O(1/R_V³); the 4/3 is derived here and checked numerically).
    Raises ValueError if the curves do not cross (small R_V, where the
    perturbative ellipse is not reliable).
    """
    r = _scalar("R_V", R_V, 0.0, lo_open=True)
    V = FOUR_PI * r**3 / 3.0
    dmax = max_multiplet_excess_area(1)

    def f(d):
        return ellipse_energy(r, d, order) - multiplet(V, d, 1).energy

    # geometric grid: the crossing sits near 1/R_V² for large R_V
    grid = np.geomspace(min(1e-2 / r**2, 1e-6), dmax, 3001)
    vals = [f(d) for d in grid]
    for i in range(len(grid) - 1):
        if vals[i] == 0.0:
            return float(grid[i])
        if vals[i] * vals[i + 1] < 0.0:
            return float(brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-14))
    raise ValueError(f"R_V = {R_V!r}: the ellipse and S+s energy curves do not cross for 0 < Δ <= 2^(1/3) - 1")
