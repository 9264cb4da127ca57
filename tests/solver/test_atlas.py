"""The shipped atlas of the ΔA pear branch (vesfem.solver.atlas) and the route through it."""
from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.model import Model
from vesfem.core.units import FOUR_PI
from vesfem.solver import atlas
from vesfem.solver.area_difference import pears
from vesfem.solver.checks import checked
from vesfem.solver.collocation import solve


@pytest.fixture(scope="module")
def book():
    return atlas.load()


@pytest.mark.slow
def test_every_stored_warm_start_solves_to_its_stored_scalars(book):
    # each stored guess is a ΔA pear at its (v, m): re-solved, it gives the stored c̄0 and
    # G to the solve tolerance, and the neck stays where it was
    count = 0
    for v in atlas.GRID:
        for p in book.branch(v):
            if p.guess is None:
                continue
            shape = solve(Model("da", v=v, m=p.m), p.guess, branch="pear", junction="neck",
                          tol=DEFAULT_TOL, remesh=True)   # as pears() solves from it
            assert shape.m == pytest.approx(p.m, rel=10 * DEFAULT_TOL)
            assert shape.c0_bar == pytest.approx(p.c0_bar, rel=10 * DEFAULT_TOL)
            assert shape.bending_energy == pytest.approx(p.energy, rel=10 * DEFAULT_TOL)
            assert shape.neck_radius == pytest.approx(p.neck_radius, rel=1e-4)
            count += 1
    assert count >= 5 * len(atlas.GRID)


def test_the_stored_branches_obey_the_legendre_relation_and_end_at_the_limit(book):
    # (4.4): along each branch ΔG/Δm = c̄0(k) + c̄0(k+1) to O(Δm²); m runs from the fold
    # (past it: one point on the far side) up to the neck that closes towards L (4.26)
    from vesfem.theory.vesiculation import limit_area_difference

    for v in atlas.GRID:
        points = book.branch(v)
        m = np.array([p.m for p in points])
        g = np.array([p.energy for p in points])
        cbar = np.array([p.c0_bar for p in points])
        slope = np.diff(g) / np.diff(m)
        ok = np.abs(np.diff(m)) > 1e-3   # next to the fold Δm is tiny and the quotient noisy
        assert np.all(np.abs(slope - (cbar[1:] + cbar[:-1]))[ok] < 5e-3 * np.abs(slope[ok]))
        assert sum(p.start for p in points) == 1
        assert np.all(np.diff(m[1:]) > 0)
        assert 1.0 < m[0] / FOUR_PI and m[-1] / FOUR_PI < limit_area_difference(v)
        assert points[0].guess is not None and points[-1].guess is not None


def test_neighbours_bracket_v_nearest_first():
    assert atlas.neighbours(atlas.GRID[3]) == (atlas.GRID[3],)
    lo, hi = atlas.GRID[3], atlas.GRID[4]
    assert atlas.neighbours(0.25 * lo + 0.75 * hi) == (hi, lo)
    assert atlas.neighbours(0.75 * lo + 0.25 * hi) == (lo, hi)
    assert atlas.neighbours(0.5 * (math.sqrt(0.5) + atlas.GRID[0])) == ()


def test_an_atlas_made_with_other_settings_is_refused(tmp_path):
    made = atlas.load().settings
    with pytest.raises(atlas.AtlasMismatch, match=r"tol 1e-07 \(not 1e-08\)"):
        atlas.load(tol=1e-8)
    stale = tmp_path / "stale.npz"
    with np.load(atlas.PATH) as f:
        data = {k: f[k] for k in f.files}
    data["settings"] = json.dumps({**made, "ds": 2 * made["ds"]})
    np.savez_compressed(stale, **data)
    with pytest.raises(atlas.AtlasMismatch, match=r"ds 0\.2 \(not 0\.1\).*rebuilds it"):
        atlas.load(path=stale)
    with pytest.raises(atlas.AtlasMismatch, match="no pear atlas"):
        atlas.load(path=tmp_path / "missing.npz")


def _same_pears(model):
    with warnings.catch_warnings():   # the atlas answers: no fallback to the followed branch
        warnings.simplefilter("error", atlas.AtlasFallback)
        with_atlas = pears(model)
    followed = pears(model, use_atlas=False)
    assert len(with_atlas) == len(followed)
    for a, b in zip(with_atlas, followed, strict=True):
        checked(a, DEFAULT_TOL, model)
        assert a.energy == pytest.approx(b.energy, rel=1e-6)
        assert a.m == pytest.approx(b.m, rel=1e-6)
    assert [s.energy for s in with_atlas] == sorted(s.energy for s in with_atlas)
    return with_atlas


@pytest.mark.slow
def test_sc_pears_at_v_0_8_c0_3_match_the_followed_branch():
    # (4.3): the two SC pears at c̄0 = c0 on the branch, either side of its minimum of c̄0;
    # the budded one (narrow neck, where c̄0 rises with m) is the lower in energy
    found = _same_pears(Model("sc", v=0.8, c0=3.0))
    assert len(found) == 2
    budded, pear = found
    assert budded.neck_radius < 0.2 * pear.neck_radius and budded.m > pear.m


@pytest.mark.slow
@pytest.mark.parametrize("model", [
    Model("sc", v=0.85, c0=3.0),                            # between grid volumes
    Model("ade", v=0.85, c0=0.0, m0=17.04, alpha=4.0),
    Model("da", v=0.85, m=FOUR_PI * 1.25),
], ids=["sc-off-grid", "ade", "da"])
def test_atlas_pears_match_the_followed_branch(model):
    found = _same_pears(model)
    if model.name == "da":
        assert found[0].m == pytest.approx(model.m, rel=1e-9)
    else:
        assert len(found) >= 1
