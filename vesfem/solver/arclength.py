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
  ½, 3/2) (e ≈ ½ κ Δs² on a branch of curvature κ), at most ``ds_max``.  Predictors
  are re-meshed by curvature when node counts pile up (continuation.remeshed).
* θ: by default chosen on the first secant so that both parts weigh equally,
  θ ‖Δu‖² = Δλ² (τ_λ = 1/√2 at the start), then kept for the whole path, so s is
  one consistent arclength.
* Folds: dλ/ds changes sign between consecutive points.  The fold is then the
  extremum of λ along the branch, found by successive parabolic interpolation in
  the chord coordinate σ = ⟨u − u_a, τ_ac⟩ between the points a, c around it, each
  evaluation a bordered solve on that hyperplane; λ(σ) = λ_f ∓ ½ κ (σ − σ_f)², so the
  parabola's vertex converges to the fold.
* Branch points: optionally the lowest FEM eigenvalue (:func:`vesfem.fem.stability.
  lowest_eigenvalue`) at every point; a sign change without a fold is a branch point.

Shapes are ordinary collocation Shapes (R_A = 1 numbers, a SolverState that warm-starts
:func:`vesfem.solver.collocation.solve` at their parameter value).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from types import SimpleNamespace

import numpy as np

from vesfem.core.budget import BudgetExceeded
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.state import NSTATE, Ensemble, Guess
from vesfem.solver.collocation import (
    DEFAULT_TOL,
    _BoundaryValueProblem,
    shape_from_solution,
    solve,
)
from vesfem.solver.continuation import remeshed

__all__ = ["Parameter", "PARAMETERS", "ArclengthCondition", "ArclengthPoint", "Fold",
           "BranchPoint", "ArclengthBranch", "arclength_path", "trace_branch",
           "find_branch_points"]


# ---------------------------------------------------------------------------
# the continuation parameter: λ → (model, ensemble)
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Parameter:
    """How λ enters a solve: ``get(model, ensemble)`` and ``put(model, ensemble, λ)``."""

    name: str
    get: Callable[[Model, Ensemble], float]
    put: Callable[[Model, Ensemble, float], tuple[Model, Ensemble]]


def _in_model(name: str) -> Parameter:
    return Parameter(name, lambda m, e: getattr(m, name),
                     lambda m, e, x: (replace(m, **{name: x}), e))


def _in_ensemble(name: str, to=float, back=float, label: str | None = None) -> Parameter:
    return Parameter(label or name, lambda m, e: to(getattr(e, name)),
                     lambda m, e, x: (m, replace(e, **{name: back(x)})))


#: The named parameters; adding one is one line λ → (model, ensemble).
PARAMETERS: dict[str, Parameter] = {
    "v": _in_model("v"),
    "c0": _in_model("c0"),
    "m": _in_model("m"),            # ΔA: the prescribed area difference M/R_A
    "m0": _in_model("m0"),          # ADE: the preferred area difference
    "alpha": _in_model("alpha"),
    "p": _in_ensemble("p"),                          # ensembles "sigma_p", "neck"
    "sigma_hat": _in_ensemble("sigma_hat"),          # ensemble "sigma_p"
    "neck_radius": _in_ensemble("neck_radius"),      # ensembles "neck", "neck_V"
    "ln_neck_radius": _in_ensemble("neck_radius", math.log, math.exp, "ln_neck_radius"),
    "volume": _in_ensemble("volume"),                # explicit volume target
}


class _Family:
    """The one-parameter family of collocation problems F(u; λ) = 0."""

    def __init__(self, model: Model, ensemble: Ensemble, parameter: Parameter,
                 symmetric: bool, junction):
        self.model, self.ensemble, self.parameter = model, ensemble, parameter
        self.symmetric, self.junction = symmetric, junction
        self._problems: dict[float, _BoundaryValueProblem] = {}

    def at(self, value: float) -> tuple[Model, Ensemble]:
        try:
            return self.parameter.put(self.model, self.ensemble, float(value))
        except (ParameterError, ValueError) as e:   # λ left the model's range
            raise ConvergenceError(f"{self.parameter.name} = {value:.6g} is outside the "
                                   f"model's range: {e}") from None

    def problem(self, value: float) -> _BoundaryValueProblem:
        prob = self._problems.get(value)
        if prob is None:
            if len(self._problems) > 16:
                self._problems.clear()
            prob = _BoundaryValueProblem(*self.at(value), self.symmetric, self.junction)
            self._problems[value] = prob
        return prob


# ---------------------------------------------------------------------------
# the θ-metric on (u, λ) and the arclength condition
# ---------------------------------------------------------------------------
def _on(g: Guess, x: np.ndarray) -> np.ndarray:
    """All rows of ``g`` on the mesh ``x`` (cubic interpolation)."""
    if g.x.size == x.size and np.array_equal(g.x, x):
        return g.y
    from scipy.interpolate import CubicSpline

    return CubicSpline(g.x, g.y, axis=1)(x)


def _combine(a: Guess, b: Guess, fa: float, fb: float, x: np.ndarray) -> Guess:
    """fa·a + fb·b on the mesh ``x`` (differences, tangents and predictors)."""
    lin = lambda u, v: fa * u + fb * v  # noqa: E731
    return Guess(x, fa * _on(a, x) + fb * _on(b, x),
                 tuple(lin(u, v) for u, v in zip(a.lengths, b.lengths, strict=True)),
                 lin(a.sigma_hat, b.sigma_hat), lin(a.p, b.p), lin(a.q, b.q))


class _Metric:
    """⟨(a, λa), (b, λb)⟩_θ = θ [∫₀¹ a_y·b_y dt + a_P·b_P] + λa λb over the collocated rows."""

    def __init__(self, rows: np.ndarray, pack: Callable[[Guess], np.ndarray], theta: float):
        self.rows, self.pack, self.theta = rows, pack, theta

    def function_part(self, a: Guess, b: Guess) -> float:
        from scipy.integrate import simpson

        f = np.sum(a.y[self.rows] * _on(b, a.x)[self.rows], axis=0)
        return float(simpson(f, x=a.x) + np.dot(self.pack(a), self.pack(b)))

    def dot(self, a: Guess, la: float, b: Guess, lb: float) -> float:
        return self.theta * self.function_part(a, b) + la * lb

    def norm(self, d: Guess, dl: float) -> float:
        return math.sqrt(max(self.dot(d, dl, d, dl), 0.0))

    def unit(self, d: Guess, dl: float) -> tuple[Guess, float, float]:
        """(d, dl) / ‖(d, dl)‖ and the norm."""
        n = self.norm(d, dl)
        return _combine(d, d, 1.0 / n, 0.0, d.x), dl / n, n


@dataclass(frozen=True)
class ArclengthCondition:
    """θ [∫₀¹ (y − y₀)·τ_y dt + (P − P₀)·τ_P] + (λ − λ₀) τ_λ = Δs for one step.

    ``base`` (u₀ at λ₀ = ``base_value``) and ``tangent`` (τ_u, τ_λ = ``tangent_value``) are
    Guesses on one mesh; ``rows`` the collocated rows, ``pack`` the unknown scalars.
    """

    base: Guess = field(repr=False)
    base_value: float
    tangent: Guess = field(repr=False)
    tangent_value: float
    theta: float
    rows: np.ndarray = field(repr=False)
    pack: Callable[[Guess], np.ndarray] = field(repr=False)

    def __post_init__(self):
        t = self.tangent
        if t.x.size != self.base.x.size or not np.array_equal(t.x, self.base.x):
            object.__setattr__(self, "tangent", _combine(t, t, 1.0, 0.0, self.base.x))

    def reference(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """y₀(x) and τ_y(x) on the collocated rows."""
        if not hasattr(self, "_spline"):
            from scipy.interpolate import CubicSpline

            both = np.vstack([self.base.y[self.rows], self.tangent.y[self.rows]])
            object.__setattr__(self, "_spline", CubicSpline(self.base.x, both, axis=1))
        ref = self._spline(x)
        return ref[: self.rows.size], ref[self.rows.size:]

    def scalar_part(self, params: np.ndarray, value: float) -> float:
        """θ (P − P₀)·τ_P + (λ − λ₀) τ_λ."""
        dp = np.asarray(params) - self.pack(self.base)
        return (self.theta * float(np.dot(dp, self.pack(self.tangent)))
                + (value - self.base_value) * self.tangent_value)

    def evaluate(self, guess: Guess, value: float) -> float:
        """The left-hand side for a solution, by its own quadrature (cubic interpolants
        on the solution's nodes and midpoints, Simpson's rule), independent of the
        collocated w row."""
        from scipy.integrate import simpson

        x = np.sort(np.concatenate([guess.x, 0.5 * (guess.x[1:] + guess.x[:-1])]))
        y0, tau = self.reference(x)
        f = np.sum((_on(guess, x)[self.rows] - y0) * tau, axis=0)
        return self.theta * float(simpson(f, x=x)) + self.scalar_part(self.pack(guess), value)


class _BorderedProblem:
    """F(u; λ) = 0 with the row w and the parameter λ appended and N(u, λ) = 0 closing it."""

    def __init__(self, family: _Family, cond: ArclengthCondition, ds: float):
        self.family, self.cond, self.ds = family, cond, ds
        self._ref: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def reference(self, x):
        key = x.tobytes()
        if key not in self._ref:
            if len(self._ref) > 8:
                self._ref.clear()
            self._ref[key] = self.cond.reference(x)
        return self._ref[key]

    def fun(self, x, y, params):
        out = np.empty_like(y)
        out[:-1] = self.family.problem(params[-1]).fun(x, y[:-1], params[:-1])
        y0, tau = self.reference(x)
        out[-1] = np.sum((y[:-1] - y0) * tau, axis=0)
        return out

    def bc(self, ya, yb, params):
        res = self.family.problem(params[-1]).bc(ya[:-1], yb[:-1], params[:-1])
        c = self.cond
        n = c.theta * yb[-1] + c.scalar_part(params[:-1], params[-1]) - self.ds
        return np.concatenate([res, [ya[-1], n]])


def _correct(family: _Family, cond: ArclengthCondition, ds: float, guess: Guess,
             value: float, opts: dict) -> tuple[Shape, float]:
    """The bordered collocation solve from the predictor (guess, value)."""
    from scipy.integrate import cumulative_trapezoid, solve_bvp

    bordered = _BorderedProblem(family, cond, ds)
    prob = family.problem(cond.base_value)
    y = prob.active(guess.y)
    y0, tau = bordered.reference(guess.x)
    w = cumulative_trapezoid(np.sum((y - y0) * tau, axis=0), guess.x, initial=0.0)
    sol = solve_bvp(bordered.fun, bordered.bc, guess.x, np.vstack([y, w]),
                    p=np.append(prob.pack(guess), value), tol=opts["tol"],
                    max_nodes=opts["max_nodes"])
    if sol.status != 0:
        raise ConvergenceError(f"bordered solve did not converge: {sol.message}")
    value = float(sol.p[-1])
    core = SimpleNamespace(x=sol.x, y=sol.y[:-1], p=sol.p[:-1],
                           rms_residuals=sol.rms_residuals)
    shape = shape_from_solution(family.at(value)[0], family.problem(value), core,
                                branch=opts["branch"], tol=opts["tol"],
                                hamiltonian_tol=opts["hamiltonian_tol"])
    return shape, value


# ---------------------------------------------------------------------------
# records
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Fold:
    """A fold (turning point) of a branch: λ is extremal, dλ/ds = 0.

    ``value`` is λ at the fold, ``shape`` the solved shape there, ``index`` the path
    point nearest to it, ``kind`` ``"max"`` or ``"min"`` of λ, ``s`` its arclength
    (interpolated along the chord), ``accuracy`` the last change of the parabolic
    estimate of λ (an error bound in λ) and ``evaluations`` the bordered solves spent.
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
                   stability: bool = False, parity: int | None = None,
                   max_turn: float = 0.6, target: float = 0.05, on_failure: str = "raise",
                   solve_kwargs: dict | None = None) -> Iterator[ArclengthPoint]:
    """Yield points (shape, λ, s, dλ/ds) of the branch through ``start`` by pseudo-arclength.

    ``model`` (solver units, as for :func:`~vesfem.solver.continuation.follow`) and
    ``ensemble`` (default: the start's) give λ₀ = λ(model, ensemble) through
    ``parameter`` (a name of :data:`PARAMETERS` or a :class:`Parameter`).  The first
    tangent is the secant from ``previous`` (a converged shape just before ``start`` and
    its λ) or from one natural step of ``ds`` in λ in the sense of ``direction``.  The start is
    yielded first (s = 0).  The path ends after ``max_points`` points, when λ leaves
    ``bounds``, or when Δs falls below ``ds_min`` (default ds/64): then it raises
    ConvergenceError (``on_failure="raise"``) or ends (``"stop"``).  Folds are located to
    ``fold_tol`` in λ and attached to the point after them; ``stability`` evaluates
    :func:`vesfem.fem.stability.lowest_eigenvalue` (``parity``) at every point.
    """
    par = _parameter(parameter)
    ensemble = start.state.ensemble if ensemble is None else ensemble
    family = _Family(model, ensemble, par, start.state.warm.symmetric, start.state.junction)
    value0 = float(par.get(model, ensemble))
    opts = dict(branch=start.branch, tol=DEFAULT_TOL, max_nodes=max(5000, 4 * start.nodes),
                hamiltonian_tol=None)
    opts.update(solve_kwargs or {})
    ds_min = ds / 64.0 if ds_min is None else ds_min
    ds_max = 10.0 * ds if ds_max is None else ds_max
    prob = family.problem(value0)
    rows = np.concatenate([k * NSTATE + np.array(prob.rows) for k in range(prob.nseg)])
    start_nodes = start.state.warm.x.size
    eigen = _eigenvalue(stability, parity)
    fail = _failure(on_failure, par.name)

    points = [ArclengthPoint(start, value0, 0.0, None, 0.0, 0, eigenvalue=eigen(start))]
    yield points[0]
    if previous is not None:
        before, after = (previous[0], float(previous[1])), (start, value0)
    else:
        first = _natural_step(family, start, value0, direction * ds, ds_min, opts)
        if first is None:
            fail(f"no first step in {par.name} from {value0:.6g} converged")
            return
        before, after = (start, value0), first
    d = _combine(after[0].state.warm, before[0].state.warm, 1.0, -1.0, after[0].state.warm.x)
    dl = after[1] - before[1]
    if theta is None:
        f = _Metric(rows, prob.pack, 1.0).function_part(d, d)
        theta = dl * dl / f if dl != 0.0 and f > 0.0 else 1.0
    metric = _Metric(rows, prob.pack, theta)
    tau, tau_l, norm = metric.unit(d, dl)
    if previous is None:
        cond = ArclengthCondition(start.state.warm, value0, tau, tau_l, theta, rows, prob.pack)
        points.append(ArclengthPoint(first[0], first[1], norm, tau_l, norm, 1, cond,
                                     eigenvalue=eigen(first[0])))
        yield points[-1]
    last, last_value, s, h = after[0].state.warm, after[1], points[-1].s, ds
    while len(points) < max_points:
        cond = ArclengthCondition(last, last_value, tau, tau_l, theta, rows, prob.pack)
        pred = remeshed(_combine(last, tau, 1.0, h, last.x), start_nodes)
        try:
            shape, value = _correct(family, cond, h, pred, last_value + h * tau_l, opts)
            warm = shape.state.warm
            new, new_l, _ = metric.unit(_combine(warm, last, 1.0, -1.0, warm.x),
                                        value - last_value)
            turn = metric.dot(new, new_l, tau, tau_l)
            if turn < math.cos(max_turn):
                raise ConvergenceError(f"the step turned by {math.acos(max(turn, -1)):.2f} rad")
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
        error = metric.norm(_combine(warm, pred, 1.0, -1.0, warm.x),
                            value - last_value - h * tau_l)
        s += h
        point = ArclengthPoint(shape, value, s, new_l, h, len(points), cond,
                               eigenvalue=eigen(shape))
        if locate_folds and len(points) >= 2:
            a, b = points[-2], points[-1]
            if (b.value - a.value) * (value - b.value) < 0.0:
                point = replace(point, fold=_locate_fold(family, metric, rows, prob.pack,
                                                         (a, b, point), fold_tol, opts))
        if bounds is not None and not bounds[0] <= value <= bounds[1]:
            return
        points.append(point)
        yield point
        last, last_value, tau, tau_l = warm, value, new, new_l
        h = min(ds_max, h * min(1.5, max(0.5, target * h / max(error, 1e-300))))


def _natural_step(family, start, value0, step, ds_min, opts):
    """The first point by one natural-parameter solve at λ₀ + step (halved on failure);
    None when none converges."""
    while abs(step) >= ds_min:
        model, ens = family.at(value0 + step)
        try:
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


def _eigenvalue(stability: bool, parity: int | None):
    if not stability:
        return lambda shape: None
    from vesfem.fem.stability import lowest_eigenvalue

    return lambda shape: lowest_eigenvalue(shape, parity=parity)


def _locate_fold(family: _Family, metric: _Metric, rows, pack, triple, tol: float,
                 opts: dict, max_evaluations: int = 16) -> Fold:
    """The extremum of λ between points a and c (b is the extremal point of the three).

    The branch is parametrised by σ = ⟨u − u_a, τ_ac⟩_θ with τ_ac the unit chord from
    a to c; λ(σ) is maximised (or minimised) by successive parabolic interpolation,
    each evaluation a bordered solve on the hyperplane σ = const, until the parabola's
    vertex and the best solved point agree to ``tol`` in λ.
    """
    a, b, c = triple
    ga, gb, gc = (p.shape.state.warm for p in triple)
    chord, chord_l, _ = metric.unit(_combine(gc, ga, 1.0, -1.0, ga.x), c.value - a.value)
    cond = ArclengthCondition(ga, a.value, chord, chord_l, metric.theta, rows, pack)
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
        if evaluations and gap < tol:
            break
        if evaluations >= max_evaluations:
            raise ConvergenceError(f"the fold in {family.parameter.name} near "
                                   f"{b.value:.8g} was not located to {tol:g} in "
                                   f"{evaluations} solves (last change {gap:.2e})")
        k = max(1, min(np.searchsorted([q[0] for q in pts], vertex), len(pts) - 1))
        (sl, ll, shl), (sh, lh, shh) = pts[k - 1], pts[k]
        t = (vertex - sl) / (sh - sl) if sh > sl else 0.0
        wl, wh = shl.state.warm, shh.state.warm
        guess = _combine(wl, wh, 1.0 - t, t, wl.x)
        shape, value = _correct(family, cond, vertex, guess, (1.0 - t) * ll + t * lh, opts)
        evaluations += 1
        pts.append((vertex, value, shape))
    sigma, value, shape = pts[i]
    span = pts[-1][0] if pts[-1][0] > 0 else 1.0
    s = a.s + sigma / max(span, 1e-300) * (c.s - a.s)
    return Fold(family.parameter.name, float(value), shape, b.index,
                "max" if sign > 0 else "min", float(s), float(gap), evaluations)


# ---------------------------------------------------------------------------
# collecting a path
# ---------------------------------------------------------------------------
def find_branch_points(points: list[ArclengthPoint], folds: list[Fold]) -> list[BranchPoint]:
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
        out.append(BranchPoint(points[0].fold.parameter if points[0].fold else "",
                               p.value + t * (q.value - p.value), p.s + t * (q.s - p.s), k,
                               (p.eigenvalue, q.eigenvalue)))
    return out


def trace_branch(start: Shape, model: Model, parameter: str | Parameter,
                 **kw) -> ArclengthBranch:
    """Collect :func:`arclength_path` into an :class:`ArclengthBranch` (points, folds
    and, when ``stability=True``, branch points)."""
    name = _parameter(parameter).name
    points = list(arclength_path(start, model, parameter, **kw))
    folds = [p.fold for p in points if p.fold is not None]
    bps = [replace(b, parameter=name) for b in find_branch_points(points, folds)]
    return ArclengthBranch(name, points, folds, bps)
