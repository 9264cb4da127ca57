"""The SC shapes of ``solve_shape`` (vesfem.solver.sc_shapes): at c0 ≠ 0 the symmetric
branches are the ones connected to the sphere."""
import pytest

from vesfem.core.model import Model
from vesfem.solver.branches import solve_shape
from vesfem.solver.sc_shapes import continued


def test_the_prolate_at_c0_3_is_the_one_followed_from_c0_0():
    """The prolate at (0.74, 3) is the c0 = 0 prolate of that v carried to c0 = 3 by
    natural continuation in c0 (another route than solve_shape's, in v from near the
    sphere), to 1e-9 relative in E; its spheroid guess at (0.74, 3) itself converges to
    another symmetric solution (a necked shape of higher energy)."""
    shape = solve_shape(Model("sc", v=0.74, c0=3.0), "prolate")
    start = Model("sc", v=0.74, c0=0.0)
    other = continued(solve_shape(start, "prolate"), start, "c0", 3.0, {})
    assert shape.energy == pytest.approx(other.energy, rel=1e-9)
    assert shape.length == pytest.approx(other.length, rel=1e-8)


def test_the_prolate_at_c0_5_is_the_sections_prolate():
    """At (0.8, 5) two symmetric shapes are reached by the two routes (in c0 at fixed v
    from c0 = 0, and in v at fixed c0 from near the sphere); solve_shape gives the one on
    the branch traced from the sphere by pseudo-arclength in v (the fixed-c0 section's,
    :func:`~vesfem.phases.plane.traced.trace_sc_branch`), the lower in energy."""
    from vesfem.phases.plane.traced import trace_sc_branch

    shape = solve_shape(Model("sc", v=0.8, c0=5.0), "prolate")
    traced = trace_sc_branch("prolate", 5.0, 0.8, 0.97)
    (end,) = [e for e in traced.ends if e.v == pytest.approx(0.8, abs=1e-12)]
    assert shape.energy == pytest.approx(end.shape.energy, rel=1e-9)
    start = Model("sc", v=0.8, c0=0.0)
    other = continued(solve_shape(start, "prolate"), start, "c0", 5.0, {})
    assert shape.energy < other.energy
