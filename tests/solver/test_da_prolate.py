"""The symmetric ΔA prolate beyond the SC prolates' band (vesfem.solver.da_prolate)."""
from __future__ import annotations

import pytest

from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.units import FOUR_PI
from vesfem.solver.branches import solve_shape
from vesfem.solver.da_prolate import da_prolate, prolate_anchors, prolate_path
from vesfem.solver.sc_shapes import continued

V = 0.85


@pytest.fixture(scope="module")
def anchors():
    return prolate_anchors(V, {})


@pytest.fixture(scope="module")
def through_fold(anchors):
    """The branch from the anchor nearest the fold (c0 = 15, Δa = 1.08557) down in m,
    to the first point past the fold."""
    start = min(anchors, key=lambda s: abs(s.c0_bar - 15.0))
    return prolate_path(start, -1)


@pytest.mark.parametrize("delta_a", [1.09, 1.10])
def test_the_prolate_has_the_requested_area_difference(delta_a):
    # the SC prolate's band at v = 0.85 ends below Δa = 1.0893: both are on the other sheet
    shape = da_prolate(Model("da", v=V, m=FOUR_PI * delta_a), {})
    assert abs(shape.reduced_area_difference - delta_a) < 1e-10
    assert shape.hamiltonian_max < 1e-8
    assert shape.state.warm.symmetric
    assert shape.c0_bar > 5.0   # G'(m) = 2 c̄0 (4.4) is far from the SC prolate's 0


def test_solve_shape_reaches_1_09_quickly():
    # natural continuation in m from the SC prolate runs off along its band (c̄0 → ∞) and
    # is cut at |c̄0| = C0_BAR_MAX; the other sheet gives the shape of da_prolate
    shape = solve_shape(Model("da", v=V, m=FOUR_PI * 1.09), "prolate")
    assert abs(shape.reduced_area_difference - 1.09) < 1e-10
    assert 10.0 < shape.c0_bar < 12.0


def test_both_routes_give_one_shape_at_1_10():
    # solve_shape reaches Δa = 1.10 by natural continuation; da_prolate by arclength
    direct = solve_shape(Model("da", v=V, m=FOUR_PI * 1.10), "prolate")
    other = da_prolate(Model("da", v=V, m=FOUR_PI * 1.10), {})
    assert abs(direct.energy - other.energy) < 1e-7 * direct.energy
    assert abs(direct.c0_bar - other.c0_bar) < 1e-5 * direct.c0_bar


def test_below_the_fold_there_is_no_symmetric_prolate():
    with pytest.raises(ConvergenceError, match=r"does not reach it and the branch of "
                                               r"larger Δa turns at a fold at Δa = 1\.0848"):
        da_prolate(Model("da", v=V, m=FOUR_PI * 1.08), {})


def test_the_branch_folds_in_m_near_the_sc_band(through_fold):
    ms = [p.value for p in through_fold]
    assert ms[-1] > ms[-2] and all(b < a for a, b in zip(ms[:-2], ms[1:-1], strict=True))
    fold = min(ms) / FOUR_PI
    assert 1.08483 < fold < 1.08485
    # two shapes at one m above the fold, one on each side, with their own c̄0 and G
    before, after = through_fold[-3], through_fold[-1]
    m = max(before.value, after.value)
    a = continued(before.shape, Model("da", v=V, m=before.value), "m", m, {})
    b = continued(after.shape, Model("da", v=V, m=after.value), "m", m, {})
    assert abs(a.m - b.m) < 1e-12 * m
    assert a.c0_bar < b.c0_bar - 0.05   # c̄0 grows through the fold
    assert abs(a.energy - b.energy) > 1e-9   # G has a cusp at the fold


def test_the_energy_obeys_the_legendre_relation_along_the_branch(through_fold):
    # (4.4): dG/dm = 2 c̄0 at fixed v, by the trapezoid rule between neighbouring solved
    # shapes away from the fold (where c̄0(m) has its square-root singularity)
    fold = min(p.value for p in through_fold)
    pts = [p for p in through_fold[:-2] if p.value - fold > 1e-3]
    assert len(pts) > 4
    for p, q in zip(pts[:-1], pts[1:], strict=True):
        dm = q.value - p.value
        dg = q.shape.bending_energy - p.shape.bending_energy
        assert abs(dg / dm - (p.shape.c0_bar + q.shape.c0_bar)) < 2e-3 * abs(dg / dm)
        # and continuous: no jump to another branch between neighbours
        assert abs(dg) < 2.01 * max(p.shape.c0_bar, q.shape.c0_bar) * abs(dm)
