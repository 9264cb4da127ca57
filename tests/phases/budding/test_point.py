"""The ADE budding diagram from the ΔA branches (vesfem.phases.budding.point, Sec. 4.2-4.3)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from vesfem.phases.budding.point import (
    EnergyBranch,
    budding_point,
    lowest,
    pear_energy_branch,
    prolate_energy_branch,
)
from vesfem.theory.vesiculation import limit_area_difference, limit_m0


def _parabola_branch(curvature: float) -> EnergyBranch:
    # G = 30 + ½ k (m − 14)²: c̄0 = G'/2 = ½ k (m − 14)
    m = np.linspace(13.0, 15.0, 401)
    g = 30.0 + 0.5 * curvature * (m - 14.0) ** 2
    return EnergyBranch(0.9, "test", m, g, 0.5 * curvature * (m - 14.0), np.full(m.size, np.nan))


@pytest.mark.parametrize("alpha", [0.5, 4.0, 50.0])
def test_mapping_keeps_the_legendre_relations(alpha):
    # (4.16): dW/dm0 = G'(m); (4.17): d²W/dm0² = α G''/(α + G'') on a parabola G
    k = 3.0
    m0, w = _parabola_branch(k).mapped(alpha)
    dw = np.gradient(w, m0)
    assert np.allclose(dw[5:-5], k * (_parabola_branch(k).m[5:-5] - 14.0), rtol=1e-6, atol=1e-8)
    d2 = np.gradient(dw, m0)
    assert np.allclose(d2[5:-5], alpha * k / (alpha + k), rtol=1e-6)


def test_c0_shifts_m0_by_minus_two_c0_over_alpha():
    # (4.38)/(4.41): the c0 section is the c0 = 0 one shifted by −2c0/α in m0, with W
    # changed by a term linear in m0 and a constant (4.36)
    branch, alpha, c0 = _parabola_branch(2.0), 4.0, 0.8
    m0, w = branch.mapped(alpha)
    m0c, wc = branch.mapped(alpha, c0)
    assert np.allclose(m0c, m0 - 2 * c0 / alpha)
    mbar = m0c + 2 * c0 / alpha
    assert np.allclose(wc, w + (2 * math.pi + 2 / alpha) * c0**2 - 2 * c0 * mbar)


def test_lowest_takes_the_lower_sheet_of_a_wing():
    # a mapped branch that folds back (the wing of Fig. 4.3b): two sheets over m0 in [1, 2]
    m0 = np.array([0.0, 1.0, 2.0, 1.0, 0.5])
    w = np.array([0.0, 1.0, 2.0, 2.5, 2.6])
    got = lowest(m0, w, np.array([0.5, 1.0, 1.5, 3.0]))
    assert got[:3] == pytest.approx([0.5, 1.0, 1.5]) and math.isnan(got[3])


@pytest.fixture(scope="module")
def pear_082(branch_db):
    return pear_energy_branch(0.82, db=branch_db)


@pytest.mark.slow
def test_pear_branch_second_derivative_has_the_properties_of_sec_4_2_1(pear_082):
    # the branch ends on the symmetric dumbbells (the bifurcation C); (ii): G_a'' is
    # negative at m_C and grows monotonically to a positive value at vesiculation
    assert pear_082.ends_on_the_symmetric_branch
    g2 = pear_082.second_derivative
    assert g2[0] < 0 < g2[-1]
    assert np.all(np.diff(g2[3:]) > -1e-2)


@pytest.mark.slow
def test_symmetric_branch_has_a_positive_second_derivative(branch_db):
    """Property (i) of Sec. 4.2.1: G_s'' = 2 dc̄0/dm > 0 along the up/down-symmetric
    branch (its m grows with c̄0 = c0), here from c0 = −2 to 6 at v = 0.82."""
    g2 = prolate_energy_branch(0.82, (-2.0, 6.0), db=branch_db).second_derivative
    assert np.all(g2 > 0.0)


@pytest.mark.slow
def test_budding_at_alpha_2_is_discontinuous_between_its_spinodal_and_the_limit(pear_082):
    # α = 2 < −G_a''(m_C): the mapping has a wing, D^pear lies above the cusp M^pear,
    # and the limit extrapolated from the necks is (4.26) to 1e-3
    point = budding_point(0.82, 2.0, pear=pear_082)
    closed = limit_m0(limit_area_difference(0.82), 2.0)
    assert abs(point.m0_limit_extrapolated - closed) < 1e-3 * closed
    assert point.m0_pear_spinodal < point.m0_discontinuous < closed


@pytest.mark.slow
def test_budding_at_large_alpha_is_continuous(pear_082):
    point = budding_point(0.82, 20.0, pear=pear_082)
    assert point.m0_pear_spinodal is None   # G_a'' > −α everywhere: no wing, no cusp
