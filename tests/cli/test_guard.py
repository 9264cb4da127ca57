"""vesfem.cli.guard: exit status 3 for a bug (one line, the traceback only with --debug),
exit 1 for named numerical failures and a spent time budget (--max-seconds), strict
JSON, and shapes printed only when they pass their checks."""
from __future__ import annotations

import dataclasses
import math
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import typer

from tests.cli.fuzzing import strict_json as _strict
from tests.cli.helpers import PROLATE, assert_one_line_error, run
from vesfem.cli.guard import WATCHDOG_GRACE

COMMANDS = {   # a quick valid call of every command (files under the test's tmp folder)
    "solve": [*PROLATE],
    "render": [*PROLATE, "--output", "x.png", "--size", "64"],
    "export": [*PROLATE, "--output", "x.vtu"],
    "gallery": ["--shape", "prolate:0.8", "--output", "g.png", "--height", "96"],
    "branch": ["--v-from", "0.9", "--v-to", "0.85", "--step", "0.05"],
    "phases": ["--volume", "272", "--excess-area", "0:0.1", "--step", "0.05", "--necks", "4"],
    "phase-diagram": ["--n-max", "1", "--volume", "272"],
}
DEFAULT_BUDGET = {"solve": 60, "render": 60, "export": 60, "gallery": 60, "branch": 600,
                  "phases": 1800, "phase-diagram": 1800}


def _inject(monkeypatch, error: BaseException):
    """Make the shape equations (every collocation solve) and the phase diagram raise."""
    from vesfem.phases.fixed_volume import diagram
    from vesfem.solver import equations

    def broken(*args, **kwargs):
        raise error

    monkeypatch.setattr(equations, "core_rates", broken)
    monkeypatch.setattr(diagram, "phase_diagram", broken)


# --------------------------------------------------------------------------
# --max-seconds on every command
# --------------------------------------------------------------------------
@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_command_has_a_time_budget_with_its_default_in_the_help(command):
    r = run(command, "--help")
    assert r.exit_code == 0
    text = " ".join(r.stdout.replace("│", " ").split())
    assert "--max-seconds" in text
    assert f"(default {DEFAULT_BUDGET[command]} s" in text, text[-600:]
    assert "3 internal error" in text and "--debug" in text   # the epilog's exit status


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "abc"])
def test_bad_budget_is_exit_2(value):
    assert_one_line_error(run("solve", *PROLATE, "--max-seconds", value), 2, "max-seconds")


def test_spent_budget_is_one_line_saying_how_far_it_got():
    t0 = time.monotonic()
    r = run("solve", "--v", "0.05", "--branch", "prolate", "--max-seconds", "1")
    wall = time.monotonic() - t0
    assert_one_line_error(r, 1, "time budget of 1 s exceeded", "continuation in v went from 0.7")
    assert wall < 1 + WATCHDOG_GRACE + 2.0


def test_a_warning_before_a_failure_is_part_of_the_one_line():
    """Below the pear atlas a ΔA pear is reached by following the whole branch (an
    AtlasFallback warning); when that runs out of its budget the warning is folded into
    the error line, not printed beside it (tests/cli/test_fuzz.py found two lines)."""
    r = run("solve", "--model", "da", "--branch", "pear", "--v", "0.5", "--delta-a", "1.0",
            "--max-seconds", "1")
    assert_one_line_error(r, 1, "time budget of 1 s exceeded", "it had warned: AtlasFallback",
                          "following the ΔA pear branch")


def test_the_warnings_of_a_command_that_succeeds_follow_its_output(monkeypatch):
    """One ``vesfem: warning:`` line per distinct warning meant for the user, after the
    output; the libraries' deprecation warnings are not shown."""
    import warnings

    from vesfem.core.errors import CheckpointWarning
    from vesfem.solver import branches

    solve = branches.solve_shape

    def warning_solve(*args, **kwargs):
        for _ in range(2):
            warnings.warn("the database is stale", CheckpointWarning, stacklevel=2)
        warnings.warn("an old keyword", DeprecationWarning, stacklevel=2)
        return solve(*args, **kwargs)

    monkeypatch.setattr(branches, "solve_shape", warning_solve)
    r = run("solve", *PROLATE, "--json")
    assert r.exit_code == 0 and _strict(r.stdout)["converged"]
    assert r.stderr.splitlines() == ["vesfem: warning: CheckpointWarning: the database is stale"]


def test_watchdog_stops_code_that_never_checks_the_budget(monkeypatch):
    """A stretch without collocation (here: a stand-in that sleeps) is stopped too."""
    def stuck(*args, **kwargs):
        while True:
            time.sleep(0.01)

    monkeypatch.setattr("vesfem.solver.branches.solve_shape", stuck)
    before = signal.getsignal(signal.SIGALRM)
    t0 = time.monotonic()
    r = run("solve", *PROLATE, "--max-seconds", "0.5")
    assert time.monotonic() - t0 < 0.5 + WATCHDOG_GRACE + 1.5
    assert_one_line_error(r, 1, "time budget of 0.5 s exceeded in the collocation step")
    assert signal.getsignal(signal.SIGALRM) is before           # the handler is restored
    assert signal.getitimer(signal.ITIMER_REAL)[0] == 0.0        # and the alarm disarmed


def test_an_exception_the_watchdog_caused_is_the_budget(monkeypatch):
    """Code that turns the watchdog's BudgetExceeded into another exception (vtk's lazy
    importer gives ModuleNotFoundError) ends with the budget's exit 1, not exit 3."""
    def lazy_import(*args, **kwargs):
        try:
            while True:
                time.sleep(0.01)
        except BaseException as e:
            raise ModuleNotFoundError("No module named 'vtkmodules.vtkViewsCore'") from e

    monkeypatch.setattr("vesfem.solver.branches.solve_shape", lazy_import)
    r = run("solve", *PROLATE, "--max-seconds", "0.5")
    assert_one_line_error(r, 1, "time budget of 0.5 s exceeded", "ModuleNotFoundError")


def test_branch_out_of_budget_keeps_and_prints_what_it_solved(tmp_path):
    out = tmp_path / "b.jsonl"
    r = run("branch", "--v-from", "0.95", "--v-to", "0.3", "--step", "0.001", "--output", out,
            "--json", "--max-seconds", "2")
    assert r.exit_code == 1
    line, = r.stderr.strip().splitlines()
    assert "time budget of 2 s exceeded" in line and "shapes solved" in line
    rows = _strict(r.stdout)
    assert rows and all(x["converged"] for x in rows)
    assert [_strict(x)["v"] for x in out.read_text().splitlines()] == [x["v"] for x in rows]


def test_phases_out_of_budget_is_one_line(tmp_path):
    t0 = time.monotonic()
    r = run("phases", "--volume", "272", "--excess-area", "0:0.35", "--db",
            tmp_path / "c.sqlite", "--max-seconds", "2")
    assert time.monotonic() - t0 < 2 + WATCHDOG_GRACE + 2.0
    assert_one_line_error(r, 1, "time budget of 2 s exceeded")


# --------------------------------------------------------------------------
# a bug is exit 3: one line, the traceback with --debug; the API raises it unchanged
# --------------------------------------------------------------------------
@pytest.mark.parametrize("command", list(COMMANDS))
def test_injected_bug_is_exit_3_with_one_line(command, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    _inject(monkeypatch, KeyError("injected"))
    r = run(command, *COMMANDS[command])
    assert r.exit_code == 3, (r.exit_code, r.stderr)
    line, = r.stderr.strip().splitlines()
    assert line == ("vesfem: internal error: KeyError: 'injected' "
                    "(rerun with --debug for the traceback)")
    assert "Traceback" not in r.stderr and r.stdout == ""


def test_debug_prints_the_traceback(monkeypatch):
    _inject(monkeypatch, KeyError("injected"))
    r = run("--debug", "solve", *PROLATE)
    assert r.exit_code == 3
    assert "Traceback (most recent call last)" in r.stderr and "core_rates" not in r.stdout
    assert "KeyError: 'injected'" in r.stderr
    assert r.stderr.strip().splitlines()[-1].startswith("vesfem: internal error: KeyError")
    again = run("solve", *PROLATE)            # --debug does not stick to the next call
    assert again.exit_code == 3 and "Traceback" not in again.stderr


@pytest.mark.parametrize("error", [ValueError("a bug"), ArithmeticError("a bug"),
                                   ZeroDivisionError("a bug"), TypeError("a bug")])
def test_generic_errors_are_bugs_not_convergence_failures(error, monkeypatch):
    _inject(monkeypatch, error)
    assert_one_line_error(run("solve", *PROLATE), 3, f"internal error: {type(error).__name__}")


@pytest.mark.parametrize("error", [np.linalg.LinAlgError("Singular matrix"),
                                   FloatingPointError("overflow encountered"),
                                   OverflowError("(34, 'Numerical result out of range')")])
def test_named_numerical_failures_are_exit_1(error, monkeypatch):
    _inject(monkeypatch, error)
    assert_one_line_error(run("solve", *PROLATE), 1, "not converged",
                          f"numerical failure {type(error).__name__}")


def test_api_raises_the_original_exception(monkeypatch):
    import vesfem
    from vesfem.cli.options import SolveRequest

    _inject(monkeypatch, KeyError("injected"))
    with pytest.raises(KeyError, match="injected"):
        vesfem.solve_shape(vesfem.Model("sc", v=0.8), "prolate")
    with pytest.raises(KeyError, match="injected"):   # through continuation (v < 0.7)
        vesfem.solve_shape(vesfem.Model("sc", v=0.6), "prolate")
    with pytest.raises(KeyError, match="injected"):
        SolveRequest(v=0.8).solve()


def test_group_maps_errors_raised_outside_a_guarded_command():
    from vesfem.cli import VesfemGroup

    bare = typer.Typer(cls=VesfemGroup)

    @bare.command()
    def boom():
        raise KeyError("outside")

    @bare.command()
    def other():
        pass

    from typer.testing import CliRunner

    r = CliRunner().invoke(bare, ["boom"])
    assert r.exit_code == 3 and "Traceback" not in r.stderr
    assert r.stderr.strip() == ("vesfem: internal error: KeyError: 'outside' "
                                "(rerun with --debug for the traceback)")


@pytest.mark.parametrize("debug", [False, True])
def test_installed_entry_point_prints_one_line_or_the_traceback(debug):
    """A fresh interpreter: typer's pretty exceptions never show; --debug shows Python's."""
    code = ("import sys\n"
            "from vesfem.solver import equations\n"
            "def broken(*a, **k):\n    raise KeyError('injected')\n"
            "equations.core_rates = broken\n"
            "from vesfem.cli import app\n"
            f"sys.argv = ['vesfem', *{(['--debug'] if debug else [])!r}, 'solve', *{PROLATE!r}]\n"
            "app()\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 3 and p.stdout == ""
    lines = p.stderr.strip().splitlines()
    assert lines[-1].startswith("vesfem: internal error: KeyError: 'injected'")
    assert ("Traceback (most recent call last)" in p.stderr) is debug
    assert len(lines) > 1 if debug else len(lines) == 1


# --------------------------------------------------------------------------
# JSON and the checks behind "converged"
# --------------------------------------------------------------------------
def test_dumps_writes_strict_json():
    from vesfem.cli.common import dumps

    text = dumps({"a": math.nan, "b": [math.inf, np.float64(-np.inf), np.float32(1.5)],
                  "c": np.array([1.0, np.nan])})
    assert _strict(text) == {"a": None, "b": [None, None, 1.5], "c": [1.0, None]}


def test_branch_lines_go_through_the_strict_writer(tmp_path, monkeypatch):
    from vesfem.core.shape import Shape

    summary = Shape.summary
    monkeypatch.setattr(Shape, "summary", lambda self: {**summary(self), "odd": math.nan})
    out = tmp_path / "b.jsonl"
    r = run("branch", "--v-from", "0.9", "--v-to", "0.85", "--step", "0.05", "--output", out,
            "--json")
    assert r.exit_code == 0, r.stderr
    assert all(x["odd"] is None for x in _strict(r.stdout))
    assert all(_strict(x)["odd"] is None for x in out.read_text().splitlines())


@pytest.mark.parametrize("change, words", [
    ({"residual": 1e-3}, "residual"),
    ({"residual": math.nan}, "residual"),
    ({"hamiltonian_max": 1.0}, "Hamiltonian"),
    ({"volume": 1.0}, "volume"),
    ({"state": None}, "no collocation solve"),
])
def test_a_shape_that_fails_its_checks_is_not_printed(change, words, monkeypatch, prolate08):
    bad = dataclasses.replace(prolate08, **change)
    monkeypatch.setattr("vesfem.solver.branches.solve_shape", lambda *a, **k: bad)
    assert_one_line_error(run("solve", *PROLATE, "--json"), 1, "fails its checks", words)


def test_a_shape_at_another_state_is_not_printed(monkeypatch, prolate08):
    monkeypatch.setattr("vesfem.solver.branches.solve_shape", lambda *a, **k: prolate08)
    r = run("solve", "--v", "0.7", "--json")
    assert_one_line_error(r, 1, "fails its checks", "not the requested 0.7")


def test_progress_shows_on_a_terminal_stderr_only(monkeypatch):
    monkeypatch.setattr("vesfem.cli.common.interactive", lambda: True)
    r = run("solve", *PROLATE, "--json")
    assert r.exit_code == 0
    assert "solve:" in r.stderr and "collocation" in r.stderr and "of 60 s" in r.stderr
    assert _strict(r.stdout)["converged"] is True
