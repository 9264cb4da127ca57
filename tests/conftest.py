"""Shared solved shapes (solved once per test session) and the suite's options."""
from pathlib import Path

import pytest

from vesfem.core.model import Model
from vesfem.solver.branches import solve_shape

#: Examples per slow fuzz profile (API and command line) unless --fuzz-examples says.
SLOW_FUZZ_EXAMPLES = 24


def pytest_addoption(parser):
    parser.addoption("--fuzz-examples", type=int, default=SLOW_FUZZ_EXAMPLES,
                     help="random calls per slow fuzz profile (default %(default)s; the "
                          "fast profiles are fixed)")


@pytest.fixture(scope="session")
def fuzz_examples(request) -> int:
    """How many random calls each slow fuzz profile makes (``--fuzz-examples``)."""
    n = request.config.getoption("--fuzz-examples")
    if n < 1:
        raise pytest.UsageError(f"--fuzz-examples must be >= 1, got {n}")
    return n


@pytest.fixture(scope="session")
def branch_db(tmp_path_factory, worker_id) -> Path:
    """One results database for the ΔA/SC energy branches of the whole run, shared by
    the xdist workers (vesfem.phases.budding.branch_store): a branch that several test files
    need is computed once, by whichever test comes first, and read by the others.
    tests/phases/budding/test_branch_store.py checks that what it gives back is what computing
    gives."""
    root = tmp_path_factory.getbasetemp()
    return (root if worker_id == "master" else root.parent) / "branches.sqlite"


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

    from vesfem.phases.fixed_volume.sequence import fixed_volume_sequence

    path = tmp_path_factory.mktemp("sweep") / "phases.sqlite"
    result = fixed_volume_sequence(272.0, 0.35, step=0.01, necks=np.geomspace(0.3, 1e-3, 8),
                                   db=path)
    return result, path
