"""Pseudo-arclength continuation through the fold of the SC pear branch in c0 at v = 0.85.

Decreasing c0 from the pear at (v, c0) = (0.85, 3) narrows the neck; at c0 ≈ 2.66222
the branch turns back (a minimum of c0) and continues to larger c0 with an ever
narrower neck.  Natural continuation stalls there, pseudo-arclength passes it.
"""
import math

import numpy as np
import pytest

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.units import FOUR_PI
from vesfem.solver.arclength import arclength_path, trace_branch
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow
from vesfem.solver.mesh_adaptation import adapted

V = 0.85


def slope_sc(shape):
    """∂E/∂c0 at fixed A, V for the SC energy E = G − 2 c0 M + ½ c0² A."""
    return -2.0 * shape.mean_curvature_integral + shape.c0 * FOUR_PI


@pytest.fixture(scope="module")
def pear_path():
    model = Model("sc", v=V, c0=3.0)
    s = solve_shape(model, "pear")
    # the route to the start leaves a fine mesh: re-mesh it by curvature
    start = solve(model, adapted(s.state.warm, 12), branch="pear", junction="neck")
    main = trace_branch(start, model, "c0", ds=0.1, direction=-1, max_points=16, target=0.1)
    k = main.folds[0].index
    # a dense pass across the fold, from the point before it, tangent from the one before
    a, b = main.points[k - 1], main.points[k - 2]
    dense = trace_branch(a.shape, Model("sc", v=V, c0=a.value), "c0", ds=0.02, ds_max=0.02,
                         previous=(b.shape, b.value), max_points=9, theta=main_theta(main))
    return model, main, dense


def main_theta(branch):
    return branch.points[1].condition.theta


@pytest.mark.slow
def test_pseudo_arclength_passes_the_fold_where_natural_continuation_stalls(pear_path):
    model, main, _ = pear_path
    assert len(main.folds) == 1
    fold = main.folds[0]
    c0 = main.values
    k = fold.index
    assert fold.kind == "min" and 2.6 < fold.value < 2.7
    # c0 falls up to the fold and rises after it, the neck narrows all along
    assert np.all(np.diff(c0[: k + 1]) < 0) and np.all(np.diff(c0[k + 1:]) > 0)
    assert c0[-1] > c0[k] + 0.03
    necks = [p.shape.neck_radius for p in main.points]
    assert np.all(np.diff(necks) < 0)
    # dλ/ds changes sign exactly at the fold
    slopes = np.array([p.slope for p in main.points[1:]])
    assert np.all(slopes[: k] < 0) and np.all(slopes[k:] > 0)
    # the second side is another shape at the same c0: a narrower neck
    later = main.points[-1]
    first_side = np.interp(later.value, c0[k::-1], necks[k::-1])
    assert later.shape.neck_radius < first_side - 0.03
    # natural continuation from the last point before the fold cannot cross it
    before = main.points[k]
    with pytest.raises(ConvergenceError, match="stalled"):
        list(follow(before.shape, Model("sc", v=V, c0=before.value), "c0",
                    [fold.value - 2e-3], on_failure="raise", max_halvings=2, min_step=1e-3,
                    solve_kwargs=dict(max_nodes=2 * before.shape.nodes)))


@pytest.mark.slow
def test_fold_is_located_to_1e_6(pear_path):
    _, main, dense = pear_path
    fold = main.folds[0]
    assert fold.accuracy < 1e-7
    # located again from the dense pass (other base point and chord): the same fold
    assert len(dense.folds) == 1
    assert dense.folds[0].value == pytest.approx(fold.value, abs=1e-7)
    # the shape at the fold is a converged solve at that c0
    assert fold.shape.c0 == pytest.approx(fold.value, abs=1e-12)
    # the dense points never go below it; a parabola through the three around the
    # minimum puts its vertex on it
    c0, s = dense.values, dense.s
    assert c0.min() > fold.value - 1e-9
    i = int(np.argmin(c0))
    coef = np.polyfit(s[i - 1:i + 2], c0[i - 1:i + 2], 2)
    vertex = coef[2] - coef[1] ** 2 / (4 * coef[0])
    print(f"fold {fold.value!r}, dense min {c0.min()!r}, fit {vertex!r}")
    assert vertex == pytest.approx(fold.value, abs=1e-6)
    h = np.max(np.diff(s))
    assert c0.min() - fold.value <= coef[0] * (h / 2) ** 2 * 1.1


@pytest.mark.slow
def test_energy_has_a_cusp_at_the_fold_and_obeys_legendre(pear_path):
    _, main, dense = pear_path
    fold = main.folds[0]
    # dE/dc0 = −2M + 4π c0 along the branch, on both sides (trapezoid in c0 per step)
    for branch, tol in ((dense, 2e-7), (main, 2e-5)):
        e = np.array([p.shape.energy for p in branch.points])
        g = np.array([slope_sc(p.shape) for p in branch.points])
        c0 = branch.values
        trapezoid = 0.5 * (g[1:] + g[:-1]) * np.diff(c0)
        print(np.max(np.abs(np.diff(e) - trapezoid)))
        assert np.max(np.abs(np.diff(e) - trapezoid)) < tol
    # the two sides of E(c0) meet at the fold with the common slope g_f ...
    gf, ef = slope_sc(fold.shape), fold.shape.energy
    k = int(np.argmin(dense.values))
    side = np.sign(dense.s - dense.folds[0].s)
    offsets = np.array([p.shape.energy - ef - gf * (p.value - fold.value)
                        for p in dense.points])
    chords = offsets / np.maximum(dense.values - fold.value, 1e-300)
    assert np.all(np.abs(chords) < 0.05 * abs(gf)), chords
    # ... and lie on opposite sides of that tangent: E − E_f − g_f Δc0 ∝ (s − s_f)³
    assert np.all(np.sign(offsets[side > 0]) == -np.sign(offsets[side < 0][0]))
    assert np.all(np.sign(offsets[side < 0]) == np.sign(offsets[side < 0][0]))
    assert k >= 1


@pytest.mark.slow
def test_every_point_satisfies_the_arclength_condition(pear_path):
    _, main, dense = pear_path
    for branch in (main, dense):
        pts = branch.points
        for p, q in zip(pts[:-1], pts[1:], strict=True):
            assert q.s - p.s == pytest.approx(q.step, rel=1e-12)
            # θ⟨u − u₀, τ_u⟩ + (λ − λ₀) τ_λ = Δs, evaluated by an independent quadrature
            lhs = q.condition.evaluate(q.shape.state.warm, q.value)
            assert lhs == pytest.approx(q.step, abs=1e-9 * max(1.0, q.step))
            # the point it was taken from satisfies it with Δs = 0
            assert abs(q.condition.evaluate(p.shape.state.warm, p.value)) < 1e-9
        # the shapes warm-start ordinary solves at their own c0
        p = pts[-1]
        again = solve(Model("sc", v=V, c0=p.value), p.shape.state.warm, branch="pear",
                      junction="neck")
        assert again.energy == pytest.approx(p.shape.energy, rel=1e-9)


def test_unknown_parameter_is_refused(prolate08):
    with pytest.raises(ParameterError, match="parameter must be one of"):
        next(iter(arclength_path(prolate08, Model("sc", v=0.8), "nonsense")))


def test_prolate_in_v_agrees_with_natural_continuation(prolate08):
    """Away from folds the path visits ordinary branch points: at each returned v the
    natural solve gives the same shape, and dE/dv = (4π/3) p (3.22) along it."""
    model = Model("sc", v=0.8)
    path = list(arclength_path(prolate08, model, "v", ds=0.02, direction=-1, max_points=5))
    assert np.all(np.diff([p.value for p in path]) < 0)
    for p in path[1:]:
        ref = solve(Model("sc", v=p.value), p.shape.state.warm)
        assert ref.energy == pytest.approx(p.shape.energy, rel=1e-10)
    e = np.array([p.shape.energy for p in path])
    pr = np.array([p.shape.pressure for p in path])
    v = np.array([p.value for p in path])
    trapezoid = 0.5 * (pr[1:] + pr[:-1]) * np.diff(v) * 4 * math.pi / 3
    np.testing.assert_allclose(np.diff(e), trapezoid, rtol=1e-4)
