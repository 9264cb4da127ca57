"""The checks a solved shape must pass before vesfem reports it as solved.

The command line prints a shape (exit 0, ``"converged": true``) and the sweep runner
stores one as "converged" only when a collocation solve produced it and its own
numbers say so:

* the collocation residual is at most the solve's tolerance (solve_bvp's criterion);
* the Hamiltonian of the arclength equations vanishes to 10 tol max(1, |σ|, |p|), the
  check of :func:`vesfem.solver.collocation.shape_from_solution` (3.13);
* R_A = 1: the area is 4π and the volume 4πv/3, with 0 < v <= 1;
* the model's condition on q holds (ΔA: M = m; ADE: ∂W/∂M = 0);
* the shape sits at the requested state point (v, c0, m, m0, α);
* energy, σ and p are finite.

Anything else is a :class:`~vesfem.core.errors.ConvergenceError` naming the failed
check.  Units: docs/CONVENTIONS.md.
"""
from __future__ import annotations

import math

from vesfem.core.errors import ConvergenceError
from vesfem.core.units import FOUR_PI

__all__ = ["shape_problems", "checked", "checked_summary"]


def _close(a, b, rel: float, abs_: float) -> bool:
    return a is not None and b is not None and math.isfinite(a) and math.isfinite(b) and \
        abs(a - b) <= abs_ + rel * max(abs(a), abs(b))


def shape_problems(shape, tol: float, want=None) -> list[str]:
    """What is wrong with ``shape`` (empty when it passes); ``want`` is the requested
    :class:`~vesfem.core.model.Model` (R_A = 1 units) the shape must sit at."""
    problems = []
    if getattr(shape, "state", None) is None:
        return ["no collocation solve produced this shape (a guess or an analytic shape)"]
    res = shape.residual
    if not (math.isfinite(res) and res <= tol * (1 + 1e-9)):
        problems.append(f"collocation residual {res:.3g} above tol {tol:.3g}")
    numbers = {"energy": shape.energy, "sigma": shape.sigma, "pressure": shape.pressure}
    bad = [k for k, x in numbers.items() if not math.isfinite(x)]
    if bad:
        problems.append(f"non-finite {', '.join(bad)}")
        return problems
    ham, scale = shape.hamiltonian_max, max(1.0, abs(shape.sigma), abs(shape.pressure))
    if not (math.isfinite(ham) and ham <= 10.0 * tol * scale * (1 + 1e-9)):
        problems.append(f"Hamiltonian max|H| = {ham:.3g} above {10 * tol * scale:.3g}")
    v = shape.v
    if not (math.isfinite(v) and 0.0 < v <= 1.0):
        problems.append(f"reduced volume v = {v} outside (0, 1]")
    if not _close(shape.area, FOUR_PI, 1e-8, 10 * tol):
        problems.append(f"area {shape.area:.10g} is not 4π (R_A = 1)")
    if not _close(shape.volume, FOUR_PI * v / 3.0, 1e-8, 10 * tol):
        problems.append(f"volume {shape.volume:.10g} is not 4πv/3 = {FOUR_PI * v / 3:.10g}")
    model = shape.model
    if model.name in ("da", "ade"):
        miss = model.q_condition(shape.q, shape.mean_curvature_integral, shape.area)
        size = max(1.0, abs(shape.mean_curvature_integral), abs(shape.q))
        if not (math.isfinite(miss) and abs(miss) <= 10 * tol * size):
            problems.append(f"the {model.name} condition on q is off by {miss:.3g}")
    if want is not None:
        for name in ("v", "c0", "m", "m0", "alpha"):
            a, b = getattr(want, name), getattr(model, name)
            if a is None and b is None:
                continue
            if not _close(a, b, 1e-6, 1e-9 + (10 * tol if name != "alpha" else 0.0)):
                problems.append(f"solved at {name} = {b}, not the requested {a}")
    return problems


def checked(shape, tol: float, want=None):
    """``shape`` if it passes :func:`shape_problems`, else ConvergenceError."""
    problems = shape_problems(shape, tol, want)
    if problems:
        raise ConvergenceError("the solved shape fails its checks: " + "; ".join(problems))
    return shape


def checked_summary(shape, tol: float, want=None) -> dict:
    """``shape.summary()`` with ``converged`` the outcome of the checks (always True:
    a failing shape raises ConvergenceError instead of being printed)."""
    checked(shape, tol, want)
    summary = shape.summary()
    summary["converged"] = True
    return summary
