"""The vesiculation limit L^pear of the ΔA and ADE models (Sec. 4.2.1, Appendix E).

R_A = 1 units (``docs/CONVENTIONS.md``): lengths in R_A, m = M/R_A = 4πΔa.  The
pear branch ends at two spheres r1 >= r2 > 0 joined by a vanishing neck, with
r1² + r2² = 1 (area 4π), v = r1³ + r2³, Δa = r1 + r2 and G = 2·8π.  With
d = Δa − 1 and r1 r2 = (Δa² − 1)/2,

    v = Δa (1 − r1 r2) = (3Δa − Δa³)/2 = 1 − (3/2) d² − (1/2) d³          (4.26)

on 1 <= Δa <= √2 (r2 = 0 to r1 = r2).  The inverse solves Δa³ − 3Δa + 2v = 0:
Δa = 2 cos(θ) with cos 3θ = −v, i.e. Δa = 2 cos[(π − φ)/3], φ = arccos v.
The multiplier of the kissing spheres is c̄0 = 1/r1 + 1/r2 = 2Δa/(Δa² − 1)
(Appendix C, (E.4)); G' = ∂G/∂m|_v = 2c̄0 on the pear branch (4.4), so the
mapping (4.13), m0 = m + (G' − 2c0)/α, gives m0_L = 4πΔa + (4/α) Δa/(Δa² − 1)
− 2c0/α ((4.26), (4.27); the c0 shift of (4.35)–(4.41)).  It ends at
E = (√2/2, 4√2(π + 1/α) − 2c0/α) where r1 = r2 = 1/√2.

Series (4.28), (4.29) in ε = (1 − v)^{1/2}: the cubic reads (3/2)d² + (1/2)d³ = ε²,
solved term by term for d = Σ a_k ε^k: a1 = √(2/3), a2 = −1/9, a3 = 5√6/324,
a4 = −4/243, ...  Then m_L = 4π(1 + d) and c̄0_L = 2(1 + d)/(d(2 + d)):

    m_L   = 4π[1 + √(2/3) ε − ε²/9 + (5√6/324) ε³ + ...]
    c̄0_L = √(3/2)/ε + 2/3 − (7√6/72) ε + (10/81) ε² − (455√6/15552) ε³ + ...

Checked against the printed formulas (also by a sympy expansion in the tests):
(4.26), both lines, is right; (4.27) agrees with it; in (4.28) 4π√(2/3) is
right; in (4.29) all three printed coefficients are right: √(3/2), 2/3 and
−√(1/6)·7/12 = −7√6/72.  (E.2), r2/r1 = √(2/3) ε + (2/9) ε² + √(1/6)(65/54) ε³,
is right too, and so is the printed end point E.  No typo was found here.
"""
from __future__ import annotations

import math

import numpy as np

from vesfem.core.errors import ParameterError, finite_array, integer
from vesfem.theory._arrays import scalar_or_array

__all__ = ["end_point", "inner_limit_volume", "limit_area_difference", "limit_m0",
           "limit_multiplier", "limit_radii", "limit_series", "limit_volume",
           "sc_limit_state", "series_coefficients"]

SQRT2 = math.sqrt(2.0)
V_END = SQRT2 / 2.0           # v at the end point E, two equal spheres
_TOL = 4.0 * np.finfo(float).eps  # slack for √2 and √2/2 written in other roundings


def _delta_a(name, delta_a, *, open_at_one=False) -> np.ndarray:
    """Δa as an array in [1, √2] ((1, √2] with ``open_at_one``), else ParameterError."""
    a = finite_array(name, delta_a)
    low_bad = a <= 1.0 if open_at_one else a < 1.0
    if np.any(low_bad) or np.any(a > SQRT2 + _TOL):
        lo = "(" if open_at_one else "["
        raise ParameterError(f"{name} must lie in {lo}1, sqrt(2)] = {lo}1, {SQRT2:.16g}], "
                             f"got {delta_a!r}")
    return np.minimum(a, SQRT2)


def _volume(name, v, *, open_at_one=False) -> np.ndarray:
    """v as an array in [√2/2, 1] ([√2/2, 1) with ``open_at_one``), else ParameterError."""
    a = finite_array(name, v)
    high_bad = a >= 1.0 if open_at_one else a > 1.0
    if np.any(high_bad) or np.any(a < V_END - _TOL):
        hi = ")" if open_at_one else "]"
        raise ParameterError(f"{name} must lie in [sqrt(2)/2, 1{hi} = [{V_END:.16g}, 1{hi}, "
                             f"got {v!r}")
    return np.maximum(a, V_END)


def _excess(v) -> np.ndarray:
    """d = Δa − 1 on L^pear from v, without cancellation near v = 1 (no checks).

    Δa = 2 cos[(π − φ)/3] = cos(φ/3) + √3 sin(φ/3) with φ = arccos v
    = 2 arcsin √((1 − v)/2); 1 − v is exact for v >= 1/2.
    """
    phi = 2.0 * np.arcsin(np.sqrt(0.5 * (1.0 - v)))
    return math.sqrt(3.0) * np.sin(phi / 3.0) - 2.0 * np.sin(phi / 6.0) ** 2


def limit_volume(delta_a):
    """v_L(Δa) = 1 − (3/2)(Δa − 1)² − (1/2)(Δa − 1)³ of the limiting two spheres (4.26).

    Equal to r1³ + r2³ with r1 + r2 = Δa, r1² + r2² = 1.  Vectorised, 1 <= Δa <= √2.
    """
    d = _delta_a("delta_a", delta_a) - 1.0
    return scalar_or_array(1.0 - 0.5 * d * d * (3.0 + d))


def inner_limit_volume(delta_a):
    """v on L^sto, the internal vesiculation of the oblate/stomatocyte side (Fig. 4.1):
    a sphere r1 holding an inverted sphere r2 on a vanishing neck, r1² + r2² = 1,
    Δa = r1 − r2 (the inner sphere's M counts −4πr2), v = r1³ − r2³ = (3Δa − Δa³)/2,
    the cubic of (4.26) on 0 <= Δa <= 1.  Vectorised."""
    a = finite_array("delta_a", delta_a)
    if np.any(a < 0.0) or np.any(a > 1.0):
        raise ParameterError(f"delta_a must lie in [0, 1] on L^sto, got {delta_a!r}")
    return scalar_or_array(0.5 * a * (3.0 - a * a))


def sc_limit_state(c0: float, inner: bool = False) -> tuple[float, float, float] | None:
    """(v, Δa, E/8π) of the SC model's limit shape at c0: two spheres on a vanishing neck
    at the kissing multiplier, 2Δa/(Δa² − 1) = c0 (E.4), with E = 16π − 8π c0 Δa + 2π c0²
    (the sum of (1/2)∮(2H − c0)² over both).  Outside (L^pear, ``inner=False``):
    Δa = (1 + √(1 + c0²))/c0 on 1 < Δa <= √2, i.e. c0 >= 2√2; inside (L^sto, ``inner``:
    the inner sphere's curvature counts negative, 1/r1 − 1/r2 = c0): Δa = (1 −
    √(1 + c0²))/c0 < 1, c0 < 0.  None where the limit does not exist."""
    if not (c0 < 0.0 if inner else c0 > 0.0):
        return None
    delta_a = ((-1.0 if inner else 1.0) * math.sqrt(1.0 + c0 * c0) + 1.0) / c0
    if delta_a > SQRT2:
        return None
    v = inner_limit_volume(delta_a) if inner else limit_volume(delta_a)
    energy = 16.0 * math.pi - 8.0 * math.pi * c0 * delta_a + 2.0 * math.pi * c0**2
    return float(v), float(delta_a), energy / (8.0 * math.pi)


def limit_area_difference(v):
    """Δa_L(v), the inverse of (4.26): the root in [1, √2] of Δa³ − 3Δa + 2v = 0.

    Closed form Δa = 2 cos[(π − arccos v)/3].  Vectorised, √2/2 <= v <= 1.
    """
    return scalar_or_array(1.0 + _excess(_volume("v", v)))


def limit_radii(v):
    """Radii (r1, r2), r1 >= r2, in units of R_A of the two spheres at L^pear (4.26), (E.1).

    r1, r2 = [Δa ± (2 − Δa²)^{1/2}]/2; r2 = (Δa² − 1)/(2 r1) keeps the small bud
    accurate as v → 1.  Vectorised, √2/2 <= v <= 1.
    """
    d = _excess(_volume("v", v))
    prod2 = d * (2.0 + d)                      # Δa² − 1 = 2 r1 r2
    r1 = 0.5 * (1.0 + d + np.sqrt(np.maximum(1.0 - prod2, 0.0)))
    return scalar_or_array(r1), scalar_or_array(0.5 * prod2 / r1)


def limit_multiplier(delta_a):
    """c̄0_L = 2Δa/(Δa² − 1) = 1/r1 + 1/r2, the kissing condition at L^pear (E.4).

    With G' = 2c̄0 (4.4) this is half the slope ∂G/∂m|_v of the pear branch at
    its end.  Vectorised, 1 < Δa <= √2 (c̄0 diverges as the bud shrinks).
    """
    a = _delta_a("delta_a", delta_a, open_at_one=True)
    d = a - 1.0
    return scalar_or_array(2.0 * a / (d * (2.0 + d)))


def limit_m0(delta_a, alpha, c0=0.0):
    """m0_L = 4πΔa + (4/α) Δa/(Δa² − 1) − 2c0/α on the vesiculation line (4.26), (4.27).

    The mapping (4.13) m0 = m + (G' − 2c0)/α with m = 4πΔa, G' = 2c̄0_L; a
    nonzero c0 shifts m0 by −2c0/α at fixed m̄0 = m0 + 2c0/α (4.35)–(4.41).
    Vectorised (broadcast), 1 < Δa <= √2, α > 0, c0 finite.
    """
    a = _delta_a("delta_a", delta_a, open_at_one=True)
    al = finite_array("alpha", alpha, minimum=0.0, strict=True)
    c = finite_array("c0", c0)
    g_prime = 2.0 * np.asarray(limit_multiplier(a))
    return scalar_or_array(4.0 * math.pi * a + (g_prime - 2.0 * c) / al)


def end_point(alpha, c0=0.0):
    """(v_E, m0_E) = (√2/2, 4√2(π + 1/α) − 2c0/α), where L^pear ends at equal spheres.

    Evaluated from (4.26) at Δa = √2 (Sec. 4.2.1).  Vectorised in α, c0.
    """
    m0 = limit_m0(SQRT2, alpha, c0)
    return limit_volume(SQRT2), m0


def _mul(a, b, n):
    """Product of two power series (coefficient arrays) truncated to n terms."""
    return np.convolve(a, b)[:n]


def series_coefficients(order):
    """Coefficients of (4.28), (4.29) in ε = (1 − v)^{1/2} up to ε^order.

    Returns (m, c) with m_L = Σ_{k=0}^{order} m[k] ε^k and
    c̄0_L = Σ_{k=0}^{order+1} c[k] ε^{k−1}, from the cubic
    (3/2)d² + (1/2)d³ = ε² solved term by term (module docstring).
    """
    order = integer("order", order, 0)
    n = order + 3                              # d up to ε^{order+2}
    a = np.zeros(n + 1)
    a[1] = math.sqrt(2.0 / 3.0)
    for k in range(2, n + 1):                  # ε^{k+1}: 6 a1 a_k + (rest) = 0
        d2 = _mul(a, a, k + 2)
        rest = 3.0 * d2[k + 1] + _mul(d2, a, k + 2)[k + 1]
        a[k] = -rest / (6.0 * a[1])
    m = 4.0 * math.pi * np.concatenate(([1.0], a[1:order + 1]))
    q = (2.0 * a + _mul(a, a, n + 1))[1:]      # d(2 + d)/ε
    num = 2.0 * np.concatenate(([1.0], a[1:]))  # 2(1 + d)
    c = np.zeros(order + 2)
    for j in range(order + 2):                 # c = num/q, term by term
        c[j] = (num[j] - np.dot(q[1:j + 1], c[j - 1::-1][:j])) / q[0]
    return m, c


def limit_series(v, order):
    """Asymptotic series (4.28), (4.29) of (m_L(v), c̄0_L(v)) as v → 1.

    Both truncated after ε^order, ε = (1 − v)^{1/2}, so the remainders are
    O((1 − v)^{(order+1)/2}); order = 1 is the printed form.  Vectorised,
    √2/2 <= v < 1 (the series converge there: the nearest singularity is v = −1).
    """
    eps = np.sqrt(1.0 - _volume("v", v, open_at_one=True))
    m, c = series_coefficients(order)
    m_l = np.polynomial.polynomial.polyval(eps, m)
    c_l = np.polynomial.polynomial.polyval(eps, c) / eps
    return scalar_or_array(m_l), scalar_or_array(c_l)
