"""The bookkeeping of solved crossings (vesfem.phases.fixed_volume.crossings); the solves
themselves are
tested on the V = 272 and 2723 sequences in tests/phases/fixed_volume/test_sequence.py."""
import pytest

from vesfem.phases.fixed_volume.candidates import PhasePoint
from vesfem.phases.fixed_volume.crossings import insert_crossing, is_solved, multiplet_spheres


def point(phase, delta, neck=None):
    return PhasePoint(phase, 272.0, delta, 0.0, 0.0, 0.0, (), neck)


def test_a_necked_state_goes_between_its_neighbours_in_the_neck_radius():
    """Through a fold Δ is not monotone along the family: the state goes where its neck
    radius lies (necks shrink to the kissing limit, neck 0), not where Δ first fits."""
    family = [point("N", d, a) for d, a in
              [(0.050, 0.3), (0.035, 0.1), (0.050, 0.03), (0.060, 0.01), (0.070, 0.0)]]
    state = point("N", 0.045, 0.04)
    assert [q.neck_radius for q in insert_crossing(family, state)] == [
        0.3, 0.1, 0.04, 0.03, 0.01, 0.0]


def test_a_state_of_a_phase_without_necks_goes_by_excess_area():
    branch = [point("E", d) for d in (0.01, 0.02, 0.03)]
    assert [q.excess_area for q in insert_crossing(branch, point("E", 0.025))] == [
        0.01, 0.02, 0.025, 0.03]
    assert insert_crossing(branch, point("E", 0.04))[-1].excess_area == 0.04


@pytest.mark.parametrize("label, n", [("S+s", 1), ("S+2s", 2), ("S+12s", 12), ("S", None),
                                      ("E+s", None), ("S+d2", None), ("N", None)])
def test_multiplet_labels(label, n):
    assert multiplet_spheres(label) == n


def test_solved_needs_a_sample_of_each_euler_phase_at_the_transition():
    candidates = {"E": [point("E", 0.07), point("E", 0.0704721)],
                  "N": [point("N", 0.0704721, 0.028)], "S+s": []}
    assert is_solved(candidates, "E", "N", 0.07047212)
    assert not is_solved(candidates, "E", "N", 0.0705)
    assert is_solved(candidates, "E", "S+s", 0.07)       # a multiplet is analytic
