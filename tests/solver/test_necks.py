"""Necked shapes near the kissing boundaries (Appendix C), C0 = 1 units.

Families of Euler shapes at fixed p are followed down to neck radii a = 1e-5.
The toy-model/matched-asymptotics results (C.14)–(C.18) are leading order in
a ln a; their first corrections are O(a) against O(a ln a), i.e. relatively
O(1/ln a), so the measured ratios approach 1 like 1 − K/ln(1/a).
"""
import numpy as np
import pytest

from vesfem.solver.necks import kissing_family
from vesfem.theory.kissing import kissing_law_ratio
from vesfem.theory.multiplets import two_sphere_partition
from vesfem.theory.spheres import sphere_radii

NECKS = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5]


def sigma_of(shape):
    return shape.sigma_c0


# the two neck families are followed to a = 1e-5 (about 15 s)
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def unequal():
    """σ → 1/2 at p = 0.3: spheres R± of (3.29) joined by a shrinking neck."""
    p = 0.3
    shapes = list(kissing_family(p, sphere_radii(0.6, p), NECKS))
    return p, shapes


@pytest.fixture(scope="module")
def dumbbells():
    """σ → p at p = 1: two Helfrich spheres (R = 2) joined by a shrinking neck."""
    p = 1.0
    shapes = list(kissing_family(p, (2.0, 2.0), NECKS, sigma_kiss=p, sigma_guess=0.96))
    return p, shapes


def assert_tends_to_one(necks, ratios):
    """ratio = 1 − K/ln(1/a) + …: K = (1 − ratio) ln(1/a) settles to a constant
    on the smallest necks, and a quadratic fit in 1/ln(1/a) extrapolates to 1
    (to 2 %, the size of the neglected higher terms over this range of a)."""
    log_inv = np.log(1.0 / np.asarray(necks))
    k = (1 - np.asarray(ratios)) * log_inv
    assert np.ptp(k[-3:]) < 0.03 * k[-1], k
    assert np.polyfit(1 / log_inv, ratios, 2)[-1] == pytest.approx(1.0, abs=0.02)


def report(title, rows):
    print(f"\n{title}\n{'a':>10} {'sigma':>12} {'p':>6} {'ratio':>9} {'nodes':>6}")
    for a, s, p, ratio, n in rows:
        print(f"{a:10.2e} {s:12.8f} {p:6.3f} {ratio:9.5f} {n:6d}")


def test_sigma_half_kissing_line(unequal):
    """[(1+2σ)² − 4p](−a ln a) / 4(σ − 1/2) → 1 as a → 0 (C.16)."""
    p, shapes = unequal
    assert len(shapes) == len(NECKS)
    necks = np.array([s.neck_radius_c0 for s in shapes])
    np.testing.assert_allclose(necks, NECKS, rtol=1e-6)   # the family is pinned at these a
    sigma = np.array([sigma_of(s) for s in shapes])
    ratios = kissing_law_ratio(necks, sigma, p)
    report("sigma = 1/2 kissing (C.16)", [(a, s_, p, r, sh.nodes)
                                          for a, s_, r, sh in zip(necks, sigma, ratios, shapes,
                                                                  strict=True)])
    assert np.all(sigma > 0.5) and np.all(np.diff(sigma) < 0)   # necks live right of σ = 1/2
    assert np.all(np.diff(ratios) > 0) and ratios[-1] < 1       # monotone approach from below
    assert abs(1 - ratios[-1]) < 0.03
    assert_tends_to_one(necks, ratios)


def test_sigma_equals_p_kissing_line(dumbbells):
    """p(−a ln a) = σ − 1/2 − [(1+2σ)²/4 − 2p]^½ for Helfrich dumbbells (C.17)."""
    p, shapes = dumbbells
    assert len(shapes) == len(NECKS)
    necks = np.array([s.neck_radius_c0 for s in shapes])
    sigma = np.array([sigma_of(s) for s in shapes])
    pressures = np.array([s.pressure_c0 for s in shapes])
    np.testing.assert_allclose(pressures, p, rtol=1e-9)
    distance = sigma - 0.5 - np.sqrt((1 + 2 * sigma) ** 2 / 4 - 2 * p)
    ratios = p * (-necks * np.log(necks)) / distance
    report("sigma = p kissing (C.17)", [(a, s_, p, r, sh.nodes)
                                        for a, s_, r, sh in zip(necks, sigma, ratios, shapes,
                                                                  strict=True)])
    assert np.all(sigma < p) and np.all(np.diff(sigma) > 0)     # necks live left of σ = p
    assert np.all(np.diff(ratios) > 0) and ratios[-1] < 1
    assert_tends_to_one(necks, ratios)


def test_neck_costs_little_energy(unequal):
    """E − E(two spheres) at the same (A, V) (C.19).

    For an Euler neck the bracket 1 − 1/R1 − 1/R2 is itself fixed by (C.14),
    −D a ln a / 2 with D = 2(1/R1² + 1/R2²) at coexistence, so (C.19) becomes
    ΔE = 2π (1/R1² + 1/R2²) a² ln a + O(a²).
    """
    _, shapes = unequal
    ratios = []
    for s in shapes[:5:2]:   # a = 1e-2, 1e-3, 1e-4: ΔE/E stays above the solver's accuracy
        r1, r2 = two_sphere_partition(s.volume_c0, s.excess_area)
        pair = 2 * np.pi * ((2 - r1) ** 2 + (2 - r2) ** 2)            # (3.32)
        a = s.neck_radius_c0
        ratios.append((s.energy - pair) / (2 * np.pi * (r1**-2 + r2**-2) * a * a * np.log(a)))
    # the necked shape is below the multiplet, by the predicted amount to leading order
    np.testing.assert_allclose(ratios, 1.0, atol=0.05)


def test_node_count_grows_like_log_of_inverse_neck(unequal, dumbbells):
    for _, shapes in (unequal, dumbbells):
        nodes = np.array([s.nodes for s in shapes], float)
        # 1/a grows a thousandfold; the curvature-adapted mesh only by the log
        assert nodes[-1] / nodes[0] < np.log(1e5) / np.log(1e2) + 1
