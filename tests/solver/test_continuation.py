"""Branch following in v (SC, c0 = 0) and the prolate/oblate energy crossing."""
import math

import numpy as np
import pytest

from vesfem.core.model import Model
from vesfem.phases.fixed_volume.sequence import energy_crossing
from vesfem.solver.branches import solve_shape
from vesfem.solver.continuation import branch, follow


@pytest.fixture(scope="module")
def branches():
    out = {}
    for name, v_end in (("prolate", 0.6), ("oblate", 0.55)):
        model = Model("sc", v=0.99)
        start = solve_shape(model, name)
        values = np.round(np.arange(0.98, v_end - 1e-9, -0.01), 10)
        out[name] = [start] + branch(start, model, "v", values)
    return out


def test_branches_reach_their_ends(branches):
    assert branches["prolate"][-1].v == pytest.approx(0.6)
    assert branches["oblate"][-1].v == pytest.approx(0.55)
    for shapes in branches.values():
        for s in shapes:
            assert s.hamiltonian_max < 1e-6 and s.residual < 1e-7


def test_branches_leave_the_sphere_at_the_l2_point(branches):
    """As v → 1 both ellipses join the sphere at the l = 2 line: σ → −6, p → −12
    in R_A = 1 units (3.38 with c0 = 0), E → 8π with slope 12Δ (3.40)."""
    for name in ("prolate", "oblate"):
        s = branches[name][0]   # v = 0.99
        assert s.sigma == pytest.approx(-6.0, abs=0.4)
        assert s.pressure == pytest.approx(-12.0, abs=0.8)
        slope = (s.energy - 8 * math.pi) / (2 * math.pi * s.excess_area)
        assert slope == pytest.approx(12, rel=0.1)
    # the prolate has Δa > 1 growing as v drops, the oblate stays close to 1 (Fig. 4.1 of ch. 4)
    prolate, oblate = branches["prolate"][-1], branches["oblate"][-1]
    assert prolate.reduced_area_difference > oblate.reduced_area_difference


def test_energy_along_branch_obeys_legendre(branches):
    """dE/dv = (4π/3) p at fixed A (3.22), checked by a spline through the branch."""
    from scipy.interpolate import CubicSpline

    for shapes in branches.values():
        v = np.array([s.v for s in shapes])[::-1]
        e = np.array([s.energy for s in shapes])[::-1]
        p = np.array([s.pressure for s in shapes])[::-1]
        de = CubicSpline(v, e)(v, 1)
        inner = slice(3, -3)
        np.testing.assert_allclose(de[inner], 4 * math.pi / 3 * p[inner], rtol=2e-4)


def test_prolate_oblate_crossing(branches):
    vc = energy_crossing(branches["prolate"], branches["oblate"], Model("sc", v=0.9))
    # above the crossing the prolate is the lower branch, below it the oblate
    assert 0.6 < vc < 0.7
    # the oblate branch ends first (at its fold); compare where both exist
    for s_p, s_o in zip(branches["prolate"], branches["oblate"], strict=False):
        assert (s_p.energy < s_o.energy) == (s_p.v > vc)


@pytest.mark.parametrize("error", [ValueError, KeyError, TypeError])
def test_a_bug_surfaces_instead_of_ending_the_branch(prolate08, monkeypatch, error):
    """Only ConvergenceError ends a continuation step; any other exception inside a
    solve is a bug and must reach the caller (not be reported as "not converged")."""
    from vesfem.solver import collocation

    def broken(*args, **kwargs):
        raise error("injected bug")

    monkeypatch.setattr(collocation.eq, "core_rates", broken)
    with pytest.raises(error, match="injected bug"):
        list(follow(prolate08, Model("sc", v=0.8), "v", [0.79, 0.78]))
