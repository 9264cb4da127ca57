"""The quasi-analytic curves and points of Fig. 3.11, vesfem.phases.fixed_volume.quasi_analytic.

C0 = 1 units (docs/CONVENTIONS.md).  Compared with the closed forms of
vesfem.theory and with the thesis text (Sec. 3.4, 3.5, Table 3.1), each number
with its source.  No shape is solved; the assembled diagram is tested in
test_diagram.py.
"""
from __future__ import annotations

import numpy as np
import pytest

from vesfem.core.units import radius_of_volume, volume_of_radius
from vesfem.phases.fixed_volume import quasi_analytic as qa
from vesfem.theory.boundaries import helfrich_vesiculation_curve, vesiculation_curve
from vesfem.theory.multiplets import max_multiplet_excess_area, multiplet

V272 = 272.0                       # Sec. 3.4, R_V = 4.02
R272 = float(radius_of_volume(V272))


@pytest.mark.parametrize("n", [2, 3, 4])
def test_sigma_eq_p_curve_inverts_helfrich_vesiculation_curve(n):
    for R in (4.0, 6.0, 9.5):
        d = qa.sigma_eq_p_delta(R, n)
        assert helfrich_vesiculation_curve(d, n) == pytest.approx(R, rel=1e-10)
        m = multiplet(volume_of_radius(R), d, n)
        assert m.R2 == pytest.approx(2.0, rel=1e-9) and m.sigma == pytest.approx(m.p, rel=1e-8)
    # below H_(n+1), R_V < 2 (n+1)^(1/3), the small spheres cannot be Helfrich spheres
    assert qa.sigma_eq_p_delta(0.99 * 2 * (n + 1) ** (1 / 3), n) is None


def test_sigma_half_curve_inverts_the_vesiculation_curve():
    for R in (2.6, R272, 9.0):
        d = qa.sigma_half_delta(R)
        assert vesiculation_curve(d, 1) == pytest.approx(R, rel=1e-10)
    assert qa.sigma_half_delta(2.5) is None    # below H_2, R_V = 2^(4/3)


def test_ellipse_plus_sphere_crosses_S_2s_where_the_thesis_says():
    # Sec. 3.4: "The (E+s) energy curve crosses the (S+2s) energy curve at Δ = 0.2866"
    assert qa.first_order_crossing(R272, 2) == pytest.approx(0.2866, abs=3e-4)
    em = qa.ellipse_multiplet(V272, 0.2866, 1)
    # the ellipse is the larger body, the sphere has shrunk below the equal radius
    assert em.sphere_radius < R272 * 2 ** (-1 / 3) < em.ellipse_radius_v
    assert em.energy == pytest.approx(multiplet(V272, 0.2866, 2).energy, abs=0.02)
    # at the equal-sphere end the E+s multiplet is the S+s multiplet
    d0 = max_multiplet_excess_area(1) + 1e-9
    assert qa.ellipse_multiplet(V272, d0, 1).energy == pytest.approx(
        multiplet(V272, d0 - 1e-9, 1).energy, abs=1e-5)


def test_ellipse_multiplet_shares_area_and_volume():
    # the ellipse takes what the n spheres leave of A and V
    for n, d in ((1, 0.27), (2, 0.45)):
        em = qa.ellipse_multiplet(V272, d, n)
        v = volume_of_radius(em.ellipse_radius_v) + n * volume_of_radius(em.sphere_radius)
        a = (4 * np.pi * em.ellipse_radius_v**2 * (1 + em.ellipse_excess_area)
             + n * 4 * np.pi * em.sphere_radius**2)
        assert v == pytest.approx(V272, rel=1e-12)
        assert a == pytest.approx(4 * np.pi * R272**2 * (1 + d), rel=1e-12)
        assert 0 <= em.ellipse_excess_area <= qa.ELLIPSE_DELTA_CAP


def test_helfrich_points_and_their_table_entries():
    points, where = qa.special_points(2, 10.0)
    h2 = next(p for p in points if p.name == "H_2")
    assert (h2.delta, h2.radius_v) == pytest.approx((2 ** (1 / 3) - 1, 2 ** (4 / 3)), rel=1e-14)
    assert h2.thesis == qa.THESIS_TABLE_3_1["H_2"] and h2.kind == "analytic"
    assert where["E_2"] == pytest.approx(qa.THESIS_TABLE_3_1["E_2"][1], abs=0.02 + 1e-3)
