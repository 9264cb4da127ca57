"""Checks of vesfem.phases.diagram: the large-volume phase diagram, thesis Fig. 3.11 / Table 3.1.

C0 = 1 units (CONVENTIONS.md).  The quasi-analytic boundaries are compared with
independent evaluations (vesfem.theory.analytic, the pole curvature of the
perturbative contour by finite differences) and with one small numerical
sweep at V = 272 shared by the module (vesfem.phases.sequence.fixed_volume_sequence).
Literal numbers come from the thesis text, each with its source.
"""
from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from vesfem.phases import diagram as dg
from vesfem.theory import analytic as an

V272 = 272.0                       # Sec. 3.4, R_V = 4.02
R272 = float(an.volume_radius(V272))
RADII = np.linspace(dg.R_V_MIN, 10.0, 40)


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    return tmp_path_factory.mktemp("diagram") / "sweep_V272.json"


@pytest.fixture(scope="module")
def diagram(checkpoint):
    """The analytic diagram plus the V = 272 sweep up to Δ = 0.1 (E, N, S+s) and one bad volume."""
    warnings.simplefilter("ignore", RuntimeWarning)
    return dg.phase_diagram(RADII, 0.7, n_perturbative=6,
                            volumes_numeric=[(V272, 0.1, checkpoint), -1.0],
                            sweep_options={"step": 0.01, "necks": np.geomspace(0.3, 1e-3, 8)})


def _at(boundary, R):
    """Δ of a boundary at R_V = R (linear interpolation in R_V)."""
    order = np.argsort(boundary.radius_v)
    return float(np.interp(R, boundary.radius_v[order], boundary.delta[order]))


# --- the fast helpers reproduce vesfem.theory.analytic -------------------------------

@pytest.mark.parametrize("n", [1, 2, 4])
def test_fast_multiplet_energy_is_analytic_multiplet(n):
    ds = np.linspace(1e-4, an.max_multiplet_excess_area(n), 13)
    for R in (3.0, 4.02, 8.66):
        V = float(an.volume_from_radius(R))
        ref = [an.multiplet(V, d, n).energy for d in ds]
        assert np.allclose(dg._multiplet_energy(R, ds, n), ref, rtol=1e-12, atol=1e-11)
        assert dg._multiplet_energy(R, float(ds[5]), n) == pytest.approx(ref[5], rel=1e-12)


def test_vectorised_ellipse_energy_is_analytic():
    for R in (2.6, 4.02, 9.0):
        for d in (0.0, 0.01, 0.1, 0.3):
            assert dg._ellipse_energy_vec(R, d) == pytest.approx(an.ellipse_energy(R, d), rel=1e-13)


@pytest.mark.parametrize("R", [3.0, R272, 7.0])
def test_necking_delta_is_analytic_necking_boundary(R):
    assert dg.necking_delta(R) == pytest.approx(an.necking_boundary(R), abs=1e-10)


# --- the boundaries against independent evaluations --------------------------

def test_sigma_half_curve_passes_through_the_S_s_kissing_point_at_V272(diagram):
    # Sec. 3.4: the neck closes at Δ = 0.086, R1 = 3.97, R2 = 1.34
    kiss = an.multiplet_special_points(V272, 1)["sigma_half"][0]
    assert kiss.excess_area == pytest.approx(0.0859, abs=5e-4)
    assert dg.sigma_half_delta(R272) == pytest.approx(kiss.excess_area, abs=1e-10)
    # the sampled curve, interpolated between its 40 samples
    assert _at(diagram.boundary("N-S+s"), R272) == pytest.approx(kiss.excess_area, abs=2e-3)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_sigma_eq_p_curve_inverts_helfrich_vesiculation_curve(n):
    for R in (4.0, 6.0, 9.5):
        d = dg.sigma_eq_p_delta(R, n)
        assert an.helfrich_vesiculation_curve(d, n) == pytest.approx(R, rel=1e-10)
        m = an.multiplet(an.volume_from_radius(R), d, n)
        assert m.R2 == pytest.approx(2.0, rel=1e-9) and m.sigma == pytest.approx(m.p, rel=1e-8)


@pytest.mark.parametrize("R", [2.7, 3.5, R272, 6.0, 9.0])
def test_boundary_ordering(diagram, R):
    d_en = _at(diagram.boundary("E-N"), R)
    d_ns = _at(diagram.boundary("N-S+s"), R)
    assert 0.0 < d_en < d_ns < 2 ** (1 / 3) - 1
    # the necked phase narrows with volume (Sec. 3.5: like const/R_V^4)
    assert d_ns - d_en < 0.1


def test_necking_boundary_approaches_its_leading_term(diagram):
    # Sec. 3.5: Δ1 = 1/R_V² + O(1/R_V³)
    b = diagram.boundary("E-N")
    ratio = b.delta * b.radius_v**2
    assert abs(ratio[-1] - 1.0) < abs(ratio[0] - 1.0)
    assert ratio[-1] == pytest.approx(1.0, abs=0.15)


def test_H_points_are_the_table_values(diagram):
    for n in (2, 3, 4):
        p = diagram.point(f"H_{n}")
        assert (p.delta, p.radius_v) == pytest.approx((n ** (1 / 3) - 1, 2 * n ** (1 / 3)), rel=1e-14)
        assert p.kind == "analytic"
        # H_n lies on the edge of the grey region Δ = R_V/2 − 1 (Fig. 3.11)
        assert p.delta == pytest.approx(p.radius_v / 2 - 1, abs=1e-14)
    # Table 3.1, three decimals
    assert diagram.point("H_3").radius_v == pytest.approx(2.884, abs=5e-4)


def test_sphere_ellipse_lines_run_from_H_to_E(diagram):
    for n in (1, 2, 3):
        b = diagram.boundary(f"{'S+s' if n == 1 else f'S+{n}s'}-{'E+s' if n == 1 else f'E+{n}s'}")
        assert np.allclose(b.delta, (n + 1) ** (1 / 3) - 1)
        assert b.radius_v[0] == pytest.approx(2 * (n + 1) ** (1 / 3))
        assert b.radius_v[-1] == pytest.approx(diagram.point(f"E_{n + 1}").radius_v)


def test_E_points_within_the_thesis_uncertainty(diagram):
    # Table 3.1: E_2 4.65 ± 0.02, E_3 4.71 ± 0.01, E_4 4.91 ± 0.01; Sec. 3.3: "for V <= 420
    # a gap first occurs between n = 1 and n = 2", V = 420 is R_V = 4.645
    for name, (d, r, _, err) in dg.THESIS_TABLE_3_1.items():
        if name.startswith("E_"):
            assert diagram.point(name).radius_v == pytest.approx(r, abs=err + 1e-3)
    assert diagram.point("E_2").radius_v == pytest.approx(float(an.volume_radius(420.0)), abs=0.01)


def test_dumbbell_window_points_near_the_table(diagram):
    # D_n from the multiplet approximation of the dumbbell energy; the real dumbbell lies
    # slightly below S+ns, so the upper D points must come out at slightly larger R_V
    for name in ("D_3^(u)", "D_4^(u)", "D_3^(l)", "D_4^(l)"):
        d, r, _, _ = dg.THESIS_TABLE_3_1[name]
        p = diagram.point(name)
        assert p.radius_v == pytest.approx(r, rel=0.02), name
        assert p.delta == pytest.approx(d, abs=0.01), name
    for name in ("D_3^(u)", "D_4^(u)"):
        assert diagram.point(name).radius_v > dg.THESIS_TABLE_3_1[name][1] - dg.THESIS_TABLE_3_1[name][3]
    # no σ = p (S+d3 -> S+3s) piece inside the window
    lo, hi = diagram.point("D_3^(l)").radius_v, diagram.point("D_3^(u)").radius_v
    for b in diagram.boundaries:
        if b.name.startswith("S+d3-S+3s"):
            assert np.all((b.radius_v <= lo + 1e-9) | (b.radius_v >= hi - 1e-9))


def test_ellipse_plus_sphere_crosses_S_2s_where_the_thesis_says():
    # Sec. 3.4: "The (E+s) energy curve crosses the (S+2s) energy curve at Δ = 0.2866"
    assert dg.first_order_crossing(R272, 2) == pytest.approx(0.2866, abs=3e-4)
    em = dg.ellipse_multiplet(V272, 0.2866, 1)
    # the ellipse is the larger body, the sphere has shrunk below the equal radius
    assert em.sphere_radius < R272 * 2 ** (-1 / 3) < em.ellipse_radius_v
    assert em.energy == pytest.approx(an.multiplet(V272, 0.2866, 2).energy, abs=0.02)
    # at the equal-sphere end the E+s multiplet is the S+s multiplet
    d0 = an.max_multiplet_excess_area(1) + 1e-9
    assert dg.ellipse_multiplet(V272, d0, 1).energy == pytest.approx(an.multiplet(V272, d0 - 1e-9, 1).energy,
                                                                      abs=1e-5)


def test_pole_curvature_by_finite_differences():
    R_V, d = 3.2, 0.05
    R, coeffs = an.ellipse_coefficients(R_V, d)
    h = 1e-3
    r, z = an.perturbed_contour(R, coeffs, theta=np.array([-h, 0.0, h]))
    # circle through the three pole points: curvature = 1 / radius
    (x1, y1), (x2, y2), (x3, y3) = zip(r, z)
    a = math.dist((x1, y1), (x2, y2))
    b = math.dist((x2, y2), (x3, y3))
    c = math.dist((x1, y1), (x3, y3))
    area2 = abs((x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1))
    kappa = 2.0 * area2 / (a * b * c)
    assert dg.ellipse_pole_curvature(R_V, d) == pytest.approx(kappa, rel=1e-5)
    assert dg.ellipse_pole_curvature(R_V, d) > 1.0 / R_V   # prolate: sharper at the pole
    assert dg.ellipse_pole_curvature(R_V, 0.0) == pytest.approx(1.0 / R_V, rel=1e-14)


def test_kissing_curve_runs_from_H2_to_N2(diagram):
    b = diagram.boundary("kissing E+s")
    h2, n2 = diagram.point("H_2"), diagram.point("N_2")
    assert (b.delta[0], b.radius_v[0]) == pytest.approx((h2.delta, h2.radius_v))
    assert (b.delta[-1], b.radius_v[-1]) == pytest.approx((n2.delta, n2.radius_v), abs=1e-4)
    # at N_2 the E+s multiplet kisses exactly where it crosses S+2s
    assert dg.kissing_delta(n2.radius_v, 1) == pytest.approx(n2.delta, abs=1e-4)
    # Table 3.1: N_2 = (0.318 ± 0.005, 3.52 ± 0.05); perturbative ellipse, so 0.15 in R_V
    assert n2.radius_v == pytest.approx(3.52, abs=0.15) and n2.delta == pytest.approx(0.318, abs=0.015)


# --- numerical dots -------------------------------------------------------------

def test_numerical_E_N_transition_near_the_quasi_analytic_boundary(diagram):
    nv = diagram.numeric[0]
    assert nv.status == "ok", nv.message
    kinds = {(t.before, t.after): t for t in nv.transitions}
    en, ns = kinds[("E", "N")], kinds[("N", "S+s")]
    assert en.order == 1 and ns.order == 2                    # Fig. 3.7: open / solid circles
    # Sec. 3.4: (E) persists until Δ = 0.07; the neck closes at 0.086
    assert en.delta == pytest.approx(0.0705, abs=1.5e-3)
    quasi = dg.necking_delta(R272)
    # the N energy lies just below S+s, so equating E with S+s (Sec. 3.5) budding comes
    # slightly late; stated distance 0.0015 (2 % of Δ)
    assert 0.0 < quasi - en.delta < 1.5e-3
    assert ns.delta == pytest.approx(dg.sigma_half_delta(R272), abs=2e-4)
    assert (R272, en.delta, "E", "N", 1) in diagram.dots()
    assert nv.warnings == []          # N closes onto S+s at V = 272


def test_sweep_kept_its_own_checkpoint(diagram, checkpoint):
    from vesfem.phases.sequence import load_candidates

    assert {"S", "E", "N", "S+s"} <= set(load_candidates(checkpoint, V272))


def test_failed_volume_is_recorded_not_faked(diagram):
    bad = diagram.numeric[1]
    assert bad.status == "failed" and bad.message and bad.transitions == []
    assert all(r != bad.radius_v for r, *_ in diagram.dots())


def test_summary_is_json(diagram):
    s = json.loads(json.dumps(diagram.summary()))
    names = {b["name"] for b in s["boundaries"]}
    assert {"E-N", "N-S+s", "S+s-E+s", "S+d2-S+2s"} <= names
    assert {p["name"] for p in s["special_points"]} >= {"H_2", "H_3", "H_4", "E_2", "N_2"}
    assert s["numeric"][0]["transitions"][0]["from"] == "E"
    assert s["numeric"][1]["status"] == "failed"


def test_bad_arguments():
    with pytest.raises(ValueError):
        dg.phase_diagram([3.0], 0.7)
    with pytest.raises(ValueError):
        dg.phase_diagram([3.0, 4.0], -0.1)


def test_closure_warning_flags_a_necked_family_that_misses_its_multiplet():
    from vesfem.phases.candidates import PhasePoint

    V, d = V272, 0.32
    m = an.multiplet(V, d, 2)
    good = PhasePoint("S+d2", V, d, m.energy + 1e-4, m.sigma + 1e-3, m.p, (m.R1,), 1e-3)
    bad = PhasePoint("S+d2", V, d, m.energy + 0.8, m.sigma + 0.17, m.p, (m.R1,), 1e-3)
    assert dg._closure_warnings({"S+d2": [good]}) == []
    (w,) = dg._closure_warnings({"S+d2": [bad]})
    assert w.startswith("S+d2") and "S+2s" in w
