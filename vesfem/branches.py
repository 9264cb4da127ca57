"""Named branches: initial guesses and the route to a requested state point.

Guesses (all scaled to R_A = 1):

* ``sphere``: exact (v = 1 only).
* ``prolate`` / ``oblate``: spheroids of the requested reduced volume; near
  v = 1 the l = 2 ellipse of (3.39) is a spheroid to first order in Δ^½.
* ``pear``: two spheres joined by a fat neck (up/down asymmetric), solved
  on the full contour with the junction at the neck; it converges directly
  at (v, c0) = (0.85, 3) and other states are reached by continuation in c0,
  then v.
* ``stomatocyte``: an outer sphere with an inner sphere joined by a narrow
  neck, built from its curvature profile, on the full contour.

Where the guess is too far from the shape (low v, large c0) the branch is
reached by continuation from a state where the guess converges.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.optimize import brentq

from .collocation import Ensemble, Guess, guess_from_contour, solve
from .equations import NSTATE
from .continuation import follow
from .geometry import Contour, contour_from_pieces, integrals, spheroid_with_volume, unit_area
from .necks import two_sphere_neck_contour
from .refinement import adapted
from .models import Model, ParameterError
from .shape import Shape

BRANCHES = ("prolate", "oblate", "pear", "stomatocyte", "sphere")
SYMMETRIC = {"prolate": True, "oblate": True, "sphere": True, "pear": False, "stomatocyte": False}
# Reduced volume from which each guess is known to converge for moderate c0;
# lower v are reached by continuation in v.
DIRECT_V = {"prolate": 0.7, "oblate": 0.7, "stomatocyte": 0.5, "sphere": 1.0}
PEAR_START = (0.85, 3.0)   # (v, c0) where the budded guess converges to a pear


def sphere_guess(c0: float, n: int = 40) -> Guess:
    """The unit sphere: ψ = s, γ = (p/2) sin s cos s with p = 2σ̂ + q (3.28)."""
    t = np.linspace(0.0, 1.0, n)
    s = t * np.pi / 2
    q = -2.0 * c0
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
    r2 = brentq(lambda x: (1 - x * x) ** 1.5 - x**3 - v, 1e-6, np.sqrt(0.5))
    r1 = np.sqrt(1 - r2 * r2)
    rho = 0.5 * (r1 - r2)
    c = contour_from_pieces([-1 / r2, 1 / rho, 1 / r1],
                            [(np.pi - opening) * r2, np.pi * rho, (np.pi - opening) * r1], n)
    return unit_area(Contour(c.s, np.maximum(c.r, 0.0), c.z, c.psi, c.u))


def initial_guess(branch: str, v: float, c0: float) -> Guess:
    q = -2.0 * c0
    if branch == "sphere":
        return sphere_guess(c0)
    if branch in ("prolate", "oblate"):
        c = spheroid_with_volume(v, prolate=branch == "prolate")
        return guess_from_contour(c, symmetric=True, q=q, n=40)
    if branch == "pear":
        c, waist = budded_contour(v)
        return adapted(guess_from_contour(c, symmetric=False, q=q, junction_s=waist, n=2000), 40)
    if branch == "stomatocyte":
        return guess_from_contour(stomatocyte_contour(v), symmetric=False, q=q, n=120)
    raise ParameterError(f"branch must be one of {', '.join(BRANCHES)}, got {branch!r}")


def solve_shape(model: Model, branch: str, **solve_kwargs) -> Shape:
    """Solve ``branch`` at the model's state point, by continuation if needed.

    SC shapes start from the branch's guess (continued in v when v is below
    the guess's range).  ΔA and ADE shapes start from the SC shape at the same
    v, which is an exact ΔA shape at its own m (q = 0) and an exact ADE shape
    at m0 = m, and are then continued in m (ΔA) or m0 (ADE).
    Raises ParameterError for an unknown branch or an impossible request and
    ConvergenceError when no converged shape is found.
    """
    if branch not in BRANCHES:
        raise ParameterError(f"branch must be one of {', '.join(BRANCHES)}, got {branch!r}")
    if branch == "sphere":
        if model.v != 1.0:
            raise ParameterError(f"the sphere branch needs v = 1, got v = {model.v}")
        return _sphere_shape(model)
    if model.v == 1.0:
        raise ParameterError(f"v = 1 is the sphere; the {branch} branch needs v < 1")
    sc = Model("sc", v=model.v, c0=model.c0)
    shape = _solve_sc(sc, branch, solve_kwargs)
    if model.name == "sc":
        return shape
    parameter = "m" if model.name == "da" else "m0"
    start = replace(model, **{parameter: shape.m})
    warm = shape.extras["warm"]
    shape = solve(start, warm, branch=branch, junction=shape.extras["junction"], **solve_kwargs)
    return _continue(shape, start, parameter, getattr(model, parameter), solve_kwargs)


def _solve_sc(model: Model, branch: str, solve_kwargs) -> Shape:
    if branch == "pear":
        start = Model("sc", v=PEAR_START[0], c0=PEAR_START[1])
        shape = solve(start, initial_guess("pear", *PEAR_START), branch="pear", junction="neck",
                      **solve_kwargs)
        shape = _continue(shape, start, "c0", model.c0, solve_kwargs)
        return _continue(shape, replace(start, c0=model.c0), "v", model.v, solve_kwargs)
    direct = DIRECT_V[branch]
    v0 = min(model.v, direct) if branch == "stomatocyte" else max(model.v, direct)
    start = replace(model, v=v0)
    shape = solve(start, initial_guess(branch, v0, model.c0), branch=branch, **solve_kwargs)
    return _continue(shape, start, "v", model.v, solve_kwargs)


def _continue(shape: Shape, model: Model, parameter: str, target: float, solve_kwargs) -> Shape:
    if getattr(model, parameter) == target:
        return shape
    return list(follow(shape, model, parameter, [target], on_failure="raise",
                       solve_kwargs=solve_kwargs))[-1]


def _sphere_shape(model: Model) -> Shape:
    """The sphere is degenerate in the (A, V) ensemble: any (σ, p) on its line
    (3.28) is a solution.  It is solved in the (σ, p) ensemble at σ̂ = 2c0 + 1,
    above all bifurcation lines (3.38), where the solution is isolated."""
    g = sphere_guess(model.c0)
    return solve(model, g, branch="sphere",
                 ensemble=Ensemble("sigma_p", sigma_hat=g.sigma_hat, p=g.p))
