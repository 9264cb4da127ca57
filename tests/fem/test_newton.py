"""Newton solves of the discrete problem (vesfem.fem.newton): spheres, convergence
orders, the Legendre and scaling relations, the SC/ΔA/ADE correspondence and the
agreement with the collocation solver.

Literal numbers are analytic (sources in comments) or tolerances; nothing is
copied from a run.
"""
import numpy as np
import pytest

from tests.fem.convergence import observed_orders
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.fem.guesses import sphere_shape, spheroid_shape
from vesfem.fem.newton import FEMConvergenceError, fem_solve
from vesfem.solver.branches import solve_shape

FOUR_PI_3 = 4.0 * np.pi / 3.0


# ---------------------------------------------------------------------------
# spheres
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("c0", [0.0, 1.5])
@pytest.mark.parametrize("sigma", [-3.0, 0.0, 2.5])
def test_sphere_is_a_solution(c0, sigma):
    """Any σ on the sphere line is a solution; the pressure follows (3.28) and the
    energy is 8π (c0 = 0) or 2π(2 − R)² in C0 = 1 units (3.32), R = c0 here."""
    energies, radii_spread, p_err = [], [], []
    p_exact = 2 * sigma + c0**2 - 2 * c0      # sphere line (3.28) in R_A = 1 units, R = 1
    for n in (16, 32):
        res = fem_solve(sphere_shape(sigma, c0=c0), n_elements=n)
        assert res.residual < 1e-12
        assert res.iterations <= 5
        assert res.ensemble == "σV"
        p_err.append(abs(res.pressure - p_exact))
        energies.append(res.energy)
        z, r = res.shape.z, res.shape.r
        zc = 0.5 * (z[0] + z[-1])
        radii_spread.append(np.ptp(np.hypot(r, z - zc)))
    exact = 8 * np.pi if c0 == 0 else 2 * np.pi * (2 - c0) ** 2   # (3.32) with R = c0
    err = np.abs(np.array(energies) - exact)
    assert err[-1] < 1e-6 * 8 * np.pi
    assert err[-1] < max(err[0] / 12, 1e-12)     # O(h⁴) (h⁶ observed for c0 = 0)
    assert radii_spread[-1] < radii_spread[0] / 8 and radii_spread[-1] < 1e-5
    assert p_err[-1] < max(p_err[0] / 8, 1e-10) and p_err[-1] < 1e-5 * (1 + abs(p_exact))


# ---------------------------------------------------------------------------
# convergence order of the energy (expected h⁴: stationary value of a
# Lagrangian with O(h²) errors in ψ ∈ P2 (H¹) and γ ∈ DG-P1 (L²))
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("kind,v,c0,grading", [("prolate", 0.8, 0.0, 0.0),
                                                ("prolate", 0.8, 0.0, 0.5),
                                                ("oblate", 0.8, 0.0, 0.0),
                                                ("prolate", 0.9, 1.0, 0.0)])
def test_energy_converges_with_order_four(kind, v, c0, grading):
    guess = spheroid_shape(v, kind=kind, c0=c0)      # rough σ, p; Newton must fix them
    energies, sigmas, ham = [], [], []
    for n in (16, 32, 64, 128):
        res = fem_solve(guess, n_elements=n, pole_grading=grading)
        assert res.residual < 1e-11
        assert res.area == pytest.approx(4 * np.pi, rel=1e-12)
        assert res.volume == pytest.approx(FOUR_PI_3 * v, rel=1e-12)
        energies.append(res.energy)
        sigmas.append(res.sigma)
        ham.append(res.hamiltonian_max)
    orders = observed_orders(energies)
    assert np.all((orders > 3.6) & (orders < 4.5)), orders
    assert np.all(observed_orders(sigmas) > 3.0)
    # conserved Hamiltonian of the arclength form vanishes (3.13); its
    # pointwise error is that of γ, O(h²)
    assert np.all(np.diff(np.log2(ham)) < -1.7), ham


def test_newton_failure_raises():
    with pytest.raises(FEMConvergenceError):
        fem_solve(spheroid_shape(0.6), n_elements=32, maxiter=2)
    # an FEM failure is a vesfem ConvergenceError like any other failed solve
    with pytest.raises(ConvergenceError):
        fem_solve(spheroid_shape(0.6), n_elements=32, maxiter=2)


def test_bad_parameters_raise_parameter_errors():
    guess = spheroid_shape(0.8)
    with pytest.raises(ParameterError, match=r"model must be one of sc, da, ade.*'bc'"):
        fem_solve(guess, model="bc")
    with pytest.raises(ParameterError, match="m0 and alpha"):
        fem_solve(guess, model="ade")
    with pytest.raises(ParameterError, match="c0 must be 0"):
        fem_solve(guess, model="da", c0=1.0)
    with pytest.raises(ParameterError, match="points"):
        fem_solve(guess, points=[0.0, 0.6, 0.5, 1.0])
    with pytest.raises(ParameterError, match="symmetric"):
        fem_solve(guess, points=[0.0, 0.2, 0.7, 1.0], mirror_symmetric=True)


def test_result_is_a_shape_plus_fem_information():
    n = 24
    res = fem_solve(spheroid_shape(0.8), n_elements=n)
    sh = res.shape
    assert isinstance(sh, Shape) and sh.branch == "prolate" and sh.model == Model("sc", v=0.8)
    assert sh.nodes == len(sh.s) == 2 * n + 1 and res.n_elements == n    # P2 nodes
    assert sh.s[0] == 0.0 and sh.r[0] == sh.r[-1] == 0.0
    assert sh.psi[0] == 0.0 and sh.psi[-1] == np.pi
    for name in ("energy", "bending_energy", "sigma", "pressure", "q", "area", "volume",
                 "mean_curvature_integral", "residual", "hamiltonian_max"):
        assert getattr(res, name) == getattr(sh, name)
    assert sh.symmetric                     # a prolate on a symmetric mesh
    assert sh.energy / (8 * np.pi) == sh.summary()["energy_over_8pi"]


# ---------------------------------------------------------------------------
# Legendre relations (3.22) and the scaling relation
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("c0", [0.0, 1.0])
def test_legendre_relation_dE_dv(c0):
    """∂E/∂V = P at fixed A, i.e. dE/dv = P · 4π/3 in R_A = 1 units."""
    v, n = 0.8, 48
    mid = fem_solve(spheroid_shape(v, c0=c0), n_elements=n)

    def central(dv):
        ep = fem_solve(mid.shape, n_elements=n, v=v + dv).energy
        em = fem_solve(mid.shape, n_elements=n, v=v - dv).energy
        return (ep - em) / (2 * dv)

    d1, d2 = central(2e-3), central(1e-3)
    dEdv = (4 * d2 - d1) / 3          # Richardson: O(dv⁴)
    # the discrete E_h(v) is the stationary value of the discrete Lagrangian, so
    # the relation holds on any mesh, up to the finite-difference error
    assert dEdv == pytest.approx(mid.pressure * FOUR_PI_3, rel=1e-6)
    assert abs(d2 - dEdv) < abs(d1 - dEdv) / 3


@pytest.mark.parametrize("kind,c0", [("prolate", 0.0), ("oblate", 0.0), ("prolate", 1.2)])
def test_scaling_relation(kind, c0):
    """Scaling r → λr: G is invariant, M ∝ λ, A ∝ λ², V ∝ λ³, so at a stationary
    point of Φ, 2σA − 3pV = 2c0 M − c0² A (for c0 = 0: 2σA = 3pV)."""
    res = fem_solve(spheroid_shape(0.75, kind=kind, c0=c0), n_elements=32)
    lhs = 2 * res.sigma * res.area - 3 * res.pressure * res.volume
    rhs = 2 * c0 * res.mean_curvature_integral - c0**2 * res.area
    assert abs(lhs - rhs) < 1e-9 * abs(3 * res.pressure * res.volume)


# ---------------------------------------------------------------------------
# ΔA and ADE (4.1), (4.14): an SC shape is a ΔA shape at its own M with
# Q = −2c0, Σ' = Σ + c0²/2, P' = P; an ADE shape is a ΔA shape with Q = q_ADE
# ---------------------------------------------------------------------------
def test_sc_da_ade_correspondence():
    c0, n = 1.0, 48
    sc = fem_solve(spheroid_shape(0.8, c0=c0), n_elements=n)
    da = fem_solve(sc.shape, model="da", n_elements=n, m=sc.mean_curvature_integral)
    assert da.q == pytest.approx(-2 * c0, abs=1e-8)
    assert da.sigma == pytest.approx(sc.sigma + 0.5 * c0**2, abs=1e-8)
    assert da.pressure == pytest.approx(sc.pressure, abs=1e-8)
    assert da.energy == pytest.approx(sc.bending_energy, rel=1e-10)
    assert da.shape.model == Model("da", v=0.8, m=sc.mean_curvature_integral)
    alpha, m0, c0a = 1.5, sc.mean_curvature_integral + 0.5, 0.5
    ade = fem_solve(sc.shape, model="ade", n_elements=n, m0=m0, alpha=alpha, c0=c0a)
    m = ade.mean_curvature_integral
    assert ade.q == pytest.approx(-2 * c0a + alpha * (m - m0), abs=1e-9)
    assert ade.energy == pytest.approx(ade.bending_energy - 2 * c0a * m + 2 * np.pi * c0a**2
                                       + 0.5 * alpha * (m - m0) ** 2, rel=1e-12)
    da2 = fem_solve(ade.shape, model="da", n_elements=n, m=m)
    assert da2.q == pytest.approx(ade.q, abs=1e-8)
    assert da2.bending_energy == pytest.approx(ade.bending_energy, rel=1e-10)


# ---------------------------------------------------------------------------
# cross-check with the collocation solver (independent discretisation)
# ---------------------------------------------------------------------------
def _agree(col, n=96):
    fem = fem_solve(col, n_elements=n)
    assert fem.energy == pytest.approx(col.energy, rel=1e-6)
    assert fem.sigma == pytest.approx(col.sigma, abs=1e-4)
    assert fem.pressure == pytest.approx(col.pressure, abs=1e-4)
    assert fem.mean_curvature_integral == pytest.approx(col.mean_curvature_integral, rel=1e-6)


def test_fem_agrees_with_collocation_v08(prolate08, oblate08):
    _agree(prolate08)
    _agree(oblate08)


@pytest.mark.parametrize("branch", ["prolate", "oblate"])
@pytest.mark.parametrize("v,c0", [(0.9, 0.0), (0.85, 1.0)])
def test_fem_agrees_with_collocation(branch, v, c0):
    _agree(solve_shape(Model("sc", v=v, c0=c0), branch))
