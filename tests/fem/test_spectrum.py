"""The verdict over every m (vesfem.fem.spectrum): consistency of stable / unstable_modes
with the eigenvalues, the rigid motions as the resolution check, and the JSON summary.

Nothing here is copied from a run: the assertions are the definitions of the verdict
and the physics of the rigid motions (exact zero modes, so their computed eigenvalues
shrink with the mesh).
"""
import json

import numpy as np
import pytest

from vesfem.core.errors import ParameterError
from vesfem.fem.spectrum import ZERO_MODE_TOL, stability_spectrum


@pytest.fixture(scope="module")
def oblate_spectrum(oblate08):
    return stability_spectrum(oblate08, 4)


def test_verdict_is_the_sign_of_every_eigenvalue(prolate08, oblate_spectrum):
    """stable ⇔ no eigenvalue of any m ≤ 0; unstable_modes lists exactly those, lowest
    first; lowest is the minimum over m."""
    for spec in (stability_spectrum(prolate08, 4), oblate_spectrum):
        every = [(md.m, x) for md in spec.modes for x in md.eigenvalues]
        negative = sorted([(m, x) for m, x in every if x <= 0], key=lambda item: item[1])
        assert spec.unstable_modes == negative
        assert spec.stable == (not negative)
        assert spec.lowest[1] == min(x for _, x in every)
        assert spec.m_values == tuple(range(5))


def test_oblate_at_v08_is_m0_stable_but_not_a_minimum(oblate_spectrum):
    """The c0 = 0 oblate at v = 0.8 passes the axisymmetric test (every m = 0 eigenvalue
    positive) and fails it for some m ≥ 1: the verdict of every m differs from m = 0."""
    assert np.all(oblate_spectrum.of(0).eigenvalues > 0)
    assert not oblate_spectrum.stable
    assert all(m >= 1 for m, _ in oblate_spectrum.unstable_modes)


def test_rigid_motions_measure_the_resolution(prolate08):
    """On a coarse mesh the rigid motions come out far from zero and the spectrum says it
    is not resolved; refining makes them shrink below the tolerance (h⁴: about 10× per
    halving of h, asserted ≥ 4×)."""
    errors = [stability_spectrum(prolate08, 1, n_elements=n).zero_mode_error
              for n in (6, 12, 24)]
    assert errors[0] > ZERO_MODE_TOL
    assert not stability_spectrum(prolate08, 1, n_elements=6).resolved
    assert errors[0] > 4 * errors[1] > 16 * errors[2]
    assert stability_spectrum(prolate08, 1).resolved


def test_marginal_modes_are_those_near_zero(oblate_spectrum):
    spec = oblate_spectrum
    margin = 10 * spec.zero_mode_error
    every = [x for md in spec.modes for x in md.eigenvalues]
    assert [x for _, x in spec.marginal_modes] == [x for x in every if abs(x) <= margin]


def test_summary_is_plain_json(oblate_spectrum):
    out = json.loads(json.dumps(oblate_spectrum.summary(mode_shapes=True, samples=11)))
    assert [item["m"] for item in out["modes"]] == list(range(5))
    assert out["stable"] is False and out["resolved"] is True
    assert len(out["zero_modes"]) == 3                       # m = 0: 1, m = 1: 2
    vec = out["modes"][2]["vectors"][0]
    assert set(vec) == {"s", "r", "z", "psi", "delta_n"}
    assert len(vec["delta_n"]) == 11 and vec["s"][0] == 0.0
    # the modes are normalised to ∫ δn² dA = 1 for δn = u cos mφ (π ∫ r u² ds, m ≥ 1)
    md = oblate_spectrum.of(2)
    s = np.linspace(0.0, oblate_spectrum.shape.length, 4001)
    r = np.interp(s, oblate_spectrum.shape.s, oblate_spectrum.shape.r)
    assert np.pi * np.trapezoid(r * md.evaluate(s)[0] ** 2, s) == pytest.approx(1.0, rel=1e-4)


@pytest.mark.parametrize("m", [-1, (0, 2.5), ()])
def test_bad_azimuthal_numbers(prolate08, m):
    with pytest.raises(ParameterError, match="m"):
        stability_spectrum(prolate08, m)
