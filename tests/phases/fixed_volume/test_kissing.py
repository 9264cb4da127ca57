"""General kissing condition C_A + C_B → 1 for a non-spherical body (C.1), (C.52)–(C.53).

A prolate "ellipse" and a sphere that share (σ, p) (the E+s multiplet of
section 3.5 (c), near its kissing boundary between H₂ and N₂ of Table 3.1)
are joined by a neck of radius a.  The family is followed at fixed p in a;
for every a the closed ellipse and the sphere are solved at the necked
shape's (σ, p), and C_A (pole mean curvature of the ellipse), C_B = 1/R_s
are compared with (C.52): C_A + C_B − 1 = −B a ln a, B of (C.53).
C0 = 1 units.  As for two spheres (tests/solver/test_necks.py) the corrections are
O(a) against O(a ln a): ratio = 1 − K/ln(1/a) with K settling to a constant
(there K = 0.21 on σ = 1/2 and 0.24 on σ = p; here K ≈ 0.37).  The closed forms
B, α and their two-sphere limits are checked in tests/theory/test_kissing.py.
"""
import numpy as np
import pytest

from vesfem.phases.fixed_volume.kissing import ellipse_sphere_family

NECKS = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4]
R_V = 3.0                                 # V = 113.1, between 2 V_H and the N₂ volume
VOLUME = 4.0 * np.pi * R_V**3 / 3.0
DELTA = 0.271                             # E+s there has C_E + 1/R_s = 0.993

# the family is solved once for the module (about 5 s, more on a loaded machine)
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def family():
    return list(ellipse_sphere_family(VOLUME, DELTA, NECKS))


def test_family_is_necked_at_the_requested_radii(family):
    assert len(family) == len(NECKS)
    necks = np.array([k.shape.neck_radius_c0 for k in family])
    np.testing.assert_allclose(necks, NECKS, rtol=1e-6)       # the narrowest waist is a
    np.testing.assert_allclose([k.shape.pressure_c0 for k in family], family[0].p, rtol=1e-9)
    for k in family:
        # two bodies of size ~2 joined by the neck: the contour reaches r ≳ 1 on both sides
        i = k.shape.neck_index
        r = k.shape.r * k.shape.c0
        assert r[:i].max() > 100 * k.neck and r[i:].max() > 100 * k.neck
        # the north body is the closed ellipse, up to the O(a) misfit (C.43)
        lengths = k.shape.state.warm.lengths
        full = 2 * k.body.state.warm.lengths[0]
        assert lengths[0] == pytest.approx(full, rel=0.05)
        assert lengths[1] == pytest.approx(np.pi / k.c_b, rel=0.05)   # the sphere, π R_B


def test_body_is_not_a_sphere(family):
    for k in family:
        # prolate: the pole is much more curved than the equator
        assert k.c_a > 1.6 * k.c_equator
        # a rule built from the body's size (1/R_A as if it were a sphere) misses 1 by far;
        # only the local curvature at the contact point enters (footnote 14 of 3.2.3)
        assert abs(1.0 / k.body.c0 + k.c_b - 1.0) > 0.1
        assert abs(k.c_equator + k.c_b - 1.0) > 0.2


def test_kissing_condition_for_an_ellipse(family):
    a = np.array([k.neck for k in family])
    defect = np.array([k.defect for k in family])
    b = np.array([k.coefficient for k in family])
    ratio = np.array([k.ratio for k in family])
    log_inv = np.log(1.0 / a)
    kk = (1.0 - ratio) * log_inv
    print(f"\nellipse + sphere kissing (C.52), V = {VOLUME:.2f}, p = {family[0].p:.6f} (C0 = 1)")
    print(f"{'a':>8} {'sigma':>13} {'C_A':>11} {'C_B':>11} {'C_A+C_B':>11} {'B':>8} "
          f"{'ratio':>8} {'K':>6} {'C_eq':>7} {'nodes':>6}")
    for k, kv in zip(family, kk, strict=True):
        print(f"{k.neck:8.1e} {k.sigma:13.9f} {k.c_a:11.8f} {k.c_b:11.8f} {k.c_a + k.c_b:11.8f} "
              f"{k.coefficient:8.4f} {k.ratio:8.5f} {kv:6.3f} {k.c_equator:7.4f} "
              f"{k.shape.nodes:6d}")
    # C_A + C_B → 1: the defect shrinks monotonically, like a ln a
    assert np.all(np.diff(np.abs(defect)) < 0)
    assert abs(defect[-1]) < 6e-4
    # σ < 0 here and B < 0, so (C.52) puts the necks on the side C_A + C_B < 1
    # (for two spheres on σ = 1/2, B > 0 and C_A + C_B > 1)
    assert np.all(b < 0) and np.all(defect < 0)
    # the defect is (C.52)'s −B a ln a up to relative O(1/ln a) corrections that
    # settle to K/ln(1/a), a rate of the size found for spheres
    assert np.all(np.diff(ratio) > 0) and np.all(ratio < 1)
    assert np.all(kk < 0.5) and np.all(kk > 0)
    assert np.ptp(kk[-3:]) < 0.03 * kk[-1], kk
    assert np.polyfit(1.0 / log_inv[-3:], ratio[-3:], 1)[-1] == pytest.approx(1.0, abs=0.01)


def test_far_pole_misfits_are_linear_in_a(family):
    """The far poles of the necked shape carry misfits δ ∝ a (C.43), (C.45)."""
    a = np.array([k.neck for k in family])
    sphere = np.array([k.sphere_misfit_ratio for k in family])     # δ_B α_B R_B² / a
    ellipse = np.array([(k.c_north - k.c_a) / k.neck for k in family])
    print("\na, δ_B α_B R_B²/a (C.45), δ_A/a:")
    for row in zip(a, sphere, ellipse, strict=True):
        print("{:8.1e} {:9.6f} {:9.5f}".format(*row))
    assert np.all(np.abs(sphere - 1.0) < a * np.log(1.0 / a))
    assert np.all(np.diff(np.abs(sphere - 1.0)) < 0)
    assert np.ptp(ellipse[-3:]) < 0.02 * abs(ellipse[-1])
