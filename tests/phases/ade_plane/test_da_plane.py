"""Transitions on solved shapes (vesfem.phases.ade_plane.da_plane): a root of the solved
energy difference is a crossing only where the two energies agree."""
import numpy as np
import pytest

from vesfem.phases.ade_plane.da_plane import Solved, located_transitions


def _energies(b_of):
    return lambda name, x: Solved(None, 2.0 * x if name == "a" else b_of(x))


def test_a_sign_change_by_a_jump_is_no_crossing_and_says_so():
    """Branch a (2x) and branch b swap as the lowest on the grid step [0.5, 1]: where b's
    solve is continuous (b = 1.2) the root x = 0.6 is a crossing with equal energies;
    where b jumps from a + 0.1 to a − 0.1 at x = 0.7 (between two of its sheets) and
    never equals a, the sign change is reported as no crossing, with the bracket and
    the energies' difference at the root."""
    grid = np.linspace(0.0, 1.0, 3)
    curves = {"a": 2.0 * grid, "b": np.array([1.2, 1.2, 1.2])}
    labels = np.array(["a", "a", "b"])
    ((a, b, x, sa, sb),) = located_transitions(grid, curves, labels, _energies(lambda x: 1.2))
    assert (a, b) == ("a", "b") and x == pytest.approx(0.6, abs=1e-10)
    assert sa.energy_value == pytest.approx(sb.energy_value, abs=1e-9)
    jumping = _energies(lambda x: 2.0 * x + (0.1 if x < 0.7 else -0.1))
    ((a, b, bracket, message, none),) = located_transitions(grid, curves, labels, jumping)
    assert none is None and bracket == (0.5, 1.0)
    assert "no crossing of a and b" in message
    assert f"{0.1 / (8 * np.pi):.3g}" in message   # a − b at the root
