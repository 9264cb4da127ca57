"""Time budgets stop solves and continuations promptly and say how far they got."""
import re
import time

import pytest

from vesfem.core.budget import BudgetExceeded, check_budget, remaining, time_budget
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.solver.branches import solve_shape
from vesfem.solver.continuation import follow


def test_nested_budgets_keep_the_earlier_deadline():
    with time_budget(10.0):
        with time_budget(100.0):
            assert remaining() <= 10.0
        with time_budget(1.0):
            assert remaining() <= 1.0
    assert remaining() is None
    check_budget()   # no budget: never raises


@pytest.mark.parametrize("seconds", [0.0, -1.0, float("nan"), "soon"])
def test_bad_budget_is_named(seconds):
    with pytest.raises(ParameterError, match="max_seconds"):
        with time_budget(seconds):
            pass


def test_spent_budget_raises_a_convergence_error():
    with time_budget(1e-3):
        time.sleep(2e-3)
        with pytest.raises(BudgetExceeded, match="time budget of 0.001 s exceeded"):
            check_budget()
    assert issubclass(BudgetExceeded, ConvergenceError)   # callers get "no shape"


def test_continuation_stops_within_budget_and_says_where(prolate08):
    values = [0.8 - 0.002 * k for k in range(1, 200)]      # a long, slow walk to v = 0.402
    t0 = time.perf_counter()
    with pytest.raises(BudgetExceeded, match=r"continuation in v went from 0\.8 to") as err:
        with time_budget(0.3):
            list(follow(prolate08, Model("sc", v=0.8), "v", values))
    assert time.perf_counter() - t0 < 2.0
    reached = float(re.search(r"to ([0-9.]+) \(target", str(err.value)).group(1))
    assert 0.402 < reached < 0.8          # it got somewhere, and not to the end


def test_solve_shape_within_budget():
    t0 = time.perf_counter()
    with pytest.raises(BudgetExceeded):
        with time_budget(0.05):
            solve_shape(Model("sc", v=0.3), "prolate")   # a continuation from v = 0.7
    assert time.perf_counter() - t0 < 2.0
