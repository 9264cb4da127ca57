"""The CLI's --check-fem / --stability reports (vesfem.fem.cross_check) on the
curvature-graded meshes of vesfem.fem.mesh.

Literal numbers are analytic (sources in comments) or tolerances; nothing is
copied from a run.
"""
import numpy as np
import pytest

from tests.fem.convergence import observed_orders
from tests.shapes import necked_kissing_shape
from vesfem.core.model import Model
from vesfem.fem.cross_check import fem_report, stability_report
from vesfem.fem.mesh import default_elements, shape_points
from vesfem.fem.newton import FEMConvergenceError
from vesfem.fem.second_variation import sphere_spectrum
from vesfem.fem.stability import analyse_point, centroid_offset, pear_seed
from vesfem.solver.branches import solve_shape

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
    col = solve_shape(Model("sc", v=v, c0=c0), branch)
    rep = fem_report(col)
    _check_report(col, rep)
    assert rep["fem_elements"] == default_elements(col)


def test_fem_report_ade_with_c0():
    """ADE with c0 ≠ 0: the FEM σ is the collocation's σ (ADE's weak form holds c0² A/2
    as the constant 2πc0² and shifts its σ dof by c0²/2)."""
    col = solve_shape(Model("ade", v=0.85, c0=1.5, m0=14.0, alpha=4.0), "prolate")
    _check_report(col, fem_report(col))


def test_fem_report_pear():
    """An up/down-asymmetric full-contour shape (the pear branch of the SC model)."""
    col = pear_seed(0.9, 6.5)
    assert not col.symmetric and abs(centroid_offset(col)) > 1e-3
    _check_report(col, fem_report(col))


def test_graded_mesh_stomatocyte_neck():
    """Stomatocyte: an inner sphere hanging from a narrow neck.  The graded mesh
    concentrates elements there; the FEM energy converges with order ≈ 4 on it
    (P2 ψ, DG-P1 γ: stationary value of the Lagrangian), uniform meshes converge
    far more slowly at these sizes."""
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
    orders = observed_orders(graded + [col.energy])[:2]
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
    anti = [l for l, p in zip(lam, rep["stability_parities"], strict=True) if p == -1]
    assert rep["stability_lowest_antisymmetric"] == anti[0]
    assert rep["stability_elements"] == default_elements(prolate08)
    assert rep["stability_constraints"] == ["A", "V"]
    # the same numbers on a finer mesh (the eigenvalues are converged)
    fine = stability_report(prolate08, n_modes=4, n_elements=2 * default_elements(prolate08))
    assert np.allclose(fine["stability_eigenvalues"], lam, rtol=1e-5)


def test_stability_report_is_analyse_point(prolate08):
    """The report formats the same computation as vesfem.fem.stability.analyse_point."""
    rep = stability_report(prolate08, n_modes=4)
    point = analyse_point(prolate08, n_modes=4)
    assert rep["stability_eigenvalues"] == [float(x) for x in point.eigenvalues]
    assert rep["stability_parities"] == point.parities
    assert rep["stable"] == point.stable and rep["stability_index"] == point.index
    assert rep["stability_lowest_antisymmetric"] == point.lowest_antisymmetric
    assert rep["stability_elements"] == point.elements


def test_stability_report_sphere_matches_C2():
    """The sphere (v = 1, σ free): lowest eigenvalue C_2^(2)(σ, p; 1) of (3.37)."""
    col = solve_shape(Model("sc", v=1.0, c0=0.0), "sphere")
    rep = stability_report(col, n_modes=3)
    expected = sorted(float(sphere_spectrum(l, col.sigma, col.pressure)) for l in (2, 3, 4))
    assert np.allclose(rep["stability_eigenvalues"], expected, rtol=1e-4)
    assert rep["stable"] == (expected[0] > 0)
    assert rep["stability_constraints"] == ["V"]     # (σ, V) ensemble at v = 1
