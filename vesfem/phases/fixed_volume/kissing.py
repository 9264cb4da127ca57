"""Necked ellipse + sphere shapes near the E+s kissing boundary (thesis (C.1), (C.46)–(C.53)).

A narrow neck of radius a between two axisymmetric Euler bodies A and B that
touch on the symmetry axis is stationary when B (a ln a) = 1 − (C_A + C_B) (C.52),
B of (C.53), with C_A, C_B the pole mean curvatures of the two closed bodies at
the (σ, p) of the necked shape; as a → 0 this is C_A + C_B = 1 (C.1).  The
closed forms, and the sign correction of (C.40), are in
:mod:`vesfem.theory.kissing`; two spheres are :mod:`vesfem.solver.necks`.

Here body A is the prolate "ellipse" of an E+s multiplet (Sec. 3.5 (c)) and B
its companion sphere.  The necked family is followed at fixed p in the neck
radius a; for every a the two limit bodies are solved at the same (σ, p): the
closed ellipse in the (σ, p) ensemble (C_A = J(0)/2) and the sphere root R_B of
p R² = (1 + 2σ) R − 2 (3.28), C_B = 1/R_B.  The corrections to (C.52) are O(a)
against O(a ln a), i.e. relatively O(1/ln a), as for spheres.  The far poles
carry the misfits δ = C − C_limit, linear in a (C.43), (C.45).

Lengths, σ̂ = σ + ½ and p are in C0 = 1 units throughout (the solver runs with
c0 = 1, ``vesfem.core.model.SC_C0_UNITS``).
"""
from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_trapezoid

from vesfem.core.contour import Contour
from vesfem.core.model import SC_C0_UNITS
from vesfem.core.shape import Shape
from vesfem.core.state import DIFF, NSTATE, PSI, Ensemble, Guess, J, R
from vesfem.phases.fixed_volume.candidates import ellipse_plus_spheres
from vesfem.solver.collocation import solve
from vesfem.solver.guesses import guess_from_contour
from vesfem.solver.necks import follow_necks, prepared, solve_staged
from vesfem.theory.kissing import kissing_defect_prediction, neck_coefficient, sphere_alpha

Q_C0 = -2.0   # q = −2 c0 with c0 = 1 (SC model in C0 = 1 units)


# --- guesses ------------------------------------------------------------------

def pole_curvature(warm: Guess, segment: int = 0) -> float:
    """Mean curvature ½(C_m + C_p) = J/2 at the pole of a segment (solver units)."""
    return float(warm.y[segment * NSTATE + J, 0]) / 2.0


def equator_curvature(warm: Guess) -> float:
    """Mean curvature J/2 at the equator of a symmetric (half-contour) body."""
    if not warm.symmetric:
        raise ValueError("equator_curvature needs a symmetric half contour")
    return float(warm.y[J, -1]) / 2.0


def body_sphere_contour(body: Guess, sphere_radius: float, neck: float, n: int = 4000):
    """Trial contour: a closed symmetric body (north), a catenoid neck, a sphere (south).

    ``body`` is the solved half contour (pole → equator, solver units) of a
    closed Euler body; its full contour is followed from the far pole until
    r sin ψ = a near the other pole, where a catenoid r = a cosh(t) of waist
    ``neck`` continues it with the same r and ψ (sin ψ = a/r on the
    catenoid).  Below the waist the catenoid meets the sphere of radius
    ``sphere_radius`` where r = (a R)^½, again tangentially.  The catenoid is
    the leading-order neck of the scaling solution (C.26), P0 = 1/x², whose
    mean curvature vanishes; a torus neck (the two-sphere guess of
    :mod:`vesfem.solver.necks`) has |J| ~ 1/a there and, next to a non-spherical
    body, does not converge.  Returns the contour and the arclength of the
    waist.
    """
    if not body.symmetric:
        raise ValueError("body must be a symmetric half contour (pole to equator)")
    length = body.lengths[0]
    s, psi, r = body.x * length, body.y[PSI], body.y[R]
    u = 0.5 * (body.y[J] - body.y[DIFF])
    s_full = np.concatenate([s, 2 * length - s[::-1][1:]])
    psi_full = np.concatenate([psi, np.pi - psi[::-1][1:]])
    u_full = np.concatenate([u, u[::-1][1:]])
    r_full = np.concatenate([r, r[::-1][1:]])
    # cut the south half where r sin ψ (≈ C r², decreasing to 0 at the pole) equals a
    south = s_full >= length
    f, ss = r_full[south] * np.sin(psi_full[south]) - neck, s_full[south]
    i = np.flatnonzero(f > 0)[-1]
    s_cut = ss[i] + (ss[i + 1] - ss[i]) * f[i] / (f[i] - f[i + 1])
    psi_cut = np.interp(s_cut, s_full, psi_full)
    t1 = np.arccosh(1.0 / np.sin(psi_cut))   # r_cut = a / sin ψ_cut
    r_join = np.sqrt(neck * sphere_radius)
    t2 = np.arccosh(r_join / neck)
    beta = np.arcsin(neck / r_join)
    sa = np.linspace(0.0, s_cut, n)
    tb = np.linspace(t1, 0.0, n)[1:]
    tc = np.linspace(0.0, t2, n)[1:]
    sd = np.linspace(0.0, (np.pi - beta) * sphere_radius, n)[1:]
    l_b, l_c = neck * np.sinh(t1), neck * np.sinh(t2)
    s_all = np.concatenate([sa, s_cut + neck * (np.sinh(t1) - np.sinh(tb)),
                            s_cut + l_b + neck * np.sinh(tc), s_cut + l_b + l_c + sd])
    psi_all = np.concatenate([np.interp(sa, s_full, psi_full),
                              np.pi - np.arcsin(1.0 / np.cosh(tb)),
                              np.arcsin(1.0 / np.cosh(tc)), beta + sd / sphere_radius])
    u_all = np.concatenate([np.interp(sa, s_full, u_full), -1.0 / (neck * np.cosh(tb) ** 2),
                            -1.0 / (neck * np.cosh(tc) ** 2),
                            np.full(sd.size, 1.0 / sphere_radius)])
    r_all = np.maximum(cumulative_trapezoid(np.cos(psi_all), s_all, initial=0.0), 0.0)
    r_all[-1] = 0.0   # the south pole (the pole limits of the guess need r = 0 exactly)
    z_all = cumulative_trapezoid(-np.sin(psi_all), s_all, initial=0.0)
    return Contour(s_all, r_all, z_all, psi_all, u_all), float(s_cut + l_b)


def body_sphere_guess(body: Guess, sphere_radius: float, neck: float, sigma_hat: float,
                      p: float) -> Guess:
    """Solver guess (junction at the waist) from :func:`body_sphere_contour`."""
    c, waist = body_sphere_contour(body, sphere_radius, neck)
    g = guess_from_contour(c, symmetric=False, q=Q_C0, junction_s=waist, n=4000,
                           sigma_hat=sigma_hat, p=p)
    return prepared(g)


# --- the family -----------------------------------------------------------------

@dataclass(frozen=True)
class KissingPoint:
    """One necked shape of the family and its two limit bodies at the same (σ, p).

    C0 = 1 units.  ``c_a``: pole mean curvature of the closed body (solved
    at (σ, p)); ``c_b``: 1/R of the companion sphere root; ``c_north``,
    ``c_south``: mean curvatures at the far poles of the necked shape;
    ``c_equator``: mean curvature of the closed body at its equator.
    ``shape`` is the necked shape and ``body`` the closed body (each in its
    own R_A = 1 units, as every :class:`Shape`).
    """

    neck: float
    sigma: float
    p: float
    c_a: float
    c_b: float
    c_north: float
    c_south: float
    c_equator: float
    shape: Shape
    body: Shape

    @property
    def defect(self) -> float:
        """C_A + C_B − 1, zero on the kissing boundary (C.1)."""
        return self.c_a + self.c_b - 1.0

    @property
    def coefficient(self) -> float:
        """B of (C.53)."""
        return float(neck_coefficient(self.sigma, self.c_a, self.c_b))

    @property
    def prediction(self) -> float:
        """−B a ln a, the defect that (C.52) predicts."""
        return float(kissing_defect_prediction(self.neck, self.sigma, self.c_a, self.c_b))

    @property
    def ratio(self) -> float:
        """defect / prediction → 1 as a → 0, like 1 − K/ln(1/a)."""
        return self.defect / self.prediction

    @property
    def sphere_misfit_ratio(self) -> float:
        """δ_B α_B R_B² / a with δ_B = c_south − c_b: → 1 by (C.45)."""
        radius = 1.0 / self.c_b
        return (self.c_south - self.c_b) * sphere_alpha(radius, self.p) * radius**2 / self.neck


def limit_bodies(shape: Shape, body: Guess, companion_root: int, tol: float = 1e-10):
    """The closed body and the sphere at the (σ̂, p) of a necked shape (C0 = 1 units).

    ``body`` warm-starts the (σ, p)-ensemble solve of the closed body (a
    symmetric half contour).  Returns (body shape, C_A, C_B).
    """
    warm = shape.state.warm
    closed = solve(SC_C0_UNITS, body, ensemble=Ensemble(
        "sigma_p", sigma_hat=warm.sigma_hat, p=warm.p), tol=tol)
    radius = Ensemble("AV", companions=1, companion_root=companion_root).companion_radius(
        warm.sigma_hat, warm.p, warm.q)
    return closed, pole_curvature(closed.state.warm), 1.0 / radius


def _companion_root(sigma_hat: float, p: float, radius: float) -> int:
    """Which root of p R² = 2σ̂R − 2 (3.28) is ``radius``."""
    roots = {k: Ensemble("AV", companions=1, companion_root=k).companion_radius(sigma_hat, p, Q_C0)
             for k in (1, -1)}
    return min(roots, key=lambda k: abs(roots[k] - radius))


def ellipse_sphere_family(volume: float, excess_area: float, neck_values, *,
                          start_neck: float = 1e-2, tol: float = 1e-6,
                          body_tol: float = 1e-10) -> Iterator[KissingPoint]:
    """Necked ellipse + sphere shapes near the E+s kissing boundary, C0 = 1 units.

    The E+s multiplet of state (V, Δ) = (``volume``, ``excess_area``)
    (:func:`vesfem.phases.fixed_volume.candidates.ellipse_plus_spheres`) gives the prolate body,
    its companion sphere and (σ, p); choose the state near the E+s kissing
    boundary, C_E + 1/R_s ≈ 1 (section 3.5 (c), Table 3.1: between H₂ and
    N₂).  The body and the sphere are joined by a catenoid neck of radius
    ``start_neck`` (:func:`body_sphere_guess`), solved at that p in the
    "neck" ensemble (σ free), and the family is followed in ln a through the
    decreasing ``neck_values`` (:func:`vesfem.solver.necks.follow_necks`).  For each
    necked shape the limit bodies are solved at its (σ, p)
    (:func:`limit_bodies`), continuing the closed body from the previous one.
    """
    point = ellipse_plus_spheres(volume, [excess_area])[-1]
    body = point.shape.state.warm          # solver (C0 = 1) units
    sigma_hat, p = body.sigma_hat, body.p
    radius = point.radii[0]
    root = _companion_root(sigma_hat, p, radius)
    model = SC_C0_UNITS
    guess = body_sphere_guess(body, radius, start_neck, sigma_hat, p)
    start = solve_staged(model, guess, ensemble=Ensemble("neck", p=p, neck_radius=start_neck),
                         tols=(1e-3, tol))

    def jumped(old: Shape, new: Shape) -> bool:
        # Along the family the two bodies change by O(a); a jump to another
        # sheet (e.g. a symmetric dumbbell) changes a segment length at once.
        lo = np.array(old.state.warm.lengths)
        ln = np.array(new.state.warm.lengths)
        return bool(np.max(np.abs(ln / lo - 1.0)) > 0.05)

    for shape in follow_necks(start, lambda a: Ensemble("neck", p=p, neck_radius=a),
                              neck_values, tol=tol, jumped=jumped):
        closed, c_a, c_b = limit_bodies(shape, body, root, body_tol)
        body = closed.state.warm
        warm = shape.state.warm
        yield KissingPoint(
            neck=float(warm.y[R, -1]), sigma=float(warm.sigma_hat - 0.5), p=float(p),
            c_a=c_a, c_b=c_b, c_north=pole_curvature(warm, 0), c_south=pole_curvature(warm, 1),
            c_equator=equator_curvature(body), shape=shape, body=closed)
