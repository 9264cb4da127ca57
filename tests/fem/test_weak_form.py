"""Physics checks of the independent scikit-fem discretisation (vesfem.fem.weak_form).

Literal numbers are analytic (sources in comments) or tolerances; nothing is
copied from a run.
"""
import numpy as np
import pytest

from tests.shapes import necked_kissing_shape
from vesfem.fem.weak_form import (
    FEMConvergenceError,
    _initial_state,
    _Problem,
    fem_solve,
    is_stable,
    make_points,
    second_variation,
    sphere_shape,
    sphere_spectrum,
    spheroid_shape,
)

FOUR_PI_3 = 4.0 * np.pi / 3.0


def _order(values):
    """Observed orders from a sequence computed on meshes halved each time."""
    d = np.abs(np.diff(values))
    return np.log2(d[:-1] / d[1:])


# ---------------------------------------------------------------------------
# discrete consistency: the assembled residual and Hessian are the exact
# first and second derivatives of the discrete Lagrangian
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("model,kw", [("sc", {}), ("da", {"m": 13.5}),
                                      ("ade", {"m0": 13.0, "alpha": 2.0})])
def test_gradient_and_hessian_match_finite_differences(model, kw):
    prob = _Problem(make_points(5, 0.3), model, 0.8, 0.7, **kw)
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
        zc = 0.5 * (res.z[0] + res.z[-1])
        radii_spread.append(np.ptp(np.hypot(res.r, res.z - zc)))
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
    orders = _order(energies)
    assert np.all((orders > 3.6) & (orders < 4.5)), orders
    assert np.all(_order(sigmas) > 3.0)
    # conserved Hamiltonian of the arclength form vanishes (3.13); its
    # pointwise error is that of γ, O(h²)
    assert np.all(np.diff(np.log2(ham)) < -1.7), ham


def test_newton_failure_raises():
    with pytest.raises(FEMConvergenceError):
        fem_solve(spheroid_shape(0.6), n_elements=32, maxiter=2)


# ---------------------------------------------------------------------------
# Legendre relations (3.22) and the scaling relation
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("c0", [0.0, 1.0])
def test_legendre_relation_dE_dv(c0):
    """∂E/∂V = P at fixed A, i.e. dE/dv = P · 4π/3 in R_A = 1 units."""
    v, n = 0.8, 48
    mid = fem_solve(spheroid_shape(v, c0=c0), n_elements=n)

    def central(dv):
        ep = fem_solve(mid.to_shape(), n_elements=n, v=v + dv).energy
        em = fem_solve(mid.to_shape(), n_elements=n, v=v - dv).energy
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
    da = fem_solve(sc.to_shape(), model="da", n_elements=n, m=sc.mean_curvature_integral)
    assert da.q == pytest.approx(-2 * c0, abs=1e-8)
    assert da.sigma == pytest.approx(sc.sigma + 0.5 * c0**2, abs=1e-8)
    assert da.pressure == pytest.approx(sc.pressure, abs=1e-8)
    assert da.energy == pytest.approx(sc.bending_energy, rel=1e-10)
    alpha, m0, c0a = 1.5, sc.mean_curvature_integral + 0.5, 0.5
    ade = fem_solve(sc.to_shape(), model="ade", n_elements=n, m0=m0, alpha=alpha, c0=c0a)
    m = ade.mean_curvature_integral
    assert ade.q == pytest.approx(-2 * c0a + alpha * (m - m0), abs=1e-9)
    assert ade.energy == pytest.approx(ade.bending_energy - 2 * c0a * m + 2 * np.pi * c0a**2
                                       + 0.5 * alpha * (m - m0) ** 2, rel=1e-12)
    da2 = fem_solve(ade.to_shape(), model="da", n_elements=n, m=m)
    assert da2.q == pytest.approx(ade.q, abs=1e-8)
    assert da2.bending_energy == pytest.approx(ade.bending_energy, rel=1e-10)


# ---------------------------------------------------------------------------
# second variation: sphere spectrum (3.37) and bifurcation lines (3.38)
# ---------------------------------------------------------------------------
def _thesis_C2(l, sigma, p, R):
    """(3.37) verbatim, C0 = 1 units."""
    return (0.5 * (l - 1) * l * (l + 1) * (l + 2) - R * l * (l + 1)
            + R**2 * (0.5 + sigma) * (1 + l * (l + 1) / 2) - p * R**3)


def _mode(sv, l):
    idx = np.flatnonzero(sv.dominant_l == l)
    assert len(idx) == 1, (l, sv.dominant_l)
    return idx[0]


@pytest.mark.parametrize("c0", [0.0, 1.5])
@pytest.mark.parametrize("sigma", [-2.0, 0.5, 3.0])
def test_sphere_spectrum_matches_C2(c0, sigma):
    res = fem_solve(sphere_shape(sigma, c0=c0), n_elements=40)
    sv = second_variation(res, n_modes=5)
    for l in (2, 3, 4):
        k = _mode(sv, l)
        expected = sphere_spectrum(l, sigma, res.pressure, c0=c0)
        if c0 != 0:    # the same number from (3.37) in C0 = 1 units: R = c0 R_A
            assert expected == pytest.approx(
                _thesis_C2(l, sigma / c0**2, res.pressure / c0**3, c0), rel=1e-12)
        scale = 0.5 * (l - 1) * l * (l + 1) * (l + 2)
        assert abs(sv.eigenvalues[k] - expected) < 1e-4 * scale
        # even l keep the up/down symmetry, odd l break it
        assert sv.parity[k] == pytest.approx(1.0 if l % 2 == 0 else -1.0, abs=1e-8)
        assert sv.legendre_weights[k, l] > 0.99


def test_sphere_spectrum_converges_with_order_four():
    errs = []
    for n in (12, 24, 48):
        res = fem_solve(sphere_shape(1.0), n_elements=n)
        sv = second_variation(res, n_modes=3)
        errs.append(abs(sv.eigenvalues[_mode(sv, 2)] - sphere_spectrum(2, 1.0, res.pressure)))
    assert np.all(np.log2(np.array(errs[:-1]) / np.array(errs[1:])) > 3.5), errs


@pytest.mark.parametrize("c0", [0.0, 1.5])
@pytest.mark.parametrize("l", [2, 3])
def test_eigenvalue_crosses_zero_on_l_line(c0, l):
    """C_l^(2) vanishes on σ_l = −½ + 2/R0 − l(l+1)/R0², p_l = −2[l(l+1) − R0]/R0³ (3.38);
    in R_A = 1 units (R0 = c0, Σ = c0² σ, P = c0³ p): Σ_l = −c0²/2 + 2c0 − l(l+1),
    P_l = −2[l(l+1) − c0] (the c0 → 0 limit is regular)."""
    if c0 != 0:
        R0 = c0
        sig_l = (-0.5 + 2 / R0 - l * (l + 1) / R0**2) * c0**2
        p_l = -2 * (l * (l + 1) - R0) / R0**3 * c0**3
    else:
        sig_l, p_l = -l * (l + 1), -2.0 * l * (l + 1)
    lam, pres = [], []
    for sig in (sig_l - 0.25, sig_l + 0.25):
        res = fem_solve(sphere_shape(sig, c0=c0), n_elements=32)
        sv = second_variation(res, n_modes=5)
        lam.append(sv.eigenvalues[_mode(sv, l)])
        pres.append(res.pressure)
    assert lam[0] < 0 < lam[1]
    w = lam[0] / (lam[0] - lam[1])            # linear in σ on the sphere line
    assert sig_l - 0.25 + 0.5 * w == pytest.approx(sig_l, abs=1e-3)
    assert pres[0] + w * (pres[1] - pres[0]) == pytest.approx(p_l, abs=2e-3)


def test_sphere_stability_flips_at_l2_line():
    # l = 2 is the first line crossed when σ decreases (Σ_2 = −6 for c0 = 0, (3.38))
    assert is_stable(fem_solve(sphere_shape(-5.5), n_elements=24))
    assert not is_stable(fem_solve(sphere_shape(-6.5), n_elements=24))


# ---------------------------------------------------------------------------
# second variation of the prolate (c0 = 0, v = 0.8)
# ---------------------------------------------------------------------------
def test_prolate_modes_symmetric_and_antisymmetric():
    res = fem_solve(spheroid_shape(0.8), n_elements=48)
    sv = second_variation(res, n_modes=8)
    assert sv.base_symmetric
    assert np.all(np.abs(np.abs(sv.parity) - 1) < 1e-8)        # every mode has a parity
    assert sv.symmetric.any() and sv.antisymmetric.any()
    # antisymmetric (up/down-breaking) modes leave L unchanged and have odd δn
    assert np.all(np.abs(sv.delta_length[sv.antisymmetric]) < 1e-10)
    dn = sv.delta_n
    mirror = sv.parity[:, None] * dn[:, ::-1]
    assert np.max(np.abs(dn - mirror)) < 1e-9 * np.max(np.abs(dn))
    # the eigenvalues converge with the mesh (h⁴ for the energy ⇒ fast here)
    sv2 = second_variation(fem_solve(spheroid_shape(0.8), n_elements=96), n_modes=4)
    assert np.allclose(sv.eigenvalues[:4], sv2.eigenvalues, rtol=1e-3)
    # prolates are the stable ground state of the SC model at c0 = 0 for this v
    # (Seifert, Berndl & Lipowsky 1991; thesis ch. 4)
    assert sv.is_stable()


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
    from vesfem.core.model import Model
    from vesfem.solver.branches import solve_shape

    _agree(solve_shape(Model("sc", v=v, c0=c0), branch))


# ---------------------------------------------------------------------------
# fem_report / stability_report (the CLI's --check-fem / --stability), graded meshes
# ---------------------------------------------------------------------------
from vesfem.fem.weak_form import default_elements, fem_report, shape_points, stability_report  # noqa: E402

REPORT_KEYS = {"fem_energy", "fem_sigma", "fem_pressure", "fem_energy_difference",
               "fem_sigma_difference", "fem_pressure_difference", "fem_elements"}


def _check_report(col, rep):
    assert REPORT_KEYS <= set(rep)
    assert rep["fem_energy_difference"] == pytest.approx(
        (rep["fem_energy"] - col.energy) / max(abs(col.energy), 1.0), abs=1e-15)
    assert rep["fem_sigma_difference"] == pytest.approx(rep["fem_sigma"] - col.sigma, abs=1e-14)
    assert abs(rep["fem_energy_difference"]) < 1e-6            # issue 5
    assert abs(rep["fem_sigma_difference"]) < 1e-4
    assert abs(rep["fem_pressure_difference"]) < 1e-4
    assert rep["fem_residual"] < 1e-9


@pytest.mark.parametrize("branch,v,c0", [("prolate", 0.95, 0.0), ("prolate", 0.6, 0.0),
                                         ("prolate", 0.85, 1.0), ("oblate", 0.6, 0.0),
                                         ("oblate", 0.7, -1.0)])
def test_fem_report_default_mesh(branch, v, c0):
    from vesfem.core.model import Model
    from vesfem.solver.branches import solve_shape

    col = solve_shape(Model("sc", v=v, c0=c0), branch)
    rep = fem_report(col)
    _check_report(col, rep)
    assert rep["fem_elements"] == default_elements(col)


def test_fem_report_pear():
    """An up/down-asymmetric full-contour shape (the pear branch of the SC model)."""
    from vesfem.fem.stability import asymmetry, pear_seed

    col = pear_seed(0.9, 6.5)
    assert not col.symmetric and abs(asymmetry(col)) > 1e-3
    _check_report(col, fem_report(col))


def test_graded_mesh_stomatocyte_neck():
    """Stomatocyte: an inner sphere hanging from a narrow neck.  The graded mesh
    concentrates elements there; the FEM energy converges with order ≈ 4 on it
    (P2 ψ, DG-P1 γ: stationary value of the Lagrangian), uniform meshes converge
    far more slowly at these sizes."""
    from vesfem.core.model import Model
    from vesfem.solver.branches import solve_shape

    col = solve_shape(Model("sc", v=0.5), "stomatocyte")
    a = col.neck_radius
    assert a is not None and a < 0.1
    _check_report(col, fem_report(col))
    pts = shape_points(col, 64)
    h = np.diff(pts) * col.length
    tn = col.s[1:-1][np.argmin(np.where(col.r[1:-1] == a, 0, 1))] / col.length
    i = min(np.searchsorted(pts, tn), len(h)) - 1
    assert h[i] < 0.5 * np.median(h)            # smaller elements at the neck
    graded, uniform = [], []
    for n in (64, 128, 256):
        graded.append(fem_report(col, n)["fem_energy"])
        uniform.append(fem_report(col, n, curvature_fraction=0.0)["fem_energy"])
    orders = _order(graded + [col.energy])[:2]
    assert np.all(orders > 3.0), orders
    assert abs(graded[-1] - col.energy) < abs(uniform[-1] - col.energy) / 4


def test_fem_report_necked_shape():
    """A narrow neck (a of order 1e-3 R_A): the default mesh adds elements for
    the neck (default_elements) and still agrees with collocation to 1e-6 in E
    and 1e-4 in σ, p."""
    col = necked_kissing_shape()
    a = col.neck_radius
    assert a is not None and a < 3e-3
    rep = fem_report(col)
    assert rep["fem_elements"] == default_elements(col) > 128 + 64 * 5   # > 5 halvings below 0.1
    _check_report(col, rep)


def test_fem_report_raises_on_newton_failure(prolate08):
    with pytest.raises(FEMConvergenceError):
        fem_report(prolate08, maxiter=1, tol=1e-30)


def test_stability_report_fields(prolate08):
    rep = stability_report(prolate08, n_modes=4)
    lam = rep["stability_eigenvalues"]
    assert len(lam) == 4 and lam == sorted(lam)
    assert rep["stable"] == (lam[0] > 0)
    assert rep["stability_index"] == sum(l < 0 for l in lam)
    assert set(rep["stability_parities"]) <= {-1, 1}
    anti = [l for l, p in zip(lam, rep["stability_parities"]) if p == -1]
    assert rep["stability_lowest_antisymmetric"] == anti[0]
    # the same numbers on a finer mesh (the eigenvalues are converged)
    fine = stability_report(prolate08, n_modes=4, n_elements=2 * default_elements(prolate08))
    assert np.allclose(fine["stability_eigenvalues"], lam, rtol=1e-5)


def test_stability_report_sphere_matches_C2():
    """The sphere (v = 1, σ free): lowest eigenvalue C_2^(2)(σ, p; 1) of (3.37)."""
    from vesfem.core.model import Model
    from vesfem.solver.branches import solve_shape

    col = solve_shape(Model("sc", v=1.0, c0=0.0), "sphere")
    rep = stability_report(col, n_modes=3)
    expected = sorted(float(sphere_spectrum(l, col.sigma, col.pressure)) for l in (2, 3, 4))
    assert np.allclose(rep["stability_eigenvalues"], expected, rtol=1e-4)
    assert rep["stable"] == (expected[0] > 0)
