"""The solved shape at a fitted state: the reported state is a solution of the shape
equations, not an interpolation.

* c0 = 0 branches (prolate, oblate, stomatocyte): the SC shape at (v, c0 = 0), from the
  family's stored warm start nearest in v; it is the ΔA shape at its own m (c̄0 = 0).
* pear, budded: the ΔA pear at (v, m = 4πΔa), its own equations, from the warm start of the
  pear atlas (:mod:`vesfem.solver.atlas`) nearest to the state on the same piece of the
  path (c̄0 falling with m: pear, rising: budded), checked against the family's c̄0; else
  :func:`vesfem.solver.area_difference.da_pear`.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model

__all__ = ["solved_shape", "C0_SLACK"]

#: How far (relative, at least 0.05 absolute) c̄0 of the solved pear may lie from the
#: family's interpolated one before the solve is taken for another branch's.
C0_SLACK = 0.05


def _atlas_start(branch: str, v: float, m: float, c0_bar: float):
    """The atlas warm start nearest to (m, c̄0) on the ``branch`` piece of the path at the
    grid volume nearest ``v``."""
    from vesfem.solver import atlas

    g = min(atlas.GRID, key=lambda x: abs(x - v))
    points = atlas.load().branch(g)
    k = int(np.argmin([p.c0_bar for p in points]))
    piece = range(k + 1) if branch == "pear" else range(k, len(points))
    scale = max(abs(c0_bar), 1.0)
    i = min(piece, key=lambda j: ((points[j].m - m) / (4 * math.pi)) ** 2
            + ((points[j].c0_bar - c0_bar) / scale) ** 2)
    return atlas.warm_near(points, i)


def _pear(branch: str, state: dict):
    from vesfem.solver.area_difference import da_pear
    from vesfem.solver.collocation import solve

    v, m, want = float(state["v"]), 4.0 * math.pi * float(state["delta_a"]), state["c0_bar"]
    model = Model("da", v=v, m=m)
    slack = max(C0_SLACK * abs(want), 0.05)
    try:
        shape = solve(model, _atlas_start(branch, v, m, want), branch="pear", junction="neck",
                      remesh=True)
        if abs(shape.c0_bar - want) <= slack:
            return shape
    except ConvergenceError:
        pass
    with warnings.catch_warnings():   # off the atlas the branch is followed (slow)
        warnings.simplefilter("ignore")
        shape = da_pear(model)
    if abs(shape.c0_bar - want) > slack:
        raise ConvergenceError(f"the ΔA pear at v = {v:.5g}, Δa = {state['delta_a']:.5g} has "
                               f"c̄0 = {shape.c0_bar:.5g}, not the {branch} family's "
                               f"{want:.5g}")
    return shape


def solved_shape(family, state: dict):
    """The solved Shape of ``family``'s branch at the fitted ``state`` (v, Δa, c̄0);
    ConvergenceError (naming the state) when the solve fails."""
    v = float(state["v"])
    try:
        if family.dimension == 1:
            from vesfem.solver.collocation import solve

            return solve(Model("sc", v=v, c0=0.0), family.nearest_warm(v),
                         branch=family.branch, remesh=True)
        return _pear(family.branch, state)
    except ConvergenceError as e:
        raise ConvergenceError(f"the {family.branch} shape at the fitted state v = {v:.5g}, "
                               f"Δa = {state['delta_a']:.5g} did not solve: {e}") from None


def in_model(shape, model: str, alpha: float | None = None, c0: float = 0.0):
    """``shape`` (a ΔA or c0 = 0 SC solution) solved again as the same contour in ``model``:
    "sc" at c0 = c̄0 (4.3), "da" at its m, "ade" at m0 of (4.13) for (``alpha``, ``c0``);
    the equations are the same at these states, so one Newton round from its warm start."""
    from vesfem.fitting.placement import ade_m0
    from vesfem.solver.collocation import solve

    if model == shape.model.name and model != "ade":
        return shape
    if model == "sc":
        target = Model("sc", v=shape.v, c0=shape.c0_bar)
    elif model == "da":
        target = Model("da", v=shape.v, m=shape.m)
    else:
        target = Model("ade", v=shape.v, m0=ade_m0(shape.m, shape.c0_bar, alpha, c0),
                       alpha=alpha, c0=c0)
    junction = "neck" if shape.branch in ("pear", "budded") else 0.5
    try:
        return solve(target, shape.state.warm, branch=shape.branch, junction=junction,
                     remesh=True)
    except ConvergenceError as e:
        raise ConvergenceError(f"the fitted {shape.branch} shape did not solve again as a "
                               f"{model.upper()} shape: {e}") from None
