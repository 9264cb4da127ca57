"""Onsets of non-axisymmetric instability (vesfem.fem.onsets, issue 21 item 4)."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from vesfem.core.model import Model
from vesfem.fem.onsets import (
    lowest_of_m,
    natural_solver,
    scan_branch,
    shift_hint,
    sphere_verdict,
    verdict,
    verdicts,
)
from vesfem.fem.second_variation import sphere_spectrum
from vesfem.solver.area_difference import mapped_m0
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow


@pytest.fixture(scope="module")
def sphere():
    return solve_shape(Model("sc", v=1.0, c0=0.0), "sphere")


def _at_tension(shape, sigma):
    """The unit sphere at tension σ on its sphere line p = 2σ̂ + q (3.28, R = 1)."""
    sigma_hat = sigma + 0.5 * shape.c0**2
    return dataclasses.replace(shape, sigma=float(sigma), pressure=2 * sigma_hat + shape.q)


def test_sphere_onsets_in_tension_are_the_zeros_of_c_l(sphere):
    """Along the unit sphere in σ, m = 1 and 2 go unstable where C_2(σ) = 0 (the l = 2
    mode holds both), m = 3 where C_3 = 0 and m = 4 where C_4 = 0 (3.37): each located by
    Brent's method on FEM eigenvalues of spheres solved at intermediate σ."""
    sigmas = np.arange(0.0, -25.0, -1.7)
    shapes = [_at_tension(sphere, s) for s in sigmas]
    scan = scan_branch(shapes, "sigma", values=list(sigmas), m_max=4, xtol=1e-10,
                       solve_at=lambda x, near: _at_tension(near, x),
                       value_of=lambda s: s.sigma)
    got = {o.m: o for o in scan.onsets}
    assert sorted(got) == [1, 2, 3, 4] and len(scan.onsets) == 4
    for m, o in got.items():
        degree = max(m, 2)
        exact = brentq(lambda s, d=degree: float(sphere_spectrum(d, s, 2 * s)), -40.0, 0.0)
        assert o.kind == "loses" and o.located == "solved"
        assert o.value == pytest.approx(exact, abs=1e-4)
        assert o.eigenvalues[0] > 0 > o.eigenvalues[1]
    assert scan.first_loss.m in (1, 2) and scan.first_loss.value == pytest.approx(-6.0, abs=1e-4)


def test_sphere_verdict_in_closed_form_agrees_with_the_fem(sphere):
    """(and in C0 = 1 units, (3.37) itself, the same numbers as the R_A = 1 form at
    c0 = C0 R)"""
    r, sig, p = 2.7, 0.3, 0.1
    a, b = sphere_verdict(sig, p, r), sphere_verdict(sig / r**2 * r**2, p, r, c0=1.0 + 1e-12)
    assert all(x == pytest.approx(y, rel=1e-8) for (_, x), (_, y) in zip(a.lowest, b.lowest,
                                                                        strict=True))
    _fem_matches_closed_form(sphere)


def _fem_matches_closed_form(sphere):
    """The analytic verdict of a sphere (C_l of (3.37), l ≥ max(m, 2)) is the FEM one of
    the same sphere, for every m ≤ 6, on both sides of σ = −6."""
    for sigma in (-3.0, -8.0):
        shape = _at_tension(sphere, sigma)
        fem = verdict(shape)
        exact = sphere_verdict(shape.sigma, shape.pressure, 1.0, c0=0.0)
        for m in range(1, 7):
            assert fem.of(m) == pytest.approx(exact.of(m), rel=1e-5, abs=1e-5)
        assert fem.stable_all_m == (sigma > -6.0) == exact.stable_all_m


@pytest.fixture(scope="module")
def oblates():
    model = Model("sc", v=0.8, c0=0.0)
    start = solve_shape(model, "oblate")
    return model, [start] + list(follow(start, model, "v", [0.75, 0.7], on_failure="raise"))


def test_oblate_onset_is_a_zero_with_opposite_signs_either_side(oblates):
    """The SC oblate at c0 = 0 is unstable to m = 2 at v = 0.8 and stable at 0.7: at the
    located v the m = 2 eigenvalue vanishes (to 1e-5 of its bracket values), it has
    opposite signs just either side, and the chord (pseudo-arclength) and natural
    continuation solves give the same v."""
    model, shapes = oblates
    chord = scan_branch(shapes, "v", m_max=3)
    natural = scan_branch(shapes, "v", m_max=3, solve_at=natural_solver(model, "v"),
                          value_of=lambda s: s.v)
    (o,), (p,) = chord.onsets, natural.onsets
    assert o.m == 2 and o.kind == "regains" and 0.7 < o.value < 0.8
    assert o.value == pytest.approx(p.value, abs=1e-7)
    assert abs(o.eigenvalue) < 1e-5 * max(abs(x) for x in o.eigenvalues)
    side = list(follow(o.shape, Model("sc", v=o.value, c0=0.0), "v",
                       [o.value + 2e-3, o.value - 2e-3], on_failure="raise"))
    assert lowest_of_m(side[0], 2) < 0 < lowest_of_m(side[1], 2)


def test_near_the_sphere_the_oblate_is_the_saddle_of_the_prolate():
    """On the l = 2 manifold near v = 1 the energy at fixed v depends on the triaxial
    angle γ as −b β³ cos 3γ: the prolate (γ = 0) is its minimum and the oblate (γ = 60°)
    its maximum with the opposite curvature, so λ_min(m = 2) of oblate / prolate → −1
    as v → 1, and the oblate's m = 2 mode is unstable."""
    ratios = []
    for v in (0.99, 0.997):
        pro, obl = (solve_shape(Model("sc", v=v, c0=0.0), b) for b in ("prolate", "oblate"))
        lp, lo = lowest_of_m(pro, 2), lowest_of_m(obl, 2)
        assert lo < 0 < lp
        ratios.append(lo / lp)
    assert abs(ratios[1] + 1) < abs(ratios[0] + 1) < 0.3


def test_ade_shape_at_the_mapped_m0_has_the_same_m_ge_1_spectrum(oblates):
    """For m ≥ 1 only the contour and the multipliers enter: the ADE shape solved at
    m0 = m + 2c̄0/α (4.13) from a ΔA-equivalent (SC) oblate is the same shape with the
    same λ_min(m) for every m, at α = 1.4 and 4."""
    shape = oblates[1][1]                       # the SC oblate at v = 0.75, c0 = 0
    base = verdict(shape, m_max=4)
    for alpha in (1.4, 4.0):
        ade = solve(Model("ade", v=shape.v, c0=0.0, m0=mapped_m0(shape, alpha), alpha=alpha),
                    shape.state.warm, branch=shape.branch, junction=shape.state.junction)
        assert ade.m == pytest.approx(shape.m, rel=1e-7)
        other = verdict(ade, m_max=4)
        for m in range(1, 5):
            assert other.of(m) == pytest.approx(base.of(m), rel=1e-5, abs=1e-6)
    assert math.isfinite(base.eigenvalue)


def test_fixed_volume_sequence_carries_the_verdicts_of_its_phases():
    """The chapter-3 sequence at V = 272 (C0 = 1 units, Δ ≤ 0.1): every point and both
    sides of every transition carry a verdict whose flag is the sign of its lowest
    eigenvalue; the sphere S is the closed form (3.37) and sits on the l = 2 line
    (S → E is second order: C_2 = 0 for every m ≤ 2), and along E the m = 2 eigenvalue
    grows out of that zero; E and N at their solved crossing are minima for every m."""
    from vesfem.phases.fixed_volume.sequence import fixed_volume_sequence

    res = fixed_volume_sequence(272.0, 0.1, step=0.01, workers=1)
    for q in res["points"]:
        d = q.summary()
        low = d["lowest_nonaxisymmetric"]
        assert d["stable_all_m"] is all(x > 0 for _, x in d["nonaxisymmetric_lowest"])
        assert low["eigenvalue"] == min(x for _, x in d["nonaxisymmetric_lowest"])
    sphere = res["points"][0]
    assert sphere.phase == "S"
    exact = sphere_verdict(sphere.sigma, sphere.pressure, sphere.radii[0])
    assert dict(sphere.nonaxisymmetric) == pytest.approx(dict(exact.lowest))
    assert abs(exact.of(2)) < 1e-9 * exact.of(3)
    e = [q for q in res["candidates"]["E"] if q.nonaxisymmetric][:3]
    lam2 = [dict(q.nonaxisymmetric)[2] for q in e]
    assert 0 < lam2[0] < lam2[1] < lam2[2]
    (en,) = [t.summary() for t in res["transitions"] if (t.before, t.after) == ("E", "N")]
    assert en["located"] == "solved" and en["stable_all_m"] is True
    assert en["stable_all_m_from"] is True and en["stable_all_m_to"] is True
    assert isinstance(res["nonaxisymmetric_onsets"], list)


def test_hinted_verdicts_along_a_branch_are_those_of_each_shape_alone(oblates):
    """verdicts() hints each shape's eigen-solves by its neighbour's λ_min(m); the
    eigenvalues are those of the unhinted solves (the Rayleigh quotients of the found
    modes), and a wrong hint falls back to bisection."""
    _, shapes = oblates
    hinted = verdicts(shapes)
    for shape, v in zip(shapes, hinted, strict=True):
        alone = verdict(shape)
        for (m, a), (_, b) in zip(alone.lowest, v.lowest, strict=True):
            assert abs(a - b) <= 1e-9 * max(1.0, abs(a)), (m, a, b)
    wrong = verdict(shapes[1], near=dataclasses.replace(hinted[0], lowest=tuple(
        (m, -1e3 if m % 2 else 1e4) for m, _ in hinted[0].lowest)))
    for (m, a), (_, b) in zip(hinted[1].lowest, wrong.lowest, strict=True):
        assert abs(a - b) <= 1e-9 * max(1.0, abs(a)), (m, a, b)


def test_the_hint_of_m1_lies_at_or_below_its_rigid_zero_modes():
    assert shift_hint(1, 12.0) == 0.0 and shift_hint(1, -3.0) == -3.0
    assert shift_hint(1, None) == 0.0 and shift_hint(1, math.nan) == 0.0
    assert shift_hint(2, 15.0) == 15.0 and shift_hint(3, None) is None
