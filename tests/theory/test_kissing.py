"""The kissing condition and narrow necks, vesfem.theory.kissing (Appendix C).

C0 = 1 units (docs/CONVENTIONS.md).  Literal numbers are analytic results or
chosen inputs; the source is named where used.  The numerical necked families
that test these limits are in tests/solver/test_necks.py (two spheres) and
tests/phases/fixed_volume/test_kissing.py (an ellipse and a sphere).
"""
import numpy as np
import pytest
from scipy.special import gamma, hyp2f1

from vesfem.theory.kissing import (
    kissing_bracket,
    kissing_condition,
    kissing_defect_prediction,
    kissing_law_ratio,
    kissing_neck_radius,
    neck_coefficient,
    sphere_alpha,
)
from vesfem.theory.spheres import sphere_radii


def test_kissing_boundaries():
    # (C.15) with R_± of (3.29): 1/R_+ + 1/R_- = (1+2σ)/2 = 1 on σ = 1/2 (any p < 1/2)
    for p in (-0.3, 0.05, 0.2, 0.49):
        Rp, Rm = sphere_radii(0.5, p)
        if Rp > 0:
            assert kissing_bracket(Rp, Rm) == pytest.approx(0.0, abs=1e-12)
        assert kissing_condition(1 / Rp, 1 / Rm) == pytest.approx(0.0, abs=1e-12)  # (C.1)
    assert kissing_bracket(2.0, 2.0) == 0.0  # Helfrich spheres, σ = p
    assert kissing_bracket(3.0, 1.2) == pytest.approx(-kissing_condition(1 / 3.0, 1 / 1.2))


def test_neck_coefficient_reduces_to_two_spheres():
    """At coexistence of R± (σ, p) B of (C.53) is [(1 + 2σ)² − 4p]/4, so (C.52) is (C.16)."""
    for sigma, p in [(0.6, 0.3), (0.9, 0.1), (0.5, 0.45)]:
        r1, r2 = sphere_radii(sigma, p)
        assert 1 / r1 + 1 / r2 - 1 == pytest.approx(sigma - 0.5)
        assert neck_coefficient(sigma, 1 / r1, 1 / r2) == pytest.approx(
            ((1 + 2 * sigma) ** 2 - 4 * p) / 4)


def test_defect_prediction_is_minus_b_a_ln_a():
    # (C.52): C_A + C_B − 1 = −B a ln a
    for a in (1e-2, 1e-4):
        b = neck_coefficient(0.3, 0.7, 0.4)
        assert kissing_defect_prediction(a, 0.3, 0.7, 0.4) == pytest.approx(-b * a * np.log(a),
                                                                            rel=1e-15)


@pytest.mark.parametrize("radius, p", [(2.3594, -0.3522), (1.06, 0.3), (2.5, 0.1)])
def test_sphere_alpha_matches_the_connection_formula(radius, p):
    """α of (C.39) is lim z ε_II(z) as z → 0 of the continued solution (C.37), δ = 1.

    This fixes the sign of (C.40): sin(πA) sin(πB) = +½ cos[(π/2)(1 + 4R − 2pR³)^½].
    """
    ab = radius * (p * radius**2 - 2) / 8                              # (C.34)
    d = np.sqrt(0.25 - 4 * ab)
    a_, b_ = (0.5 + d) / 2, (0.5 - d) / 2
    z = 1e-8
    eps = np.sqrt(np.pi) / 2 * (
        hyp2f1(a_, b_, -0.5, 1 - z) / (gamma(2 - a_) * gamma(2 - b_))
        - 8 / 3 * (1 - z) ** 1.5 * hyp2f1(2 - a_, 2 - b_, 2.5, 1 - z) / (gamma(a_) * gamma(b_)))
    assert z * eps == pytest.approx(sphere_alpha(radius, p), rel=1e-5)


def test_sphere_alpha_is_vectorised():
    radii, ps = np.array([2.3594, 1.06, 2.5, 3.0]), np.array([-0.3522, 0.3, 0.1, 0.3])
    # the last has 1 + 4R − 2pR³ < 0: the cosine becomes a cosh
    assert 1 + 4 * 3.0 - 2 * 0.3 * 27 < 0
    assert sphere_alpha(radii, ps) == pytest.approx(
        [sphere_alpha(r, q) for r, q in zip(radii, ps, strict=True)], rel=1e-15)


@pytest.mark.parametrize("sigma, p", [(0.5001, 0.3), (0.52, 0.377), (0.6, -0.2)])
def test_neck_radius_solves_the_kissing_law(sigma, p):
    """kissing_neck_radius inverts (C.16): the law ratio is 1 there, on the branch a < 1/e."""
    a = kissing_neck_radius(sigma, p)
    assert 0 < a < 1 / np.e
    assert kissing_law_ratio(a, sigma, p) == pytest.approx(1.0, rel=1e-10)
    # (C.16) to leading order: σ − ½ = (1 − p)(−a ln a) near σ = ½
    if sigma - 0.5 < 1e-3:
        assert (sigma - 0.5) / ((1 - p) * -a * np.log(a)) == pytest.approx(1.0, rel=1e-3)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: kissing_bracket(0.0, 1.0), "R_A"),
        (lambda: kissing_condition(0.5, float("nan")), "C_B"),
        (lambda: kissing_law_ratio(0.0, 0.6, 0.3), "neck"),
        (lambda: kissing_neck_radius(0.4, 0.3), "sigma"),    # left of the σ = ½ line
        (lambda: kissing_neck_radius(0.6, 1.15), "sigma"),   # no a < 1/e
    ],
)
def test_bad_input_raises(call, name):
    with pytest.raises(ValueError, match=name):
        call()
