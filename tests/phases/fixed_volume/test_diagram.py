"""Checks of vesfem.phases.fixed_volume.diagram: the large-volume phase diagram, thesis Fig. 3.11
/ Table 3.1.

C0 = 1 units (docs/CONVENTIONS.md).  The quasi-analytic boundaries are compared with
independent evaluations (vesfem.theory, vesfem.phases.fixed_volume.quasi_analytic) and with one
small numerical sweep at V = 272 shared by the module
(vesfem.phases.fixed_volume.sequence.fixed_volume_sequence).  Every test here uses that diagram
(about 20 s): those tests are marked slow; the fast checks of the curves and points are
in test_quasi_analytic.py.  Literal numbers come from the thesis text, each with
its source.
"""
from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from vesfem.core.units import radius_of_volume
from vesfem.phases.fixed_volume import diagram as dg
from vesfem.phases.fixed_volume import quasi_analytic as qa
from vesfem.phases.fixed_volume.store import load_candidates
from vesfem.theory.boundaries import necking_boundary
from vesfem.theory.multiplets import multiplet_special_points

V272 = 272.0                       # Sec. 3.4, R_V = 4.02
R272 = float(radius_of_volume(V272))
RADII = np.linspace(dg.R_V_MIN, 10.0, 40)


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    return tmp_path_factory.mktemp("diagram") / "phases.sqlite"


@pytest.fixture(scope="module")
def diagram(db):
    """The analytic diagram plus the V = 272 sweep up to Δ = 0.1 (E, N, S+s) and one bad volume."""
    warnings.simplefilter("ignore", RuntimeWarning)
    return dg.phase_diagram(RADII, 0.7, n_perturbative=6,
                            volumes_numeric=[(V272, 0.1), -1.0], db=db,
                            sweep_options={"step": 0.01, "necks": np.geomspace(0.3, 1e-3, 8)})


def _at(boundary, R):
    """Δ of a boundary at R_V = R (linear interpolation in R_V)."""
    order = np.argsort(boundary.radius_v)
    return float(np.interp(R, boundary.radius_v[order], boundary.delta[order]))


# --- the boundaries against independent evaluations --------------------------

@pytest.mark.slow
def test_sigma_half_curve_passes_through_the_S_s_kissing_point_at_V272(diagram):
    # Sec. 3.4: the neck closes at Δ = 0.086, R1 = 3.97, R2 = 1.34
    kiss = multiplet_special_points(V272, 1)["sigma_half"][0]
    assert kiss.excess_area == pytest.approx(0.0859, abs=5e-4)
    assert qa.sigma_half_delta(R272) == pytest.approx(kiss.excess_area, abs=1e-10)
    # the sampled curve, interpolated between its 40 samples
    assert _at(diagram.boundary("N-S+s"), R272) == pytest.approx(kiss.excess_area, abs=2e-3)


@pytest.mark.slow
@pytest.mark.parametrize("R", [2.7, 3.5, R272, 6.0, 9.0])
def test_boundary_ordering(diagram, R):
    d_en = _at(diagram.boundary("E-N"), R)
    d_ns = _at(diagram.boundary("N-S+s"), R)
    assert 0.0 < d_en < d_ns < 2 ** (1 / 3) - 1
    # the necked phase narrows with volume (Sec. 3.5: like const/R_V^4)
    assert d_ns - d_en < 0.1


@pytest.mark.slow
def test_necking_boundary_approaches_its_leading_term(diagram):
    # Sec. 3.5: Δ1 = 1/R_V² + O(1/R_V³)
    b = diagram.boundary("E-N")
    ratio = b.delta * b.radius_v**2
    assert abs(ratio[-1] - 1.0) < abs(ratio[0] - 1.0)
    assert ratio[-1] == pytest.approx(1.0, abs=0.15)


@pytest.mark.slow
def test_H_points_are_the_table_values(diagram):
    for n in (2, 3, 4):
        p = diagram.point(f"H_{n}")
        assert (p.delta, p.radius_v) == pytest.approx((n ** (1 / 3) - 1, 2 * n ** (1 / 3)),
                                                      rel=1e-14)
        assert p.kind == "analytic"
        # H_n lies on the edge of the grey region Δ = R_V/2 − 1 (Fig. 3.11)
        assert p.delta == pytest.approx(p.radius_v / 2 - 1, abs=1e-14)
    # Table 3.1, three decimals
    assert diagram.point("H_3").radius_v == pytest.approx(2.884, abs=5e-4)


@pytest.mark.slow
def test_sphere_ellipse_lines_run_from_H_to_E(diagram):
    for n in (1, 2, 3):
        b = diagram.boundary(f"{'S+s' if n == 1 else f'S+{n}s'}-{'E+s' if n == 1 else f'E+{n}s'}")
        assert np.allclose(b.delta, (n + 1) ** (1 / 3) - 1)
        assert b.radius_v[0] == pytest.approx(2 * (n + 1) ** (1 / 3))
        assert b.radius_v[-1] == pytest.approx(diagram.point(f"E_{n + 1}").radius_v)


@pytest.mark.slow
def test_E_points_within_the_thesis_uncertainty(diagram):
    # Table 3.1: E_2 4.65 ± 0.02, E_3 4.71 ± 0.01, E_4 4.91 ± 0.01; Sec. 3.3: "for V <= 420
    # a gap first occurs between n = 1 and n = 2", V = 420 is R_V = 4.645
    for name, (_, r, _, err) in qa.THESIS_TABLE_3_1.items():
        if name.startswith("E_"):
            assert diagram.point(name).radius_v == pytest.approx(r, abs=err + 1e-3)
    assert diagram.point("E_2").radius_v == pytest.approx(float(radius_of_volume(420.0)), abs=0.01)


@pytest.mark.slow
def test_dumbbell_window_points_near_the_table(diagram):
    # D_n from the multiplet approximation of the dumbbell energy; the real dumbbell lies
    # slightly below S+ns, so the upper D points must come out at slightly larger R_V
    for name in ("D_3^(u)", "D_4^(u)", "D_3^(l)", "D_4^(l)"):
        d, r, _, _ = qa.THESIS_TABLE_3_1[name]
        p = diagram.point(name)
        assert p.radius_v == pytest.approx(r, rel=0.02), name
        assert p.delta == pytest.approx(d, abs=0.01), name
    for name in ("D_3^(u)", "D_4^(u)"):
        table = qa.THESIS_TABLE_3_1[name]
        assert diagram.point(name).radius_v > table[1] - table[3]
    # no σ = p (S+d3 -> S+3s) piece inside the window
    lo, hi = diagram.point("D_3^(l)").radius_v, diagram.point("D_3^(u)").radius_v
    for b in diagram.boundaries:
        if b.name.startswith("S+d3-S+3s"):
            assert np.all((b.radius_v <= lo + 1e-9) | (b.radius_v >= hi - 1e-9))


@pytest.mark.slow
def test_kissing_curve_runs_from_H2_to_N2(diagram):
    b = diagram.boundary("kissing E+s")
    h2, n2 = diagram.point("H_2"), diagram.point("N_2")
    assert (b.delta[0], b.radius_v[0]) == pytest.approx((h2.delta, h2.radius_v))
    assert (b.delta[-1], b.radius_v[-1]) == pytest.approx((n2.delta, n2.radius_v), abs=1e-4)
    # at N_2 the E+s multiplet kisses exactly where it crosses S+2s
    assert qa.kissing_delta(n2.radius_v, 1) == pytest.approx(n2.delta, abs=1e-4)
    # Table 3.1: N_2 = (0.318 ± 0.005, 3.52 ± 0.05); perturbative ellipse, so 0.15 in R_V
    assert n2.radius_v == pytest.approx(3.52, abs=0.15)
    assert n2.delta == pytest.approx(0.318, abs=0.015)


# --- numerical dots -------------------------------------------------------------

@pytest.mark.slow
def test_numerical_E_N_transition_near_the_quasi_analytic_boundary(diagram):
    nv = diagram.numeric[0]
    assert nv.status == "ok", nv.message
    kinds = {(t.before, t.after): t for t in nv.transitions}
    en, ns = kinds[("E", "N")], kinds[("N", "S+s")]
    assert en.order == 1 and ns.order == 2                    # Fig. 3.7: open / solid circles
    # Sec. 3.4: (E) persists until Δ = 0.07; the neck closes at 0.086
    assert en.delta == pytest.approx(0.0705, abs=1.5e-3)
    quasi = necking_boundary(R272)
    # the N energy lies just below S+s, so equating E with S+s (Sec. 3.5) budding comes
    # slightly late; stated distance 0.0015 (2 % of Δ)
    assert 0.0 < quasi - en.delta < 1.5e-3
    assert ns.delta == pytest.approx(qa.sigma_half_delta(R272), abs=2e-4)
    assert (R272, en.delta, "E", "N", 1) in diagram.dots()
    assert nv.warnings == []          # N closes onto S+s at V = 272


@pytest.mark.slow
def test_sweep_kept_its_candidates(diagram, db):
    settings = {"delta_max": 0.1, "step": 0.01, "necks": list(np.geomspace(0.3, 1e-3, 8))}
    assert {"S", "E", "N", "S+s"} <= set(load_candidates(db, V272, settings))


@pytest.mark.slow
def test_failed_volume_is_recorded_not_faked(diagram):
    bad = diagram.numeric[1]
    assert bad.status == "failed" and bad.message and bad.transitions == []
    assert all(r != bad.radius_v for r, *_ in diagram.dots())


@pytest.mark.slow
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
