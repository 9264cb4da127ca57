"""Stability of branches (vesfem.fem.stability, issue 5): physics relations, not run outputs.

Literal numbers are analytic (sources in comments) or tolerances.  The located
points (C^pear, the oblate spinodal) are computed here and only *related* to
other computed quantities: an independent continuation of the pear branch, the
sign of the eigenvalue on either side, the pitchfork normal form.
"""
import numpy as np
import pytest

from vesfem.core.model import Model
from vesfem.fem.cross_check import stability_report
from vesfem.fem.second_variation import sphere_spectrum
from vesfem.fem.stability import (
    analyse_point,
    centroid_offset,
    classify_branch,
    locate_bifurcation_by_continuation,
    locate_instability,
    lowest_eigenvalue,
    pear_seed,
    symmetric_branch,
)
from vesfem.solver.branches import solve_shape
from vesfem.solver.continuation import follow

# State points.  The C^pear search grids bracket the crossing of the lowest
# antisymmetric eigenvalue; the pear starts are where the l = 2 + l = 3 guess of
# pear_seed converges to an asymmetric shape (further from C^pear it gives the prolate).
PEAR_CASES = {
    0.9: dict(grid=(6.5, 7.0), pear_start=6.5),
    0.85: dict(grid=(4.5, 5.0, 5.5), pear_start=4.9),
}


@pytest.fixture(scope="module", params=sorted(PEAR_CASES))
def pear_case(request):
    v = request.param
    case = PEAR_CASES[v]
    branch = symmetric_branch(v, case["grid"])
    model = Model("sc", v=v, c0=case["grid"][0])
    classified = classify_branch(branch, "c0", n_modes=6)
    ins = locate_instability(branch, "c0", model=model, classified=classified, xtol=1e-7)
    pear = pear_seed(v, case["pear_start"])
    bif = locate_bifurcation_by_continuation(pear, "c0", direction=+1.0)
    return dict(v=v, model=model, branch=branch, classified=classified, ins=ins, bif=bif)


# ---------------------------------------------------------------------------
# C^pear: eigenvalue crossing on the prolate branch = pitchfork of the pear branch
# ---------------------------------------------------------------------------
def test_pear_instability_matches_continuation(pear_case):
    ins, bif = pear_case["ins"], pear_case["bif"]
    lo, hi = ins.bracket
    assert lo < ins.value < hi
    # the pear branch was started on the symmetric-stable side and approached the
    # symmetric branch: its asymmetry falls monotonically toward the bifurcation
    a = np.abs(bif.asymmetries)
    assert np.all(np.diff(a) < 0) and a[-1] < 0.3 * a[0]
    assert np.all(bif.values < bif.value)
    assert bif.spread < 1e-4                        # extrapolation error estimate
    assert abs(bif.value - ins.value) < 1e-3        # issue 5
    # pitchfork scaling: c is even in the amplitude, so a² is linear in c near c*
    a2 = bif.asymmetries[-3:] ** 2
    slopes = np.diff(a2) / np.diff(bif.values[-3:])
    assert slopes[0] < 0 and slopes[1] < 0
    assert slopes[1] == pytest.approx(slopes[0], rel=0.2)


def test_eigenvalue_changes_sign_exactly_at_located_point(pear_case):
    ins, model = pear_case["ins"], pear_case["model"]
    start = ins.shape
    delta = 1e-3
    lam = {}
    for side in (-1, +1):
        c = ins.value + side * delta
        shape = list(follow(start, Model("sc", v=model.v, c0=ins.value), "c0", [c],
                            on_failure="raise"))[-1]
        point = analyse_point(shape, n_modes=4)
        lam[side] = point.lowest_antisymmetric
        # classification follows the side of the located point
        assert point.stable == (side < 0)
        assert point.label == ("stable" if side < 0 else "saddle")
        assert point.index == (0 if side < 0 else 1)
    assert lam[-1] > 0 > lam[+1]
    # and it crosses linearly, with the slope of the bracketing secant
    assert lam[-1] == pytest.approx(-ins.slope * delta, rel=0.1)
    assert lam[+1] == pytest.approx(ins.slope * delta, rel=0.1)
    # branch points are classified by the side of the crossing they lie on
    for point in pear_case["classified"]:
        assert point.stable == (point.value < ins.value)
        assert point.parities[0] == -1 or point.stable   # the unstable mode breaks up/down symmetry


def test_pear_branch_exchange_of_stability(pear_case):
    """Near a pitchfork the bifurcating branch has the opposite stability in the
    critical direction, with eigenvalue −2μ where the symmetric one has μ
    (normal form ȧ = μa − ba³: at a² = μ/b, ∂/∂a(μa − ba³) = −2μ)."""
    ins, bif, model = pear_case["ins"], pear_case["bif"], pear_case["model"]
    ratios = []
    for pear in bif.shapes[-2:]:
        p = analyse_point(pear, n_modes=4)
        assert p.index == 1 and not p.stable          # subcritical: the pears are saddles
        sym = list(follow(ins.shape, Model("sc", v=model.v, c0=ins.value), "c0", [pear.c0],
                          on_failure="raise"))[-1]
        lam_sym = lowest_eigenvalue(sym, -1)
        assert lam_sym > 0
        ratios.append(p.eigenvalues[0] / lam_sym)
        # subcritical pitchfork: the saddle lies above the stable symmetric state
        assert pear.energy > sym.energy
    assert abs(ratios[-1] + 2) < abs(ratios[0] + 2) or abs(ratios[-1] + 2) < 0.02
    assert ratios[-1] == pytest.approx(-2.0, rel=0.05)


def test_asymmetry_vanishes_on_symmetric_shapes(pear_case):
    for shape in pear_case["branch"]:
        assert abs(centroid_offset(shape)) < 1e-12
    assert all(abs(centroid_offset(s)) > 1e-3 for s in pear_case["bif"].shapes)


# ---------------------------------------------------------------------------
# c0 = 0: prolate ground state, sphere limit, oblate spinodal
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("v", [0.95, 0.8, 0.7])
def test_prolate_stable_where_it_is_the_ground_state(v):
    prolate = solve_shape(Model("sc", v=v), "prolate")
    oblate = solve_shape(Model("sc", v=v), "oblate")
    assert prolate.energy < oblate.energy      # the lower of the two ellipse branches
    rep = stability_report(prolate)
    assert rep["stable"] and rep["stability_index"] == 0
    assert min(rep["stability_eigenvalues"]) > 0
    assert set(rep["stability_parities"]) == {-1, 1}
    assert rep["stability_lowest_antisymmetric"] == min(
        l for l, p in zip(rep["stability_eigenvalues"], rep["stability_parities"],
                          strict=True) if p == -1)


@pytest.mark.parametrize("c0", [0.0, 2.0])
def test_prolate_spectrum_tends_to_sphere_on_l2_line(c0):
    """As v → 1 the prolate is the sphere on the l = 2 line (3.38), where (3.37)
    gives C_3 = 30 and C_4 = 126 for every c0; the amplitude a_2 ∝ Δ^½, so the
    eigenvalues approach these linearly in Δ^½ (Δ = v^(−2/3) − 1)."""
    sigma2 = -0.5 * c0**2 + 2 * c0 - 6.0           # l = 2 line in R_A = 1 units
    p2 = -2 * (6 - c0)
    c3, c4 = (float(sphere_spectrum(l, sigma2, p2, c0=c0)) for l in (3, 4))
    assert c3 == pytest.approx(30.0, abs=1e-12) and c4 == pytest.approx(126.0, abs=1e-12)
    rd, anti, sym = [], [], []
    for v in (0.996, 0.999):
        point = analyse_point(solve_shape(Model("sc", v=v, c0=c0), "prolate"), n_modes=4)
        rd.append(np.sqrt(v ** (-2 / 3) - 1))
        anti.append(point.lowest_antisymmetric)
        sym.append(point.lowest_symmetric)
    def at_sphere(f):                               # linear extrapolation to Δ^½ = 0
        return f[1] - rd[1] * (f[1] - f[0]) / (rd[1] - rd[0])

    assert at_sphere(anti) == pytest.approx(c3, rel=0.01)
    assert at_sphere(sym) == pytest.approx(c4, rel=0.01)
    assert anti[0] < anti[1] < c3 and sym[0] < sym[1] < c4


def test_oblate_branch_loses_stability_where_eigenvalue_crosses():
    v0 = 0.6                                         # below the prolate/oblate crossing
    start = solve_shape(Model("sc", v=v0), "oblate")
    branch = [start] + list(follow(start, Model("sc", v=v0), "v", [0.55, 0.5, 0.45],
                                   on_failure="raise"))
    points = classify_branch(branch, "v", n_modes=4)
    for p in points:                                  # labels are the sign of the lowest λ
        assert p.stable == (p.eigenvalues[0] > 0)
        assert p.index == int(np.sum(p.eigenvalues < 0))
    # oblate below v ≈ 0.65 is the lower ellipse branch at c0 = 0
    assert start.energy < solve_shape(Model("sc", v=v0), "prolate").energy
    assert points[0].stable
    lam = [p.lowest_antisymmetric for p in points]
    crosses = any(np.sign(a) != np.sign(b) for a, b in zip(lam[:-1], lam[1:], strict=True))
    if not crosses:       # whatever the eigenvalues say: then no point may be a saddle
        assert all(p.stable for p in points)
    else:
        ins = locate_instability(branch, "v", model=Model("sc", v=v0), classified=points)
        for p in points:                             # stable exactly above the crossing
            assert p.stable == (p.value > ins.value)
        delta = 2e-3
        for side in (-1, +1):
            shape = list(follow(ins.shape, Model("sc", v=ins.value), "v",
                                [ins.value + side * delta], on_failure="raise"))[-1]
            assert np.sign(lowest_eigenvalue(shape, -1)) == side    # above the point: stable
