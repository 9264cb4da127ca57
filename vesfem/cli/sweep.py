"""``vesfem sweep``: a grid or a list of state points, by chains of continuation in
parallel, into an SQLite results database (:mod:`vesfem.sweeps`, docs/CONVENTIONS.md).
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import typer

from vesfem.cli.common import ModelName, dumps, epilog, not_a_directory, numbers, ticking
from vesfem.cli.guard import Failure, exit_status, guarded, stage
from vesfem.cli.options import ShapeBranchName
from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.errors import ParameterError

__all__ = ["register", "sweep_command"]

BUDGET = 120.0   # default --max-seconds, for each point

SWEEP_EPILOG = """Examples:

vesfem sweep --model sc --branch prolate --v 0.95:0.6:36 --c0 0:2:5 --db results.sqlite --json

vesfem sweep --branch oblate --volume 272 --excess-area 0.02:0.2:10 --workers 2

vesfem sweep --model ade --v 0.9:0.7:21 --c0 0 --m0 12.8,13.0,13.2 --alpha 1.4 --dask

vesfem sweep --model da --points points.json --chain v

Values: VALUE, START:STOP:N (N values, both ends included, in that order) or V1,V2,...;
the grid is the product of the values given (--v/--c0 in R_A = 1 units, or
--volume/--excess-area in C0 = 1 units).  --points reads a JSON list of objects or a CSV
file with a header, naming the same parameters in every point (v, c0, volume,
excess_area, m, delta_a, m0, alpha).  The points that share every parameter but --chain
form a chain: its first point is solved directly, each next one by continuation from its
neighbour; chains run in parallel (--workers processes, default all cores; --dask a
dask LocalCluster, --scheduler a running dask cluster).

Each point is committed to --db (SQLite) as soon as it is done, with its status, the
reason of a failure, the shape's numbers, its contour, timing, the vesfem version and the
solver code hash.  A rerun (after a crash or a kill, too) computes only the points that are
missing or were computed by other code; failed points are kept as failed unless
--retry-failed.  Read the database with vesfem.load_results(PATH, **filters) (pandas).
JSON keys: db, points, reused, computed, converged, failed, seconds, points_per_second,
chains, workers, backend, records (one per point: the point, status, message, energy,
sigma, pressure, reduced_area_difference, route, seconds).

""" + exit_status("sweep", "every point converged", "some points failed (each is recorded "
                  "with its reason; --max-seconds is the budget of each point, default "
                  f"{BUDGET:g} s)")

_VALUES = "VALUE, START:STOP:N or V1,V2,..."
_LABELS = {"v": "--v", "c0": "--c0", "volume": "--volume", "excess_area": "--excess-area",
           "m": "--m", "delta_a": "--delta-a", "m0": "--m0", "alpha": "--alpha"}
_RECORD = ("v", "c0", "m", "m0", "alpha", "volume", "excess_area", "status", "message",
           "energy", "sigma", "pressure", "reduced_area_difference", "route", "seconds")


def _read_points(path: Path) -> list[dict]:
    """The points of a JSON list or a CSV file; ParameterError naming --points."""
    try:
        text = path.read_text()
    except OSError as e:
        raise ParameterError(f"--points {str(path)!r}: {e.strerror or e}") from None
    if path.suffix.lower() == ".csv":
        rows = list(csv.DictReader(text.splitlines()))
        try:
            return [{k.strip(): float(x) for k, x in r.items()} for r in rows]
        except (AttributeError, TypeError, ValueError):
            raise ParameterError(f"--points {str(path)!r}: every CSV field must be a "
                                 "number under a parameter name") from None
    try:
        data = json.loads(text)
    except ValueError as e:
        raise ParameterError(f"--points {str(path)!r} is not JSON ({e})") from None
    if not isinstance(data, list):
        raise ParameterError(f"--points {str(path)!r} must hold a JSON list of points")
    return data


def _text_row(r: dict) -> str:
    point = "  ".join(f"{k}={r[k]:.6g}" for k in ("v", "c0", "m", "m0", "alpha")
                      if r.get(k) is not None)
    if r["status"] != "converged":
        return f"{point}  failed: {r['message']}"
    return f"{point}  {numbers(r)}"


@guarded(max_seconds_default=BUDGET, per="point")
def sweep_command(
    model: ModelName = typer.Option(ModelName.sc, help="sc, da (ΔA) or ade"),
    branch: ShapeBranchName = typer.Option(ShapeBranchName.prolate, help="shape branch"),
    v: str | None = typer.Option(None, help=f"reduced volume v in (0, 1]: {_VALUES}"),
    c0: str | None = typer.Option(None, help=f"reduced spontaneous curvature c0 (SC, ADE; "
                                  f"default 0): {_VALUES}"),
    volume: str | None = typer.Option(None, help=f"volume V > 0, C0 = 1 units: {_VALUES}"),
    excess_area: str | None = typer.Option(None, help=f"excess area Δ >= 0, C0 = 1 units: "
                                           f"{_VALUES}"),
    m: str | None = typer.Option(None, help=f"ΔA: m = M/R_A: {_VALUES}"),
    delta_a: str | None = typer.Option(None, help=f"ΔA: Δa = m/4π: {_VALUES}"),
    m0: str | None = typer.Option(None, help=f"ADE: m0: {_VALUES}"),
    alpha: str | None = typer.Option(None, help=f"ADE: α > 0: {_VALUES}"),
    points: Path | None = typer.Option(None, help="JSON or CSV file of points (instead of "
                                       "a grid)"),
    chain: str | None = typer.Option(None, help="parameter the chains continue in (default "
                                     "v, or excess-area with --volume)"),
    chain_length: int | None = typer.Option(None, help="at most this many points per chain"),
    db: Path = typer.Option(Path("results.sqlite"), help="SQLite results database"),
    workers: int | None = typer.Option(None, help="worker processes (default: all cores)"),
    dask: bool = typer.Option(False, "--dask", help="run on a dask LocalCluster "
                              "(pip install 'vesfem[dask]')"),
    scheduler: str | None = typer.Option(None, help="address of a running dask scheduler"),
    tol: float = typer.Option(DEFAULT_TOL, help="collocation tolerance, in (0, 1e-2)"),
    retry_failed: bool = typer.Option(False, "--retry-failed", help="recompute the points "
                                      "recorded as failed"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
    *,
    max_seconds: float,
):
    """Solve a branch at every point of a grid or list, in parallel, into a database."""
    from vesfem.io.database import open_db
    from vesfem.sweeps.results import read_rows
    from vesfem.sweeps.runner import plan, sweep

    given = {"v": v, "c0": c0, "volume": volume, "excess_area": excess_area, "m": m,
             "delta_a": delta_a, "m0": m0, "alpha": alpha}
    grid = {k: x for k, x in given.items() if x is not None}
    if points is not None and grid:
        raise ParameterError(f"--points replaces the grid options, got also "
                             f"{', '.join(_LABELS[k] for k in grid)}")
    if points is None and not grid:
        raise ParameterError("give the points: --v (and --c0, ...), --volume/--excess-area, "
                             "or --points FILE")
    if workers is not None and workers < 1:
        raise ParameterError(f"workers must be >= 1, got {workers}")
    not_a_directory(db, "--db")
    listed = _read_points(points) if points is not None else None
    if chain is not None:
        chain = chain.replace("-", "_")
    kw = dict(chain=chain, chain_length=chain_length, tol=tol, labels=_LABELS)
    pts, chains, _ = plan(model.value, branch.value, grid or None, listed, **kw)
    stage(f"sweep of {len(pts)} points in {len(chains)} chains")
    with ticking(total=len(pts), desc=f"{branch.value} sweep", leave=False) as bar:

        def progress(row):
            bar.update()
            bar.set_postfix_str(f"{row['status']} {row['chain']}"[-50:])

        report = sweep(model.value, branch.value, grid or None, listed, db=db,
                       workers=workers, dask=dask, scheduler=scheduler,
                       max_seconds=max_seconds, retry_failed=retry_failed,
                       progress=progress, **kw)
    conn = open_db(db, create=False)
    try:
        rows = read_rows(conn, report.keys)
    finally:
        conn.close()
    records = [rows[k] for k in report.keys if k in rows]
    failed = [r for r in records if r["status"] != "converged"]
    if as_json:
        out = report.summary()
        out["records"] = [{k: r[k] for k in _RECORD} for r in records]
        typer.echo(dumps(out))
    else:
        for r in records:
            typer.echo(_text_row(r))
        s = report.summary()
        typer.echo(f"{s['points']} points ({s['reused']} already in {s['db']}, "
                   f"{s['computed']} computed in {s['seconds']:.1f} s, {s['backend']}, "
                   f"{s['workers']} worker(s)), {len(failed)} failed")
    if failed:
        raise Failure(1, f"{len(failed)} of {len(records)} points failed (each is recorded "
                         f"with its reason in {db}), e.g. {failed[0]['message']}")


def register(app: typer.Typer) -> None:
    """Add sweep to ``app``."""
    app.command("sweep", epilog=epilog(SWEEP_EPILOG))(sweep_command)
