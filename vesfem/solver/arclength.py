"""Pseudo-arclength continuation of a branch through folds, with fold location.

Natural continuation (:mod:`vesfem.solver.continuation`) solves F(u; λ) = 0 at
prescribed λ and stalls where the branch turns back (a fold, dλ/ds = 0), because
F_u is singular there.  Here λ is an unknown of the collocation system and one
more equation closes it (Keller's pseudo-arclength condition)::

    N(u, λ) = θ [⟨y − y₀, τ_y⟩ + (P − P₀)·τ_P] + (λ − λ₀) τ_λ − Δs = 0,
    ⟨f, g⟩ = ∫₀¹ Σ_rows f(t)·g(t) dt,

with u = (y(t), P): the collocated state rows y of every segment on t ∈ [0, 1] and
the unknown scalars P (segment lengths, σ̂, p, q) of :mod:`vesfem.solver.collocation`;
(u₀, λ₀) is the last converged point and (τ_u, τ_λ) the unit tangent,
θ ‖τ_u‖² + τ_λ² = 1.  The function part of the inner product is carried by one
extra state row, w' = (y − y₀(t))·τ_y(t) with w(0) = 0 (y₀, τ_y cubic interpolants
of the previous solution and tangent), so N uses w(1), and λ is appended to the
solve_bvp parameters: one row and one parameter more, two boundary conditions more.

* Predictor: u₀ + Δs τ with τ the unit secant of the last two points (oriented by
  construction: ⟨τ_new, τ_old⟩ = Δs/‖u − u₀‖ > 0; a step that turns by more than
  ``max_turn`` is refused as a branch jump).  Corrector: the bordered collocation solve.
* Step control: Δs is halved on failure (stop or ConvergenceError below ``ds_min``)
  and otherwise rescaled by the predictor error e = ‖u − u_pred‖, Δs ← Δs · clip(ε Δs/e,
  ½, 3/2) (e ≈ ½ κ Δs² on a branch of curvature κ), at most ``ds_max``.  With
  ``max_step_turn`` a step over which the branch turned by more than that (κ Δs ≈ 2e/Δs)
  is retaken at half the length: its secant, the next predictor's tangent, would be far
  from the branch's (the SC prolate at c0 = 2 turns sharply near v = 0.698, and after a
  long step there every shorter one was refused as a jump).  Predictors
  are re-meshed by curvature when node counts pile up (continuation.remeshed).
* θ: by default chosen on the first secant so that both parts weigh equally,
  θ ‖Δu‖² = Δλ² (τ_λ = 1/√2 at the start), then kept for the whole path, so s is
  one consistent arclength.
* Folds: dλ/ds changes sign between consecutive points.  The fold is then the
  extremum of λ along the branch, found by successive parabolic interpolation in
  the chord coordinate σ = ⟨u − u_a, τ_ac⟩ between the points a, c around it, each
  evaluation a bordered solve on that hyperplane; λ(σ) = λ_f ∓ ½ κ (σ − σ_f)², so the
  parabola's vertex converges to the fold.
* Branch points: optionally a lowest eigenvalue at every point, from a function the
  caller passes (e.g. :func:`vesfem.fem.stability.lowest_eigenvalue`, which sits a layer
  above the solver); a sign change without a fold is a branch point.

Shapes are ordinary collocation Shapes (R_A = 1 numbers, a SolverState that warm-starts
:func:`vesfem.solver.collocation.solve` at their parameter value).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from vesfem.core.budget import BudgetExceeded
from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.state import NSTATE, Ensemble, combine
from vesfem.solver.bordered import (
    PARAMETERS,
    ArclengthCondition,
    Family,
    Metric,
    Parameter,
    correct,
)
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import remeshed

__all__ = ["Parameter", "PARAMETERS", "ArclengthCondition", "ArclengthPoint", "Fold",
           "BranchPoint", "ArclengthBranch", "arclength_path", "trace_branch",
           "find_branch_points"]


# ---------------------------------------------------------------------------
# records
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Fold:
    """A fold (turning point) of a branch: λ is extremal, dλ/ds = 0.

    ``value`` is λ at the fold, ``shape`` the solved shape there, ``index`` the path
    point nearest to it, ``kind`` ``"max"`` or ``"min"`` of λ, ``s`` its arclength
    (interpolated along the chord), ``accuracy`` |λ_vertex − λ| between the final
    parabola's vertex and the best solved point (the error estimate in λ) and
    ``evaluations`` the bordered solves spent on locating it.
    """

    parameter: str
    value: float
    shape: Shape = field(repr=False)
    index: int
    kind: str
    s: float
    accuracy: float
    evaluations: int


@dataclass(frozen=True)
class BranchPoint:
    """A sign change of the lowest FEM eigenvalue between points ``index`` and
    ``index + 1`` without a fold: where another branch crosses.  ``value`` and ``s``
    interpolate the eigenvalue's zero linearly."""

    parameter: str
    value: float
    s: float
    index: int
    eigenvalues: tuple[float, float]


@dataclass(frozen=True)
class ArclengthPoint:
    """One point of a path: the shape at λ = ``value`` and arclength ``s``.

    ``slope`` is dλ/ds, the λ-component of the unit secant that ends at the point (the
    next predictor's tangent; None at the start), ``step`` the Δs that reached it and
    ``condition`` the arclength condition it satisfies (None at the start).  ``fold``
    is a fold located between the point before last and this one, ``eigenvalue`` the
    lowest FEM eigenvalue when the path evaluates stability.
    """

    shape: Shape = field(repr=False)
    value: float
    s: float
    slope: float | None
    step: float
    index: int
    condition: ArclengthCondition | None = field(default=None, repr=False)
    fold: Fold | None = None
    eigenvalue: float | None = None


@dataclass
class ArclengthBranch:
    """The points of a path with the folds and branch points found on it."""

    parameter: str
    points: list[ArclengthPoint]
    folds: list[Fold]
    branch_points: list[BranchPoint]

    @property
    def values(self) -> np.ndarray:
        return np.array([p.value for p in self.points])

    @property
    def s(self) -> np.ndarray:
        return np.array([p.s for p in self.points])

    @property
    def shapes(self) -> list[Shape]:
        return [p.shape for p in self.points]


# ---------------------------------------------------------------------------
# the path
# ---------------------------------------------------------------------------
def _parameter(parameter: str | Parameter) -> Parameter:
    if isinstance(parameter, Parameter):
        return parameter
    if parameter not in PARAMETERS:
        raise ParameterError(f"parameter must be one of {', '.join(PARAMETERS)} or a "
                             f"Parameter, got {parameter!r}")
    return PARAMETERS[parameter]


def arclength_path(start: Shape, model: Model, parameter: str | Parameter, *,
                   ds: float = 0.05, max_points: int = 50, direction: int = 1,
                   ensemble: Ensemble | None = None,
                   previous: tuple[Shape, float] | None = None,
                   ds_min: float | None = None, ds_max: float | None = None,
                   theta: float | None = None, bounds: tuple[float, float] | None = None,
                   locate_folds: bool = True, fold_tol: float = 1e-8,
                   stability: Callable[[Shape], float] | None = None,
                   max_turn: float = 0.6, max_step_turn: float | None = None,
                   target: float = 0.1, on_failure: str = "raise",
                   solve_kwargs: dict | None = None) -> Iterator[ArclengthPoint]:
    """Yield points (shape, λ, s, dλ/ds) of the branch through ``start`` by pseudo-arclength.

    ``model`` (solver units, as for :func:`~vesfem.solver.continuation.follow`) and
    ``ensemble`` (default: the start's) give λ₀ through ``parameter`` (a name of
    :data:`PARAMETERS` or a :class:`Parameter`).  The first tangent is the secant from
    ``previous`` (a converged shape just before ``start``, and its λ) or from one natural
    step of ``ds`` in λ, in the sense of ``direction``.  The start is yielded first (s = 0).
    The path ends after ``max_points`` points or when λ leaves ``bounds``; when Δs falls
    below ``ds_min`` (default ds/64; ``ds_min = ds_max`` fixes the step) it raises
    ConvergenceError (``on_failure="raise"``) or ends (``"stop"``).  Folds are located to
    ``fold_tol`` in λ (a failure raises ConvergenceError) and attached to the point after
    them; ``stability`` (shape → lowest eigenvalue, such as
    ``functools.partial(vesfem.fem.stability.lowest_eigenvalue, parity=-1)``) is
    evaluated at every point.  ``max_turn`` bounds the angle between consecutive secants
    (a larger turn is a jump), ``max_step_turn`` the branch's turn over one step (the
    module's docstring).
    """
    par = _parameter(parameter)
    ensemble = start.state.ensemble if ensemble is None else ensemble
    try:
        value0 = float(par.get(model, ensemble))
    except (TypeError, ValueError):
        raise ParameterError(f"{par.name} is not a given parameter of this model and "
                             f"{ensemble.kind!r} ensemble") from None
    family = Family(model, ensemble, par, start.state.warm.symmetric, start.state.junction)
    opts = dict(branch=start.branch, tol=DEFAULT_TOL, max_nodes=max(5000, 4 * start.nodes),
                hamiltonian_tol=None)
    opts.update(solve_kwargs or {})
    ds_min = ds / 64.0 if ds_min is None else ds_min
    ds_max = 10.0 * ds if ds_max is None else ds_max
    prob = family.problem(value0)
    rows = np.concatenate([k * NSTATE + np.array(prob.rows) for k in range(prob.nseg)])
    eigen = stability if stability is not None else (lambda shape: None)
    fail = _failure(on_failure, par.name)

    recent = [ArclengthPoint(start, value0, 0.0, None, 0.0, 0, eigenvalue=eigen(start))]
    yield recent[0]
    if previous is None:
        first = _natural_step(family, start, value0, direction * ds, ds_min, opts)
        if first is None:
            fail(f"no first step in {par.name} from {value0:.6g} converged")
            return
        before, after = (start, value0), first
    else:
        before, after = (previous[0], float(previous[1])), (start, value0)
    last, last_value = after[0].state.warm, after[1]
    d, dl = combine(last, before[0].state.warm, 1.0, -1.0, last.x), last_value - before[1]
    if theta is None:   # both parts weigh equally on the first secant
        f = Metric(rows, prob.pack, 1.0).function_part(d, d)
        theta = dl * dl / f if dl != 0.0 and f > 0.0 else 1.0
    metric = Metric(rows, prob.pack, theta)
    tau, tau_l, norm = metric.unit(d, dl)
    if previous is None:
        cond = ArclengthCondition(start.state.warm, value0, tau, tau_l, theta, rows, prob.pack,
                                  prob.scale)
        recent.append(ArclengthPoint(after[0], last_value, norm, tau_l, norm, 1, cond,
                                     eigenvalue=eigen(after[0])))
        yield recent[-1]
    s, h, count = recent[-1].s, ds, len(recent)
    while count < max_points:
        cond = ArclengthCondition(last, last_value, tau, tau_l, theta, rows, prob.pack,
                                  prob.scale)
        pred = remeshed(combine(last, tau, 1.0, h, last.x), start.state.warm.x.size)
        try:
            shape, value = correct(family, cond, h, pred, last_value + h * tau_l, opts)
            warm = shape.state.warm
            new, new_l, _ = metric.unit(combine(warm, last, 1.0, -1.0, warm.x),
                                        value - last_value)
            turn = metric.dot(new, new_l, tau, tau_l)   # > 0 along the secants
            if turn < math.cos(max_turn):
                raise ConvergenceError(f"the step turned by {math.acos(max(turn, -1)):.2f} "
                                       "rad (a jump to another branch?)")
        except BudgetExceeded as e:
            raise BudgetExceeded(f"{e}: pseudo-arclength continuation in {par.name} reached "
                                 f"s = {s:.6g}, {par.name} = {last_value:.6g}") from None
        except ConvergenceError as e:
            h /= 2.0
            if h < ds_min:
                fail(f"the step fell below ds_min = {ds_min:g} at s = {s:.6g}, "
                     f"{par.name} = {last_value:.6g} ({e})")
                return
            continue
        if bounds is not None and not bounds[0] <= value <= bounds[1]:
            return
        # predictor error e ≈ ½ κ h²: aim at e = target·h, within a factor 1.5 per step
        error = metric.norm(combine(warm, pred, 1.0, -1.0, warm.x),
                            value - last_value - h * tau_l)
        if max_step_turn is not None and 2.0 * error > max_step_turn * h and h >= 2.0 * ds_min:
            h /= 2.0   # the branch turned by κh ≈ 2e/h over the step: its secant is no tangent
            continue
        s += h
        point = ArclengthPoint(shape, value, s, new_l, h, count, cond, eigenvalue=eigen(shape))
        a, b = ([None] + recent)[-2:]
        if locate_folds and a is not None and (b.value - a.value) * (value - b.value) < 0.0:
            point = replace(point, fold=_locate_fold(family, metric, rows, prob,
                                                     (a, b, point), fold_tol, opts))
        recent, count = [b, point], count + 1
        yield point
        last, last_value, tau, tau_l = warm, value, new, new_l
        h = min(ds_max, max(ds_min, h * min(1.5, max(0.5, target * h / max(error, 1e-300)))))


def _natural_step(family, start, value0, step, ds_min, opts):
    """The first point by one natural-parameter solve at λ₀ + step (halved on failure);
    None when none converges."""
    while abs(step) >= ds_min:
        try:
            model, ens = family.at(value0 + step)
            shape = solve(model, start.state.warm, branch=opts["branch"], ensemble=ens,
                          junction=family.junction, tol=opts["tol"],
                          max_nodes=opts["max_nodes"], hamiltonian_tol=opts["hamiltonian_tol"])
            return shape, value0 + step
        except BudgetExceeded:
            raise
        except ConvergenceError:
            step /= 2.0
    return None


def _failure(on_failure: str, name: str):
    if on_failure not in ("raise", "stop"):
        raise ParameterError(f"on_failure must be 'raise' or 'stop', got {on_failure!r}")

    def fail(message: str) -> None:
        if on_failure == "raise":
            raise ConvergenceError(f"pseudo-arclength continuation in {name} stalled: "
                                   f"{message}")
    return fail


def _locate_fold(family: Family, metric: Metric, rows, prob, triple, tol: float,
                 opts: dict, max_evaluations: int = 16) -> Fold:
    """The extremum of λ between points a and c (b is the extremal point of the three).

    The branch is parametrised by σ = ⟨u − u_a, τ_ac⟩_θ with τ_ac the unit chord from
    a to c; λ(σ) is maximised (or minimised) by successive parabolic interpolation,
    each evaluation a bordered solve on the hyperplane σ = const, until the parabola's
    vertex and the best solved point agree to ``tol`` in λ.
    """
    a, b, c = triple
    ga, gb, gc = (p.shape.state.warm for p in triple)
    chord, chord_l, _ = metric.unit(combine(gc, ga, 1.0, -1.0, ga.x), c.value - a.value)
    cond = ArclengthCondition(ga, a.value, chord, chord_l, metric.theta, rows, prob.pack,
                              prob.scale)
    sign = 1.0 if b.value > a.value else -1.0
    pts = [(0.0, a.value, a.shape), (cond.evaluate(gb, b.value), b.value, b.shape),
           (cond.evaluate(gc, c.value), c.value, c.shape)]
    evaluations, gap = 0, math.inf
    while True:
        pts.sort(key=lambda q: q[0])
        i = max(range(len(pts)), key=lambda k: sign * pts[k][1])
        j = min(max(i - 1, 0), len(pts) - 3)
        (s0, l0, _), (s1, l1, _), (s2, l2, _) = pts[j:j + 3]
        d01, d12 = (l1 - l0) / (s1 - s0), (l2 - l1) / (s2 - s1)
        curv = (d12 - d01) / (s2 - s0)
        if sign * curv < 0.0:
            vertex = 0.5 * (s0 + s1) - 0.5 * d01 / curv
            f_vertex = l1 + d12 * (vertex - s1) + curv * (vertex - s1) * (vertex - s2)
        else:   # not concave (round-off): bisect the larger side of the best point
            wide = (s0, s1) if s1 - s0 > s2 - s1 else (s1, s2)
            vertex, f_vertex = 0.5 * sum(wide), pts[i][1]
        vertex = min(max(vertex, s0), s2)
        gap = abs(f_vertex - pts[i][1])
        if evaluations and (gap < tol or min(abs(vertex - q[0]) for q in pts)
                            < 1e-12 * (s2 - s0)):
            break
        if evaluations >= max_evaluations:
            raise ConvergenceError(f"the fold in {family.parameter.name} near "
                                   f"{b.value:.8g} was not located to {tol:g} in "
                                   f"{evaluations} solves (last change {gap:.2e})")
        k = max(1, min(np.searchsorted([q[0] for q in pts], vertex), len(pts) - 1))
        (sl, ll, shl), (sh, lh, shh) = pts[k - 1], pts[k]
        t = (vertex - sl) / (sh - sl) if sh > sl else 0.0
        wl, wh = shl.state.warm, shh.state.warm
        guess = combine(wl, wh, 1.0 - t, t, wl.x)
        shape, value = correct(family, cond, vertex, guess, (1.0 - t) * ll + t * lh, opts)
        evaluations += 1
        pts.append((vertex, value, shape))
    sigma, value, shape = pts[i]
    s = a.s + sigma / max(max(q[0] for q in pts), 1e-300) * (c.s - a.s)
    return Fold(family.parameter.name, float(value), shape, b.index,
                "max" if sign > 0 else "min", float(s), float(gap), evaluations)


# ---------------------------------------------------------------------------
# collecting a path
# ---------------------------------------------------------------------------
def find_branch_points(points: list[ArclengthPoint], folds: list[Fold],
                       parameter: str = "") -> list[BranchPoint]:
    """Sign changes of the points' eigenvalues not explained by a fold.

    A fold is itself a change of stability (the lowest eigenvalue of the constrained
    second variation vanishes there), so a sign change next to a located fold (its
    index is one of the pair's) is not a branch point.
    """
    near_fold = {f.index for f in folds} | {f.index - 1 for f in folds}
    out = []
    for k in range(len(points) - 1):
        p, q = points[k], points[k + 1]
        if p.eigenvalue is None or q.eigenvalue is None or p.eigenvalue * q.eigenvalue > 0:
            continue
        if k in near_fold:
            continue
        t = p.eigenvalue / (p.eigenvalue - q.eigenvalue)
        out.append(BranchPoint(parameter, p.value + t * (q.value - p.value),
                               p.s + t * (q.s - p.s), k, (p.eigenvalue, q.eigenvalue)))
    return out


def trace_branch(start: Shape, model: Model, parameter: str | Parameter,
                 **kw) -> ArclengthBranch:
    """Collect :func:`arclength_path` into an :class:`ArclengthBranch` (points, folds
    and, when ``stability`` is given, branch points)."""
    name = _parameter(parameter).name
    points = list(arclength_path(start, model, parameter, **kw))
    folds = [p.fold for p in points if p.fold is not None]
    return ArclengthBranch(name, points, folds, find_branch_points(points, folds, name))
