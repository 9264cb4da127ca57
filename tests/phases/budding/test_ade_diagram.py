"""The assembled ADE budding diagram (vesfem.phases.budding.ade_diagram, Fig. 4.2)."""
from __future__ import annotations

import pytest

from vesfem.phases.budding.ade_diagram import budding_diagram
from vesfem.theory.vesiculation import end_point


@pytest.mark.slow
def test_diagram_has_a_tricritical_point_between_two_volumes(branch_db):
    # G_a''(m_C) grows in magnitude with v (property (iii)) and passes −4 between
    # v = 0.8 and 0.85: there the α = 4 budding turns from continuous to discontinuous.
    # At 0.85 the pear branch of the vesiculation limit ends in a fold, not at C: C
    # comes from branch switching there
    out = budding_diagram([0.8, 0.85], 4.0, db=branch_db)
    assert [r["lower_end"] for r in out["rows"]] == ["bifurcation", "fold"]
    g2 = [r["g2_C"] for r in out["rows"]]
    assert g2[1] < -4.0 < g2[0] < 0
    v_t, _ = out["tricritical"]
    assert 0.8 < v_t < 0.85
    assert [p[0] for p in out["C_pear"]] == [0.8] and [p[0] for p in out["M_pro"]] == [0.85]
    # D^pear lies between the pear spinodal and the vesiculation limit where it exists
    for r in out["rows"]:
        if r["D"] is not None:
            assert r["M_pear"] <= r["D"] < r["L"]
    assert out["E"] == pytest.approx(list(end_point(4.0)))
