"""The traced SC sections at c0 <= 0: the nested-sphere limit L^sto against the kissing
condition, D^ob as a solved energy crossing, every row a solved shape."""
import math

import pytest

from vesfem.core.model import Model
from vesfem.phases.plane.section import inner_limit_state, traced_section
from vesfem.solver.branches import solve_shape

EIGHT_PI = 8.0 * math.pi


@pytest.mark.parametrize("c0", [-0.5, -1.0, -2.0])
def test_inner_limit_is_two_nested_kissing_spheres(c0):
    """L^sto: r1² + r2² = 1, 1/r1 − 1/r2 = c0 (the inner sphere's curvature is negative
    on the outward normal), v = r1³ − r2³, E the sum of (1/2)∮(2H − c0)² of both."""
    v, delta_a, energy = inner_limit_state(c0)
    r1 = 0.5 * (delta_a + math.sqrt(2.0 - delta_a**2))
    r2 = r1 - delta_a
    assert 0 < r2 < r1
    assert r1**2 + r2**2 == pytest.approx(1.0, abs=1e-14)
    assert 1 / r1 - 1 / r2 == pytest.approx(c0, rel=1e-12)
    assert v == pytest.approx(r1**3 - r2**3, rel=1e-12)
    spheres = sum(0.5 * 4 * math.pi * r * r * (2 * sign / r - c0) ** 2
                  for r, sign in ((r1, 1), (r2, -1)))
    assert energy == pytest.approx(spheres / EIGHT_PI, rel=1e-12)


def test_no_inner_limit_without_negative_c0():
    assert inner_limit_state(0.0) is None and inner_limit_state(1.0) is None


@pytest.fixture(scope="module")
def symmetric_section():
    return traced_section(0.0, [0.6, 0.65, 0.7], branches=("prolate", "oblate"))


def test_prolate_oblate_transition_is_where_fresh_solves_cross(symmetric_section):
    """D^ob at c0 = 0 is a root of E_prolate − E_oblate: the two shapes solved afresh
    from their guesses at its v have equal energies, the prolate lower above it."""
    (t,) = [t for t in symmetric_section["transitions"] if t["name"] == "D^ob"]
    assert 0.6 < t["v"] < 0.7 and (t["from"], t["to"]) == ("prolate", "oblate")

    def energies(v):
        return [solve_shape(Model("sc", v=v, c0=0.0), b).energy / EIGHT_PI
                for b in ("prolate", "oblate")]
    prolate, oblate = energies(t["v"])
    assert abs(prolate - oblate) < 1e-7
    assert prolate == pytest.approx(t["energy_over_8pi"], abs=1e-7)
    above, below = energies(t["v"] + 0.01), energies(t["v"] - 0.01)
    assert above[0] < above[1] and below[0] > below[1]


def test_rows_are_solved_shapes(symmetric_section):
    for row in symmetric_section["rows"]:
        for branch in ("prolate", "oblate"):
            fresh = solve_shape(Model("sc", v=row["v"], c0=0.0), branch).energy / EIGHT_PI
            assert row[branch] == pytest.approx(fresh, abs=1e-8)
    assert symmetric_section["missing"] == {}
    assert {e["kind"] for ends in symmetric_section["branch_ends"].values()
            for e in ends} == {"range"}
