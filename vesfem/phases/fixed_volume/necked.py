"""The necked phase N at fixed V, C0 = 1 units (section 3.4, Appendix C): its family
(:func:`necked_branch`) and its shape at one state (V, Δ) (:func:`necked_shape`).

The family follows the pear of the state in its neck radius at fixed V; where there
is no pear (large V) it is solved next to the kissing point state by state.  One
state has two routes:

* along the N family at fixed V (:func:`vesfem.phases.fixed_volume.candidates.necked_branch`):
  the two neighbours whose Δ brackets the target are refined by Brent's method in
  ln a (:func:`necked_shape`); this finds both shapes where the family folds;
* next to the σ = ½ kissing point Δ_L of S+s, from the matched asymptotics of
  Appendix C, with no family (:func:`necked_near_kissing`).  The outer solution is the
  S+s multiplet at (V, Δ); (C.16) at its (σ, p) predicts the neck radius a₀; the
  catenoid of (C.26) matched to its spheres (:func:`~vesfem.solver.necks.catenoid_neck_guess`)
  is solved at fixed V and neck radius, the parametrisation in which Newton starts
  within its basin (at fixed (A, V) from the same guess it does not); where a₀ is too
  narrow for that start, the neck is solved wider and walked in to a₀; the secant
  method in ln a then moves a until Δ(a) is the target.
"""
from __future__ import annotations

from collections.abc import Iterable
from contextlib import suppress
from itertools import pairwise

import numpy as np
from scipy.optimize import brentq

from vesfem.core.budget import BudgetExceeded
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import SC_C0_UNITS, Model
from vesfem.core.shape import Shape
from vesfem.core.state import Ensemble, Guess
from vesfem.core.units import from_chapter3, radius_of_volume
from vesfem.phases.fixed_volume.candidates import (
    PhasePoint,
    _av,
    _c0_units_guess,
    _check_volume,
    closes_onto,
    from_shape,
    kissing_point,
)
from vesfem.solver.collocation import solve
from vesfem.solver.necks import catenoid_neck_guess, follow_necks, prepared
from vesfem.theory.boundaries import necking_boundary
from vesfem.theory.kissing import kissing_neck_radius
from vesfem.theory.multiplets import multiplet, multiplet_special_points

#: Next to the kissing point, within this fraction of the N window [Δ_N, Δ_L] (Δ_N the
#: quasi-analytic necking boundary), the narrow-necked shape is the only N shape, and
#: :func:`necked_shape` solves it directly (:func:`necked_near_kissing`).
NEAR_KISSING_FRACTION = 0.1
#: A neck is narrow (the asymptotics apply) below this fraction of the small sphere's radius.
NARROW_NECK = 0.05
#: The narrowest gap Δ_L − Δ of the family :func:`necked_branch_near_kissing` samples.
NEAREST_GAP = 1e-5
#: The secant method in ln a stops when |Δ(a) − Δ| is below this.
DELTA_TOL = 1e-11
#: A start from the catenoid guess gives up at this many mesh nodes (one that converges
#: needs a few thousand) and is tried again at a neck ``WIDER`` times wider ...
CATENOID_MAX_NODES, WIDER = 10000, 10.0
#: ... from which warm-started solves walk the neck in by at most this factor each.
WALK_FACTOR = 3.0


def necked_near_kissing(volume: float, excess_area: float, *, tol: float = 1e-6,
                        max_nodes: int = 40000, max_steps: int = 12) -> PhasePoint:
    """N at (V, Δ) for Δ below the σ = ½ kissing point Δ_L, from the asymptotics of
    Appendix C (module docstring).  Each step is one solve at fixed V and neck radius
    from the previous one; Δ is met to ``DELTA_TOL``.  Necks down to about 5e-7 (C0 = 1
    units) are reached: Δ_L − Δ = 1e-6 at V = 272, 2e-7 at V = 2723.

    Raises ParameterError where (V, Δ) is not below a kissing point, ConvergenceError
    where a solve fails or the secant method leaves the narrow-necked branch (the
    neck radius far from what (C.16) predicts).
    """
    volume = _check_volume(volume)
    kiss = kissing_point(volume, 1)
    if not 0.0 < excess_area < kiss.excess_area:
        raise ParameterError(f"excess area must lie in (0, {kiss.excess_area:.8g}), below "
                             f"the S+s kissing point of V = {volume:g}; got {excess_area}")
    outer = multiplet(volume, excess_area, 1)
    try:
        predicted = kissing_neck_radius(outer.sigma, outer.p)
    except ParameterError as e:
        raise ConvergenceError(f"no narrow neck predicted at V = {volume:g}, "
                               f"Delta = {excess_area:g}: {e}") from None
    if predicted > NARROW_NECK * outer.R2:
        raise ConvergenceError(f"at V = {volume:g}, Delta = {excess_area:g} (C.16) predicts "
                               f"a neck of {predicted:.3g}, not narrow against the small "
                               f"sphere (R = {outer.R2:.3g}): too far from the kissing point")

    def delta_at(log_a: float, guess: Guess) -> tuple[Shape, float]:
        shape = _at_neck(volume, float(np.exp(log_a)), guess, tol, max_nodes)
        return shape, from_shape("N", volume, shape).excess_area - excess_area

    x = float(np.log(predicted))
    shape = _start_near_kissing(volume, outer, predicted, tol, max_nodes)
    f = from_shape("N", volume, shape).excess_area - excess_area
    # Newton's first step from the law gap ∝ a ln(1/a): d gap / d ln a = gap (1 − 1/ln(1/a))
    gap = kiss.excess_area - (excess_area + f)
    x_new = x - f / (gap * (1.0 - 1.0 / abs(x)))
    for _ in range(max_steps):
        if abs(f) < DELTA_TOL:
            break
        if abs(x_new - np.log(predicted)) > np.log(4.0):
            raise ConvergenceError(f"the necked shape of V = {volume:g}, Delta = "
                                   f"{excess_area:g} left the narrow-necked branch: neck "
                                   f"{np.exp(x_new):.3g}, (C.16) predicts {predicted:.3g}")
        shape_new, f_new = delta_at(x_new, shape.state.warm)
        if f_new == f:
            break
        x, x_new, f, shape = x_new, x_new - f_new * (x_new - x) / (f_new - f), f_new, shape_new
    if abs(f) >= DELTA_TOL:
        raise ConvergenceError(f"no necked shape of V = {volume:g} at Delta = {excess_area:g}"
                               f" within {max_steps} steps (|Delta - target| = {abs(f):.2g})")
    return from_shape("N", volume, shape)


def _at_neck(volume: float, neck: float, guess: Guess, tol: float, max_nodes: int) -> Shape:
    """The N shape of V with neck radius ``neck`` (C0 = 1 units), solved from ``guess``."""
    return solve(SC_C0_UNITS, guess, branch="necked", junction="neck", tol=tol,
                 max_nodes=max_nodes, ensemble=Ensemble("neck_V", neck_radius=neck, volume=volume))


def _start_near_kissing(volume: float, outer, neck: float, tol: float, max_nodes: int) -> Shape:
    """The N shape of V with neck radius ``neck`` next to the kissing point: from the
    catenoid guess of (C.26) between the spheres of the multiplet ``outer``, or, where
    Newton does not converge from it (at V = 272 below a ≈ 5e-6), solved from that guess
    at a neck ``WIDER`` (then 100, …) times wider and walked in by warm-started solves,
    re-meshed for the neck, that shrink it by at most ``WALK_FACTOR`` each."""
    wide = neck
    while True:
        guess = catenoid_neck_guess((outer.R1, outer.R2), wide, outer.sigma + 0.5, outer.p,
                                    -2.0)
        try:
            shape = _at_neck(volume, wide, guess, tol, min(max_nodes, CATENOID_MAX_NODES))
            break
        except ConvergenceError:
            wide *= WIDER
            if wide > NARROW_NECK * outer.R2:
                raise
    steps = int(np.ceil(np.log(wide / neck) / np.log(WALK_FACTOR)))
    for a in np.geomspace(wide, neck, steps + 1)[1:]:
        shape = _at_neck(volume, float(a), prepared(shape.state.warm), tol, max_nodes)
    return shape


def necked_branch(volume: float, necks: Iterable[float], *, start: float = 0.07
                  ) -> list[PhasePoint]:
    """N: the budded branch at fixed V (section 3.4), in order along the branch.

    Where the necks of the whole window below the kissing point are narrow
    (:func:`narrow_window`: large V), the family is solved state by state next to the
    kissing point (:func:`necked_branch_near_kissing`).  Otherwise the pear of the state
    (V, Δ = ``start``) (:mod:`vesfem.solver.branches`) is followed in its neck radius
    through ``necks`` at fixed V (the ``neck_V`` ensemble), which passes the fold in Δ
    between pear and budded shapes; where that fails or does not close onto S+s
    (:func:`~vesfem.phases.fixed_volume.candidates.closes_onto`), the state-by-state route is used.
    Raises ConvergenceError when neither route gives a family that closes (volumes
    without an S+s point on σ = 1/2 have nothing to close onto).
    """
    volume = _check_volume(volume)
    if not kissing_point_exists(volume):
        return _necked_branch_from_pear(volume, necks, start)  # nothing to close onto
    kiss = kissing_point(volume, 1)
    if narrow_window(volume, start):
        points = necked_branch_near_kissing(volume, start)
    else:
        try:
            points = _necked_branch_from_pear(volume, necks, start)
            closes_onto(points, kiss)
            return points
        except BudgetExceeded:
            raise
        except ConvergenceError:
            points = necked_branch_near_kissing(volume, start)
    closes_onto(points, kiss)
    return points


def narrow_window(volume: float, start: float) -> bool:
    """Whether (C.16) predicts a narrow neck (``NARROW_NECK``) one window width below
    ``start``, the window being [``start``, Δ_L]: then the asymptotic start of
    :func:`necked_near_kissing` covers the N family wherever it can matter."""
    below = 2.0 * start - kissing_point(volume, 1).excess_area
    if below <= 0.0:
        return False
    outer = multiplet(volume, below, 1)
    try:
        return kissing_neck_radius(outer.sigma, outer.p) < NARROW_NECK * outer.R2
    except ParameterError:
        return False


def _necked_branch_from_pear(volume: float, necks: Iterable[float], start: float
                             ) -> list[PhasePoint]:
    guess = _c0_units_guess(Model("sc", *from_chapter3(volume, start)), "pear")
    shape = solve(SC_C0_UNITS, guess, branch="pear", junction="neck",
                  ensemble=_av(volume, start))
    family = follow_necks(shape, lambda a: Ensemble("neck_V", neck_radius=a, volume=volume),
                          necks)
    return [from_shape("N", volume, s) for s in family]


def necked_branch_near_kissing(volume: float, start: float, samples: int = 12
                               ) -> list[PhasePoint]:
    """N from Δ = ``start`` less 1.5 times the window [``start``, Δ_L] up to the σ = ½
    kissing point Δ_L, in order of Δ.

    Each state is solved on its own (:func:`necked_near_kissing`), at ``samples`` gaps
    Δ_L − Δ spaced geometrically down to the larger of ``NEAREST_GAP`` and 1 % of the
    window.  States at the wide end whose neck is not narrow enough for the asymptotic
    start are left out; a failure after the first solved state raises ConvergenceError.
    """
    kiss = kissing_point(volume, 1)
    window = kiss.excess_area - start
    gaps = np.geomspace(2.5 * window, max(NEAREST_GAP, 0.01 * window), samples)
    points: list[PhasePoint] = []
    for gap in gaps:
        try:
            points.append(necked_near_kissing(volume, kiss.excess_area - gap))
        except ConvergenceError:
            if points:
                raise
    if len(points) < 2:
        raise ConvergenceError(f"no necked shapes of V = {volume:g} next to the kissing "
                               f"point Delta = {kiss.excess_area:.6g}")
    return points


def kissing_point_exists(volume: float) -> bool:
    """Whether V has an S+s point on the σ = ½ line, where N closes."""
    return bool(multiplet_special_points(volume, 1)["sigma_half"])


def is_near_kissing(volume: float, excess_area: float) -> bool:
    """Whether Δ lies within ``NEAR_KISSING_FRACTION`` of the N window below Δ_L."""
    kiss = kissing_point(volume, 1)
    start = float(necking_boundary(radius_of_volume(volume)))
    gap = kiss.excess_area - excess_area
    return 0.0 < gap <= NEAR_KISSING_FRACTION * (kiss.excess_area - start)


def _necked_between(volume: float, excess_area: float, q0: PhasePoint, q1: PhasePoint
                    ) -> Shape | None:
    """The N shape of Δ = ``excess_area`` between the family neighbours q0, q1 (Brent's
    method on Δ(ln a) − Δ at fixed V), or None where the solves fail."""
    solved = {}

    def mismatch(log_a: float) -> float:
        if log_a in solved:
            return from_shape("N", volume, solved[log_a]).excess_area - excess_area
        warm = min((q0, q1), key=lambda q: abs(np.log(q.neck_radius) - log_a))
        shape = _at_neck(volume, float(np.exp(log_a)), warm.shape.state.warm, 1e-6, 20000)
        solved[log_a] = shape
        return from_shape("N", volume, shape).excess_area - excess_area

    lo, hi = np.log(q0.neck_radius), np.log(q1.neck_radius)
    try:
        if np.sign(mismatch(lo)) == np.sign(mismatch(hi)):
            return None   # the family does not pass this Δ between these members
        root = brentq(mismatch, lo, hi, xtol=1e-10)
    except BudgetExceeded:
        raise
    except ConvergenceError:
        return None
    return solved[root] if root in solved else solved[min(solved, key=lambda x: abs(x - root))]


def necked_shape(volume: float, excess_area: float, *, neck_guess: float | None = None,
                 family: list[PhasePoint] | None = None) -> Shape:
    """The necked (N) shape of the state (V, Δ), C0 = 1 units (section 3.4).

    Next to the kissing point (:func:`is_near_kissing`), without a ``family`` or a
    ``neck_guess``, the shape is solved directly (:func:`necked_near_kissing`); so is a
    Δ between the family's last member and the kissing point.  Otherwise, along the N
    family at fixed V (:func:`necked_branch`, or ``family`` if given), each pair
    of neighbours whose Δ brackets ``excess_area`` is refined by Brent's method on
    Δ(ln a) − Δ, each evaluation a solve at fixed V and neck radius a.  Where the
    branch folds there are two such shapes (a wide pear-like neck and a narrow bud):
    ``neck_guess`` (a neck radius, C0 = 1 units) picks the one with the closer neck, by
    default the lower energy.  Raises ConvergenceError when no necked shape exists there.
    """
    volume = _check_volume(volume)
    near = kissing_point_exists(volume) and is_near_kissing(volume, excess_area)
    if family is None and neck_guess is None and near:
        return necked_near_kissing(volume, excess_area).shape
    if family is None:
        start = float(necking_boundary(radius_of_volume(volume)))
        family = necked_branch(volume, np.geomspace(0.3, 1e-3, 15), start=start)
    family = [q for q in family if q.shape is not None and q.neck_radius]
    found = []
    for q0, q1 in pairwise(family):
        lo, hi = sorted((q0.excess_area, q1.excess_area))
        if lo <= excess_area <= hi:
            shape = _necked_between(volume, excess_area, q0, q1)
            if shape is not None:
                found.append(shape)
    beyond = [q.excess_area for q in family if q.excess_area >= excess_area]
    if not found and not beyond and kissing_point_exists(volume):
        # between the family's last member and the kissing point
        with suppress(ParameterError, ConvergenceError):
            found.append(necked_near_kissing(volume, excess_area).shape)
    if not found:
        span = [q.excess_area for q in family]
        where = f"; the necked family spans Δ in [{min(span):.5g}, {max(span):.5g}]" if span else ""
        raise ConvergenceError(f"no necked shape at V = {volume:g}, Δ = {excess_area:g}{where}")
    if neck_guess is None:
        return min(found, key=lambda s: s.energy)
    return min(found, key=lambda s: abs(np.log(s.neck_radius_c0 / neck_guess)))
