"""ΔA and ADE pears followed in m (vesfem.solver.area_difference, chapter 4)."""
from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest

from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.units import FOUR_PI
from vesfem.solver.area_difference import da_pear, mapped_m0, pears
from vesfem.solver.atlas import AtlasFallback
from vesfem.solver.checks import checked
from vesfem.solver.continuation import follow
from vesfem.solver.pear_path import pear_path, pear_start
from vesfem.theory.vesiculation import limit_area_difference, limit_m0, limit_multiplier

V = 0.85


@pytest.fixture(scope="module")
def start():
    return pear_start(V, {})


def _at_m(start, m):
    shape, model = start
    return list(follow(shape, model, "m", [m], on_failure="raise"))[-1]


def test_the_multiplier_is_half_the_slope_of_g(start):
    # (4.4): ∂G/∂m at fixed v is 2 c̄0; central differences converge to it as h²
    shape, _ = start
    errors = []
    for h in (4e-3, 2e-3):
        lo, hi = _at_m(start, shape.m - h), _at_m(start, shape.m + h)
        slope = (hi.bending_energy - lo.bending_energy) / (2 * h)
        errors.append(abs(slope - 2 * shape.c0_bar))
    assert errors[1] < 1e-5 * abs(2 * shape.c0_bar)
    assert errors[1] < 0.4 * errors[0]   # second order (1/4), with room for round-off


def test_da_pear_sits_at_the_requested_m_and_passes_the_checks():
    want = Model("da", v=V, m=FOUR_PI * 1.2)
    shape = da_pear(want)
    checked(shape, DEFAULT_TOL, want)
    assert not shape.symmetric and shape.neck_radius is not None
    assert shape.energy == pytest.approx(shape.bending_energy, rel=1e-12)   # W = G for ΔA


def test_da_pear_below_the_fold_names_the_span_of_the_branch():
    with pytest.raises(ConvergenceError, match=r"spans Δa in \[1\.1"):
        da_pear(Model("da", v=V, m=FOUR_PI * 1.05))


def test_ade_pear_is_the_mapped_da_pear(start):
    # (4.13)-(4.14): the ΔA pear at m is the ADE pear at m0 = m + (2c̄0 − 2c0)/α
    for alpha, c0 in ((4.0, 0.0), (2.0, 0.7)):
        da = _at_m(start, FOUR_PI * 1.22)
        m0 = mapped_m0(da, alpha, c0)
        w = da.bending_energy - 2 * c0 * da.m + 2 * math.pi * c0**2 + 0.5 * alpha * (da.m - m0) ** 2
        found = pears(Model("ade", v=V, c0=c0, m0=m0, alpha=alpha))
        near = min(found, key=lambda s: abs(s.m - da.m))
        assert near.m == pytest.approx(da.m, rel=1e-8)
        assert near.energy == pytest.approx(w, rel=1e-8)
        checked(near, DEFAULT_TOL, Model("ade", v=V, c0=c0, m0=m0, alpha=alpha))
        assert [s.energy for s in found] == sorted(s.energy for s in found)


@pytest.mark.slow
def test_pear_branch_ends_at_the_vesiculation_limit(start):
    points = list(pear_path(V, 1, start=start))
    shapes = [p.shape for p in points]
    m = np.array([s.m for s in shapes])
    g = np.array([s.bending_energy for s in shapes])
    cbar = np.array([s.c0_bar for s in shapes])
    neck = np.array([s.neck_radius for s in shapes])
    # Legendre relation along the whole branch: ΔG/Δm = c̄0(i) + c̄0(i+1) to O(Δm²)
    slope = np.diff(g) / np.diff(m)
    assert np.all(np.abs(slope - (cbar[1:] + cbar[:-1])) < 2e-3 * np.abs(slope))
    assert np.all(np.diff(m) > 0) and neck[-1] < 6e-3
    # the limit L (4.26): Δa and c̄0 = 1/r1 + 1/r2 (the kissing condition), G → 16π;
    # the distance to it shrinks with the neck
    da_l = limit_area_difference(V)
    gap_da = np.abs(m / FOUR_PI - da_l)
    gap_c = np.abs(cbar - limit_multiplier(da_l))
    for gap in (gap_da, gap_c, np.abs(g - 16 * math.pi)):
        assert np.all(np.diff(gap[-12:]) < 0)
    assert gap_da[-1] < 5e-3 and gap_c[-1] < 0.25 and abs(g[-1] / (16 * math.pi) - 1) < 5e-3
    # linear in the neck radius near L: extrapolated to a = 0 it lands much closer
    fit = np.polyfit(neck[-5:], m[-5:] / FOUR_PI, 2)
    assert abs(np.polyval(fit, 0.0) - da_l) < 0.2 * gap_da[-1]


def test_start_is_a_da_pear_at_other_v():
    shape, model = pear_start(0.9, {})
    assert model == replace(model, v=0.9) and shape.v == pytest.approx(0.9, abs=1e-9)
    assert 1.0 < shape.reduced_area_difference < limit_area_difference(0.9)


def test_sc_pears_are_the_da_pears_where_c0_bar_is_c0():
    # (4.3): an SC pear at (v, c0) is a ΔA pear with c̄0 = c0; the branch has two there
    # (wide and narrow neck, either side of the minimum of c̄0), lowest E first
    want = Model("sc", v=V, c0=3.0)
    found = pears(want)
    assert len(found) >= 2
    for shape in found:
        checked(shape, DEFAULT_TOL, want)
    assert [s.energy for s in found] == sorted(s.energy for s in found)
    necks = sorted(s.neck_radius for s in found)
    assert necks[0] < 0.5 * necks[-1]


def test_no_sc_pear_below_the_branch_minimum_of_c0_bar_says_its_range():
    # V = 0.85 lies between the atlas volumes 0.84 and 0.86, whose branches' c̄0 begin
    # at 2.599 and 2.733: the answer gives both ranges
    with pytest.raises(ConvergenceError, match=r"c̄0 = c0 takes values in \[2\.7.*"
                                                r"at v = 0\.84 in \[2\.5.*none at v = 0\.85"):
        pears(Model("sc", v=V, c0=2.0))


def test_a_da_pear_far_below_both_neighbouring_branches_is_refused_at_once():
    """The ΔA pear at v = 0.75, Δa = 1 (found by tests/cli/test_fuzz.py): below the Δa
    walked on both neighbouring grid volumes' branches by more than they differ there is
    no pear, answered with both ranges and no fall-back to following the whole branch."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", AtlasFallback)
        with pytest.raises(ConvergenceError, match=r"v = 0\.74, .*spans Δa in \[1\.1.*at "
                                                   r"v = 0\.76 it spans Δa in \[1\.1.*none "
                                                   r"at v = 0\.75"):
            da_pear(Model("da", v=0.75, m=FOUR_PI * 1.0))


def test_between_atlas_volumes_far_below_both_branches_there_is_no_pear_at_once():
    """Off the atlas grid, at a c0 below the c̄0 of both neighbouring grid volumes'
    branches by more than they differ, the answer is no pear (with both ranges), not a
    fall-back to following the whole branch (slow, and a warning on a CLI's stderr)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", AtlasFallback)
        with pytest.raises(ConvergenceError, match=r"v = 0\.74 in \[2\.1.*none at v = 0\.75"):
            pears(Model("sc", v=0.75, c0=0.0))


@pytest.mark.parametrize("model", [
    Model("ade", v=0.9, c0=0.0, m0=limit_m0(limit_area_difference(0.9), 4.0) + 0.01, alpha=4.0),
    Model("ade", v=0.9, c0=0.5, m0=limit_m0(limit_area_difference(0.9), 2.0, 0.5) + 0.01,
          alpha=2.0),
    Model("sc", v=0.8, c0=limit_multiplier(limit_area_difference(0.8)) + 0.01),
])
def test_states_beyond_the_vesiculation_limit_have_no_pear_on_the_branch(model):
    # past its minimum c̄0 (hence m0 of (4.13)) grows monotonically up to its value at L
    # (4.26): a state beyond it is answered at once, without following the branch
    with pytest.raises(ConvergenceError, match="beyond the vesiculation limit"):
        pears(model)
