"""Necked shapes: two bodies joined by a narrow neck (thesis 3.2.3, Appendix C).

The contour is solved as two segments, one from each pole, that meet at the
neck (ψ = π/2, the waist), so the neck is a boundary of both segments and the
mesh of :mod:`vesfem.solver.mesh_adaptation` concentrates there.  Guesses are two spheres
joined by a toroidal neck whose meridional curvature −1/a cancels the parallel
curvature 1/a at the waist, as in the neck scaling solution (C.26): C_m = −C_p
to leading order; or, for any neck radius, by the catenoid of (C.26) itself,
matched to the spheres (:func:`catenoid_neck_guess`).  A family of necks is
followed in ln a at fixed p (the "neck" ensemble), which pins the branch even
where σ(a) is flat; a → 0 is the kissing boundary, (C.14)–(C.18).
"""
from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

from vesfem.core.budget import BudgetExceeded
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import SC_C0_UNITS, Model
from vesfem.core.shape import Shape
from vesfem.core.state import Ensemble, Guess, R
from vesfem.solver.collocation import solve
from vesfem.solver.guesses import (
    catenoid_chain_contour,
    contour_nodes,
    guess_from_contour,
    two_sphere_neck_contour,
)
from vesfem.solver.mesh_adaptation import FINE_NODES_PER_RADIAN, adapted


def prepared(g: Guess) -> Guess:
    """``g`` on a curvature-adapted mesh."""
    return adapted(g, FINE_NODES_PER_RADIAN)


def neck_guess(r1: float, r2: float, neck: float, sigma_hat: float, p: float, q: float) -> Guess:
    """Solver guess of a two-sphere necked shape with the given multipliers."""
    c, waist = two_sphere_neck_contour(r1, r2, neck)
    g = guess_from_contour(c, symmetric=False, q=q, junction_s=waist, n=4000,
                           sigma_hat=sigma_hat, p=p)
    return prepared(g)


def catenoid_neck_guess(radii, neck: float, sigma_hat: float, p: float, q: float) -> Guess:
    """Solver guess of a chain of spheres (north to south) joined by catenoids of (C.26)
    (any neck radius), the junction at the first neck."""
    c, waists = catenoid_chain_contour(radii, neck)
    g = guess_from_contour(c, symmetric=False, q=q, junction_s=waists[0], sigma_hat=sigma_hat,
                           p=p, t=contour_nodes(c, waists[0]))
    return prepared(g)


def solve_staged(model: Model, guess: Guess, *, tols=(1e-3, 1e-6), **kw) -> Shape:
    """Solve with a loose then a tight tolerance, re-meshing in between."""
    shape = None
    for i, tol in enumerate(tols):
        last = i == len(tols) - 1
        shape = solve(model, guess, tol=tol, junction="neck",
                      hamiltonian_tol=None if last else 1.0, **kw)
        guess = prepared(shape.state.warm)
    return shape


def kissing_family(p: float, radii: tuple[float, float], neck_values, *, sigma_kiss: float = 0.5,
                   start_neck: float = 0.03, sigma_guess: float | None = None,
                   tol: float = 1e-6, min_factor: float = 1.02) -> Iterator[Shape]:
    """Necked shapes at fixed p (C0 = 1 units) with prescribed neck radii.

    Starts from two spheres of radii ``radii`` (C0 = 1 units) joined by a neck
    of radius ``start_neck`` and follows the branch in ln a through the
    decreasing ``neck_values`` (:func:`follow_necks`).  ``sigma_kiss`` is the
    σ of the kissing line the family approaches (1/2 or p); a step whose σ
    moves by more than its distance to that line has jumped to another sheet
    and is retried smaller.
    """
    model = SC_C0_UNITS
    r1, r2 = radii
    if sigma_guess is None:
        sigma_guess = 1 / r1 + 1 / r2 - 0.5  # coexistence of the two spheres (3.34)
    g = neck_guess(r1, r2, start_neck, sigma_guess + 0.5, p, -2.0)
    shape = solve_staged(model, g, ensemble=Ensemble("neck", p=p, neck_radius=start_neck),
                         tols=(1e-3, tol))

    def jumped(old: Shape, new: Shape) -> bool:
        # σ − σ_kiss ∝ −a ln a (C.14): a jump to another sheet shows as a
        # change of σ larger than the whole distance to the kissing value.
        sigma, new_sigma = old.state.warm.sigma_hat, new.state.warm.sigma_hat
        return abs(new_sigma - sigma) > abs(sigma - 0.5 - sigma_kiss) + 1e-3

    yield from follow_necks(shape, lambda a: Ensemble("neck", p=p, neck_radius=a), neck_values,
                            tol=tol, min_factor=min_factor, jumped=jumped)


def follow_necks(start: Shape, ensemble_at: Callable[[float], Ensemble], neck_values, *,
                 tol: float = 1e-6, min_factor: float = 1.02, max_nodes: int = 20000,
                 jumped: Callable[[Shape, Shape], bool] | None = None) -> Iterator[Shape]:
    """Follow a necked family in ln a (C0 = 1 units) through ``neck_values``.

    ``start`` is a solved necked shape (solver in C0 = 1 units, junction at
    the neck or a symmetric waist), re-solved first in ``ensemble_at(a)``,
    the ensemble of the family that pins the neck radius to a, unless it was
    solved in that family already.  Steps in ln a start at ln 1.3, are halved on failure and
    grown by 1.3 on success (capped at ln 3); the values may increase or decrease.
    ``jumped(old, new)`` rejects a converged step that left the branch.
    Each shape is yielded when its neck value is reached; the sweep ends
    early when a step ratio would drop below ``min_factor``.
    """
    model = SC_C0_UNITS
    junction = start.state.junction

    def solve_at(a: float, guess: Guess) -> Shape:
        return solve(model, prepared(guess), junction=junction, ensemble=ensemble_at(a),
                     tol=tol, max_nodes=max_nodes, branch=start.branch)

    # The north segment ends at the neck: its last r is the neck radius.  A
    # start solved in another ensemble is re-solved in the family's first.
    a0 = float(start.state.warm.y[R, -1])
    own = start.state.ensemble
    in_family = own is not None and own.neck_radius is not None and ensemble_at(
        own.neck_radius) == own
    last = start if in_family else solve_at(a0, start.state.warm)
    warm, log_a, step = last.state.warm, np.log(a0), np.log(1.3)
    for target in neck_values:
        log_target = np.log(target)
        direction = np.sign(log_target - log_a)
        while abs(log_target - log_a) > 1e-12:
            nxt = log_a + direction * min(step, abs(log_target - log_a))
            try:
                shape = solve_at(float(np.exp(nxt)), warm)
                if jumped is not None and jumped(last, shape):
                    raise ConvergenceError("jumped to another branch")
            except BudgetExceeded:
                raise
            except ConvergenceError:
                step /= 2
                if step < np.log(min_factor):
                    return
                continue
            warm, last = shape.state.warm, shape
            log_a, step = nxt, min(step * 1.3, np.log(3.0))
        yield last
