"""Large-volume phase boundaries, vesfem.theory.boundaries (Sec. 3.5, Table 3.1).

C0 = 1 units (docs/CONVENTIONS.md).  Literal numbers come only from analytic
results or from the thesis text; the source is named where used.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from vesfem.core.units import volume_of_radius
from vesfem.theory.boundaries import (
    helfrich_multiplet_point,
    helfrich_vesiculation_curve,
    necking_boundary,
    necking_boundary_leading,
    vesiculation_curve,
)
from vesfem.theory.multiplets import max_multiplet_excess_area, multiplet
from vesfem.theory.perturbation import ellipse_energy

PI = math.pi


def test_helfrich_multiplet_points_table_3_1():
    table = {2: (0.260, 2.520), 3: (0.442, 2.884), 4: (0.587, 3.175)}  # Table 3.1, H_n
    for n, (d_t, rv_t) in table.items():
        d, rv = helfrich_multiplet_point(n)
        assert d == pytest.approx(d_t, abs=5e-4) and rv == pytest.approx(rv_t, abs=5e-4)
        # n Helfrich spheres (R0 = 2) carry exactly that volume and area
        assert n * 4 * PI * 8 / 3 == pytest.approx(4 * PI * rv**3 / 3, rel=1e-13)
        assert n * 16 * PI == pytest.approx(4 * PI * rv**2 * (1 + d), rel=1e-13)
        # ...and the S+(n−1)s multiplet there consists of n Helfrich spheres
        m = multiplet(4 * PI * rv**3 / 3, d, n - 1)
        assert m.R1 == pytest.approx(2.0, rel=1e-9) and m.R2 == pytest.approx(2.0, rel=1e-9)


def test_vesiculation_curves_end_at_helfrich_points():
    # σ = 1/2 curve ends at H_2: R_V = 2^(4/3) (Sec. 3.5, "V = 2 V_H")
    d2, rv2 = helfrich_multiplet_point(2)
    assert vesiculation_curve(d2) == pytest.approx(rv2, rel=1e-9)
    assert rv2 == pytest.approx(2 ** (4 / 3), rel=1e-14)
    for n in (1, 2, 3):
        dn, rvn = helfrich_multiplet_point(n + 1)
        assert helfrich_vesiculation_curve(dn, n) == pytest.approx(rvn, rel=1e-9)
    # on the curves the multiplet is at σ = 1/2, resp. σ = p with R2 = 2
    for d in (0.01, 0.1, 0.2):
        rv = vesiculation_curve(d)
        m = multiplet(4 * PI * rv**3 / 3, d, 1)
        assert m.sigma == pytest.approx(0.5, abs=1e-10)
        for n in (1, 3):
            rv = helfrich_vesiculation_curve(d, n)
            m = multiplet(4 * PI * rv**3 / 3, d, n)
            assert m.R2 == pytest.approx(2.0, rel=1e-10) and m.sigma == pytest.approx(m.p,
                                                                                      rel=1e-9)


def test_necking_boundary():
    # Sec. 3.4: at R_V = 4.02 the (E) → (N) transition is at Δ = 0.07 (numerical Euler
    # shapes); Sec. 3.5: equating (3.40)+(D.39) to E_{S+s} is "an excellent approximation"
    assert necking_boundary(4.02) == pytest.approx(0.07, abs=0.005)
    # Sec. 3.5: Δ1 = 1/R_V² + O(1/R_V³); the 1/R_V³ coefficient 4/3 follows from
    # expanding both energies at Δ = c/R_V² (see necking_boundary's docstring)
    for RV in (200.0, 1000.0):
        d1 = necking_boundary(RV)
        assert d1 * RV**2 == pytest.approx(1.0, abs=2 / RV)
        assert (d1 * RV**2 - 1) * RV == pytest.approx(4 / 3, abs=5 / RV)
    assert necking_boundary_leading(10.0) == pytest.approx(0.01)


def _first_crossing_scalar_scan(R_V):
    """The smallest crossing of ellipse_energy with the S+s energy from point
    evaluations of ``multiplet`` on a 3001-point geometric grid, refined by
    Brent's method (an independent evaluation of the same root)."""
    V = volume_of_radius(R_V)

    def f(d):
        return ellipse_energy(R_V, d) - multiplet(V, d, 1).energy

    grid = np.geomspace(min(1e-2 / R_V**2, 1e-6), max_multiplet_excess_area(1), 3001)
    vals = [f(d) for d in grid]
    for i in range(len(grid) - 1):
        if vals[i] * vals[i + 1] < 0.0:
            return brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-14)
    return None


@pytest.mark.parametrize("R", [2.6, 3.0, 4.019389542491953, 7.0, 200.0])
def test_necking_boundary_is_the_first_crossing(R):
    # the root of ellipse (3.40)+(D.39) = S+s and the first one (no crossing below it)
    assert necking_boundary(R) == pytest.approx(_first_crossing_scalar_scan(R), abs=1e-10)


def test_no_necking_boundary_where_the_curves_do_not_cross():
    # below V = 2 V_H the perturbative ellipse stays below S+s (Fig. 3.11 starts at 2^(4/3))
    assert _first_crossing_scalar_scan(2.0) is None
    with pytest.raises(ValueError, match="do not cross"):
        necking_boundary(2.0)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: helfrich_multiplet_point(0), "n"),
        (lambda: helfrich_vesiculation_curve(0.7, 1), "excess_area"),
        (lambda: necking_boundary_leading(-4.0), "R_V"),
        (lambda: vesiculation_curve(0.0), "excess_area"),
    ],
)
def test_bad_input_raises(call, name):
    with pytest.raises(ValueError, match=name):
        call()
