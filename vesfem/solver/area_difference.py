"""ΔA and ADE pears: the asymmetric branch at fixed v, followed in m (chapter 4).

A ΔA shape at (v, m) is a stationary SC shape at c0 = c̄0 = −q/2, the multiplier of
M (4.3)–(4.4), and G'(m) = ∂G/∂m at fixed v is 2c̄0.  The pear branch is reached from
the SC pear at v = 0.85, c0 = 3 (where the budded guess converges), which is an exact
ΔA shape at its own m, carried to the requested v, and then followed in m at fixed M
(the ΔA condition M = m) by pseudo-arclength
(:func:`vesfem.solver.arclength.arclength_path`), through folds.
Continuing in c0 does not get there: c̄0 is not monotonic along the branch.

Towards larger m the neck closes and the branch ends at the vesiculation limit L, two
spheres of total area 4π (4.26); towards smaller m it turns at a fold.

An ADE shape at (v, c0, m0, α) is the ΔA shape at the m where the mapping (4.13)

    m0(m) = m + (G'(m) − 2 c0)/α

takes the value m0; :func:`pears` finds every such m on the branch (the mapping is
not monotonic where G'' < −α, Sec. 4.2.1) and solves the ADE equations there; an SC
pear at (v, c0) is the ΔA pear where c̄0(m) = c0.
"""
from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.units import FOUR_PI
from vesfem.solver.arclength import ArclengthPoint, arclength_path
from vesfem.solver.branches import lean, sc_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow
from vesfem.theory.vesiculation import limit_area_difference, limit_m0, limit_multiplier

__all__ = ["mapped_m0", "pear_path", "da_pear", "pears", "START_V", "PEAR_SC_C0",
           "START_FRACTION", "MIN_NECK"]

#: The SC pear (v, c0) that starts every branch, and where in m the start sits at other v.
START_V, PEAR_SC_C0, START_FRACTION = 0.85, 3.0, 0.6
#: The path towards the vesiculation limit stops at this neck radius (R_A units).
MIN_NECK = 5e-3


def mapped_m0(shape: Shape, alpha: float, c0: float = 0.0) -> float:
    """m0 = m + (2c̄0 − 2c0)/α, the ADE state of a ΔA shape (4.13)."""
    return shape.m + (2.0 * shape.c0_bar - 2.0 * c0) / alpha


def _start(v: float, solve_kwargs: dict) -> tuple[Shape, Model]:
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
    shape, model = start or _start(v, solve_kwargs)
    for point in arclength_path(shape, model, "m", ds=ds, max_points=max_points,
                                direction=direction, on_failure="stop",
                                solve_kwargs=solve_kwargs):
        yield point
        neck = point.shape.neck_radius
        if (neck is not None and neck < min_neck) or (point.fold and not through_folds):
            return


def _at(point: ArclengthPoint, model: Model, solve_kwargs: dict) -> Shape:
    """The shape at ``model`` from ``point``, its neighbour on the branch: one natural
    step in m (ΔA), else a solve of the model's own equations from its warm start."""
    if model.name == "da":
        return list(follow(point.shape, replace(model, m=point.value), "m", [model.m],
                           on_failure="raise", solve_kwargs=solve_kwargs))[-1]
    return solve(model, point.shape.state.warm, branch="pear",
                 junction=point.shape.state.junction, **solve_kwargs)


def _crossings(points: list[ArclengthPoint], f) -> list[tuple[ArclengthPoint, float]]:
    """(the nearer point, its f) for every sign change of f between neighbours."""
    out, values = [], [f(p) for p in points]
    for k in range(len(points) - 1):
        (p, a), (q, b) = (points[k], values[k]), (points[k + 1], values[k + 1])
        if a == 0.0 or a * b < 0.0:
            out.append((p, a) if abs(a) <= abs(b) else (q, b))
    return out


def _span(points: list[ArclengthPoint]) -> str:
    ms = [p.value for p in points]
    return f"Δa in [{min(ms) / FOUR_PI:.6g}, {max(ms) / FOUR_PI:.6g}]"


def da_pear(model: Model, **solve_kwargs) -> Shape:
    """The ΔA pear at (v, m): followed in m from the start towards m, then solved at m
    from its nearest neighbour.  ConvergenceError (naming the Δa range the branch
    was followed over) when the branch does not reach m."""
    shape, start_model = _start(model.v, solve_kwargs)
    if shape.m == model.m:
        return shape
    direction = 1 if model.m > shape.m else -1
    points = []
    # past a fold m only returns over values it has passed
    for point in pear_path(model.v, direction, through_folds=False,
                           start=(shape, start_model), solve_kwargs=solve_kwargs):
        points.append(point)
        if len(points) > 1 and (points[-2].value - model.m) * (point.value - model.m) <= 0:
            break
    hits = _crossings(points, lambda p: p.value - model.m)
    if not hits:
        raise ConvergenceError(
            f"the ΔA pear branch at v = {model.v:g}, followed from the SC pear at v = "
            f"{START_V:g}, c0 = {PEAR_SC_C0:g}, spans {_span(points)}; "
            f"Δa = {model.m / FOUR_PI:.6g} is not on it")
    return _at(hits[0][0], model, solve_kwargs)


def _state_of(model: Model):
    """The quantity of a ΔA shape that fixes the state of ``model`` on the pear branch,
    its target, its symbol and what it is: c̄0 = c0 (SC, (4.3)) or m0 of (4.13) (ADE)."""
    if model.name == "sc":
        return (lambda p: p.shape.c0_bar), model.c0, "c̄0", "c̄0 = c0"
    return ((lambda p: mapped_m0(p.shape, model.alpha, model.c0)), model.m0, "m0",
            "m0 (4.13)")


def _limit_value(model: Model) -> float:
    """c̄0 (SC) or m0 (ADE) of the vesiculation limit at the model's v (4.26)."""
    delta_a = limit_area_difference(model.v)
    if model.name == "sc":
        return float(limit_multiplier(delta_a))
    return float(limit_m0(delta_a, model.alpha, model.c0))


def pears(model: Model, **solve_kwargs) -> list[Shape]:
    """Every pear at the state of ``model`` on the ΔA pear branch of the vesiculation
    limit, lowest energy first.  ΔA: the one at m (:func:`da_pear`).  SC and ADE: the
    branch is followed from its lower end (C or a fold) up to where no more roots can
    come, and each root of c̄0(m) = c0 (SC, (4.3)) or m0(m) = m0 (ADE, (4.13)) is solved
    with the model's own equations.  ConvergenceError when the branch has none."""
    if model.name == "da":
        return [da_pear(model, **solve_kwargs)]
    if not math.sqrt(0.5) < model.v < 1.0:
        raise ConvergenceError(f"the pear branch followed here ends at two spheres, which "
                               f"needs √2/2 < v < 1; got v = {model.v:g}")
    quantity, target, symbol, name = _state_of(model)
    limit = _limit_value(model)
    if target > limit:   # past its minimum c̄0, hence m0, grows monotonically up to L
        raise ConvergenceError(
            f"no {model.name.upper()} pear at {symbol} = {target:g}: it is beyond "
            f"the vesiculation limit L^pear at v = {model.v:g}, where {name} = {limit:.6g} "
            "(4.26): the pear of this branch has vesiculated")
    shape, start_model = _start(model.v, solve_kwargs)

    def excess(p):
        return quantity(p) - target

    kw = dict(ds=0.1, through_folds=False, start=(shape, start_model),
              solve_kwargs=solve_kwargs)
    points = list(pear_path(model.v, -1, **kw))[::-1]
    for point in pear_path(model.v, 1, **kw):
        if point.s == 0.0:
            continue   # the start, already in
        points.append(point)
        # where c̄0 grows with m, so does m0(m) (4.20): no root after it passes the target
        if excess(point) > 0 and point.shape.c0_bar > points[-2].shape.c0_bar:
            break
    found = []
    for point, _ in _crossings(points, excess):
        try:
            found.append(_at(point, model, solve_kwargs))
        except ConvergenceError:
            continue
    if not found:
        span = [quantity(p) for p in points]
        raise ConvergenceError(
            f"no {model.name.upper()} pear at {symbol} = {target:g}: along the "
            f"ΔA pear branch at v = {model.v:g} ({_span(points)}) {name} takes values in "
            f"[{min(span):.6g}, {max(span):.6g}]")
    return sorted(found, key=lambda s: s.energy)
