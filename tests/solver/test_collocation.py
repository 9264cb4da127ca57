"""Collocation solves: convergence, Legendre relations (3.22), scaling, near-sphere limit (3.40)."""
import math

import numpy as np
import pytest
from scipy.interpolate import interp1d

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import SC_C0_UNITS, Model
from vesfem.core.state import Ensemble, Guess
from vesfem.core.units import Units
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import AREA_AND_VOLUME, _BoundaryValueProblem, solve
from vesfem.solver.guesses import guess_from_contour, spheroid_with_volume
from vesfem.solver.mesh_adaptation import collocate, residual_mesh, rms_residuals, state_on
from vesfem.solver.sc_shapes import initial_guess


def on_uniform_mesh(g: Guess, n: int) -> Guess:
    x = np.linspace(0.0, 1.0, n)
    return Guess(x, interp1d(g.x, g.y, kind="cubic")(x), g.lengths, g.sigma_hat, g.p, g.q)


def refined(g: Guess) -> Guess:
    x = np.sort(np.concatenate([g.x, 0.5 * (g.x[1:] + g.x[:-1])]))
    return Guess(x, interp1d(g.x, g.y, kind="cubic")(x), g.lengths, g.sigma_hat, g.p, g.q)


def test_diagnostics_of_a_solve(prolate08):
    s = prolate08
    assert s.area == pytest.approx(4 * math.pi, rel=1e-12)
    assert s.volume == pytest.approx(4 * math.pi * 0.8 / 3, rel=1e-12)
    assert s.residual < 1e-7
    assert s.hamiltonian_max < 1e-8
    # C_p = C_m at both poles, ψ from 0 to π
    assert s.c_parallel[0] == s.c_meridional[0] and s.psi[-1] == pytest.approx(math.pi)


def test_energy_converged_under_refinement(prolate08):
    """Relative change of E below 1e-8 when the converged mesh is refined twice."""
    model = Model("sc", v=0.8)
    g = refined(refined(prolate08.state.warm))
    fine = solve(model, g, remesh=False)
    assert abs(fine.energy - prolate08.energy) / prolate08.energy < 1e-8
    assert fine.nodes >= 4 * prolate08.nodes - 3


def test_fourth_order_convergence_on_fixed_meshes(prolate08):
    """3-stage Lobatto collocation: energy error ∝ N⁻⁴ on uniform meshes."""
    model = Model("sc", v=0.8)
    ref = solve(model, refined(prolate08.state.warm), tol=1e-10)
    errors = []
    for n in (20, 40, 80):
        s = solve(model, on_uniform_mesh(ref.state.warm, n), tol=1.0, max_nodes=n,
                  hamiltonian_tol=1.0, remesh=False)
        assert s.nodes == n
        errors.append(abs(s.energy - ref.energy))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.6) & (orders < 4.6)), orders


def test_half_and_full_contour_agree(prolate08):
    g = guess_from_contour(spheroid_with_volume(0.8, prolate=True), symmetric=False, q=0.0)
    full = solve(Model("sc", v=0.8), g, branch="prolate")
    assert full.energy == pytest.approx(prolate08.energy, rel=1e-9)
    assert full.sigma == pytest.approx(prolate08.sigma, rel=1e-7)
    assert full.pressure == pytest.approx(prolate08.pressure, rel=1e-7)
    assert not full.symmetric and prolate08.symmetric


@pytest.mark.parametrize("branch", ["prolate", "oblate"])
def test_scale_invariance_relation(branch, prolate08, oblate08):
    """c0 = 0: E(λ²A, λ³V) = E(A, V) and (3.22) give 2σA = 3pV."""
    s = prolate08 if branch == "prolate" else oblate08
    assert 2 * s.sigma * s.area == pytest.approx(3 * s.pressure * s.volume, rel=1e-8)


def energy_c0_units(area, volume, branch="prolate"):
    """E(A, V) in C0 = 1 units, via v and c0 = R_A."""
    ra = math.sqrt(area / (4 * math.pi))
    v = volume / (4 * math.pi * ra**3 / 3)
    return solve_shape(Model("sc", v=v, c0=ra), branch)


@pytest.mark.parametrize("branch", ["prolate", "oblate"])
def test_legendre_relations(branch):
    """∂E/∂A = −σ and ∂E/∂V = p at C0 = 1 (3.22), by central differences."""
    ra, v = 2.0, 0.85
    area, volume = 4 * math.pi * ra**2, 4 * math.pi * ra**3 * v / 3
    s = energy_c0_units(area, volume, branch)
    h_a, h_v = 1e-4 * area, 1e-4 * volume
    de_da = (energy_c0_units(area + h_a, volume, branch).energy
             - energy_c0_units(area - h_a, volume, branch).energy) / (2 * h_a)
    de_dv = (energy_c0_units(area, volume + h_v, branch).energy
             - energy_c0_units(area, volume - h_v, branch).energy) / (2 * h_v)
    assert de_da == pytest.approx(-s.sigma_c0, rel=1e-5)
    assert de_dv == pytest.approx(s.pressure_c0, rel=1e-5)


def test_sphere_energy_and_multipliers():
    for c0 in (0.0, 1.5):
        s = solve_shape(Model("sc", v=1.0, c0=c0), "sphere")
        # solved at fixed (σ, p), the sphere's R_A (hence c0) is a result, close to the request
        assert s.c0 == pytest.approx(c0, rel=1e-7, abs=1e-12)
        # (3.32)
        assert s.energy == pytest.approx(2 * math.pi * (2 - s.c0) ** 2, rel=1e-9, abs=1e-9)
        assert np.allclose(s.r**2 + (s.z + 1) ** 2, 1.0, atol=1e-8)
        # its multipliers lie on the sphere line (3.28), here in C0 = 1 units (R = c0)
        if c0:
            expected = (1 + 2 * s.sigma_c0) / c0 - 2 / c0**2
            assert s.pressure_c0 == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("c0", [0.0, 3.0])
def test_near_sphere_energy_slope_eq_3_40(c0):
    """[E − E0(R_V)]/2π = (R_V² − 4R_V + 12)Δ + O(Δ^{3/2}) in C0 = 1 units (3.40).

    In R_A = 1 units R_V = c0 v^{1/3} (C0 = 1 units) and E0(R_V) = 2π(2 − R_V)².
    The relative error of the slope must shrink like Δ^{1/2}.
    """
    errs, deltas = [], []
    for v in (0.995, 0.99875):
        s = solve_shape(Model("sc", v=v, c0=c0), "prolate")
        rv, delta = c0 * v ** (1 / 3), s.excess_area
        slope = (s.energy - 2 * math.pi * (2 - rv) ** 2) / (2 * math.pi * delta)
        errs.append(abs(slope / (rv**2 - 4 * rv + 12) - 1))
        deltas.append(delta)
    assert errs[1] < 0.05
    order = math.log(errs[0] / errs[1]) / math.log(deltas[0] / deltas[1])
    assert 0.35 < order < 0.7, order


def test_no_shape_when_not_converged():
    g = initial_guess("prolate", 0.6, 0.0)   # a spheroid is far from the v = 0.6 prolate
    with pytest.raises(ConvergenceError, match="did not converge"):
        solve(Model("sc", v=0.6), g, max_nodes=300)


def test_ade_shape_is_the_same_in_c0_units():
    """An ADE prolate solved in C0 = 1 units (lengths in 1/C0, m0 → m0 c0, A = 4π c0²,
    V = 4π v c0³/3) is the R_A = 1 shape: the same W (4.14), σ, p and model."""
    model = Model("ade", v=0.9, c0=1.5, m0=13.0, alpha=1.4)
    ra = solve_shape(model, "prolate", tol=1e-9)
    c0 = model.c0
    ensemble = Ensemble("AV", area=4 * math.pi * c0**2, volume=4 * math.pi * model.v * c0**3 / 3)
    in_c0 = solve(model.in_c0_units(), ra.state.warm.scaled(c0), branch="prolate",
                  ensemble=ensemble, tol=1e-9)
    assert in_c0.units is Units.C0 and ra.units is Units.R_A
    assert in_c0.energy == pytest.approx(ra.energy, rel=1e-8)
    assert in_c0.sigma == pytest.approx(ra.sigma, rel=1e-7)
    assert in_c0.pressure == pytest.approx(ra.pressure, rel=1e-7)
    assert in_c0.model.m0 == pytest.approx(model.m0, rel=1e-10)
    assert in_c0.model.c0 == pytest.approx(c0, rel=1e-10)
    # the ADE condition q = −2 c0 + α (m − m0) of (4.14) holds in R_A = 1 units
    assert in_c0.q == pytest.approx(-2 * c0 + model.alpha * (in_c0.m - model.m0), abs=1e-7)


def test_c0_units_need_explicit_targets():
    with pytest.raises(ParameterError, match="targets"):
        solve(SC_C0_UNITS, initial_guess("prolate", 0.8, 1.0))


@pytest.mark.parametrize("length_scale", [0.5, 3.0])
def test_integral_scaling_leaves_the_solution_unchanged(length_scale, prolate08):
    """A, V and M are collocated divided by a sphere's (the round-off floor of a large
    vesicle with a narrow neck, module docstring); the solution does not depend on
    the factor: another length scale gives the same shape to the solver's accuracy."""
    from scipy.integrate import solve_bvp

    from vesfem.solver.collocation import AREA_AND_VOLUME, _BoundaryValueProblem

    # the ΔA model at the prolate's own m: A, V and M are all collocated
    model = Model("da", v=0.8, m=1.001 * prolate08.mean_curvature_integral)
    guess = prolate08.state.warm
    out = []
    for scale in (None, length_scale):
        prob = _BoundaryValueProblem(model, AREA_AND_VOLUME, True, 0.5, scale)
        sol = solve_bvp(prob.fun, prob.bc, guess.x, prob.active(guess.y), p=prob.pack(guess),
                        fun_jac=prob.fun_jac, bc_jac=prob.bc_jac, tol=1e-8)
        assert sol.status == 0
        full = prob.full_state(sol)
        assert full[5, -1] == pytest.approx(2 * math.pi, rel=1e-10)      # A/2 on the half
        assert full[6, -1] == pytest.approx(2 * math.pi * 0.8 / 3, rel=1e-10)
        out.append((sol.p, full[8, -1]))
    np.testing.assert_allclose(out[0][0], out[1][0], rtol=1e-7)
    assert out[0][1] == pytest.approx(out[1][1], rel=1e-9)              # G


def _problem(model: Model, g: Guess):
    prob = _BoundaryValueProblem(model, AREA_AND_VOLUME, g.symmetric, 0.5)
    return prob, prob.active(g.y), prob.pack(g)


def test_residual_estimate_is_solve_bvps(prolate08):
    """rms_residuals reproduces solve_bvp's own estimate, and state_on its interpolant."""
    from scipy.integrate import solve_bvp

    model = Model("sc", v=0.8)
    prob, y, params = _problem(model, prolate08.state.warm)
    sol = solve_bvp(prob.fun, prob.bc, prolate08.state.warm.x, y, p=params, fun_jac=prob.fun_jac,
                    bc_jac=prob.bc_jac, tol=1e-7)
    rms, f, middle = rms_residuals(prob.fun, sol.x, sol.y, sol.p)
    np.testing.assert_allclose(rms, sol.rms_residuals, rtol=1e-6)
    assert middle < 0.05 * 1e-7     # a converged collocation solution
    new = residual_mesh(sol.x, rms, 1e-7)
    np.testing.assert_allclose(state_on(sol.x, sol.y, f, new), sol.sol(new), atol=1e-14)


def test_residual_mesh_needs_fewer_nodes_for_the_same_error(prolate08):
    """Equidistributing the residual meets tol with fewer nodes than solve_bvp's node
    insertion from the same guess, at an energy error as small."""
    model = Model("sc", v=0.8)
    ref = solve_shape(model, "prolate", tol=1e-10)
    guess = initial_guess("prolate", 0.8, 0.0)
    inserted = solve(model, guess, branch="prolate", remesh=False)
    equidistributed = solve(model, guess, branch="prolate", remesh=True)
    assert equidistributed.residual < 1e-7
    assert equidistributed.nodes < 0.97 * inserted.nodes
    errors = [abs(s.energy - ref.energy) / ref.energy for s in (inserted, equidistributed)]
    assert errors[1] < 1.5 * errors[0] and errors[1] < 3e-11, errors


def test_warm_step_converges_in_one_round(prolate08):
    """From a solved shape the next continuation step needs one Newton round of solve_bvp
    and no node insertion: the residual mesh leaves a margin of 2 below tol."""
    prob, y, params = _problem(Model("sc", v=0.79), prolate08.state.warm)
    sol = collocate(prob, prolate08.state.warm.x, y, params, 1e-7, 20000)
    assert sol.status == 0 and sol.niter == 1
    assert np.max(sol.rms_residuals) < 1e-7


def test_energy_converges_with_the_residual_tolerance():
    """On residual meshes h ∝ tol^(1/3) (the residual is ∝ h³), so the nodes grow by
    10^(1/3) and the energy error, ∝ h⁴, falls by 10^(4/3) per decade of tol."""
    model = Model("sc", v=0.8)
    ref = solve_shape(model, "prolate", tol=1e-11)
    coarse = solve_shape(model, "prolate", tol=1e-4).state.warm
    shapes = [solve(model, coarse, tol=tol, remesh=True) for tol in (1e-6, 1e-7, 1e-8)]
    nodes = np.array([s.nodes for s in shapes], float)
    errors = np.array([abs(s.energy - ref.energy) / ref.energy for s in shapes])
    assert np.all((nodes[1:] / nodes[:-1] > 1.8) & (nodes[1:] / nodes[:-1] < 2.6)), nodes
    orders = np.log10(errors[:-1] / errors[1:])
    assert np.all((orders > 1.1) & (orders < 1.6)), (errors, orders)
