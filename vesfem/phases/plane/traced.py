"""The axisymmetric SC branches at fixed c0, each followed in v by pseudo-arclength
through its folds (R_A = 1 units).

A branch is started where its guess converges (``prolate`` and ``oblate`` from the
spheroids, :func:`vesfem.solver.branches.solve_shape`; the ``stomatocyte`` at
(0.64, c0 = 0) and the ``pear`` at (0.85, 3), each followed to the section's c0 by
pseudo-arclength in c0 at fixed v, :func:`start_shape`) and then traced in v both ways
(:func:`vesfem.solver.arclength.arclength_path`) until it leaves the section's v range
or ends:

* at a **fold** (dv/ds = 0, a limit of metastability) the path turns and goes on: the
  fold is located where it is (solved, not interpolated) and kept;
* at a fold of an asymmetric branch (solved on the whole contour) whose shape is up/down
  symmetric the branch meets a symmetric one in a pitchfork (the stomatocyte leaving
  the oblate branch, the pear the prolate): beyond it the path is the mirror image of
  what was traced, so it ends there, a **bifurcation** (and where a step lands on the
  symmetric branch itself, it ends at that symmetric shape);
* where the neck radius falls below ``NECK_END`` the branch runs into its limit shape
  (L^sto: two nested spheres, :mod:`vesfem.theory.vesiculation`), a **neck** end.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.solver.arclength import arclength_path
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.sc_shapes import PEAR_START

__all__ = ["NECK_END", "SYMMETRY_TOL", "START_V", "TracedBranch", "BranchEnd", "asymmetry",
           "start_shape", "trace_sc_branch"]

#: A traced branch ends where its neck radius (R_A units) falls below this.
NECK_END = 0.02
#: A fold whose shape's :func:`asymmetry` is below this is a symmetric bifurcation.
SYMMETRY_TOL = 1e-3
#: Where the trace of a branch starts by default (the stomatocyte at c0 = 0, then
#: followed in c0; the pear where its guess converges); the symmetric branches start at
#: the range's largest v, nearest the sphere, where their spheroid guesses hold.
START_V = {"stomatocyte": 0.64, "pear": PEAR_START[0]}
#: The c0 at which a branch's guess converges, from where it is followed in c0.
ROUTE_C0 = {"stomatocyte": 0.0, "pear": PEAR_START[1]}
#: The branches solved on the whole contour, up/down asymmetric.
ASYMMETRIC = ("stomatocyte", "pear")
#: The most points of the stomatocyte's path in c0 to the section's c0.
START_POINTS = 80


@dataclass(frozen=True)
class BranchEnd:
    """Where and why a traced path ended: ``kind`` "range" (left [v_min, v_max]),
    "points" (``max_points`` reached), "bifurcation" (a symmetric fold), "neck" (the
    neck closing) or "stalled" (the continuation failed; ``message`` says why), at ``shape``."""

    kind: str
    v: float
    shape: Shape = field(repr=False)
    message: str = ""


@dataclass(frozen=True)
class TracedBranch:
    """One branch at fixed c0: its solved ``shapes`` in path order (through its folds,
    each located fold shape among them), the located ``folds`` (each a
    :class:`vesfem.solver.arclength.Fold`) and its two ``ends``."""

    branch: str
    c0: float
    shapes: list[Shape] = field(repr=False)
    folds: list = field(repr=False)
    ends: list[BranchEnd] = field(repr=False)

    @property
    def v(self) -> np.ndarray:
        return np.array([s.v for s in self.shapes])

    @property
    def energy_over_8pi(self) -> np.ndarray:
        return np.array([s.energy for s in self.shapes]) / (8.0 * math.pi)


def asymmetry(shape: Shape) -> float:
    """max_s |ψ(s) + ψ(L − s) − π|: zero for an up/down symmetric contour."""
    s = np.linspace(0.0, shape.length, 801)
    psi = np.interp(s, shape.s, shape.psi)
    return float(np.max(np.abs(psi + psi[::-1] - math.pi)))


def start_shape(branch: str, c0: float, v: float, solve_kwargs: dict | None = None) -> Shape:
    """A converged shape of ``branch`` at (v, c0) to trace from (raises ConvergenceError).

    The stomatocyte and the pear are solved where their guesses converge (c0 = 0 and
    c0 = 3, :data:`ROUTE_C0`) and followed from there to c0 by pseudo-arclength in c0 at
    fixed v; where the branch turns back in c0 (a fold) or its neck closes before c0 is
    reached, it does not exist at (v, c0) on that route.  The last point before c0 is
    solved at c0."""
    solve_kwargs = solve_kwargs or {}
    origin = ROUTE_C0.get(branch, c0)
    model = Model("sc", v=v, c0=origin)
    last = solve_shape(model, branch, **solve_kwargs)
    if origin == c0:
        return last
    reached = origin
    for point in arclength_path(last, model, "c0", ds=0.1, direction=1 if c0 > origin else -1,
                                max_points=START_POINTS,
                                bounds=(min(c0, origin), max(c0, origin)),
                                locate_folds=False, on_failure="stop",
                                solve_kwargs=solve_kwargs):
        neck = point.shape.neck_radius
        if neck is not None and neck < NECK_END or abs(point.value - c0) > abs(reached - c0):
            break   # the neck closes, or the branch turns back in c0 before reaching it
        last, reached = point.shape, point.value
    try:
        if abs(reached - c0) < 0.2:
            return solve(Model("sc", v=v, c0=c0), last.state.warm, branch=branch,
                         junction=last.state.junction, **solve_kwargs)
    except ConvergenceError:
        pass
    raise ConvergenceError(f"the {branch} branch could not be followed from c0 = {origin:g} "
                           f"to c0 = {c0:g} at v = {v:g}: it turned back or its neck closed "
                           f"at c0 = {reached:.6g}")


def _half_path(shape: Shape, c0: float, direction: int, bounds, ds: float, max_points: int,
               solve_kwargs: dict):
    """The points of one direction of the trace after ``shape``, its folds and its end."""
    model = Model("sc", v=shape.v, c0=c0)
    shapes, folds = [], []
    end = None
    try:
        for point in arclength_path(shape, model, "v", ds=ds, direction=direction,
                                    max_points=max_points, bounds=bounds,
                                    on_failure="raise", solve_kwargs=solve_kwargs):
            if point.index == 0:
                continue
            if not bounds[0] <= point.value <= bounds[1]:
                break   # the first (natural) step is not held to the bounds
            if point.fold is not None:
                if not shape.symmetric and asymmetry(point.fold.shape) < SYMMETRY_TOL:
                    end = BranchEnd("bifurcation", point.fold.value, point.fold.shape)
                    shapes.append(point.fold.shape)
                    break
                folds.append(point.fold)
                shapes.append(point.fold.shape)   # the fold itself is a point of the path
            if not shape.symmetric and asymmetry(point.shape) < SYMMETRY_TOL:
                # the path crossed onto the symmetric branch at the pitchfork
                end = BranchEnd("bifurcation", point.value, point.shape)
                shapes.append(point.shape)
                break
            neck = point.shape.neck_radius
            shapes.append(point.shape)
            if neck is not None and neck < NECK_END:
                end = BranchEnd("neck", point.value, point.shape)
                break
    except ConvergenceError as e:
        last = shapes[-1] if shapes else shape
        end = BranchEnd("stalled", last.v, last, str(e))
    if end is None and len(shapes) >= max_points - 1:
        end = BranchEnd("points", shapes[-1].v, shapes[-1],
                        f"the path reached max_points = {max_points}")
    if end is None:   # the path left the range: its last step solved at the bound
        last = shapes[-1] if shapes else shape
        bound = min(bounds, key=lambda b: abs(b - last.v))
        try:
            if last.v == bound:
                raise ConvergenceError("already at the bound")
            last = solve(Model("sc", v=bound, c0=c0), last.state.warm, branch=last.branch,
                         junction=last.state.junction, **solve_kwargs)
            shapes.append(last)
        except ConvergenceError:
            pass
        end = BranchEnd("range", last.v, last)
    return shapes, folds, end


def trace_sc_branch(branch: str, c0: float, v_min: float, v_max: float, *,
                    v_start: float | None = None, ds: float = 0.02, max_points: int = 120,
                    solve_kwargs: dict | None = None) -> TracedBranch:
    """``branch`` (prolate, oblate, stomatocyte or pear) at c0 traced in v over
    [v_min, v_max] from ``v_start``, ``max_points`` at most each way.  A branch that
    starts at a fixed v (:data:`START_V`) outside that range is traced over the range
    widened to it."""
    solve_kwargs = solve_kwargs or {}
    if v_start is None:
        v_start = START_V.get(branch, v_max)
    if branch not in START_V:
        v_start = min(max(v_start, v_min), v_max)
    start = start_shape(branch, c0, v_start, solve_kwargs)
    if branch in ASYMMETRIC and asymmetry(start) < SYMMETRY_TOL:
        raise ConvergenceError(f"the {branch} route to (v, c0) = ({v_start:g}, {c0:g}) ends "
                               "on an up/down symmetric shape: no such branch there")
    bounds = (min(v_min, v_start), max(v_max, v_start))
    down, folds_down, end_down = _half_path(start, c0, -1, bounds, ds, max_points, solve_kwargs)
    up, folds_up, end_up = _half_path(start, c0, 1, bounds, ds, max_points, solve_kwargs)
    return TracedBranch(branch, c0, [*reversed(down), start, *up],
                        [*reversed(folds_down), *folds_up], [end_down, end_up])
