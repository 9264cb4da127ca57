"""Fixed-c0 sections of the SC model (the classic SC budding diagrams, α → 0 of ch. 4)."""
from __future__ import annotations

import math

import pytest

from vesfem.core.model import Model
from vesfem.phases.budding.section import fixed_c0_sections
from vesfem.solver.area_difference import pears
from vesfem.theory.vesiculation import limit_multiplier, limit_volume

pytestmark = pytest.mark.slow

C0 = 3.0
VOLUMES = (0.74, 0.80, 0.86)


@pytest.fixture(scope="module")
def section(branch_db):
    return fixed_c0_sections([C0], VOLUMES, db=branch_db)[C0]


def _named(items, name):
    found = [x for x in items if x["name"] == name]
    assert len(found) == 1, items
    return found[0]


def test_budding_is_first_order_between_the_volumes_where_the_energies_swap(section):
    """D^pear: above it the prolate is the lowest shape, below it the budded one; the
    SC budding point of the α → 0 limit at v = 0.8 is c̄0_D = 2.78 < 3, so at c0 = 3
    the budded shape is already lower there."""
    d = _named(section["transitions"], "D^pear")
    assert 0.80 < d["v"] < 0.86 and d["order"] == 1
    assert (d["from"], d["to"]) == ("prolate", "budded")
    prolate, budded = (dict(map(tuple, section["branches"][k])) for k in ("prolate", "budded"))
    assert budded[0.80] < prolate[0.80] and budded[0.86] > prolate[0.86]


def test_the_budded_shape_is_the_lowest_pear_of_a_direct_solve(section):
    """The budded root at v = 0.8 (solved from the section's branch shape) is the lowest
    pear that :func:`pears` finds along its own path, to 1e-8."""
    budded = dict(map(tuple, section["branches"]["budded"]))[0.80]
    direct = pears(Model("sc", v=0.80, c0=C0))[0].energy / (8 * math.pi)
    assert budded == pytest.approx(direct, rel=1e-8)


def test_vesiculation_where_the_kissing_multiplier_is_c0(section):
    """L^pear at c̄0_L(v) = c0 (4.26), (E.4): below it no budded shape is left (v = 0.74),
    and above it the budded neck narrows as v falls toward it."""
    ell = _named(section["transitions"], "L^pear")
    delta_a = (1 + math.sqrt(1 + C0**2)) / C0
    assert float(limit_multiplier(delta_a)) == pytest.approx(C0, rel=1e-12)
    assert ell["v"] == pytest.approx(float(limit_volume(delta_a)), rel=1e-12)
    assert 0.74 < ell["v"] < 0.80
    rows = {r["v"]: r for r in section["rows"]}
    assert not [r for r in rows[0.74]["roots"] if r["kind"] == "budded"]
    neck = {v: min(r["neck_radius"] for r in rows[v]["roots"] if r["kind"] == "budded")
            for v in (0.80, 0.86)}
    assert neck[0.80] < neck[0.86]


def test_the_prolates_lose_stability_where_the_pear_branch_leaves_them(section):
    """M^pro: c̄0_C(v) = c0 between the computed volumes (c̄0_C rises with v)."""
    m = _named(section["branch_points"], "M^pro")
    assert m["kind"] == "bifurcation" and m["branch"] == "prolate"
    rows = {r["v"]: r for r in section["rows"]}
    assert rows[0.74]["c0_bar_C"] < C0 < rows[0.80]["c0_bar_C"]
    assert 0.74 < m["v"] < 0.80
