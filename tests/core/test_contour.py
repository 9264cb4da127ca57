"""The one Contour record and its quadratures (A, V, M, G of a sampled meridian)."""
import math

import numpy as np
import pytest

from vesfem.core.contour import (
    Contour,
    contour_from_curve,
    contour_from_pieces,
    integrals,
    reduced_volume,
    self_intersects,
    unit_area,
)


def circle(radius=1.0, n=2001):
    t = np.linspace(0.0, math.pi, n)
    return Contour(radius * t, radius * np.sin(t), radius * np.cos(t), t, np.full(n, 1 / radius))


def test_parallel_curvature_is_computed_with_pole_limits():
    c = circle(2.0)
    assert np.allclose(c.c_parallel, 0.5)                       # sin ψ / r = 1/R, poles: C_m
    assert c.c_parallel[0] == c.c_meridional[0] == 0.5


@pytest.mark.parametrize("radius", [0.5, 1.0, 3.0])
def test_sphere_integrals_converge_to_the_closed_forms(radius):
    """A = 4πR², V = 4πR³/3, M = 4πR, G = 8π (trapezoid error O(h²))."""
    errors = []
    for n in (201, 401, 801):
        ii = integrals(circle(radius, n))
        exact = (4 * math.pi * radius**2, 4 * math.pi * radius**3 / 3, 4 * math.pi * radius,
                 8 * math.pi)
        got = (ii["area"], ii["volume"], ii["mean_curvature_integral"], ii["bending"])
        errors.append(max(abs(g / e - 1) for g, e in zip(got, exact, strict=True)))
    assert errors[-1] < 1e-5
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.05)   # second order


def test_scaling_and_unit_area():
    c = circle(1.7)
    scaled = c.scaled(2.0)
    assert np.allclose(scaled.r, 2 * c.r) and np.allclose(scaled.c_meridional, c.c_meridional / 2)
    assert integrals(unit_area(c))["area"] == pytest.approx(4 * math.pi, rel=1e-12)
    assert reduced_volume(c) == pytest.approx(1.0, rel=1e-5)


def test_built_contours_close_on_the_axis():
    # two quarter circles of radius 1 make a half circle: a sphere's meridian
    c = contour_from_pieces([1.0, 1.0], [math.pi / 2, math.pi / 2], n=4001)
    assert c.r[-1] == pytest.approx(0.0, abs=1e-6) and c.psi[-1] == pytest.approx(math.pi)
    t = np.linspace(0, math.pi, 500)
    d = contour_from_curve(np.sin(t), 2 * np.cos(t))             # a prolate spheroid
    assert d.r[0] == d.r[-1] == 0.0 and reduced_volume(d) < 1.0


def test_self_intersection():
    t = np.linspace(0, math.pi, 200)
    assert not self_intersects(np.sin(t), np.cos(t))
    r, z = np.array([0.0, 1.0, 1.0, 0.5, 0.5]), np.array([0.0, 0.0, 1.0, 1.0, -1.0])
    assert self_intersects(r, z)


def crosses_pairwise(r, z):
    """The quadratic reference: every pair of non-adjacent segments, by orientations."""
    p = np.stack([r, z], axis=1)

    def side(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    return any(side(p[i], p[i + 1], p[j]) * side(p[i], p[i + 1], p[j + 1]) < 0
               and side(p[j], p[j + 1], p[i]) * side(p[j], p[j + 1], p[i + 1]) < 0
               for i in range(len(p) - 1) for j in range(i + 2, len(p) - 1))


@pytest.mark.parametrize("block", [1, 7, 1 << 18])
def test_self_intersection_agrees_with_every_pair(block):
    """The z-sorted candidate pairs miss no crossing (random polylines, small blocks)."""
    rng = np.random.default_rng(3)
    found = 0
    for n in rng.integers(2, 30, 150):
        if rng.random() < 0.5:
            r, z = rng.random(n), rng.random(n)
        else:   # a wiggly meridian
            t = np.linspace(0.0, math.pi, n)
            r = np.sin(t) + 0.4 * rng.standard_normal() * np.sin(3 * t)
            z = np.cos(t) + 0.6 * rng.standard_normal() * np.sin(2 * t)
        expected = crosses_pairwise(r, z)
        assert self_intersects(r, z, block=block) == expected
        found += expected
    assert 0 < found < 150
