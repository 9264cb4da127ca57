"""Any named branch at a requested state point, in any model (the public entry point).

SC shapes come from the branch's guess (:mod:`vesfem.solver.sc_shapes`); ΔA and ADE
shapes from the SC shape at the same v, continued in m or m0 (ΔA prolates beyond the
SC prolates' band of Δa from :mod:`vesfem.solver.da_prolate`); pears of ΔA and ADE from
the ΔA pear branch (:mod:`vesfem.solver.area_difference`); the sphere is solved where it
is an isolated solution.
"""
from __future__ import annotations

from dataclasses import replace

from vesfem.core.defaults import BRANCHES
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.state import Ensemble
from vesfem.core.units import FOUR_PI
from vesfem.solver.area_difference import pears
from vesfem.solver.collocation import solve
from vesfem.solver.da_prolate import RunAway, bounded, da_prolate
from vesfem.solver.guesses import sphere_guess
from vesfem.solver.sc_shapes import continued, sc_shape

__all__ = ["solve_shape"]


def solve_shape(model: Model, branch: str, **solve_kwargs) -> Shape:
    """Solve ``branch`` at the model's state point, by continuation if needed.

    SC shapes start from the branch's guess (continued in v when v is below
    the guess's range).  ΔA and ADE shapes start from the SC shape at the same
    v, which is an exact ΔA shape at its own m (q = 0) and an exact ADE shape
    at m0 = m, and are then continued in m (ΔA) or m0 (ADE); pears are followed
    along the ΔA pear branch in m instead (:mod:`vesfem.solver.area_difference`).  A ΔA
    prolate the continuation in m does not reach is sought on the symmetric branch of
    larger Δa (:mod:`vesfem.solver.da_prolate`).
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
    if branch == "pear" and model.name != "sc":
        return pears(model, **solve_kwargs)[0]
    sc = Model("sc", v=model.v, c0=model.c0)
    shape = sc_shape(sc, branch, solve_kwargs)
    if model.name == "sc":
        return shape
    parameter = "m" if model.name == "da" else "m0"
    start = replace(model, **{parameter: shape.m})
    warm = shape.state.warm
    shape = solve(start, warm, branch=branch, junction=shape.state.junction, **solve_kwargs)
    if (model.name, branch) != ("da", "prolate"):
        return continued(shape, start, parameter, getattr(model, parameter), solve_kwargs)
    try:
        return continued(shape, start, parameter, model.m, solve_kwargs, check=bounded)
    except (ConvergenceError, RunAway):
        return da_prolate(model, solve_kwargs)


def _sphere_shape(model: Model) -> Shape:
    """The sphere is degenerate in the (A, V) ensemble: any (σ, p) on its line
    (3.28) is a solution.  It is solved in the (σ, p) ensemble at σ̂ = 2c0 + 1,
    above all bifurcation lines (3.38), where the solution is isolated.  The unit
    sphere has M = 4π, so ΔA needs m = 4π, and the ADE q of (4.14) is
    −2 c0 + α (4π − m0): with it the solution is the sphere R_A = 1 itself.  It is
    solved on the guess's uniform mesh, refined by solve_bvp's halving: there the
    collocation errors of a sphere cancel (V to 1e-12, where a residual-equidistributed
    mesh leaves 3e-10), which the degenerate (σ, V) FEM check at v = 1 needs."""
    q = None
    if model.name == "da":
        if abs(model.m - FOUR_PI) > 1e-9 * FOUR_PI:
            raise ParameterError(f"the sphere has m = 4π = {FOUR_PI:.10g}; the ΔA sphere "
                                 f"needs that m, got m = {model.m}")
        q = 0.0
    elif model.name == "ade":
        q = -2.0 * model.c0 + model.alpha * (FOUR_PI - model.m0)
    g = sphere_guess(model.c0, q=q)
    return solve(model, g, branch="sphere",
                 ensemble=Ensemble("sigma_p", sigma_hat=g.sigma_hat, p=g.p))
