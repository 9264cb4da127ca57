"""The second variation for every azimuthal number m (vesfem.fem.azimuthal): the sphere
spectrum (3.37) for every (l, m), the h⁴ convergence of the Hermite elements, the rigid
zero modes, agreement with the axisymmetric (m = 0) code, an independent 3D energy
check (tests/fem/surface_energy.py) and the variational bound.

Literal numbers are analytic (sources in comments) or tolerances; nothing is
copied from a run.
"""
import dataclasses
import math

import numpy as np
import pytest

from tests.fem.surface_energy import (
    SurfaceQuadrature,
    mode_trial,
    polynomial_trial,
    rigid_trials,
)
from tests.shapes import neck_shape, necked_kissing_shape, sphere_shape
from vesfem.core.errors import ParameterError
from vesfem.core.model import SC_C0_UNITS, Model
from vesfem.core.state import Ensemble
from vesfem.fem import azimuthal as az
from vesfem.fem.azimuthal import MeridianFields, azimuthal_modes, max_resolved_m
from vesfem.fem.second_variation import shape_second_variation, sphere_spectrum
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.guesses import sphere_guess

L_MAX = 8


# ---------------------------------------------------------------------------
# shapes, solved once per module
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def stomatocyte06():
    return solve_shape(Model("sc", v=0.6, c0=0.0), "stomatocyte")


@pytest.fixture(scope="module")
def pear():
    """SC, c0 = 3, v = 0.8: up/down asymmetric, unstable to m = 0 (a saddle)."""
    return solve_shape(Model("sc", v=0.8, c0=3.0), "pear")


@pytest.fixture(scope="module")
def da_prolate():
    return solve_shape(Model("da", v=0.85, m=4 * math.pi * 1.0848), "prolate")


@pytest.fixture(scope="module")
def ade_prolate():
    return solve_shape(Model("ade", v=0.9, c0=0.0, m0=13.5, alpha=1.4), "prolate")


@pytest.fixture(scope="module")
def necked():
    """A solved necked SC shape, neck radius 0.0074 R_A (tests/shapes.py)."""
    return necked_kissing_shape(0.05)


def c0_units_sphere(radius=1.6, sigma_c0=0.3):
    """A sphere solved in C0 = 1 units (chapter 3): radius R = c0 R_A, σ̂ = σ + ½ and p
    on the sphere line p R² = 2σ̂R − 2 (3.28, q = −2)."""
    p = (2 * (sigma_c0 + 0.5) * radius - 2) / radius**2
    return solve(SC_C0_UNITS, sphere_guess(radius).scaled(radius), branch="sphere",
                 ensemble=Ensemble("sigma_p", sigma_hat=sigma_c0 + 0.5, p=p))


def on_sphere_line(shape, sigma):
    """The same unit sphere at another tension: p = 2σ̂ + q (R = 1, (3.28))."""
    sigma_hat = sigma + 0.5 * shape.c0**2
    return dataclasses.replace(shape, sigma=sigma, pressure=2 * sigma_hat + shape.q)


SPHERES = {
    "sc c0=1.5": lambda: solve_shape(Model("sc", v=1.0, c0=1.5), "sphere"),
    "sc c0=1.5 sigma=-5": lambda: on_sphere_line(
        solve_shape(Model("sc", v=1.0, c0=1.5), "sphere"), -5.0),
    "sc c0=-1 sigma=20": lambda: on_sphere_line(
        solve_shape(Model("sc", v=1.0, c0=-1.0), "sphere"), 20.0),
    "sc C0=1 units": c0_units_sphere,
    "da": lambda: solve_shape(Model("da", v=1.0, m=4 * math.pi), "sphere"),
    "ade c0=0": lambda: solve_shape(Model("ade", v=1.0, c0=0.0, m0=11.0, alpha=2.0), "sphere"),
    "ade c0=0.7": lambda: solve_shape(Model("ade", v=1.0, c0=0.7, m0=14.0, alpha=1.4),
                                      "sphere"),
}


# ---------------------------------------------------------------------------
# 1. the sphere: C_l^(2) of (3.37) for every l ≤ 8 and m ≤ l
# ---------------------------------------------------------------------------
def sphere_expected(shape, m, k):
    """The k lowest C_l, l ≥ max(m, 2) (l = 1 is the rigid translation, l = 0 is removed
    by δA = δV = 0).  Any model's sphere is stationary for G + σ̂A − pV + qM, which is
    the SC functional of c̄0 = −q/2 at σ = σ̂ − c̄0²/2 ((2.29), CONVENTIONS.md); for
    m = 0 the ΔA constraint δM = ∫K_G δn dA and the ADE term ∝ (δM)² vanish with δV
    on a sphere (K_G = 1/R²)."""
    sigma_hat = shape.sigma + 0.5 * shape.c0**2
    c0_bar = -0.5 * shape.q
    ls = np.arange(max(m, 2), L_MAX + 30)
    values = sphere_spectrum(ls, sigma_hat - 0.5 * c0_bar**2, shape.pressure, c0=c0_bar)
    order = np.argsort(values)
    return values[order][:k], ls[order][:k]


@pytest.mark.parametrize("name", list(SPHERES))
def test_sphere_spectrum_every_l_and_m(name):
    shape = SPHERES[name]()
    assert shape.converged and shape.area == pytest.approx(4 * math.pi, rel=1e-9)
    sigma_hat = shape.sigma + 0.5 * shape.c0**2
    # the sphere line (3.28) in R_A = 1 units, R = 1: p = 2σ̂ + q
    assert shape.pressure == pytest.approx(2 * sigma_hat + shape.q, abs=1e-8)
    if name == "sc C0=1 units":       # the Shape reports R_A = 1 units: σ = σ_c0 c0²
        assert shape.c0 == pytest.approx(1.6, rel=1e-9)
        assert shape.sigma == pytest.approx(0.3 * 1.6**2, rel=1e-8)
    worst = 0.0
    for m in range(L_MAX + 1):
        k = L_MAX + 1 - max(m, 2)              # l = max(m, 2) … 8
        modes = azimuthal_modes(shape, m, k=k)
        expected, ls = sphere_expected(shape, m, k)
        # the bending, tension and pressure scales of C_l (3.37)
        scale = (0.5 * (ls - 1) * ls * (ls + 1) * (ls + 2)
                 + ls * (ls + 1) * (abs(sigma_hat) + abs(shape.q) + 1) + abs(shape.pressure))
        err = np.abs(modes.eigenvalues - expected) / scale
        worst = max(worst, float(err.max()))
        # 1e-7 of the scale: the solved sphere is exact to its residual (1e-10), the
        # splines of its contour to O(h⁴) ~ 1e-9, and the default Hermite mesh resolves
        # l ≤ 8 to ~1e-8 of the bending scale (the convergence test below)
        assert np.all(err < 1e-7), (name, m, modes.eigenvalues, expected)
        # rigid motions: m = 0 translation along the axis, m = 1 translation ⊥ axis
        # (a sphere's rotations move no point along its normal)
        assert len(modes.zero_modes) == (1 if m <= 1 else 0)
        assert np.all(np.abs(modes.zero_modes) < 1e-6 * scale[0])
    print(f"{name}: worst |λ − C_l| / scale = {worst:.2e}")


# ---------------------------------------------------------------------------
# 2. convergence: O(h⁴) eigenvalues of cubic Hermite elements (an H² problem)
# ---------------------------------------------------------------------------
def test_sphere_eigenvalues_converge_like_h4(monkeypatch):
    """On an analytic sphere (exact fields, 2001 samples) against C_l exactly, uniform
    meshes of 12 … 96 elements: the observed order log2(e_n / e_2n) is the theoretical
    2(p − 1) = 4 of cubic (p = 3) C¹ elements for a fourth-order operator.

    The mesh is uniform here because the graded mesh of vesfem.fem.mesh.shape_points
    equidistributes |d²C_m/ds²|^(1/3), which on a constant-curvature contour is round-off
    noise: its meshes are irregular (h_min/h_max ≈ 0.06 at 64 elements) and not nested,
    so successive errors do not show a clean rate (graded meshes: the prolate test)."""
    sigma = 0.7
    shape = dataclasses.replace(sphere_shape(n=2001), sigma=sigma, pressure=2 * sigma,
                                residual=0.0)
    monkeypatch.setattr(az, "shape_points", lambda shape, n: np.linspace(0.0, 1.0, n + 1))
    sizes = [12, 24, 48, 96]
    for m in (0, 1, 2, 3):
        expected, _ = sphere_expected(shape, m, 3)
        err = np.array([np.abs(azimuthal_modes(shape, m, k=3, n_elements=n).eigenvalues
                               - expected) for n in sizes])
        orders = np.log2(err[:-1] / err[1:])
        print(f"m = {m}: errors {err[:, 0]}, orders {orders.min():.3f}…{orders.max():.3f}")
        # 4 ± 0.3: the pre-asymptotic h⁶ terms at 12 elements (≈ 0.5 rad each)
        assert np.all(orders > 3.7) and np.all(orders < 4.3), orders
        assert np.all(err[-1] < 1e-5 * expected)


def test_prolate_eigenvalues_converge_like_h4_on_graded_meshes(prolate08):
    """The solved prolate (v = 0.8, no exact spectrum) on the graded meshes the code
    uses: the order from successive differences, log2(|λ_n − λ_n/2| / |λ_2n − λ_n|),
    n = 32 … 512, is 4 for every m."""
    sizes = [32, 64, 128, 256, 512]
    for m in (0, 1, 2, 3):
        lam = np.array([azimuthal_modes(prolate08, m, k=2, n_elements=n).eigenvalues
                        for n in sizes])
        d = np.abs(np.diff(lam, axis=0))
        orders = np.log2(d[:-1] / d[1:])
        print(f"m = {m}: orders {orders.min():.3f}…{orders.max():.3f}")
        # ≥ 3.5: graded (not nested) meshes shift the constant by some %; the spline
        # error of the base shape (~1e-9) stays far below the differences (≥ 1e-7)
        assert np.all(orders > 3.5), orders


# ---------------------------------------------------------------------------
# 3. the rigid motions are zero modes
# ---------------------------------------------------------------------------
ZERO_SHAPES = ["prolate08", "oblate08", "stomatocyte06", "pear", "da_prolate", "necked"]


@pytest.mark.parametrize("name", ZERO_SHAPES)
def test_rigid_motions_are_zero_modes(name, request):
    shape = request.getfixturevalue(name)
    sizes = []
    for m, count in ((0, 1), (1, 2), (2, 0)):
        modes = azimuthal_modes(shape, m, k=4)
        assert len(modes.zero_modes) == count
        # the physical scale of the discretised operator at this m
        scale = float(np.max(np.abs(modes.eigenvalues)))
        # 1e-6 of it: the zero modes carry the discretisation error of an eigenvalue,
        # O(h⁴) of the operator (≤ 1e-7 relative on these meshes, the convergence
        # tests; largest at the neck) plus the base shape's solve error
        assert np.all(np.abs(modes.zero_modes) < 1e-6 * scale), (m, modes.zero_modes, scale)
        # the eigenvectors are the exact rigid motions (principal cosines)
        assert np.all(modes.zero_overlaps > 1 - 1e-6), modes.zero_overlaps
        sizes += [abs(x) / scale for x in modes.zero_modes]
    print(f"{name}: max |zero mode| / scale = {max(sizes):.1e}")


def test_zero_modes_shrink_with_the_base_shape_error():
    """The zero modes of a prolate come from the solve's error (its collocation residual
    and the splines through its nodes): solving to 1e-10 instead of 1e-6 shrinks them."""
    loose, tight = (solve_shape(Model("sc", v=0.8, c0=0.0), "prolate", tol=t)
                    for t in (1e-6, 1e-10))
    for m in (0, 1):
        a = np.max(np.abs(azimuthal_modes(loose, m, k=1).zero_modes))
        b = np.max(np.abs(azimuthal_modes(tight, m, k=1).zero_modes))
        print(f"m = {m}: tol 1e-6 → {a:.2e}, tol 1e-10 → {b:.2e}")
        assert b < 0.2 * a, (m, a, b)      # the residual falls 1e4-fold; ask for 5


def test_zero_modes_of_a_neck_shrink_with_the_mesh(necked):
    """At a narrow neck the mode mesh, not the base shape, limits the zero modes: halving
    the elements raises them by O(2⁴) (asked: 4)."""
    n = az.default_mode_elements(necked)
    coarse, fine = (azimuthal_modes(necked, 1, k=1, n_elements=k) for k in (n // 2, n))
    a, b = np.max(np.abs(coarse.zero_modes)), np.max(np.abs(fine.zero_modes))
    print(f"neck, m = 1: {n // 2} elements → {a:.2e}, {n} → {b:.2e}")
    assert b < a / 4


# ---------------------------------------------------------------------------
# 4. m = 0 is the axisymmetric second variation of vesfem.fem.second_variation
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["prolate08", "oblate08", "da_prolate", "ade_prolate",
                                  "pear"])
def test_m0_agrees_with_the_axisymmetric_code(name, request):
    """The P2 (ψ, r) FEM of second_variation converges to the Hermite m = 0 eigenvalues:
    at 200 elements it is closer than at its default mesh, and the remaining difference
    is below its own last step (a converging sequence's error bound)."""
    shape = request.getfixturevalue(name)
    lam = azimuthal_modes(shape, 0, k=3).eigenvalues
    _, coarse = shape_second_variation(shape, 4)
    _, fine = shape_second_variation(shape, 4, n_elements=200)
    coarse, fine = coarse.eigenvalues[:3], fine.eigenvalues[:3]
    err_fine = np.abs(fine - lam)
    print(f"{name}: Hermite {lam}, P2 {fine}, rel. diff {err_fine / np.abs(lam)}")
    # the same sign (the pear is unstable to m = 0) and 1e-3 relative even at 200 P2 elements
    assert np.all(err_fine < 1e-3 * np.abs(lam))
    assert np.all(err_fine < np.abs(fine - coarse) + 1e-9 * np.abs(lam))
    assert np.all(err_fine <= 0.5 * np.abs(coarse - lam) + 1e-9 * np.abs(lam))


@pytest.mark.slow
def test_m0_agrees_with_the_axisymmetric_code_at_800_elements(da_prolate):
    """The ΔA prolate, whose M constraint converges slowest in the P2 code: at 800
    elements the two agree to 1e-6 (measured P2 error ~h^4: 6e-3 at the default mesh)."""
    lam = azimuthal_modes(da_prolate, 0, k=3).eigenvalues
    _, fine = shape_second_variation(da_prolate, 4, n_elements=800)
    assert np.allclose(fine.eigenvalues[:3], lam, rtol=1e-6, atol=0)


# ---------------------------------------------------------------------------
# 5. the independent check: Φ of the perturbed 3D surface
# ---------------------------------------------------------------------------
def quadrature(shape, modes=None):
    """The (s, φ) rule of a shape: Gauss points between the mode mesh and spline knots."""
    breaks = np.asarray(shape.s, float) if modes is None else np.union1d(modes.s, shape.s)
    model = shape.model
    alpha = model.alpha if model.name == "ade" else None
    return SurfaceQuadrature(MeridianFields.of(shape), breaks, az.multipliers(shape),
                             n_gauss=4, alpha=alpha, area=shape.area)


EPS = 1e-3     # |δn| ≤ 1 (∫ δn² dA = 1): the perturbed surface stays smooth and embedded


@pytest.mark.parametrize("name,ms", [("prolate08", (0, 1, 2, 3)), ("ade_prolate", (0, 1, 2)),
                                     ("pear", (0, 1, 2))])
def test_eigenvalues_are_the_energy_of_the_perturbed_surface(name, ms, request):
    """λ = [Φ(ε) − 2Φ(0) + Φ(−ε)]/(2ε²) / ∫ δn² dA for the computed eigenvectors, with Φ
    integrated over the revolved 3D surface X + ε u cos(mφ) N (the eigenvalue
    convention of the module); for ADE at m = 0 Φ carries 2πα(M − m0)²/A."""
    shape = request.getfixturevalue(name)
    for m in ms:
        modes = azimuthal_modes(shape, m, k=2)
        quad = quadrature(shape, modes)
        for i, lam in enumerate(modes.eigenvalues):
            trial = mode_trial(quad, modes, i)
            norm = quad.norm2(trial)
            # the modes' own normalisation ∫ δn² dA = 1 (quadrature exact for cubics·r)
            assert norm == pytest.approx(1.0, rel=1e-8)
            energy = quad.hessian(trial, EPS) / norm
            print(f"{name} m = {m} #{i}: λ = {lam:.10g}, 3D {energy:.10g}, "
                  f"rel {energy / lam - 1:.1e}")
            # 1e-7: the Richardson residual O(ε⁴) and round-off (1e-16/ε² of the O(10)
            # densities) are ~1e-10; the rest is the derivation of Q, exact if correct
            assert energy == pytest.approx(lam, rel=1e-7, abs=1e-7)


@pytest.mark.parametrize("name", ["prolate08", "ade_prolate", "pear", "stomatocyte06"])
def test_shapes_are_stationary_points_of_the_3d_functional(name, request):
    """dΦ/dε = 0 for any axisymmetric δn = u(s), also one violating δA = δV = 0: the
    shape with its multipliers (σ̂, p, q) is a stationary point of the Lagrangian the 3D
    quadrature integrates (this fixes its signs and terms), while its single terms are
    not."""
    shape = request.getfixturevalue(name)
    quad = quadrature(shape)
    # u = ζ^j (u' = 0 at the poles); odd j vanish by symmetry on up/down-symmetric shapes
    diffs = [quad.first_difference(polynomial_trial(quad, 0, j), 1e-4) for j in (1, 2, 3, 4)]
    terms = max(abs(d[key]) for d in diffs for key in ("G", "A", "V", "M"))
    worst = max(abs(d["Phi"]) for d in diffs)
    print(f"{name}: max |dΦ/dε| = {worst:.1e}, its terms up to {terms:.1e}")
    assert terms > 1.0                          # the trials do move G, A, V and M
    # 1e-6 of the terms: the base shape's residual and spline error (≤ 1e-8) times
    # the O(100) stiffness, and O(ε⁴) of the extrapolated difference
    assert worst < 1e-6 * terms


@pytest.mark.parametrize("name", ["prolate08", "pear"])
def test_rigid_motions_cost_no_3d_energy(name, request):
    """The normal parts of the exact translations and rotation (no FEM): the 3D quadrature
    gives them zero second variation (the check of surface_energy.py itself)."""
    shape = request.getfixturevalue(name)
    quad = quadrature(shape)
    for m in (0, 1):
        for trial in rigid_trials(quad, m):
            energy = quad.hessian(trial, EPS) / quad.norm2(trial)
            # 1e-6 of the lowest eigenvalue scale (≥ 10 here): see the stationarity test
            assert abs(energy) < 1e-5, (m, energy)


# ---------------------------------------------------------------------------
# 6. the variational bound
# ---------------------------------------------------------------------------
def ritz_values(quad, trials, constraints=()):
    """Rayleigh–Ritz on span(trials): Q_ij by polarisation of the 3D second variation
    and G_ij = ∫ δn_i δn_j dA, restricted to the null space of the first variations
    ``constraints`` (keys of first_difference, e.g. "dA", "dV")."""
    n = len(trials)
    trials = [t * (1.0 / math.sqrt(quad.norm2(t))) for t in trials]   # ∫ δn² dA = 1
    diag = [quad.hessian(t, EPS) for t in trials]
    Q = np.diag(diag)
    for i in range(n):
        for j in range(i + 1, n):
            Q[i, j] = Q[j, i] = 0.5 * (quad.hessian(trials[i] + trials[j], EPS)
                                       - diag[i] - diag[j])
    G = np.array([[quad.norm2(a, b) for b in trials] for a in trials])
    Z = np.eye(n)
    if constraints:
        first = [quad.first_difference(t, 1e-4) for t in trials]
        C = np.array([[f[key] for f in first] for key in constraints])
        _, sv, vt = np.linalg.svd(C)
        Z = vt[int(np.sum(sv > 1e-10 * sv[0])):].T
    Qz, Gz = Z.T @ Q @ Z, Z.T @ G @ Z
    w, V = np.linalg.eigh(Gz)                       # G-orthonormal basis of the span
    B = V / np.sqrt(w)
    return np.sort(np.linalg.eigvalsh(B.T @ Qz @ B))


@pytest.mark.parametrize("m", [0, 1, 2, 3, 4])
def test_eigenvalues_lie_below_the_ritz_values_of_smooth_trials(m, prolate08):
    """Min–max: the j-th Ritz value of any trial space bounds the j-th eigenvalue from
    above.  Trials u = r^m z^j (δn = Re (x + iy)^m z^j, smooth with the pole conditions),
    for m = 0 restricted to δA = δV = 0; Q from the 3D energy, not from azimuthal.py.
    The spectrum bounded is the full one: physical eigenvalues and rigid zero modes."""
    quad = quadrature(prolate08)
    trials = [polynomial_trial(quad, m, j) for j in range(6 if m == 0 else 5)]
    ritz = ritz_values(quad, trials, ("dA", "dV") if m == 0 else ())
    modes = azimuthal_modes(prolate08, m, k=4)
    spectrum = np.sort(np.concatenate([modes.zero_modes, modes.eigenvalues]))
    k = min(len(ritz), len(spectrum))
    print(f"m = {m}: eigenvalues {spectrum[:k]}, Ritz {ritz[:k]}")
    # the Hermite eigenvalues lie above the exact ones by their discretisation error
    # (≤ 1e-7 relative, the convergence test), which the margin covers
    assert np.all(spectrum[:k] <= ritz[:k] + 1e-6 * np.abs(ritz[:k]) + 1e-6)


@pytest.mark.slow
def test_m0_bound_with_the_area_difference_constraint(da_prolate):
    """ΔA, m = 0: trials restricted to δA = δV = δM = 0 bound the constrained spectrum."""
    quad = quadrature(da_prolate)
    trials = [polynomial_trial(quad, 0, j) for j in range(7)]
    ritz = ritz_values(quad, trials, ("dA", "dV", "dM"))
    modes = azimuthal_modes(da_prolate, 0, k=4)
    spectrum = np.sort(np.concatenate([modes.zero_modes, modes.eigenvalues]))
    k = min(len(ritz), len(spectrum))
    assert np.all(spectrum[:k] <= ritz[:k] + 1e-6 * np.abs(ritz[:k]) + 1e-6)


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------
def test_bad_input_names_the_parameter(prolate08):
    with pytest.raises(ParameterError, match=r"\bm\b"):
        azimuthal_modes(prolate08, -1)
    with pytest.raises(ParameterError, match=r"\bm\b"):
        azimuthal_modes(prolate08, 1.5)
    n = 64
    too_many = max_resolved_m(prolate08, n) + 1
    assert too_many >= 2
    azimuthal_modes(prolate08, too_many - 1, k=1, n_elements=n)     # the limit itself works
    with pytest.raises(ParameterError, match=rf"m = {too_many}"):
        azimuthal_modes(prolate08, too_many, n_elements=n)
    with pytest.raises(ParameterError, match=r"\bk\b"):
        azimuthal_modes(prolate08, 2, k=0)
    failed = dataclasses.replace(prolate08, residual=float("nan"))
    with pytest.raises(ParameterError, match="shape"):
        azimuthal_modes(failed, 2)


# ---------------------------------------------------------------------------
# the solver: the m-split assembly and the hinted shift
# ---------------------------------------------------------------------------
@az.BilinearForm
def _direct_form(u, v, w):
    """B of (SV.3) by scikit-fem's assembly."""
    return az._pair(az._blocks(u, w), az._blocks(v, w), w)


@pytest.mark.parametrize("m", [0, 1, 2, 6])
def test_stiffness_is_the_form_at_each_m(m, pear):
    mesh = az.ModeMesh(pear, 256)
    f = mesh.f
    direct = _direct_form.assemble(mesh.basis, m=float(m), r=f["r"], cos=np.cos(f["psi"]),
                                   **mesh.coef)
    free = np.setdiff1d(np.arange(direct.shape[0]), mesh.fixed_dofs(m))
    a, b = direct[free][:, free].toarray(), mesh.stiffness(m)[free][:, free].toarray()
    assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a))


def _eigen_inputs(shape, m, n=256):
    mesh = az.ModeMesh(shape, n)
    free = np.setdiff1d(np.arange(mesh.metric.shape[0]), mesh.fixed_dofs(m))
    return mesh, mesh.stiffness(m)[free][:, free], mesh.metric[free][:, free]


@pytest.mark.parametrize("hint_of", [lambda lam: lam, lambda lam: 1.1 * lam,
                                     lambda lam: 50.0 * lam + 100.0, lambda lam: -lam - 100.0,
                                     lambda lam: math.nan])
def test_a_hinted_shift_gives_the_eigenvalues_of_bisection(hint_of, pear):
    """Good, near, far-above, far-below and missing hints: the same eigenvalues."""
    for m in (1, 3):
        mesh = az.ModeMesh(pear, 512)
        plain = azimuthal_modes(pear, m, 3, mesh=mesh)
        hinted = azimuthal_modes(pear, m, 3, mesh=mesh,
                                 hint=hint_of(min(plain.lowest, *plain.zero_modes, np.inf)))
        scale = max(1.0, abs(plain.lowest))
        assert np.allclose(hinted.eigenvalues, plain.eigenvalues, rtol=0, atol=1e-9 * scale)
        assert np.allclose(hinted.zero_modes, plain.zero_modes, rtol=0, atol=1e-9 * scale)


def test_the_shift_is_certified_below_the_spectrum(pear, monkeypatch):
    """A good hint takes two factorisations; every hint gives τ below λ_min and the
    Cholesky factor of H − τM, a wrong one by the fallback to bisection."""
    from scipy.linalg import cho_solve_banded, eigh

    from vesfem.fem import banded_eigen as be

    _, H, M = _eigen_inputs(pear, 3, 64)
    lam_min = eigh(H.toarray(), M.toarray(), eigvals_only=True)[0]
    h, mm = be._banded_upper(H, 3), be._banded_upper(M, 3)
    calls = []
    factor = be._factor
    monkeypatch.setattr(be, "_factor", lambda *args: calls.append(args[2]) or factor(*args))
    b = np.random.default_rng(1).standard_normal(H.shape[0])
    for hint in (lam_min, 3 * lam_min, -1e4, None):
        calls.clear()
        tau, upper = be._shift_below(h, mm, hint)
        assert tau < lam_min
        x = cho_solve_banded((upper, False), b)
        assert np.allclose((H - tau * M) @ x, b, rtol=0, atol=1e-8 * np.abs(b).max())
        if hint is lam_min:
            assert len(calls) == 2 and lam_min - tau < 2 * (0.25 * abs(lam_min) + 0.5)
        else:
            assert len(calls) > 2


def test_a_short_lanczos_try_that_fails_falls_back_and_an_unconverged_mode_raises(
        pear, monkeypatch):
    """The short first Lanczos try (SHORT_NCV vectors, SHORT_LANCZOS restarts) is only a
    shortcut: when it fails the full iteration gives the same eigenvalues, and when that
    fails too the solve raises ConvergenceError (lowest_of_m: nan)."""
    from vesfem.core.errors import ConvergenceError
    from vesfem.fem import banded_eigen as be
    from vesfem.fem.onsets import lowest_of_m

    mesh = az.ModeMesh(pear, 512)
    plain = azimuthal_modes(pear, 2, 3, mesh=mesh)
    monkeypatch.setattr(be, "SHORT_LANCZOS", 1)
    monkeypatch.setattr(be, "SHORT_NCV", 1)
    fallback = azimuthal_modes(pear, 2, 3, mesh=mesh)
    assert np.allclose(fallback.eigenvalues, plain.eigenvalues, rtol=1e-10, atol=0)
    monkeypatch.undo()
    neck = neck_shape(a=1e-3)             # far narrower than the default mesh resolves
    with pytest.raises(ConvergenceError, match="did not converge"):
        azimuthal_modes(neck, 1, 1)
    assert math.isnan(lowest_of_m(neck, 1))
