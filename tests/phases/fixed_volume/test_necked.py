"""The necked shape N at one state (V, Δ) next to its kissing point (Appendix C).

Solved from the matched asymptotics, with no family: the S+s multiplet at (V, Δ),
the neck radius of (C.16) and the catenoid of (C.26) between its spheres (solved at a
wider neck and walked in where Newton does not converge from it, as at Δ_L − Δ = 1e-6).  The
measured law ratio tends to 1 like 1 − K/ln(1/a) (the neglected terms are O(a)
against O(a ln a)), as along the fixed-p families of tests/solver/test_necks.py.
"""
import numpy as np
import pytest

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.units import area_of, excess_area_of
from vesfem.phases.fixed_volume.candidates import kissing_point
from vesfem.phases.fixed_volume.necked import (
    DELTA_TOL,
    is_near_kissing,
    necked_near_kissing,
    necked_shape,
)
from vesfem.theory.kissing import kissing_law_ratio
from vesfem.theory.multiplets import multiplet, multiplet_energies

GAPS = [1e-3, 1e-4, 1e-5, 1e-6]   # the last walked in from a wider neck


def approach(volume, gaps):
    kiss = kissing_point(volume, 1)
    return kiss, [necked_near_kissing(volume, kiss.excess_area - g) for g in gaps]


@pytest.fixture(scope="module")
def near272():
    return approach(272.0, GAPS)


def check_kissing_law(volume, kiss, points, gaps):
    deltas = np.array([q.excess_area for q in points])
    np.testing.assert_allclose(kiss.excess_area - deltas, gaps, rtol=0, atol=DELTA_TOL)  # Δ met
    for q in points:
        assert q.shape.volume_c0 == pytest.approx(volume, rel=1e-10)
        assert 4 * np.pi * q.shape.c0**2 == pytest.approx(area_of(volume, q.excess_area),
                                                          rel=1e-10)
    necks = np.array([q.neck_radius for q in points])
    sigma = np.array([q.sigma for q in points])
    ratios = kissing_law_ratio(necks, sigma, [q.pressure for q in points])
    assert np.all(np.diff(necks) < 0) and np.all(sigma > 0.5)
    assert sigma[-1] - 0.5 < 1e-3                      # σ → ½ on the kissing line
    assert np.all(np.diff(ratios) > 0) and 0.95 < ratios[-1] < 1.0
    k = (1.0 - ratios) * np.log(1.0 / necks)           # K of 1 − K/ln(1/a): settles
    assert abs(k[-1] - k[-2]) < 0.05 * k[-1], k
    return necks, ratios


def test_necks_follow_the_kissing_law_at_v272(near272):
    """Δ_L − Δ = 1e-3 … 1e-6 at V = 272: (C.16) with the O(1/ln a) correction."""
    kiss, points = near272
    necks, _ = check_kissing_law(272.0, kiss, points, GAPS)
    assert necks[-1] < 1e-6


def test_necked_shapes_lie_below_the_multiplet(near272):
    """On the σ > ½ side a small neck is stable: E_N < E_S+s at the same (A, V), the gap
    closing as a → 0 ((C.19): O(a² ln a) at the equilibrium neck)."""
    _, points = near272
    gaps = [q.energy - float(multiplet_energies(272.0, q.excess_area, 1)) for q in points[:2]]
    assert gaps[0] < gaps[1] < 0
    assert abs(gaps[1]) < 0.05 * abs(gaps[0])


@pytest.mark.slow
def test_necks_follow_the_kissing_law_at_v2723():
    """The same at V = 2723 (R_V = 8.66), where the N window is 7e-4 wide."""
    kiss, points = approach(2723.0, GAPS)
    check_kissing_law(2723.0, kiss, points, GAPS)


def test_the_radii_are_the_multiplets():
    """The shape is the S+s multiplet at (V, Δ) joined by the neck: its far-pole radii
    (J = 2/R at each pole) are the multiplet's to O(a)."""
    volume = 272.0
    delta = kissing_point(volume, 1).excess_area - 1e-4
    q = necked_near_kissing(volume, delta)
    m = multiplet(volume, delta, 1)
    warm = q.shape.state.warm
    poles = 2.0 / np.array([warm.y[1, 0], warm.y[10 + 1, 0]])   # solver (C0 = 1) units
    np.testing.assert_allclose(poles, [m.R1, m.R2], rtol=5 * q.neck_radius)


def test_necked_shape_solves_near_kissing_directly(monkeypatch):
    """Near the kissing point necked_shape needs no family (the issue's command)."""
    import vesfem.phases.fixed_volume.necked as necked

    monkeypatch.setattr(necked, "necked_branch",
                        lambda *a, **k: pytest.fail("the family was computed"))
    delta = 0.0858311              # Δ_L − 1e-4 at V = 272
    assert is_near_kissing(272.0, delta)
    shape = necked_shape(272.0, delta)
    assert excess_area_of(272.0, 4 * np.pi * shape.c0**2) == pytest.approx(delta, abs=1e-10)
    assert shape.sigma_c0 > 0.5 and shape.neck_radius_c0 < 1e-3


@pytest.mark.parametrize("delta, error", [(0.0859312, ParameterError), (0.2, ParameterError),
                                          (-0.01, ParameterError)])
def test_bad_states_raise(delta, error):
    with pytest.raises(error, match="excess area"):
        necked_near_kissing(272.0, delta)


def test_no_narrow_neck_far_from_the_kissing_point():
    """Where (C.16) has no small root (σ of S+s far above ½) no shape is returned."""
    with pytest.raises(ConvergenceError):
        necked_near_kissing(272.0, 0.01)
