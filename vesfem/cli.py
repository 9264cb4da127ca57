"""The ``vesfem`` command line (typer).

Examples::

    vesfem solve --model sc --v 0.8 --c0 0 --branch prolate --json
    vesfem solve --model sc --volume 272 --excess-area 0.05 --branch prolate --json
    vesfem branch --model sc --branch oblate --v-from 0.95 --v-to 0.55 --step 0.01 --output oblate.jsonl

Exit status: 0 for a converged shape that passed its residual and Hamiltonian
checks, 1 when the solve did not converge (nothing is printed on stdout),
2 for bad input (a one-line message naming the parameter and its range).
"""
from __future__ import annotations

import json
import math
import sys
from enum import Enum
from pathlib import Path
from typing import Optional

import numpy as np
import typer

from .branches import BRANCHES, solve_shape
from .collocation import DEFAULT_TOL, ConvergenceError
from .models import Model, ParameterError, from_chapter3

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Equilibrium shapes of fluid lipid-bilayer vesicles (SC, ΔA, ADE).")

ModelName = Enum("ModelName", {m: m for m in ("sc", "da", "ade")}, type=str)
BranchName = Enum("BranchName", {b: b for b in BRANCHES}, type=str)


def _fail(code: int, message: str):
    typer.echo(f"vesfem: {message}", err=True)
    raise typer.Exit(code)


def _build_model(model, v, c0, volume, excess_area, m, delta_a, m0, alpha) -> Model:
    if (volume is None) != (excess_area is None):
        raise ParameterError("--volume and --excess-area go together (C0 = 1 units of chapter 3)")
    if volume is not None:
        if v is not None or c0 is not None:
            raise ParameterError("give either --v/--c0 (R_A = 1 units) or --volume/--excess-area, not both")
        v, c0 = from_chapter3(volume, excess_area)
    if v is None:
        raise ParameterError("--v (reduced volume, 0 < v <= 1) or --volume/--excess-area is required")
    if delta_a is not None:
        if m is not None:
            raise ParameterError("give either --m or --delta-a, not both")
        if not math.isfinite(delta_a):
            raise ParameterError(f"delta-a must be finite, got {delta_a}")
        m = 4 * math.pi * delta_a
    return Model(model.value, v=v, c0=0.0 if c0 is None else c0, m=m, m0=m0, alpha=alpha)


@app.command(epilog="Example: vesfem solve --model sc --v 0.8 --c0 0 --branch prolate --json")
def solve(
    model: ModelName = typer.Option(ModelName.sc, help="sc (spontaneous curvature), da (ΔA), ade"),
    branch: BranchName = typer.Option(BranchName.prolate, help="shape branch"),
    v: Optional[float] = typer.Option(None, help="reduced volume v, 0 < v <= 1 (R_A = 1 units)"),
    c0: Optional[float] = typer.Option(None, help="reduced spontaneous curvature c0 = C0 R_A"),
    volume: Optional[float] = typer.Option(None, help="volume V in C0 = 1 units (chapter 3)"),
    excess_area: Optional[float] = typer.Option(None, help="excess area Δ >= 0 (chapter 3)"),
    m: Optional[float] = typer.Option(None, help="ΔA: reduced area difference m = M/R_A"),
    delta_a: Optional[float] = typer.Option(None, help="ΔA: Δa = m/4π"),
    m0: Optional[float] = typer.Option(None, help="ADE: relaxed area difference m0"),
    alpha: Optional[float] = typer.Option(None, help="ADE: α = κ̄/κ > 0"),
    tol: float = typer.Option(DEFAULT_TOL, help="collocation tolerance (solve_bvp tol)"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
    picture: Optional[Path] = typer.Option(None, help="write a PNG of the contour"),
):
    """Solve one shape and print its energy, multipliers and diagnostics."""
    try:
        mod = _build_model(model, v, c0, volume, excess_area, m, delta_a, m0, alpha)
        if not (math.isfinite(tol) and 0 < tol < 1e-2):
            raise ParameterError(f"tol must lie in (0, 1e-2), got {tol}")
        shape = solve_shape(mod, branch.value, tol=tol)
    except ParameterError as e:
        _fail(2, str(e))
    except ConvergenceError as e:
        _fail(1, f"not converged, no shape returned: {e}")
    summary = shape.summary()
    if picture is not None:
        from .render import plot_contour

        plot_contour([shape], picture)
        summary["picture"] = str(picture)
    if as_json:
        typer.echo(json.dumps(summary))
    else:
        for key, value in summary.items():
            typer.echo(f"{key:>24}: {value}")


@app.command(epilog="Example: vesfem branch --branch prolate --v-from 0.99 --v-to 0.6 --step 0.01")
def branch(
    branch: BranchName = typer.Option(BranchName.prolate, help="shape branch"),
    c0: float = typer.Option(0.0, help="reduced spontaneous curvature (SC model)"),
    v_from: float = typer.Option(0.99, help="first reduced volume"),
    v_to: float = typer.Option(0.6, help="last reduced volume"),
    step: float = typer.Option(0.01, help="spacing of the reported points (> 0)"),
    output: Optional[Path] = typer.Option(None, help="append one JSON line per shape (resumable)"),
    as_json: bool = typer.Option(False, "--json", help="print a JSON list at the end"),
):
    """Follow an SC branch in v; each shape is written as soon as it is solved."""
    from tqdm import tqdm

    from .continuation import follow

    try:
        if not step > 0:
            raise ParameterError(f"step must be > 0, got {step}")
        model = Model("sc", v=v_from, c0=c0)
        Model("sc", v=v_to, c0=c0)
        start = solve_shape(model, branch.value)
    except ParameterError as e:
        _fail(2, str(e))
    except ConvergenceError as e:
        _fail(1, f"not converged at v = {v_from}: {e}")
    n = int(round(abs(v_to - v_from) / step))
    values = list(np.linspace(v_from, v_to, n + 1)[1:])
    rows = [start.summary()]
    sink = output.open("a") if output is not None else None
    bar = tqdm(total=n, disable=not sys.stderr.isatty(), desc=f"{branch.value} branch")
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
        _fail(1, f"branch stopped at v = {rows[-1]['v']:.6g}: continuation did not converge further")


def main():  # pragma: no cover - entry point
    app()
