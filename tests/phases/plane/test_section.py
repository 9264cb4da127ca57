"""The traced SC sections at c0 <= 0: the nested-sphere limit L^sto against the kissing
condition, D^ob as a solved energy crossing, every row a solved shape."""
import math

import pytest

from vesfem.core.model import Model
from vesfem.fem.onsets import verdict, verdict_fields
from vesfem.phases.plane.section import traced_section
from vesfem.solver.branches import solve_shape
from vesfem.theory.vesiculation import sc_limit_state

EIGHT_PI = 8.0 * math.pi


@pytest.mark.parametrize("c0", [-0.5, -1.0, -2.0, 2.9, 4.0, 8.0])
def test_limit_shapes_are_kissing_spheres(c0):
    """L^pear (c0 > 0) and L^sto (c0 < 0): r1² + r2² = 1, 1/r1 ± 1/r2 = c0 (the inner
    sphere's curvature is negative on the outward normal), v = r1³ ± r2³, E the sum of
    (1/2)∮(2H − c0)² over both spheres."""
    sign = -1.0 if c0 < 0 else 1.0
    v, delta_a, energy = sc_limit_state(c0, inner=c0 < 0)
    # r1 ± r2 = Δa with r1² + r2² = 1
    r1 = 0.5 * (delta_a + math.sqrt(2.0 - delta_a**2))
    r2 = sign * (delta_a - r1)
    assert 0 < r2 <= r1
    assert r1**2 + r2**2 == pytest.approx(1.0, abs=1e-14)
    assert 1 / r1 + sign / r2 == pytest.approx(c0, rel=1e-12)
    assert v == pytest.approx(r1**3 + sign * r2**3, rel=1e-12)
    spheres = sum(0.5 * 4 * math.pi * r * r * (2 * s / r - c0) ** 2
                  for r, s in ((r1, 1), (r2, sign)))
    assert energy == pytest.approx(spheres / EIGHT_PI, rel=1e-12)


@pytest.mark.parametrize("c0, inner", [(0.0, False), (0.0, True), (1.0, True),
                                       (-1.0, False), (2.8, False)])
def test_no_limit_shape_outside_its_c0_range(c0, inner):
    """L^sto needs c0 < 0, L^pear c0 >= 2√2 (Δa <= √2: r2 <= r1)."""
    assert sc_limit_state(c0, inner=inner) is None


@pytest.fixture(scope="module")
def symmetric_section():
    return traced_section(0.0, [0.6, 0.65, 0.7], branches=("prolate", "oblate"))


def test_prolate_oblate_transition_is_where_fresh_solves_cross(symmetric_section):
    """D^ob at c0 = 0 is a root of E_prolate − E_oblate: the two shapes solved afresh
    from their guesses at its v have equal energies, the prolate lower above it."""
    (t,) = [t for t in symmetric_section["transitions"] if t["name"] == "D^ob"]
    assert 0.6 < t["v"] < 0.7 and (t["from"], t["to"]) == ("prolate", "oblate")
    assert {"stable_all_m_from", "stable_all_m_to"} <= set(t)

    def energies(v):
        return [solve_shape(Model("sc", v=v, c0=0.0), b).energy / EIGHT_PI
                for b in ("prolate", "oblate")]
    prolate, oblate = energies(t["v"])
    assert abs(prolate - oblate) < 1e-7
    assert prolate == pytest.approx(t["energy_over_8pi"], abs=1e-7)
    above, below = energies(t["v"] + 0.01), energies(t["v"] - 0.01)
    assert above[0] < above[1] and below[0] > below[1]


def test_rows_are_solved_shapes_with_their_verdicts(symmetric_section):
    """Every row entry is the energy of the shape solved afresh at its v, and its verdict
    against m >= 1 that of the fresh shape."""
    for row in symmetric_section["rows"]:
        for branch in ("prolate", "oblate"):
            fresh = solve_shape(Model("sc", v=row["v"], c0=0.0), branch)
            assert row[branch] == pytest.approx(fresh.energy / EIGHT_PI, abs=1e-8)
            mine, theirs = row["verdicts"][branch], verdict_fields(verdict(fresh))
            assert mine["stable_all_m"] == theirs["stable_all_m"]
            assert mine["lowest_nonaxisymmetric"]["m"] == theirs["lowest_nonaxisymmetric"]["m"]
            assert mine["lowest_nonaxisymmetric"]["eigenvalue"] == pytest.approx(
                theirs["lowest_nonaxisymmetric"]["eigenvalue"], rel=1e-6)
    assert symmetric_section["missing"] == {}
    assert {e["kind"] for ends in symmetric_section["branch_ends"].values()
            for e in ends} == {"range"}
