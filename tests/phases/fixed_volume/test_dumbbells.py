"""S+d_n: a large sphere and an n-part dumbbell of Helfrich spheres (section 3.5,
Fig. 3.10), followed in the neck radius at fixed V onto S+ns on the σ = p line."""
import math

import numpy as np
import pytest

from vesfem.phases.fixed_volume.candidates import dumbbell_plus_sphere, kissing_point
from vesfem.theory.multiplets import multiplet_energies

NECKS = np.geomspace(0.3, 1e-3, 15)


def waists(shape):
    """Radii (C0 = 1 units) of the interior local minima of r along the contour."""
    r = shape.contour.r * shape.c0
    inner = np.flatnonzero((r[1:-1] < r[:-2]) & (r[1:-1] <= r[2:])) + 1
    return r[inner][r[inner] > 0]


def check_closes(volume, parts, points):
    kiss = kissing_point(volume, parts)
    necked = [q for q in points if q.neck_radius]
    narrow = min(necked, key=lambda q: q.neck_radius)
    assert narrow.neck_radius < 2e-3
    assert narrow.sigma == pytest.approx(kiss.sigma, abs=0.01)            # σ → p
    gap = narrow.energy - float(multiplet_energies(volume, narrow.excess_area, parts))
    assert -0.05 < gap < 0                      # just below S+ns, on the side σ > p
    assert narrow.radii[0] == pytest.approx(kiss.R1, rel=0.01)            # the large sphere


def test_s_d2_closes_at_rv_3_5():
    """R_V = 3.5: the family opened from a torus neck went to another sheet (σ → 0.50);
    from catenoid necks it closes onto S+2s (p = 0.334)."""
    volume = 4 * math.pi * 3.5**3 / 3
    check_closes(volume, 2, dumbbell_plus_sphere(volume, NECKS))


@pytest.mark.slow
def test_s_d3_at_v2723():
    """S+d3 at V = 2723: three Helfrich spheres in a chain, the two necks equal (the
    mirror symmetry is not imposed on the solve), closing onto S+3s."""
    points = dumbbell_plus_sphere(2723.0, NECKS, parts=3)
    assert all(q.phase == "S+d3" for q in points)
    check_closes(2723.0, 3, points)
    for q in points[-3:]:
        necks = waists(q.shape)
        assert necks.size == 2 and necks[1] == pytest.approx(necks[0], rel=1e-3)
