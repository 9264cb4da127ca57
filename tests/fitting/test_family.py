"""The shipped fit family (vesfem/data/fit_family.npz, made by ``python -m
vesfem.fitting.family``): made with the current settings, and sampled members re-solved
here by the solver's public routes give the stored state and section."""
from __future__ import annotations

import math

import numpy as np
import pytest

from vesfem.core.model import Model
from vesfem.fitting.family import FAMILY_BRANCHES, K, _bud_down, load, section_of, settings

#: largest difference of a re-solved section from the stored one (float32, R_A = 1)
SECTION_TOL = 2e-4


def test_the_file_has_every_branch_at_the_current_settings():
    fams = load()
    assert set(fams) == set(FAMILY_BRANCHES)
    assert settings()["K"] == K
    for f in fams.values():
        assert f.sections.shape[2:] == (K, 2)
        assert np.all(np.isfinite(f.sections)) and np.all(np.diff(f.volumes) != 0)


@pytest.mark.parametrize("branch, k", [("prolate", 9), ("oblate", 27), ("stomatocyte", 5)])
def test_a_c0_0_member_is_the_solved_shape(branch, k):
    from vesfem.solver.branches import solve_shape

    f = load()[branch]
    v = float(f.volumes[k])
    s = solve_shape(Model("sc", v=v, c0=0.0), branch)
    flip = branch == "stomatocyte" and _bud_down(s.r, s.z)
    assert f.delta_a[k, 0] == pytest.approx(s.reduced_area_difference, abs=1e-6)
    assert np.abs(section_of(s.r, s.z, flip) - f.sections[k, 0]).max() < SECTION_TOL


@pytest.mark.parametrize("branch, k, u", [("pear", 3, 0.3), ("budded", 8, 0.7)])
def test_a_pear_member_is_the_solved_da_pear(branch, k, u):
    from vesfem.solver.area_difference import da_pear

    f = load()[branch]
    j = int(round(u * (f.counts[k] - 1)))
    v = float(f.volumes[k])
    s = da_pear(Model("da", v=v, m=4.0 * math.pi * f.delta_a[k, j]))
    assert s.c0_bar == pytest.approx(f.c0_bar[k, j], abs=1e-5)
    sec = section_of(s.r, s.z, _bud_down(s.r, s.z))
    assert np.abs(sec - f.sections[k, j]).max() < SECTION_TOL
