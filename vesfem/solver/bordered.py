"""The collocation system bordered by a pseudo-arclength condition (the corrector of
:mod:`vesfem.solver.arclength`).

A one-parameter family F(u; λ) = 0 of collocation problems
(:class:`~vesfem.solver.collocation._BoundaryValueProblem`, one per λ through a
:class:`Parameter` λ → (model, ensemble)) is solved with λ as an unknown, closed by

    N(u, λ) = θ [⟨y − y₀, τ_y⟩ + (P − P₀)·τ_P] + (λ − λ₀) τ_λ − Δs = 0,
    ⟨f, g⟩ = ∫₀¹ Σ_rows f(t)·g(t) dt,

u = (y(t), P): the collocated rows y of every segment on t ∈ [0, 1] and the unknown
scalars P (segment lengths, σ̂, p, q).  The function part is one extra state row,
w' = (y − y₀(t))·τ_y(t), w(0) = 0, with y₀, τ_y cubic interpolants of the previous
solution and of the tangent, so N reads w(1); λ is appended to solve_bvp's
parameters.  One row and one parameter more, two boundary conditions more (w(0) = 0
and N = 0).  The solution goes through the same checks as an ordinary solve
(:func:`~vesfem.solver.collocation.shape_from_solution`).  The Jacobians are the
problem's analytic ones bordered by τ_y, θ τ_P and τ_λ; only the λ column is a forward
difference (λ may move a target or a fixed multiplier).
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from types import SimpleNamespace

import numpy as np

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.state import Ensemble, Guess, combine
from vesfem.solver.collocation import (
    _BoundaryValueProblem,
    length_scale_of,
    shape_from_solution,
)
from vesfem.solver.mesh_adaptation import collocate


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


class Family:
    """The one-parameter family of collocation problems F(u; λ) = 0 (one per λ, cached)."""

    def __init__(self, model: Model, ensemble: Ensemble, parameter: Parameter,
                 symmetric: bool, junction):
        self.model, self.ensemble, self.parameter = model, ensemble, parameter
        self.symmetric, self.junction = symmetric, junction
        # one scaling of the collocated rows for every λ (the bordered rows mix them)
        self.length_scale = length_scale_of(model, ensemble)
        self._problems: dict[float, _BoundaryValueProblem] = {}

    def at(self, value: float) -> tuple[Model, Ensemble]:
        try:
            return self.parameter.put(self.model, self.ensemble, float(value))
        except ParameterError as e:   # λ left the model's range
            raise ConvergenceError(f"{self.parameter.name} = {value:.6g} is outside the "
                                   f"model's range: {e}") from None

    def problem(self, value: float) -> _BoundaryValueProblem:
        prob = self._problems.get(value)
        if prob is None:
            if len(self._problems) > 16:
                self._problems.clear()
            prob = _BoundaryValueProblem(*self.at(value), self.symmetric, self.junction,
                                         self.length_scale)
            self._problems[value] = prob
        return prob


# ---------------------------------------------------------------------------
# the θ-metric on (u, λ) and the arclength condition
# ---------------------------------------------------------------------------
class Metric:
    """⟨(a, λa), (b, λb)⟩_θ = θ [∫₀¹ a_y·b_y dt + a_P·b_P] + λa λb over the collocated rows."""

    def __init__(self, rows: np.ndarray, pack: Callable[[Guess], np.ndarray], theta: float):
        self.rows, self.pack, self.theta = rows, pack, theta

    def function_part(self, a: Guess, b: Guess) -> float:
        from scipy.integrate import simpson

        f = np.sum(a.y[self.rows] * b.rows_on(a.x)[self.rows], axis=0)
        return float(simpson(f, x=a.x) + np.dot(self.pack(a), self.pack(b)))

    def dot(self, a: Guess, la: float, b: Guess, lb: float) -> float:
        return self.theta * self.function_part(a, b) + la * lb

    def norm(self, d: Guess, dl: float) -> float:
        return math.sqrt(max(self.dot(d, dl, d, dl), 0.0))

    def unit(self, d: Guess, dl: float) -> tuple[Guess, float, float]:
        """(d, dl) / ‖(d, dl)‖ and the norm."""
        n = self.norm(d, dl)
        return combine(d, d, 1.0 / n, 0.0, d.x), dl / n, n


@dataclass(frozen=True)
class ArclengthCondition:
    """θ [∫₀¹ (y − y₀)·τ_y dt + (P − P₀)·τ_P] + (λ − λ₀) τ_λ = Δs for one step.

    ``base`` (u₀ at λ₀ = ``base_value``) and ``tangent`` (τ_u, τ_λ = ``tangent_value``) are
    Guesses on one mesh; ``rows`` the collocated rows, ``pack`` the unknown scalars,
    ``scale`` the factors of the collocated rows (``_BoundaryValueProblem.scale``): the
    solve sees y·scale, so :meth:`reference` gives y₀·scale and τ_y/scale.
    """

    base: Guess = field(repr=False)
    base_value: float
    tangent: Guess = field(repr=False)
    tangent_value: float
    theta: float
    rows: np.ndarray = field(repr=False)
    pack: Callable[[Guess], np.ndarray] = field(repr=False)
    scale: np.ndarray = field(repr=False)

    def __post_init__(self):
        t = self.tangent
        if t.x.size != self.base.x.size or not np.array_equal(t.x, self.base.x):
            object.__setattr__(self, "tangent", combine(t, t, 1.0, 0.0, self.base.x))

    def reference(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """y₀(x) and τ_y(x) on the collocated (scaled) rows."""
        if not hasattr(self, "_spline"):
            from scipy.interpolate import CubicSpline

            scale = self.scale[:, None]
            both = np.vstack([self.base.y[self.rows] * scale,
                              self.tangent.y[self.rows] / scale])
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
        f = np.sum((guess.rows_on(x)[self.rows] * self.scale[:, None] - y0) * tau, axis=0)
        return self.theta * float(simpson(f, x=x)) + self.scalar_part(self.pack(guess), value)


class _BorderedProblem:
    """F(u; λ) = 0 with the row w and the parameter λ appended and N(u, λ) = 0 closing it."""

    def __init__(self, family: Family, cond: ArclengthCondition, ds: float):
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

    def _moved(self, value: float) -> tuple[float, _BoundaryValueProblem]:
        """λ's forward-difference step (solve_bvp's own) and the problem at λ + h."""
        h = float(np.finfo(float).eps ** 0.5 * (1.0 + abs(value)))
        return (value + h) - value, self.family.problem(value + h)

    def fun_jac(self, x, y, params):
        """∂fun/∂(y, params): the problem's analytic blocks, τ_y for the w row, and the
        λ column through the multipliers (σ̂, p, q) that λ moves (a forward difference
        of ``unpack``; exact, since the shape equations are linear in them)."""
        prob = self.family.problem(params[-1])
        n, m = y.shape
        df_dy, df_dp = np.zeros((n, n, m)), np.zeros((n, params.size, m))
        df_dy[:-1, :-1], df_dp[:-1, :-1], df_dc = prob.fun_jac(x, y[:-1], params[:-1],
                                                              multipliers=True)
        df_dy[-1, :-1] = self.reference(x)[1]
        h, moved = self._moved(params[-1])
        rate = (np.array(moved.unpack(params[:-1])[1:], float)
                - np.array(prob.unpack(params[:-1])[1:], float)) / h
        df_dp[:-1, -1] = np.einsum("icm,c->im", df_dc, rate)
        return df_dy, df_dp

    def bc_jac(self, ya, yb, params):
        """∂bc/∂(ya, yb, params): the problem's analytic blocks, a forward difference
        in λ (targets and fixed multipliers may depend on it) and the rows w(0), N."""
        prob, c = self.family.problem(params[-1]), self.cond
        n, k = ya.size, params.size
        dya, dyb, dp = np.zeros((n + k, n)), np.zeros((n + k, n)), np.zeros((n + k, k))
        a, b, d = prob.bc_jac(ya[:-1], yb[:-1], params[:-1])
        rows = a.shape[0]
        dya[:rows, :-1], dyb[:rows, :-1], dp[:rows, :-1] = a, b, d
        h, moved = self._moved(params[-1])
        dp[:rows, -1] = (moved.bc(ya[:-1], yb[:-1], params[:-1])
                         - prob.bc(ya[:-1], yb[:-1], params[:-1])) / h
        dya[rows, -1] = 1.0
        dyb[rows + 1, -1] = c.theta
        dp[rows + 1, :-1] = c.theta * c.pack(c.tangent)
        dp[rows + 1, -1] = c.tangent_value
        return dya, dyb, dp


def correct(family: Family, cond: ArclengthCondition, ds: float, guess: Guess,
             value: float, opts: dict) -> tuple[Shape, float]:
    """The bordered collocation solve from the predictor (guess, value), round by round on
    residual meshes (:func:`~vesfem.solver.mesh_adaptation.collocate`: a step converges in
    one or two Newton rounds instead of solve_bvp's three or four of node insertion)."""
    from scipy.integrate import cumulative_trapezoid

    bordered = _BorderedProblem(family, cond, ds)
    prob = family.problem(cond.base_value)
    y = prob.active(guess.y)
    y0, tau = bordered.reference(guess.x)
    w = cumulative_trapezoid(np.sum((y - y0) * tau, axis=0), guess.x, initial=0.0)
    sol = collocate(bordered, guess.x, np.vstack([y, w]), np.append(prob.pack(guess), value),
                    opts["tol"], opts["max_nodes"])
    if sol.status != 0:
        raise ConvergenceError(f"bordered solve did not converge: {sol.message}")
    value = float(sol.p[-1])
    core = SimpleNamespace(x=sol.x, y=sol.y[:-1], p=sol.p[:-1],
                           rms_residuals=sol.rms_residuals)
    shape = shape_from_solution(family.at(value)[0], family.problem(value), core,
                                branch=opts["branch"], tol=opts["tol"],
                                hamiltonian_tol=opts["hamiltonian_tol"])
    return shape, value
