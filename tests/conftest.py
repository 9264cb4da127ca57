"""Shared solved shapes (solved once per test session)."""
import pytest

from vesfem.branches import solve_shape
from vesfem.models import Model


@pytest.fixture(scope="session")
def prolate08():
    return solve_shape(Model("sc", v=0.8, c0=0.0), "prolate")


@pytest.fixture(scope="session")
def oblate08():
    return solve_shape(Model("sc", v=0.8, c0=0.0), "oblate")
