"""The ΔA pear branch at fixed v, followed in m by pseudo-arclength (chapter 4).

The branch is reached from the SC pear at v = 0.85, c0 = 3 (where the budded guess
converges), which is an exact ΔA shape at its own m, carried to the requested v, and
then followed in m at fixed M (the ΔA condition M = m) by pseudo-arclength
(:func:`vesfem.solver.arclength.arclength_path`), through folds.  Towards larger m the
neck closes and the branch ends at the vesiculation limit L (4.26); towards smaller m it
turns at a fold.  :mod:`vesfem.solver.area_difference` finds the pears of a state on
it, and :mod:`vesfem.solver.atlas` stores it at a grid of v.
"""
from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from vesfem.core.errors import ParameterError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.units import FOUR_PI
from vesfem.solver.arclength import ArclengthPoint, arclength_path
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow
from vesfem.solver.sc_shapes import lean, sc_shape
from vesfem.theory.vesiculation import limit_area_difference

__all__ = ["START_V", "PEAR_SC_C0", "START_FRACTION", "MIN_NECK", "pear_start", "pear_path"]

#: The SC pear (v, c0) that starts every branch, and where in m the start sits at other v.
START_V, PEAR_SC_C0, START_FRACTION = 0.85, 3.0, 0.6
#: The path towards the vesiculation limit stops at this neck radius (R_A units).
MIN_NECK = 5e-3



def pear_start(v: float, solve_kwargs: dict) -> tuple[Shape, Model]:
    """A ΔA pear at ``v``: the SC pear at (:data:`START_V`, :data:`PEAR_SC_C0`), an exact
    ΔA shape at its own m, then followed in steps of 0.01 in v, each with m moved to
    :data:`START_FRACTION` of the way from the sphere's 4π to the vesiculation limit."""
    sc = sc_shape(Model("sc", v=START_V, c0=PEAR_SC_C0), "pear", solve_kwargs)
    model = Model("da", v=START_V, m=sc.m)
    shape = solve(model, sc.state.warm, branch="pear", junction=sc.state.junction,
                  **solve_kwargs)
    steps = math.ceil(abs(v - START_V) / 0.01 - 1e-9)
    for v_k in np.linspace(START_V, v, steps + 1)[1:]:
        m_k = FOUR_PI * (1.0 + START_FRACTION * (limit_area_difference(v_k) - 1.0))
        for name, value in (("v", float(v_k)), ("m", m_k)):
            shape = list(follow(shape, model, name, [value], on_failure="raise",
                                solve_kwargs=solve_kwargs))[-1]
            model = replace(model, **{name: value})
        shape = lean(shape, model, solve_kwargs)   # solve_bvp's refinements pile up
    return shape, model


def pear_path(v: float, direction: int, *, ds: float = 0.05, max_points: int = 60,
              min_neck: float = MIN_NECK, through_folds: bool = True,
              start: tuple[Shape, Model] | None = None,
              solve_kwargs: dict | None = None) -> Iterator[ArclengthPoint]:
    """The ΔA pear branch at fixed ``v`` from the SC pear at c0 = 3, in the sense of
    ``direction`` in m (+1: towards the vesiculation limit, −1: towards the fold and
    past it), as pseudo-arclength points (λ = m).  Ends after ``max_points``, when the
    neck radius falls below ``min_neck``, at the first fold unless ``through_folds``,
    or where a step fails."""
    if direction not in (1, -1):
        raise ParameterError(f"direction must be +1 or -1, got {direction!r}")
    solve_kwargs = dict(solve_kwargs or {})
    shape, model = start or pear_start(v, solve_kwargs)
    for point in arclength_path(shape, model, "m", ds=ds, max_points=max_points,
                                direction=direction, on_failure="stop",
                                solve_kwargs=solve_kwargs):
        yield point
        neck = point.shape.neck_radius
        if (neck is not None and neck < min_neck) or (point.fold and not through_folds):
            return
