"""Shared solved shapes (solved once per test session)."""
import pytest

from vesfem.core.model import Model
from vesfem.solver.branches import solve_shape


@pytest.fixture(scope="session")
def prolate08():
    return solve_shape(Model("sc", v=0.8, c0=0.0), "prolate")


@pytest.fixture(scope="session")
def oblate08():
    return solve_shape(Model("sc", v=0.8, c0=0.0), "oblate")


@pytest.fixture(scope="session")
def sweep272(tmp_path_factory):
    """The V = 272 phase sequence up to Δ = 0.35 at small resolution, with its results database."""
    import numpy as np

    from vesfem.phases.sequence import fixed_volume_sequence

    path = tmp_path_factory.mktemp("sweep") / "phases.sqlite"
    result = fixed_volume_sequence(272.0, 0.35, step=0.01, necks=np.geomspace(0.3, 1e-3, 8),
                                   db=path)
    return result, path
