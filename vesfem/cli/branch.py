"""``vesfem branch``: follow an SC branch in the reduced volume v (R_A = 1 units,
docs/CONVENTIONS.md), writing each shape as soon as it is solved.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import typer

from vesfem.cli.common import epilog, fail, interactive
from vesfem.cli.options import ShapeBranchName
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model

__all__ = ["register", "branch"]

BRANCH_EPILOG = """Examples:

vesfem branch --branch prolate --v-from 0.99 --v-to 0.6 --step 0.01

vesfem branch --branch oblate --v-from 0.99 --v-to 0.55 --step 0.01 --output oblate.jsonl

vesfem branch --branch prolate --c0 1.0 --v-from 0.95 --v-to 0.7 --step 0.05 --json

Each shape is appended to --output as one JSON line as soon as it is solved (resumable);
the exit status is 1 when the continuation stops before --v-to."""


def branch(
    branch: ShapeBranchName = typer.Option(ShapeBranchName.prolate, help="shape branch"),
    c0: float = typer.Option(0.0, help="reduced spontaneous curvature (SC model)"),
    v_from: float = typer.Option(0.99, help="first reduced volume"),
    v_to: float = typer.Option(0.6, help="last reduced volume"),
    step: float = typer.Option(0.01, help="spacing of the reported points (> 0)"),
    output: Path | None = typer.Option(None, help="append one JSON line per shape (resumable)"),
    as_json: bool = typer.Option(False, "--json", help="print a JSON list at the end"),
):
    """Follow an SC branch in v; each shape is written as soon as it is solved."""
    from tqdm import tqdm

    from vesfem.solver.branches import solve_shape
    from vesfem.solver.continuation import follow

    try:
        if not (math.isfinite(step) and step > 0):
            raise ParameterError(f"step must be > 0, got {step}")
        model = Model("sc", v=v_from, c0=c0)
        Model("sc", v=v_to, c0=c0)
        start = solve_shape(model, branch.value)
    except ParameterError as e:
        fail(2, str(e))
    except ConvergenceError as e:
        fail(1, f"not converged at v = {v_from}: {e}")
    n = int(round(abs(v_to - v_from) / step))
    values = list(np.linspace(v_from, v_to, n + 1)[1:])
    rows = [start.summary()]
    sink = output.open("a") if output is not None else None
    bar = tqdm(total=n, disable=not interactive(), desc=f"{branch.value} branch", file=sys.stderr)
    try:
        if sink:
            sink.write(json.dumps(rows[0]) + "\n")
        for shape in follow(start, model, "v", values):
            rows.append(shape.summary())
            if sink:
                sink.write(json.dumps(rows[-1]) + "\n")
                sink.flush()
            bar.update()
    finally:
        bar.close()
        if sink:
            sink.close()
    if as_json:
        typer.echo(json.dumps(rows))
    else:
        for r in rows:
            typer.echo(f"v={r['v']:.4f}  E/8π={r['energy_over_8pi']:.8f}  σ={r['sigma']:.6f}  "
                       f"p={r['pressure']:.6f}  Δa={r['reduced_area_difference']:.6f}")
    if len(rows) < n + 1:
        fail(1, f"branch stopped at v = {rows[-1]['v']:.6g}: continuation did not converge further")


def register(app: typer.Typer) -> None:
    """Add branch to ``app``."""
    app.command(epilog=epilog(BRANCH_EPILOG))(branch)
