"""Trial contours for guesses: the catenoid neck of (C.26) between two spheres."""
import numpy as np
import pytest

from vesfem.core.contour import integrals
from vesfem.solver.guesses import catenoid_neck_contour, contour_nodes, guess_from_contour

R1, R2 = 3.97, 1.34


@pytest.mark.parametrize("neck", [1e-2, 1e-4, 1e-6])
def test_catenoid_neck_joins_two_spheres(neck):
    """Area, volume and bending energy are the two spheres' to O(a) (the catenoid has
    zero mean curvature); at the waist r = a, ψ = π/2 and C_m = −C_p = −1/a."""
    c, waist = catenoid_neck_contour(R1, R2, neck)
    ii = integrals(c)
    assert ii["area"] == pytest.approx(4 * np.pi * (R1**2 + R2**2), rel=10 * neck)
    assert ii["volume"] == pytest.approx(4 * np.pi / 3 * (R1**3 + R2**3), rel=10 * neck)
    assert ii["bending"] == pytest.approx(16 * np.pi, rel=10 * neck + 1e-5)
    k = int(np.argmin(np.abs(c.s - waist)))
    assert c.r[k] == pytest.approx(neck, rel=1e-12)
    assert c.psi[k] == pytest.approx(np.pi / 2, abs=1e-12)
    assert c.c_parallel[k] * neck == pytest.approx(1.0, rel=1e-6)
    assert c.c_meridional[k] * neck == pytest.approx(-1.0, rel=0.01)
    assert np.all(np.abs(np.gradient(c.r, c.s) - np.cos(c.psi))[1:-1] < 1e-4)  # r' = cos ψ
    assert c.r[0] == c.r[-1] == 0.0 and np.all(c.r[1:-1] > 0)


def test_contour_nodes_keep_the_grading():
    """A guess on contour_nodes resolves a neck of 1e-6; a uniform mesh cannot."""
    neck = 1e-6
    c, waist = catenoid_neck_contour(R1, R2, neck)
    g = guess_from_contour(c, symmetric=False, q=-2.0, junction_s=waist, sigma_hat=1.0,
                           p=0.38, t=contour_nodes(c, waist))
    spacing = np.diff(g.x)[-1] * g.lengths[0]
    assert spacing < neck
    assert g.y[3, -1] == pytest.approx(neck, rel=1e-9)       # r at the junction is the waist
    assert g.y[10 + 3, -1] == pytest.approx(neck, rel=1e-9)
