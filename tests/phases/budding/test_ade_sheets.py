"""The (α, c0, m0) sheets at v = 0.8 and the SC limit of the ADE model (Sec. 4.2.2)."""
from __future__ import annotations

import pytest

from vesfem.core.errors import ParameterError
from vesfem.core.model import Model
from vesfem.phases.budding.ade_sheets import budding_sheets
from vesfem.solver.area_difference import pears
from vesfem.solver.branches import solve_shape

pytestmark = pytest.mark.slow

V = 0.8


@pytest.fixture(scope="module")
def sheets(branch_db):
    return budding_sheets(V, [0.125, 0.25, 0.5, 10.0], db=branch_db)


def test_budding_is_discontinuous_below_alpha_t_and_continuous_above(sheets):
    assert 0.5 < sheets["alpha_T"] < 10.0
    kinds = {r["alpha"]: r["kind"] for r in sheets["rows"]}
    assert kinds == {0.125: "D", 0.25: "D", 0.5: "D", 10.0: "C"}


def test_discontinuous_budding_tends_to_the_sc_point_p_linearly_in_alpha(sheets):
    """m0_D(α) = 2c̄0_D/α + (m_s,D + m_a,D)/2 + O(α) (4.31): the remainder, computed from
    the equal-W condition (4.40), halves with α; c̄0_D, m_s,D and m_a,D come from the SC
    energies of the same branches, a different condition."""
    c0_d, p = sheets["sc"]["c0_bar_D"], sheets["P"][2]
    rest = {r["alpha"]: r["m0_budding"] - 2.0 * c0_d / r["alpha"] - p
            for r in sheets["rows"] if r["kind"] == "D"}
    assert abs(rest[0.125]) < 0.03
    for a in (0.125, 0.25):
        assert rest[a] / rest[2 * a] == pytest.approx(0.5, abs=0.05)


def test_the_sc_budding_point_agrees_with_direct_sc_solves(sheets):
    """Below c̄0_D the SC prolate is lower than every SC pear, above it a pear is lower:
    both solved with the SC equations at fixed c0."""
    c0_d = sheets["sc"]["c0_bar_D"]
    for c0, pear_lower in ((c0_d - 0.05, False), (c0_d + 0.05, True)):
        model = Model("sc", v=V, c0=c0)
        prolate = solve_shape(model, "prolate").energy
        pear = pears(model)[0].energy
        assert (pear < prolate) is pear_lower, (c0, pear, prolate)


def test_sheets_reject_a_non_positive_alpha():
    with pytest.raises(ParameterError, match="alpha"):
        budding_sheets(V, [0.0, 1.0])
