"""Analytic fun_jac / bc_jac of the collocation problems against central differences.

Every ensemble (AV, sigma_p, neck, neck_V), half and full contours (junction at a
fraction or at the neck), the three models (SC with q fixed, ΔA and ADE with q free)
and companion spheres (both roots), at random states that include the pole t = 0 and
at states with a narrow neck; plus the bordered (pseudo-arclength) system.
"""
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from vesfem.core.model import Model
from vesfem.core.state import AREA, DIFF, GAMMA, MEANCURV, PSI, VOLUME, Ensemble, J, R
from vesfem.solver.bordered import PARAMETERS, ArclengthCondition, Family, _BorderedProblem
from vesfem.solver.collocation import _BoundaryValueProblem, solve

RTOL = 1e-6
MODELS = {
    "sc": Model("sc", v=0.8, c0=0.7),
    "da": Model("da", v=0.8, m=13.0),
    "ade": Model("ade", v=0.8, c0=0.6, m0=13.0, alpha=1.4),
}
ENSEMBLES = {
    "AV": Ensemble(),
    "AV+1s": Ensemble(companions=1),
    "AV+2s_small": Ensemble(companions=2, companion_root=-1),
    "sigma_p": Ensemble("sigma_p", sigma_hat=0.8, p=1.3),
    "neck": Ensemble("neck", p=1.1, neck_radius=0.05),
    "neck_V": Ensemble("neck_V", neck_radius=0.05, volume=3.0),
    "neck_V+1s": Ensemble("neck_V", neck_radius=0.05, volume=3.0, companions=1),
}
GEOMETRIES = {"half": (True, 0.5), "full@0.4": (False, 0.4), "full@neck": (False, "neck")}
COMBOS = [(m, e, g) for m in MODELS for e in ENSEMBLES for g in GEOMETRIES]


def problem(model, ensemble, geometry):
    symmetric, junction = GEOMETRIES[geometry]
    return _BoundaryValueProblem(MODELS[model], ENSEMBLES[ensemble], symmetric, junction)


def nparams(prob):
    return prob.nseg + len(prob._param_at)


def random_state(prob, rng, m=6, pole=False, neck=None):
    """Nodes on [0, 1] with t = 0 first, a random state (an exact pole state at t = 0
    with ``pole``; a neck of radius ``neck`` at the last node) and random parameters."""
    x = np.concatenate([[0.0], np.sort(rng.uniform(0.0, 1.0, m - 2)), [1.0]])
    y = np.empty((prob.nrow * prob.nseg, m))
    at = prob._at
    for k in range(prob.nseg):
        seg = y[k * prob.nrow:(k + 1) * prob.nrow]
        seg[at[PSI]] = rng.uniform(0.05, 3.0, m)
        seg[at[J]] = rng.uniform(-3.0, 3.0, m)
        seg[at[GAMMA]] = rng.uniform(-1.0, 1.0, m)
        seg[at[R]] = rng.uniform(0.05, 2.0, m)
        seg[at[DIFF]] = rng.uniform(-3.0, 3.0, m)
        for row in (AREA, VOLUME, MEANCURV):
            if row in at:
                seg[at[row]] = rng.uniform(0.5, 10.0, m)
        if pole:
            seg[[at[PSI], at[GAMMA], at[R], at[DIFF]], 0] = 0.0
        if neck is not None:   # C_p ≈ 1/a, C_m ≈ −1/a: D ≈ 2/a, J bounded
            seg[at[PSI], -1] = math.pi / 2 + rng.uniform(-0.05, 0.05)
            seg[at[R], -1] = neck
            seg[at[DIFF], -1] = 2.0 / neck + rng.uniform(-1.0, 1.0)
    params = [rng.uniform(0.5, 4.0) for _ in range(prob.nseg)]
    if "sigma_hat" in prob._param_at:
        params.append(rng.uniform(0.5, 2.0))
    if "p" in prob._param_at:
        params.append(rng.uniform(0.3, 3.0))
    if "q" in prob._param_at:
        params.append(rng.uniform(-2.0, 2.0))
    return x, y, np.array(params)


def central(f, u, i, h):
    up, down = u.copy(), u.copy()
    up.flat[i] += h
    down.flat[i] -= h
    return (f(up) - f(down)) / (up.flat[i] - down.flat[i])


def step(value):
    """Central-difference step: truncation O(h²) against round-off O(ε|f|/h).  At 1e-6
    the round-off reached 1.25e-6 of the derivative at a state hypothesis found (the
    ADE bc with two companions); at 1e-5 the worst over 60 states of every combination
    is 5e-8."""
    return 1e-5 * np.maximum(np.abs(value), 1e-3)


def fd_fun_jac(prob, x, y, params):
    """Central differences of ``fun``, one state row (all nodes at once) at a time: the
    rates at a node depend on that node only."""
    n, m = y.shape
    dy = np.empty((n, n, m))
    for i in range(n):
        h = step(y[i])
        up, down = y.copy(), y.copy()
        up[i] += h
        down[i] -= h
        dy[:, i] = (prob.fun(x, up, params) - prob.fun(x, down, params)) / (up[i] - down[i])
    dp = np.stack([central(lambda q: prob.fun(x, y, q), params, i, step(params[i]))
                   for i in range(params.size)], axis=1)
    return dy, dp


def fd_bc_jac(prob, ya, yb, params):
    cols = lambda f, u: np.stack([central(f, u, i, step(u[i])) for i in range(u.size)], 1)  # noqa: E731
    return (cols(lambda a: prob.bc(a, yb, params), ya), cols(lambda b: prob.bc(ya, b, params), yb),
            cols(lambda q: prob.bc(ya, yb, q), params))


def assert_close(analytic, fd, axis):
    """Agreement to RTOL relative to the largest derivative of the same residual (the
    entries along ``axis`` are the derivatives of one component), floor 1."""
    scale = np.maximum(np.max(np.abs(fd), axis=axis, keepdims=True), 1.0)
    err = np.abs(analytic - fd) / scale
    assert np.max(err) < RTOL, f"max relative error {np.max(err):.2e} at {np.argmax(err)}"


def check_fun(prob, x, y, params):
    df_dy, df_dp = prob.fun_jac(x, y, params)
    n, m = y.shape
    assert df_dy.shape == (n, n, m) and df_dp.shape == (n, params.size, m)
    fd_dy, fd_dp = fd_fun_jac(prob, x, y, params)
    assert_close(df_dy, fd_dy, axis=1)
    assert_close(df_dp, fd_dp, axis=1)


def check_bc(prob, ya, yb, params):
    analytic = prob.bc_jac(ya, yb, params)
    n, k = ya.size, params.size
    assert [a.shape for a in analytic] == [(n + k, n), (n + k, n), (n + k, k)]
    for a, fd in zip(analytic, fd_bc_jac(prob, ya, yb, params), strict=True):
        assert_close(a, fd, axis=1)


def companions_exist(prob, params):
    _, sigma_hat, p, q = prob.unpack(params)
    return abs(sigma_hat * sigma_hat + p * q) > 0.05 and abs(p) > 0.1


@pytest.mark.parametrize("combo", COMBOS, ids="-".join)
@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), pole=st.booleans())
def test_fun_jac_matches_central_differences(combo, seed, pole):
    prob = problem(*combo)
    x, y, params = random_state(prob, np.random.default_rng(seed), pole=pole)
    check_fun(prob, x, y, params)


@pytest.mark.parametrize("combo", COMBOS, ids="-".join)
@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_bc_jac_matches_central_differences(combo, seed):
    prob = problem(*combo)
    _, y, params = random_state(prob, np.random.default_rng(seed))
    # the companion radius (3.28) has a square-root branch point at σ̂² + p q = 0
    assume(not prob.ensemble.companions or companions_exist(prob, params))
    check_bc(prob, y[:, 0], y[:, -1], params)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("geometry", GEOMETRIES)
@pytest.mark.parametrize("neck", [1e-2, 1e-3])
def test_jacobians_near_a_narrow_neck(model, geometry, neck):
    prob = problem(model, "neck_V+1s", geometry)
    x, y, params = random_state(prob, np.random.default_rng(7), pole=True, neck=neck)
    for name, value in (("sigma_hat", 1.5), ("p", 0.5), ("q", 0.3)):   # companions exist
        if name in prob._param_at:
            params[prob._param_at[name]] = value
    check_fun(prob, x, y, params)
    check_bc(prob, y[:, 0], y[:, -1], params)


def test_pole_row_is_the_regular_limit_of_the_linearisation():
    """At t = 0 the rates use D/r → 0 and γ sin ψ / r → 0.  Along a sphere (an exact
    solution) perturbed in a way a pole allows (δψ, δr ∝ t; δD, δγ ∝ t²; δJ, δA, δV
    finite), fun_jac(t) δy(t) → fun_jac(0) δy(0) as t → 0+ at the rate t."""
    prob = problem("ade", "AV", "half")
    radius, sigma_hat, q = 1.3, 0.4, -0.5
    p = (2.0 * sigma_hat * radius + q) / radius**2
    length = 0.5 * math.pi * radius
    params = np.array([length, sigma_hat, p, q])

    def on(t):
        s = length * np.atleast_1d(t)
        psi = s / radius
        y = np.zeros((prob.nrow, s.size))
        at = prob._at
        y[at[PSI]], y[at[J]], y[at[R]] = psi, 2.0 / radius, radius * np.sin(psi)
        y[at[GAMMA]] = 0.5 * p * radius**2 * np.sin(psi) * np.cos(psi)
        y[at[AREA]] = 2 * math.pi * radius**2 * (1 - np.cos(psi))
        y[at[VOLUME]] = math.pi * radius**3 * (2 / 3 - np.cos(psi) + np.cos(psi) ** 3 / 3)
        y[at[MEANCURV]] = 2 * math.pi * radius * (1 - np.cos(psi))
        dy = np.zeros_like(y)
        dy[at[PSI]], dy[at[R]] = 0.3 * s, -0.7 * s
        dy[at[DIFF]], dy[at[GAMMA]] = 1.1 * s * s, -0.9 * s * s
        dy[at[J]], dy[at[AREA]], dy[at[VOLUME]], dy[at[MEANCURV]] = 0.5, 0.2, -0.1, 0.4
        return y, dy

    def directional(t):
        y, dy = on(t)
        return np.einsum("ijm,jm->im", prob.fun_jac(np.atleast_1d(t), y, params)[0], dy)[:, 0]

    at_pole = directional(0.0)
    errors = [np.max(np.abs(directional(t) - at_pole)) for t in (1e-2, 1e-3, 1e-4)]
    assert errors[-1] < 1e-4 * 50.0, errors
    assert errors[0] / errors[1] > 8 and errors[1] / errors[2] > 8, errors


@pytest.mark.parametrize("name, model, ensemble", [
    ("v", MODELS["sc"], ENSEMBLES["AV"]),
    ("c0", MODELS["ade"], ENSEMBLES["AV+1s"]),
    ("c0", MODELS["sc"], ENSEMBLES["sigma_p"]),
    ("p", MODELS["sc"], ENSEMBLES["neck"]),
    ("ln_neck_radius", MODELS["da"], ENSEMBLES["neck_V"]),
])
@pytest.mark.parametrize("geometry", ["half", "full@neck"])
def test_bordered_jacobians_match_central_differences(name, model, ensemble, geometry):
    symmetric, junction = GEOMETRIES[geometry]
    parameter = PARAMETERS[name]
    family = Family(model, ensemble, parameter, symmetric, junction)
    value = parameter.get(model, ensemble)
    prob = family.problem(value)
    rng = np.random.default_rng(3)
    x, y, params = random_state(prob, rng, pole=True)
    n, m = y.shape
    nstate = 10
    rows = np.concatenate([k * nstate + np.array(prob.rows) for k in range(prob.nseg)])

    def guess(yy, pp):
        from vesfem.core.state import Guess

        full = np.zeros((nstate * prob.nseg, m))
        full[rows] = yy
        lengths, sigma_hat, p, q = prob.unpack(pp)
        return Guess(x, full, tuple(lengths), sigma_hat, p, q)

    # full-state guesses whose collocated (scaled) rows are y + noise and N(0, 1)
    scale = prob.scale[:, None]
    base = guess((y + 0.1 * rng.standard_normal(y.shape)) / scale, params * 1.1)
    tangent = guess(rng.standard_normal(y.shape) * scale, rng.standard_normal(params.size))
    cond = ArclengthCondition(base, value * 0.99, tangent, 0.7, 0.3, rows, prob.pack,
                              prob.scale)
    bordered = _BorderedProblem(family, cond, 0.05)
    yw = np.vstack([y, rng.uniform(-1.0, 1.0, m)])
    pw = np.append(params, value)
    check_fun(bordered, x, yw, pw)
    check_bc(bordered, yw[:, 0], yw[:, -1], pw)


def test_solve_agrees_with_finite_difference_jacobians(prolate08):
    """The same collocation solution with solve_bvp's own finite differences."""
    from scipy.integrate import solve_bvp

    model = Model("sc", v=0.79)
    prob = _BoundaryValueProblem(model, Ensemble(), True, 0.5)
    warm = prolate08.state.warm
    fd = solve_bvp(prob.fun, prob.bc, warm.x, prob.active(warm.y), p=prob.pack(warm), tol=1e-7)
    shape = solve(model, warm, remesh=False)   # solve_bvp on the same mesh
    assert fd.status == 0
    assert shape.nodes == fd.x.size
    np.testing.assert_allclose(shape.state.warm.lengths, fd.p[:1], rtol=1e-9)
    assert shape.sigma == pytest.approx(prob.unpack(fd.p)[1], rel=1e-7)
