"""SC shapes of the named branches: initial guesses and the route to a state point.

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

import math
from dataclasses import replace

from vesfem.core.defaults import BRANCHES
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.state import Guess
from vesfem.solver.collocation import NECK_JUNCTIONS, solve
from vesfem.solver.continuation import follow
from vesfem.solver.guesses import (
    budded_contour,
    contour_nodes,
    guess_from_contour,
    sphere_guess,
    spheroid_with_volume,
    stomatocyte_contour,
)
from vesfem.solver.mesh_adaptation import FINE_NODES_PER_RADIAN, adapted

__all__ = ["SYMMETRIC", "DIRECT_V", "NEAR_SPHERE", "PEAR_START", "initial_guess", "sc_shape",
           "from_guess", "lean", "continued", "waist_junction", "rejoined"]

# up/down-symmetric branches (solved on half the contour)
SYMMETRIC = {b: b in ("prolate", "oblate", "sphere") for b in BRANCHES}
# Reduced volume from which each guess is known to converge for moderate c0;
# lower v are reached by continuation in v.
DIRECT_V = {"prolate": 0.7, "oblate": 0.7, "stomatocyte": 0.5, "sphere": 1.0}
#: At c0 ≠ 0 the symmetric branches start this near the sphere instead, where their
#: guesses land on the branch connected to the sphere, and are followed down in v:
#: further from it, at large c0, the guess can converge to another symmetric solution
#: (at v = 0.74, c0 = 3 a necked shape with E/8π = 0.530 instead of the prolate's 0.195).
NEAR_SPHERE = {"prolate": 0.9, "oblate": 0.9}
PEAR_START = (0.85, 3.0)   # (v, c0) where the budded guess converges to a pear


def initial_guess(branch: str, v: float, c0: float) -> Guess:
    q = -2.0 * c0
    if branch == "sphere":
        return sphere_guess(c0)
    if branch in ("prolate", "oblate"):
        c = spheroid_with_volume(v, prolate=branch == "prolate")
        return guess_from_contour(c, symmetric=True, q=q, n=40)
    if branch == "pear":
        c, waist = budded_contour(v)
        g = guess_from_contour(c, symmetric=False, q=q, junction_s=waist, n=2000)
        return adapted(g, FINE_NODES_PER_RADIAN)
    if branch == "stomatocyte":
        return guess_from_contour(stomatocyte_contour(v), symmetric=False, q=q, n=120)
    raise ParameterError(f"branch must be one of {', '.join(BRANCHES)}, got {branch!r}")


def sc_shape(model: Model, branch: str, solve_kwargs: dict) -> Shape:
    """The SC shape of ``branch`` at (v, c0) from the branch's guess, by continuation (at
    c0 ≠ 0 the symmetric ones from near the sphere, :data:`NEAR_SPHERE`)."""
    if branch == "pear":
        start = Model("sc", v=PEAR_START[0], c0=PEAR_START[1])
        shape = solve(start, initial_guess("pear", *PEAR_START), branch="pear", junction="neck",
                      **solve_kwargs)
        shape = continued(shape, start, "c0", model.c0, solve_kwargs)
        shape = continued(shape, replace(start, c0=model.c0), "v", model.v, solve_kwargs)
        return lean(shape, model, solve_kwargs)
    if model.c0 != 0.0 and branch in NEAR_SPHERE:
        return from_guess(model, branch, solve_kwargs, NEAR_SPHERE[branch])
    return from_guess(model, branch, solve_kwargs)


def from_guess(model: Model, branch: str, solve_kwargs: dict,
               direct: float | None = None) -> Shape:
    """The SC shape of the symmetric or stomatocyte ``branch`` solved from its guess at
    v0 = max(v, ``direct``) (min for the stomatocyte; default :data:`DIRECT_V`) and
    continued in v to the model's v."""
    direct = DIRECT_V[branch] if direct is None else direct
    v0 = min(model.v, direct) if branch == "stomatocyte" else max(model.v, direct)
    start = replace(model, v=v0)
    shape = solve(start, initial_guess(branch, v0, model.c0), branch=branch, **solve_kwargs)
    return continued(shape, start, "v", model.v, solve_kwargs)


def lean(shape: Shape, model: Model, solve_kwargs) -> Shape:
    """The shape re-solved on a curvature-adapted mesh when solve_bvp's refinements have
    left it with more than twice the nodes that mesh needs (later continuation from it
    is then several times faster); the shape itself where that re-solve fails."""
    lean = adapted(shape.state.warm, 12.0)
    if 2 * lean.x.size >= shape.state.warm.x.size:
        return shape
    try:
        return solve(model, lean, branch=shape.branch, junction=shape.state.junction,
                     **solve_kwargs)
    except ConvergenceError:
        return shape


def continued(shape: Shape, model: Model, parameter: str, target: float, solve_kwargs,
              check=None) -> Shape:
    """``shape`` followed in ``parameter`` to ``target`` by natural continuation (raises
    ConvergenceError where a step fails; ``check`` as for :func:`follow`)."""
    if getattr(model, parameter) == target:
        return shape
    return list(follow(shape, model, parameter, [target], on_failure="raise",
                       solve_kwargs=solve_kwargs, check=check))[-1]


def waist_junction(shape: Shape) -> str | None:
    """The key of :data:`vesfem.solver.collocation.NECK_JUNCTIONS` for the narrowest
    waist of a full contour (its tangent angle there, ±π/2), None without a waist."""
    k = shape.neck_index
    if k is None:
        return None
    for name, angle in NECK_JUNCTIONS.items():
        if abs(math.remainder(shape.psi[k] - angle, 2.0 * math.pi)) < 0.1:
            return name
    return None


def rejoined(shape: Shape, junction: float | str, solve_kwargs) -> Shape:
    """``shape`` (a full contour) re-solved with its two segments meeting at
    ``junction``: a fraction of the arclength, or the key of its waist
    (:func:`waist_junction`), where the mesh then concentrates as the neck narrows (a
    junction at a fixed fraction lets the neck drift inside a segment, whose mesh
    solve_bvp refines until it runs out of nodes).  ConvergenceError when the re-solve
    fails or the shape has no such waist."""
    if isinstance(junction, str):
        if waist_junction(shape) != junction:
            raise ConvergenceError(f"the {shape.branch or 'shape'} has no {junction} "
                                   "to put the junction at")
    contour = shape.contour.scaled(1.0 / shape.state.scale)   # in solver units
    split = (float(contour.s[shape.neck_index]) if isinstance(junction, str)
             else junction * contour.length)
    warm = shape.state.warm
    guess = guess_from_contour(contour, symmetric=False, q=warm.q, sigma_hat=warm.sigma_hat,
                               p=warm.p, junction_s=split, t=contour_nodes(contour, split))
    return solve(shape.model, adapted(guess, FINE_NODES_PER_RADIAN), branch=shape.branch,
                 junction=junction, ensemble=shape.state.ensemble, **solve_kwargs)
