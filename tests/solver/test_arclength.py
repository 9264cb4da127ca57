"""Pseudo-arclength continuation through the fold of the SC pear branch in c0 at v = 0.85.

Decreasing c0 from the pear at (v, c0) = (0.85, 3) narrows the neck; at c0 ≈ 2.66222
the branch turns back (a minimum of c0) and continues to larger c0 with an ever
narrower neck.  Natural continuation stalls there, pseudo-arclength passes it.
"""
import math
from dataclasses import replace
from functools import partial

import numpy as np
import pytest

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.state import Ensemble, R
from vesfem.core.units import FOUR_PI
from vesfem.solver.arclength import (
    ArclengthPoint,
    Fold,
    arclength_path,
    find_branch_points,
    trace_branch,
)
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow

V = 0.85
H = 0.03   # the step of the dense pass


def slope_sc(shape):
    """∂E/∂c0 at fixed A, V for the SC energy E = G − 2 c0 M + ½ c0² A."""
    return -2.0 * shape.mean_curvature_integral + shape.c0 * FOUR_PI


@pytest.fixture(scope="module")
def pear_path():
    model = Model("sc", v=V, c0=3.0)
    start = solve_shape(model, "pear")   # on a curvature-adapted mesh (sc_shapes.lean)
    main = trace_branch(start, model, "c0", ds=0.1, direction=-1, max_points=16, target=0.1)
    fold = main.folds[0]
    # a dense pass across the fold, from the last point at least 0.1 before it (in s),
    # its tangent from the point before that, on the same metric
    j = max(i for i, p in enumerate(main.points) if p.s < fold.s - 0.1)
    a, b = main.points[j], main.points[j - 1]
    dense = trace_branch(a.shape, Model("sc", v=V, c0=a.value), "c0", ds=H, ds_min=H, ds_max=H,
                         previous=(b.shape, b.value), max_points=10,
                         theta=main.points[1].condition.theta)
    return model, main, dense


@pytest.mark.slow
def test_pseudo_arclength_passes_the_fold_where_natural_continuation_stalls(pear_path):
    _, main, _ = pear_path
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
    # the dense points never go below it, and a quartic through the five around their
    # minimum has its minimum on it
    c0, s = dense.values, dense.s
    assert c0.min() > fold.value - 1e-9
    i = int(np.argmin(c0))
    fit = np.polynomial.Polynomial.fit(s[i - 2:i + 3], c0[i - 2:i + 3], 4)
    roots = fit.deriv().roots()
    root = min((r.real for r in roots if abs(r.imag) < 1e-12), key=lambda r: abs(r - s[i]))
    print(f"fold {fold.value!r}, dense min {c0.min()!r}, fit {fit(root)!r}")
    assert fit(root) == pytest.approx(fold.value, abs=1e-6)
    assert abs(root - dense.folds[0].s) < H / 2
    # the sampled minimum is above it by at most the parabola's value half a step away
    curvature = fit.deriv(2)(root)
    assert c0.min() - fold.value <= 0.5 * curvature * (H / 2) ** 2 * 1.1


@pytest.mark.slow
def test_the_fold_is_where_the_fem_second_variation_changes_sign(pear_path):
    """Independent check by the FEM second variation: the wide-necked side is a saddle
    (the barrier), the narrow-necked side beyond the fold is stable, and the lowest
    eigenvalue, linear in s through the fold, vanishes where the fold was located.
    (At the fold itself the FEM Newton solve at fixed c0 is singular.)"""
    from vesfem.fem.stability import lowest_eigenvalue

    _, main, _ = pear_path
    fold = main.folds[0]
    p, q = main.points[fold.index], main.points[fold.index + 1]
    before, after = (lowest_eigenvalue(x.shape, parity=None) for x in (p, q))
    assert before < 0 < after
    zero = p.s + before / (before - after) * (q.s - p.s)
    print("lowest eigenvalues", before, after, "zero at s =", zero, "fold at", fold.s)
    assert abs(zero - fold.s) < 0.15 * (q.s - p.s)


@pytest.mark.slow
def test_energy_has_a_cusp_at_the_fold_and_obeys_legendre(pear_path):
    _, main, dense = pear_path
    # dE/dc0 = −2M + 4π c0 along the branch, on both sides: per step of the dense pass,
    # ΔE = ∫ g dλ = trapezoid + h³ (g' λ'' − g'' λ')/12 + O(h⁵) in the arclength s
    s, c0 = dense.s, dense.values
    e = np.array([p.shape.energy for p in dense.points])
    g = np.array([slope_sc(p.shape) for p in dense.points])
    assert np.allclose(np.diff(s), H, rtol=1e-12)
    trapezoid = 0.5 * (g[1:] + g[:-1]) * np.diff(c0)
    d1 = lambda f: (f[2:-1] - f[1:-2]) / H  # noqa: E731
    d2 = lambda f: (f[3:] - f[2:-1] - f[1:-2] + f[:-3]) / (2 * H * H)  # noqa: E731
    correction = H**3 * (d1(g) * d2(c0) - d2(g) * d1(c0)) / 12
    residual = (np.diff(e) - trapezoid)[1:-1] - correction
    print("Legendre: trapezoid", np.abs(np.diff(e) - trapezoid).max(), "corrected",
          np.abs(residual).max())
    assert np.all(np.abs(residual) < 1e-8)
    assert np.all(np.abs(correction) > 10 * np.abs(residual))   # the h³ term is real
    # the two sides of E(c0) meet at the fold with the common slope g_f ...
    dfold = dense.folds[0]
    gf, ef = slope_sc(dfold.shape), dfold.shape.energy
    side = np.sign(s - dfold.s)
    assert np.sum(side < 0) >= 3 and np.sum(side > 0) >= 3
    offsets = e - ef - gf * (c0 - dfold.value)
    chords = (e - ef) / (c0 - dfold.value)
    near = np.argsort(np.abs(s - dfold.s))[:2]        # the nearest point on each side
    assert set(side[near]) == {-1.0, 1.0}
    print("slopes at the fold", gf, chords[near])
    assert np.all(np.abs(chords[near] - gf) < 1e-2 * abs(gf))
    # ... and lie on opposite sides of that tangent: E − E_f − g_f Δc0 ∝ (s − s_f)³
    assert len(set(np.sign(offsets[side < 0]))) == 1
    assert np.all(np.sign(offsets[side > 0]) == -np.sign(offsets[side < 0][0]))
    # far from the fold the two sides have different slopes dE/dc0 (different M)
    assert abs(g[0] - g[-1]) > 10 * np.max(np.abs(chords[near] - gf))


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


@pytest.mark.slow
def test_path_in_ln_neck_radius(pear_path):
    """λ = ln a in the "neck" ensemble (p and the neck radius a fixed, σ̂ free, A and V
    follow): every point is the ordinary neck-ensemble solve at its own a."""
    model, main, _ = pear_path
    w = main.points[0].shape.state.warm
    ens = Ensemble("neck", p=w.p, neck_radius=float(w.y[R, -1]))
    start = solve(model, w, ensemble=ens, junction="neck", branch="pear")
    path = list(arclength_path(start, model, "ln_neck_radius", ds=0.05, direction=-1,
                               max_points=3))
    assert np.all(np.diff([p.value for p in path]) < 0)
    for p in path[1:]:
        assert p.shape.state.ensemble.neck_radius == pytest.approx(math.exp(p.value))
        at = replace(ens, neck_radius=math.exp(p.value))
        ref = solve(model, p.shape.state.warm, ensemble=at, junction="neck")
        assert ref.energy == pytest.approx(p.shape.energy, rel=1e-9)


def test_unknown_parameter_is_refused(prolate08):
    with pytest.raises(ParameterError, match="parameter must be one of"):
        next(iter(arclength_path(prolate08, Model("sc", v=0.8), "nonsense")))


def _prolate_in(case, prolate08):
    """(start, model, ensemble) of the prolate at v = 0.8 set up for ``case``."""
    w = prolate08.state.warm
    if case == "v":
        return prolate08, Model("sc", v=0.8), Ensemble()
    if case == "p":
        ens = Ensemble("sigma_p", sigma_hat=w.sigma_hat, p=w.p)
        model = Model("sc", v=0.8)
    else:   # ΔA at the SC shape's own m (q = 0), ADE at m0 = m
        model = (Model("da", v=0.8, m=prolate08.m) if case == "m"
                 else Model("ade", v=0.8, m0=prolate08.m, alpha=1.0))
        ens = Ensemble()
    return solve(model, w, ensemble=ens), model, ens


@pytest.mark.parametrize("case", ["v", "p", "m", "m0"])
def test_paths_in_model_and_ensemble_parameters_visit_ordinary_solutions(case, prolate08):
    """Away from folds the path visits ordinary branch points: at each returned λ an
    ordinary solve from the point's warm state gives the same shape, and the
    Shapes report λ as their own parameter."""
    start, model, ens = _prolate_in(case, prolate08)
    path = list(arclength_path(start, model, case, ds=0.02, max_points=4,
                               direction=-1 if case == "v" else 1))
    values = [p.value for p in path]
    assert len(path) == 4 and np.all(np.diff(values) * (-1 if case == "v" else 1) > 0)
    for p in path[1:]:
        at = replace(model, **{case: p.value}) if case != "p" else model
        e = replace(ens, p=p.value) if case == "p" else ens
        ref = solve(at, p.shape.state.warm, ensemble=e)
        assert ref.energy == pytest.approx(p.shape.energy, rel=1e-8)
        if case == "p":
            assert p.shape.state.ensemble.p == p.value
        elif case == "m":
            assert p.shape.m == pytest.approx(p.value, abs=1e-7)
        else:
            assert getattr(p.shape.model, case) == p.value


def test_a_step_beyond_the_model_range_ends_the_path_with_convergence_error(prolate08):
    """Up in v the prolate runs into v = 1; λ > 1 is no model, the step halves below
    ds_min and the path raises ConvergenceError (never a wrong shape)."""
    model = Model("sc", v=0.8)
    got = []
    with pytest.raises(ConvergenceError, match="stalled.*outside the model's range"):
        for p in arclength_path(prolate08, model, "v", ds=0.05, ds_min=1e-2, max_points=40):
            got.append(p)
    assert 0.99 < got[-1].value <= 1.0
    # "stop" ends the same path quietly, with the same points
    stopped = list(arclength_path(prolate08, model, "v", ds=0.05, ds_min=1e-2,
                                  max_points=40, on_failure="stop"))
    assert [p.value for p in stopped] == [p.value for p in got]


def test_budget_exceeded_propagates(prolate08):
    from vesfem.core.budget import BudgetExceeded, time_budget

    with pytest.raises(BudgetExceeded), time_budget(0.05):
        list(arclength_path(prolate08, Model("sc", v=0.8), "v", ds=0.01, direction=-1,
                            max_points=1000))


def test_a_parameter_the_ensemble_does_not_fix_is_refused(prolate08):
    with pytest.raises(ParameterError, match="not a given parameter"):
        next(iter(arclength_path(prolate08, Model("sc", v=0.8), "p")))


def test_branch_points_are_sign_changes_away_from_folds(prolate08):
    """find_branch_points: a sign change next to a fold is the fold's own change of
    stability, one elsewhere is a branch point at the interpolated zero."""
    pts = [ArclengthPoint(prolate08, 1.0 + 0.1 * k, 0.1 * k, None, 0.1, k, eigenvalue=e)
           for k, e in enumerate([-2.0, -1.0, 1.0, 2.0, 3.0, -1.0])]
    assert [b.index for b in find_branch_points(pts, [], "c0")] == [1, 4]
    fold = Fold("c0", 1.2, prolate08, 2, "max", 0.2, 0.0, 0)     # explains the first
    (bp,) = find_branch_points(pts, [fold], "c0")
    assert bp.index == 4 and bp.parameter == "c0" and bp.eigenvalues == (3.0, -1.0)
    assert bp.value == pytest.approx(1.4 + 0.1 * 3 / 4) and bp.s == pytest.approx(0.475)
    assert find_branch_points(pts, [fold, replace(fold, index=5)], "c0") == []


def test_stability_along_a_path(prolate08):
    """The prolate at c0 = 0 near v = 0.8 is stable to antisymmetric (pear) modes."""
    from vesfem.fem.stability import lowest_eigenvalue

    path = list(arclength_path(prolate08, Model("sc", v=0.8), "v", ds=0.01, direction=-1,
                               max_points=3,
                               stability=partial(lowest_eigenvalue, parity=-1)))
    assert all(p.eigenvalue is not None and p.eigenvalue > 0 for p in path)
