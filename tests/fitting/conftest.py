"""The solver's own shapes that the fitting tests measure: one of each branch a fit can
use, solved once per session (none of them a stored family member)."""
from __future__ import annotations

import math

import pytest

from vesfem.core.model import Model

#: (branch, v, and for pears the position u along the family piece that sets Δa)
TRUTHS = {"prolate": (0.83, None), "oblate": (0.62, None), "stomatocyte": (0.47, None),
          "pear": (0.83, 0.5), "budded": (0.81, 0.4)}


def solve_truth(branch: str):
    """The solved shape of ``branch`` at its :data:`TRUTHS` state (pears: the ΔA pear at
    the Δa that the family interpolates there, solved by the solver's own route)."""
    from vesfem.fitting.family import load
    from vesfem.solver.area_difference import da_pear
    from vesfem.solver.branches import solve_shape

    v, u = TRUTHS[branch]
    if u is None:
        return solve_shape(Model("sc", v=v, c0=0.0), branch)
    delta_a = load()[branch].state([v, u])["delta_a"]
    return da_pear(Model("da", v=v, m=4.0 * math.pi * delta_a))


@pytest.fixture(scope="session")
def truths():
    return {b: solve_truth(b) for b in TRUTHS}
