"""The mirror-symmetrised FEM solve (vesfem.fem.mirror through fem_solve).

Literal numbers are tolerances; nothing is copied from a run.
"""
import numpy as np
import pytest

from vesfem.fem.guesses import spheroid_shape
from vesfem.fem.mesh import make_points, shape_points
from vesfem.fem.mirror import mirror_symmetrised
from vesfem.fem.newton import fem_solve, fem_solve_shape
from vesfem.fem.second_variation import fem_asymmetry


def test_mirror_symmetrised_shape_is_exactly_symmetric(prolate08):
    sym = mirror_symmetrised(prolate08)
    # on the collocation nodes (symmetric in s for a symmetric solve)
    mirrored = np.interp(sym.length - sym.s, sym.s, sym.psi)
    assert np.max(np.abs(sym.psi + mirrored - np.pi)) < 1e-12
    assert np.max(np.abs(sym.psi - prolate08.psi)) < 1e-6   # a small correction only


def test_symmetric_solve_is_symmetric_to_round_off(prolate08):
    res = fem_solve_shape(prolate08, 64)
    assert res.shape.symmetric and fem_asymmetry(res) < 1e-12
    assert res.residual < 1e-9
    # the same stationary point as the plain solve on the same mesh
    plain = fem_solve(prolate08, points=shape_points(prolate08, 64))
    assert res.energy == pytest.approx(plain.energy, rel=1e-12)


def test_an_asymmetric_guess_becomes_symmetric():
    guess = spheroid_shape(0.8)
    tilted = guess.contour.psi + 1e-3 * np.sin(np.pi * guess.s / guess.length)
    from dataclasses import replace

    guess = replace(guess, contour=replace(guess.contour, psi=tilted))
    res = fem_solve(guess, points=make_points(32), mirror_symmetric=True)
    assert fem_asymmetry(res) < 1e-12
