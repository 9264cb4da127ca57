"""The discrete Lagrangian of vesfem.fem.weak_form: its assembled residual and Hessian
are the exact first and second derivatives of ℓ.

Literal numbers are tolerances; nothing is copied from a run.
"""
import numpy as np
import pytest

from vesfem.core.model import Model
from vesfem.fem.guesses import spheroid_shape
from vesfem.fem.mesh import make_points
from vesfem.fem.newton import _initial_state
from vesfem.fem.weak_form import _Problem


# ΔA has no spontaneous curvature (its Lagrangian does not involve c0)
@pytest.mark.parametrize("model", [Model("sc", v=0.8, c0=0.7),
                                   Model("da", v=0.8, m=13.5),
                                   Model("ade", v=0.8, c0=0.7, m0=13.0, alpha=2.0)],
                         ids=["sc", "da", "ade"])
def test_gradient_and_hessian_match_finite_differences(model):
    prob = _Problem(make_points(5, 0.3), model)
    x = _initial_state(prob, spheroid_shape(0.8),
                       {"sigma": 0.3, "p": -1.2, "Q": 0.4, "mb": 13.2})
    x[prob.sl_gam] = np.random.default_rng(0).normal(size=prob.ng)
    R, H = prob.residual(x), prob.hessian(x).toarray()
    h = 1e-6
    for i in range(prob.N):
        e = np.zeros(prob.N)
        e[i] = h
        fd = (prob.lagrangian(x + e) - prob.lagrangian(x - e)) / (2 * h)
        assert abs(fd - R[i]) < 1e-7 * (1 + abs(R[i]))
        fdH = (prob.residual(x + e) - prob.residual(x - e)) / (2 * h)
        assert np.max(np.abs(fdH - H[:, i])) < 1e-6 * (1 + np.max(np.abs(H[:, i])))
    assert np.max(np.abs(H - H.T)) < 1e-12


@pytest.mark.parametrize("model", [Model("sc", v=0.8, c0=0.7),
                                   Model("ade", v=0.8, c0=0.7, m0=13.0, alpha=2.0)],
                         ids=["sc", "ade"])
def test_energy_is_the_energy_part_of_the_lagrangian(model):
    """With the multipliers σ, p, Q, γ zero (and m̄ = M for ADE) 2πℓ is the energy
    E = G − 2c0 M + c0² A/2 (2.29) of SC, or W = G − 2c0 M + 2π c0² + (α/2)(M − m0)²
    (4.14) of ADE."""
    prob = _Problem(make_points(8), model)
    x = _initial_state(prob, spheroid_shape(0.8), {"sigma": 0.0, "p": 0.0, "Q": 0.0})
    x[prob.sl_gam] = 0.0
    E, G, M, A, V = prob.integrals(x)
    if model.name == "ade":
        x[prob.ig["mb"]] = M
        expected = G - 2 * model.c0 * M + 2 * np.pi * model.c0 ** 2 \
            + 0.5 * model.alpha * (M - model.m0) ** 2
    else:
        expected = G - 2 * model.c0 * M + 0.5 * model.c0 ** 2 * A
    assert E == pytest.approx(expected, rel=1e-13)
    assert 2 * np.pi * prob.lagrangian(x) == pytest.approx(E, rel=1e-12)
