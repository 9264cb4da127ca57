"""``vesfem branch``: follow an SC branch in the reduced volume v (R_A = 1 units,
docs/CONVENTIONS.md), writing each shape as soon as it is solved.
"""
from __future__ import annotations

import math
from pathlib import Path

import typer

from vesfem.cli.common import dumps, epilog, not_a_directory, numbers, ticking
from vesfem.cli.guard import Failure, exit_status, guarded, stage
from vesfem.cli.options import ShapeBranchName, check_c0
from vesfem.core.budget import BudgetExceeded
from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model

__all__ = ["register", "branch", "MAX_POINTS"]

MAX_POINTS = 10_000
BUDGET = 600.0   # default --max-seconds

BRANCH_EPILOG = """Examples:

vesfem branch --branch prolate --v-from 0.99 --v-to 0.6 --step 0.01

vesfem branch --branch oblate --v-from 0.99 --v-to 0.55 --step 0.01 --output oblate.jsonl

vesfem branch --branch prolate --c0 1.0 --v-from 0.95 --v-to 0.7 --step 0.05 --json

Each shape is appended to --output as one JSON line as soon as it is solved (resumable);
only shapes that pass their checks (residual, Hamiltonian, A = 4π, V = 4πv/3) are written.

""" + exit_status("branch", "the branch reached --v-to",
                  "the continuation stopped before --v-to (the shapes solved so far are "
                  f"printed and kept) or the time budget (--max-seconds, default {BUDGET:g} s) "
                  "ran out")


def _text_row(r: dict) -> str:
    return f"v={r['v']:.4f}  {numbers(r)}"


def _append(sink, row: dict) -> None:
    """One JSON line of ``row``, flushed at once (a killed run keeps it)."""
    if sink is not None:
        sink.write(dumps(row) + "\n")
        sink.flush()


@guarded(max_seconds_default=BUDGET)
def branch(
    branch: ShapeBranchName = typer.Option(ShapeBranchName.prolate, help="shape branch"),
    c0: float = typer.Option(0.0, help="reduced spontaneous curvature (SC model)"),
    v_from: float = typer.Option(0.99, help="first reduced volume"),
    v_to: float = typer.Option(0.6, help="last reduced volume"),
    step: float = typer.Option(0.01, help="spacing of the reported points (> 0, at most "
                                          f"{MAX_POINTS} points)"),
    output: Path | None = typer.Option(None, help="append one JSON line per shape (resumable)"),
    as_json: bool = typer.Option(False, "--json", help="print a JSON list at the end"),
):
    """Follow an SC branch in v; each shape is written as soon as it is solved."""
    import numpy as np

    from vesfem.solver.branches import solve_shape
    from vesfem.solver.checks import checked_summary
    from vesfem.solver.continuation import follow

    if not (math.isfinite(step) and step > 0):
        raise ParameterError(f"step must be > 0, got {step}")
    model = Model("sc", v=v_from, c0=check_c0(c0))
    Model("sc", v=v_to, c0=c0)
    n = int(round(abs(v_to - v_from) / step))
    if n > MAX_POINTS:
        raise ParameterError(f"step {step:g} gives {n} points from v = {v_from:g} to "
                             f"{v_to:g}: at most {MAX_POINTS}")
    if output is not None:
        not_a_directory(output, "--output")
    values = list(np.linspace(v_from, v_to, n + 1)[1:])
    stage(f"solve at v = {v_from:g}")
    try:
        start = solve_shape(model, branch.value)
        rows = [checked_summary(start, DEFAULT_TOL, model)]
    except BudgetExceeded:
        raise
    except ConvergenceError as e:
        raise ConvergenceError(f"at v = {v_from:g}: {e}") from None
    sink = output.open("a") if output is not None else None
    stopped = out_of_time = None
    try:
        _append(sink, rows[0])
        with ticking(total=n, desc=f"{branch.value} branch", leave=False) as bar:
            stage(f"continuation in v from {v_from:g}")
            for shape, value in zip(follow(start, model, "v", values), values, strict=False):
                try:
                    rows.append(checked_summary(shape, DEFAULT_TOL, Model("sc", v=value, c0=c0)))
                except ConvergenceError as e:
                    stopped = f"the shape there fails its checks ({e})"
                    break
                _append(sink, rows[-1])
                bar.update()
                bar.set_postfix_str(f"v={value:.4f}")
    except BudgetExceeded as e:   # what was solved is kept, printed and reported
        out_of_time = f"{e}; {len(rows)} of {n + 1} shapes solved"
    finally:
        if sink:
            sink.close()
    if as_json:
        typer.echo(dumps(rows))
    else:
        for r in rows:
            typer.echo(_text_row(r))
    if out_of_time:
        raise Failure(1, out_of_time)
    if len(rows) < n + 1:
        why = stopped or "continuation did not converge further"
        raise Failure(1, f"branch stopped at v = {rows[-1]['v']:.6g}: {why}")


def register(app: typer.Typer) -> None:
    """Add branch to ``app``."""
    app.command(epilog=epilog(BRANCH_EPILOG))(branch)
