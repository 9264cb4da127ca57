"""Analytic FEM guesses (vesfem.fem.guesses): area 4π, the requested v, the sphere line."""
import numpy as np
import pytest

from vesfem.core.errors import ParameterError
from vesfem.fem.guesses import sphere_shape, spheroid_shape


@pytest.mark.parametrize("kind", ["prolate", "oblate"])
@pytest.mark.parametrize("v", [0.6, 0.9])
def test_spheroid_has_unit_area_and_the_reduced_volume(kind, v):
    sh = spheroid_shape(v, kind=kind, c0=0.5, sigma=1.0)
    assert sh.area == pytest.approx(4 * np.pi, rel=1e-6)
    assert sh.volume == pytest.approx(4 * np.pi / 3 * v, rel=1e-3)
    assert sh.branch == kind and sh.model.v == v and sh.q == -1.0
    assert sh.pressure == 2 * 1.0 + 0.5**2 - 2 * 0.5          # sphere line (3.28), R = 1
    height, width = np.ptp(sh.z), 2 * np.max(sh.r)
    assert (height > width) == (kind == "prolate")
    with pytest.raises(ParameterError, match="kind"):
        spheroid_shape(v, kind="pear")


def test_sphere_energy():
    """E = 8π − 8π c0 + 2π c0² for the unit sphere (2.29): G = 8π, M = 4π, A = 4π."""
    sh = sphere_shape(c0=1.5)
    assert sh.bending_energy == pytest.approx(8 * np.pi, rel=1e-5)
    assert sh.energy == pytest.approx(8 * np.pi - 8 * np.pi * 1.5 + 2 * np.pi * 1.5**2, rel=1e-4)
