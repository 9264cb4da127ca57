"""Initial guesses: trial contours (spheres, spheroids, budded and stomatocyte shapes,
two spheres joined by a neck) and their conversion into solver Guesses.

A trial contour is cut into the solver's segments and the multipliers are fitted so
that the contour nearly satisfies the u' equation (:func:`fit_multipliers`).  All
trial contours are in R_A = 1 units unless said otherwise.
"""
from __future__ import annotations

import numpy as np

from vesfem.core.contour import (
    Contour,
    contour_from_curve,
    contour_from_pieces,
    integrals,
    parallel_curvature_of,
    unit_area,
)
from vesfem.core.state import (
    AREA,
    BENDING,
    DIFF,
    GAMMA,
    MEANCURV,
    NSTATE,
    PSI,
    VOLUME,
    Guess,
    J,
    R,
    Z,
)


def sphere_guess(c0: float, n: int = 40, q: float | None = None) -> Guess:
    """The unit sphere: ψ = s, γ = (p/2) sin s cos s with p = 2σ̂ + q (3.28);
    q = −2 c0 (SC) unless given (the ΔA and ADE models fix q otherwise)."""
    t = np.linspace(0.0, 1.0, n)
    s = t * np.pi / 2
    q = -2.0 * c0 if q is None else q
    sigma_hat = 2.0 * c0 + 1.0  # above every l-line σ̂_l = 2c0 − l(l+1) (3.38)
    p = 2.0 * sigma_hat + q
    y = np.zeros((NSTATE, n))
    y[0], y[1], y[2] = s, 2.0, 0.5 * p * np.sin(s) * np.cos(s)  # ψ, J = 2/R, γ
    y[3], y[4] = np.sin(s), np.cos(s) - 1.0
    y[5] = y[7] = 2 * np.pi * (1 - np.cos(s))
    y[6] = np.pi * (2 / 3 - np.cos(s) + np.cos(s) ** 3 / 3)
    y[8] = 4 * np.pi * (1 - np.cos(s))
    return Guess(t, y, (np.pi / 2,), sigma_hat, p, q)


def budded_contour(v: float, neck_fraction: float = 0.6, n: int = 4001):
    """Two spheres, R1² + R2² = 1 and R1³ + R2³ ≈ v, joined by a fat toroidal neck.

    The up/down-asymmetric ("pear") guess: the neck of radius
    ``neck_fraction`` · R2 is the junction of the two segments.  Returns the
    contour (unit area) and the arclength of the neck.
    """
    from scipy.optimize import brentq

    r2 = brentq(lambda x: (1 - x * x) ** 1.5 + x**3 - v, 1e-4, np.sqrt(0.5))
    c, waist = two_sphere_neck_contour(np.sqrt(1 - r2 * r2), r2, neck_fraction * r2, n)
    f = np.sqrt(4 * np.pi / integrals(c)["area"])
    return c.scaled(f), waist * f


def stomatocyte_contour(v: float, opening: float = 0.5, n: int = 2001) -> Contour:
    """Outer sphere R1 with an inner sphere R2 hanging from a toroidal neck.

    Curvature profile: −1/R2 (inner sphere, ψ from 0 to −(π − δ)), +1/ρ (neck,
    ψ back up to δ), 1/R1 (outer sphere, ψ up to π), with δ = ``opening``.
    The contour closes at the south pole exactly when ρ = (R1 − R2)/2;
    R1² + R2² = 1 and R1³ − R2³ = v fix the radii.
    """
    from scipy.optimize import brentq

    r2 = brentq(lambda x: (1 - x * x) ** 1.5 - x**3 - v, 1e-6, np.sqrt(0.5))
    r1 = np.sqrt(1 - r2 * r2)
    rho = 0.5 * (r1 - r2)
    c = contour_from_pieces([-1 / r2, 1 / rho, 1 / r1],
                            [(np.pi - opening) * r2, np.pi * rho, (np.pi - opening) * r1], n)
    return unit_area(c.with_radius(np.maximum(c.r, 0.0)))


def two_sphere_neck_contour(r1: float, r2: float, neck: float, n: int = 20001):
    """Spheres R1 (north) and R2 (south) joined by a toroidal neck of waist ``neck``.

    Each sphere runs to the angle β_i with sin β_i = 2a/(R_i + a), where a torus
    of radius a reaches the waist r = a with a vertical tangent.  Returns the
    contour and the arclength of the waist.
    """
    b1, b2 = np.arcsin(2 * neck / (r1 + neck)), np.arcsin(2 * neck / (r2 + neck))
    lengths = [(np.pi - b1) * r1, (np.pi / 2 - b1) * neck, (np.pi / 2 - b2) * neck,
               (np.pi - b2) * r2]
    c = contour_from_pieces([1 / r1, -1 / neck, -1 / neck, 1 / r2], lengths, n)
    c = c.with_radius(np.maximum(c.r, 0.0))
    return c, lengths[0] + lengths[1]


def catenoid_neck_contour(r1: float, r2: float, neck: float, n: int = 4000):
    """Spheres R1 (north) and R2 (south) joined by a catenoid neck of waist ``neck``.

    The leading order of the matched asymptotics of Appendix C: the inner (neck scaling)
    solution P0 = 1/x² of (C.26) is the catenoid r = a cosh(z/a), of zero mean curvature,
    and the outer solution the two touching spheres.  Near the neck each body is the
    composite z(r) = (R² − a²)^½ − (R² − r²)^½ + a arccosh(r/a) (sphere plus catenoid,
    whose overlap z = 0 + a ln(2r/a) is counted once), exact in both limits r ~ a and
    r ≫ a.  The samples are graded toward the waist (r = a cosh u with u uniform), so
    the contour resolves any a > 0; :func:`contour_nodes` keeps that grading in a
    guess.  Returns the contour and the arclength of the waist.
    """
    c, waists = catenoid_chain_contour((r1, r2), neck, n)
    return c, waists[0]


def catenoid_chain_contour(radii, neck: float, n: int = 4000):
    """A chain of spheres (north to south) joined by equal catenoid necks of waist
    ``neck`` (:func:`catenoid_neck_contour`; three Helfrich spheres are the triple
    dumbbell d₃).  Returns the contour and the arclengths of the waists."""
    def side(radius):   # the composite from a waist (r = a) to the equator (r = R)
        r_join = min(0.25 * radius, max(50.0 * neck, 10.0 * np.sqrt(neck * radius)))
        u = np.linspace(0.0, np.arccosh(r_join / neck), n)
        theta = np.linspace(np.arcsin(r_join / radius), np.pi / 2, n)[1:]
        r = np.concatenate([neck * np.cosh(u), radius * np.sin(theta)])
        outer, inner = np.sqrt(np.maximum(radius**2 - r**2, 0.0)), np.sqrt(r**2 - neck**2)
        rise = np.sqrt(radius**2 - neck**2) - outer + neck * np.arccosh(r / neck)  # 0 at r = a
        # dz/dr = r/outer + a/inner = slope / run, both finite; ψ going down toward the waist
        return r, rise, np.arctan2(r * inner + neck * outer, -outer * inner)

    rs, zs, psis, waist_at, z = [], [], [], [], 0.0
    last = len(radii) - 1
    for i, radius in enumerate(radii):
        if i == 0:                       # the north pole cap
            phi = np.linspace(0.0, np.pi / 2, n)[:-1]
            rs.append(radius * np.sin(phi))
            zs.append(z - radius * (1.0 - np.cos(phi)))
            psis.append(phi)
            z -= radius
        else:                            # up from the waist above to the equator
            r, rise, psi = side(radius)
            rs.append(r[1:])
            zs.append(z - rise[1:])
            psis.append(np.pi - psi[1:])
            z -= rise[-1]
        if i == last:                    # the south pole cap
            phi = np.linspace(np.pi / 2, np.pi, n)[1:]
            rs.append(radius * np.sin(phi))
            zs.append(z + radius * np.cos(phi))
            psis.append(phi)
        else:                            # down from the equator to the waist below
            r, rise, psi = side(radius)
            z -= rise[-1]
            skip = 0 if i == 0 else 1    # the equator ends the half above already
            rs.append(r[::-1][skip:])
            zs.append(z + rise[::-1][skip:])
            psis.append(psi[::-1][skip:])
            waist_at.append(sum(x.size for x in rs) - 1)
    r, z, psi = np.concatenate(rs), np.concatenate(zs), np.concatenate(psis)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r), np.diff(z)))])
    r[0] = r[-1] = 0.0
    return Contour(s, r, z - z[0], psi, np.gradient(psi, s)), [float(s[i]) for i in waist_at]


def contour_nodes(c: Contour, junction_s: float) -> np.ndarray:
    """The shared mesh t ∈ [0, 1] of the two segments on which each takes the contour's
    own samples (north s = t·s_j, south s = ℓ − t(ℓ − s_j)): a contour graded toward a
    narrow neck at the junction keeps its grading in the guess."""
    length = c.s[-1]
    north = c.s[c.s <= junction_s] / junction_s
    south = (length - c.s[c.s >= junction_s]) / (length - junction_s)
    return np.unique(np.concatenate([[0.0, 1.0], north, south]))


def spheroid(aspect: float, n: int = 401) -> Contour:
    """Spheroid with polar/equatorial semi-axis ratio ``aspect``, unit area."""
    th = np.linspace(0.0, np.pi, 2 * n)
    return unit_area(contour_from_curve(np.sin(th), aspect * np.cos(th), n))


def spheroid_with_volume(v: float, prolate: bool, n: int = 401) -> Contour:
    """Prolate (aspect > 1) or oblate (aspect < 1) spheroid of reduced volume v."""
    from scipy.optimize import brentq

    if v >= 1.0:
        return spheroid(1.0, n)

    def f(k):
        return _spheroid_reduced_volume(k) - v

    k = brentq(f, 1.0, 50.0) if prolate else brentq(f, 1e-3, 1.0)
    return spheroid(k, n)


def _spheroid_reduced_volume(k: float) -> float:
    """Exact reduced volume of a spheroid x²+y² + z²/k² = 1."""
    if abs(k - 1.0) < 1e-12:
        return 1.0
    if k > 1.0:
        e = np.sqrt(1.0 - 1.0 / k**2)
        area = 2 * np.pi * (1 + k * np.arcsin(e) / e)
    else:
        e = np.sqrt(1.0 - k**2)
        area = 2 * np.pi * (1 + k**2 * np.arctanh(e) / e)
    ra = np.sqrt(area / (4 * np.pi))
    return k / ra**3


def fit_multipliers(c: Contour, q: float | None):
    """Least-squares (σ̂, p[, q]) making a trial contour nearly satisfy the u' equation.

    γ(s) = ∫₀ˢ γ' ds is linear in the multipliers, so the residual of the u'
    equation is too; returns (σ̂, p, q, γ(s)).
    """
    from scipy.integrate import cumulative_trapezoid

    s, psi, u, r = c.s, c.psi, c.c_meridional, c.r
    cp = c.c_parallel
    sin, cos = np.sin(psi), np.cos(psi)
    du = np.gradient(u, s)
    g0 = cumulative_trapezoid(0.5 * u**2 - 0.5 * cp**2, s, initial=0.0)
    gu = cumulative_trapezoid(0.5 * u, s, initial=0.0)
    grs = cumulative_trapezoid(r * sin, s, initial=0.0)
    inner = (r > 1e-3 * r.max())
    rr = r[inner]   # also the weights of the rows
    base = du[inner] - (cos[inner] * (cp[inner] - u[inner]) + g0[inner] * sin[inner]) / rr
    cols = [s[inner] * sin[inner] / rr, -grs[inner] * sin[inner] / rr - 0.5 * rr * cos[inner]]
    if q is None:
        cols.append(gu[inner] * sin[inner] / rr)
    else:
        base = base - q * gu[inner] * sin[inner] / rr
    a = np.stack(cols, axis=1) * rr[:, None]
    coef = np.linalg.lstsq(a, base * rr, rcond=None)[0]
    sigma_hat, p = coef[0], coef[1]
    q = coef[2] if q is None else q
    return float(sigma_hat), float(p), float(q), gamma_profile(c, q, sigma_hat, p)


def guess_from_contour(c: Contour, *, symmetric: bool, q: float | None,
                       junction_s: float | None = None, n: int = 60,
                       sigma_hat: float | None = None, p: float | None = None,
                       t: np.ndarray | None = None) -> Guess:
    """Cut a full trial contour into solver segments on the mesh ``t`` (default: n
    uniform nodes); the multipliers not given (σ̂ and p together, q) are fitted
    (:func:`fit_multipliers`)."""
    if sigma_hat is None or q is None:
        fitted_sigma_hat, fitted_p, q, gamma = fit_multipliers(c, q)
    if sigma_hat is None:
        sigma_hat, p = fitted_sigma_hat, fitted_p
    else:
        gamma = gamma_profile(c, q, sigma_hat, p)
    length = c.s[-1]
    if junction_s is None:
        junction_s = 0.5 * length
    t = np.linspace(0.0, 1.0, n) if t is None else t
    north = _segment_state(c, gamma, t * junction_s, +1)
    if symmetric:
        return Guess(t, north, (junction_s,), sigma_hat, p, q)
    south = _segment_state(c, gamma, length - t * (length - junction_s), -1)
    return Guess(t, np.vstack([north, south]), (junction_s, length - junction_s), sigma_hat, p,
                 q)


def gamma_profile(c: Contour, q, sigma_hat, p) -> np.ndarray:
    """γ(s) = ∫₀ˢ γ' ds along a trial contour for the given multipliers."""
    from scipy.integrate import cumulative_trapezoid

    cp = c.c_parallel
    cm = c.c_meridional
    dg = 0.5 * cm**2 - 0.5 * cp**2 + 0.5 * q * cm + sigma_hat - p * c.r * np.sin(c.psi)
    return cumulative_trapezoid(dg, c.s, initial=0.0)


def _segment_state(c: Contour, gamma, s_nodes, direction):
    """State rows of a segment sampled at contour arclengths ``s_nodes``."""
    y = np.zeros((NSTATE, s_nodes.size))
    interp = lambda f: np.interp(s_nodes, c.s, f)  # noqa: E731
    psi, u, r = interp(c.psi), interp(c.c_meridional), interp(c.r)
    if direction > 0:
        y[PSI], y[GAMMA], y[Z] = psi, interp(gamma), interp(c.z)
    else:
        y[PSI], y[GAMMA], y[Z] = np.pi - psi, -interp(gamma), -(interp(c.z) - c.z[-1])
    y[R] = r
    ds = np.abs(np.diff(s_nodes))
    sin = np.sin(y[PSI])
    cp = parallel_curvature_of(psi, r, u)
    y[J], y[DIFF] = u + cp, cp - u
    for row, f in ((AREA, 2 * np.pi * r), (VOLUME, np.pi * r**2 * sin),
                   (MEANCURV, np.pi * (r * u + sin)), (BENDING, np.pi * r * (u + cp) ** 2)):
        y[row] = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * ds)])
    return y
