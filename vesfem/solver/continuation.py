"""Branch following: natural-parameter continuation with a secant predictor.

A branch is followed in one model parameter (v, c0, m, m0, …) from a solved
shape.  Each step is warm-started from the secant extrapolation of the last
two shapes; a failed step is retried with half the step, down to ``min_step``.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import replace

import numpy as np

from vesfem.core.budget import BudgetExceeded
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.state import Guess, combine
from vesfem.solver.collocation import solve
from vesfem.solver.mesh_adaptation import FINE_NODES_PER_RADIAN, adapted


def secant_guess(prev: Guess, last: Guess, ratio: float) -> Guess:
    """Extrapolate ``last + ratio (last − prev)`` on the mesh of ``last``."""
    return combine(last, prev, 1.0 + ratio, -ratio, last.x)


def follow(start: Shape, model: Model, parameter: str, values: Iterable[float], *,
           min_step: float = 1e-4, max_halvings: int = 6, on_failure: str = "stop",
           solve_kwargs: dict | None = None,
           check: Callable[[Shape], None] | None = None) -> Iterator[Shape]:
    """Yield shapes along ``values`` of the model ``parameter`` starting from ``start``.

    Intermediate steps are inserted automatically when a step fails to
    converge; after ``max_halvings`` failures in a row, or below ``min_step``,
    iteration stops (``on_failure="stop"``) or raises ConvergenceError
    (``"raise"``): the end of a branch (a fold) is found quickly.  Shapes already yielded are kept
    by the caller, so an interrupted sweep loses nothing computed.  ``check`` is called
    with every solved step; what it raises (other than ConvergenceError, which fails the
    step) ends the continuation.
    """
    # A failing step should fail fast: cap the mesh at a few times the start's.  A step
    # starts from a solved neighbour: residual meshes (collocation.solve's ``remesh``).
    kw = dict(branch=start.branch, junction=start.state.junction,
              max_nodes=max(5000, 4 * start.nodes), remesh=True)
    kw.update(solve_kwargs or {})

    def solve_at(value, guess):
        shape = solve(replace(model, **{parameter: value}), guess, **kw)
        if check is not None:
            check(shape)
        return shape

    return follow_path(start, solve_at, getattr(model, parameter), values, min_step=min_step,
                       max_halvings=max_halvings, on_failure=on_failure, name=parameter)


def follow_path(start: Shape, solve_at: Callable[[float, Guess], Shape], start_value: float,
                values: Iterable[float], *, min_step: float = 1e-4, max_halvings: int = 6,
                on_failure: str = "stop", name: str = "the parameter") -> Iterator[Shape]:
    """:func:`follow` for any one-parameter family: ``solve_at(value, guess)`` solves it
    (with ``remesh=True``: nothing here re-meshes the predictors, :func:`remeshed`).

    This is how branches are followed in quantities that are not model
    parameters, such as the excess area Δ at fixed volume in C0 = 1 units.
    """
    history = [(start_value, start.state.warm)]
    current = start_value
    for target in values:
        step = target - current
        failures = 0
        while abs(target - current) > 1e-15:
            nxt = current + step if abs(step) < abs(target - current) else target
            try:
                shape = _try_step(history, solve_at, nxt)
            except BudgetExceeded as e:
                raise BudgetExceeded(f"{e}: continuation in {name} went from {start_value:.6g} "
                                     f"to {current:.6g} (target {target:.6g})") from None
            if shape is None:
                step /= 2.0
                failures += 1
                if abs(step) < min_step or failures > max_halvings:
                    if on_failure == "raise":
                        raise ConvergenceError(
                            f"continuation in {name} stalled at {current:.6g} "
                            f"(step below {min_step:g}): the branch was followed from "
                            f"{start_value:.6g} to {current:.6g} and could not be continued "
                            f"towards {target:.6g}")
                    return
                continue
            history = history[-1:] + [(nxt, shape.state.warm)]
            current, failures = nxt, 0
            if nxt == target:
                yield shape
            step = min(abs(step) * 1.5, abs(target - current) or abs(step)) * np.sign(step)


def remeshed(guess: Guess, start_nodes: int) -> Guess:
    """``guess`` re-meshed by curvature once it has twice ``start_nodes`` mesh nodes.

    solve_bvp only ever adds nodes, so warm starts would pile them up along a branch.
    Every natural continuation (:func:`follow`, and the ``solve_at`` of every caller of
    :func:`follow_path`) solves with ``remesh=True``, which re-meshes a solution-like
    guess by its residual, so it needs nothing more; the bordered solves of
    pseudo-arclength continuation re-mesh their predictors through here.
    """
    if guess.x.size > 2 * start_nodes:
        return adapted(guess, FINE_NODES_PER_RADIAN)
    return guess


def _try_step(history, solve_at, value) -> Shape | None:
    (v_last, g_last) = history[-1]
    if len(history) > 1:
        v_prev, g_prev = history[-2]
        guess = secant_guess(g_prev, g_last, (value - v_last) / (v_last - v_prev))
    else:
        guess = g_last
    try:
        return solve_at(value, guess)
    except BudgetExceeded:
        raise
    except ConvergenceError:
        return None


def branch(start: Shape, model: Model, parameter: str, values: Iterable[float],
           progress: Callable[[Shape], None] | None = None, **kw) -> list[Shape]:
    """Collect :func:`follow` into a list, calling ``progress`` after each shape."""
    out = []
    for shape in follow(start, model, parameter, values, **kw):
        out.append(shape)
        if progress is not None:
            progress(shape)
    return out
