"""The sweep runner: many state points of one model and branch, by chains of continuation.

:func:`sweep` takes a grid or a list of points (:mod:`vesfem.sweeps.grid`), groups
them into chains along one parameter (default v, or the excess area Δ in C0 = 1
units), and runs the chains in parallel (:mod:`vesfem.sweeps.pool`).  In a chain the
first point is solved by :func:`vesfem.solver.branches.solve_shape` and each next one
by continuation from its neighbour (:func:`vesfem.solver.continuation.follow`, warm
starts with a secant predictor).  When a continuation step fails, the point is tried
directly with solve_shape; a point that fails both ways (or spends its time budget) is
recorded as failed with the reason, and the chain goes on directly from the next point.
A solved shape counts as converged only when it passes the checks the command line
applies too (:mod:`vesfem.solver.checks`).

Each point is written to the results database (:mod:`vesfem.sweeps.results`) as soon
as it is done.  A rerun computes only the points that this vesfem version and solver
code have not done yet (a failed point counts as done unless ``retry_failed``): a run
of missing points in a chain starts again with solve_shape.
"""
from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.io.database import RESULT_COLUMNS, current_code, open_db, worker_name
from vesfem.sweeps import grid as _grid
from vesfem.sweeps import results as _results

__all__ = ["SweepReport", "sweep", "plan", "run_chain"]

DEFAULT_MAX_SECONDS = 120.0
# what ends one point as failed (the guard's numerical failures: LinAlgError and co)
FAILURES = (ConvergenceError, ParameterError, np.linalg.LinAlgError, FloatingPointError,
            OverflowError)
# what a worker imports as it starts (scipy's solvers: most of a first solve's time)
PRELOAD = ("scipy.integrate", "scipy.interpolate", "scipy.optimize", "scipy.sparse.linalg",
           "vesfem.solver.branches", "vesfem.sweeps.runner")


@dataclass
class SweepReport:
    """What a :func:`sweep` did: ``total`` points, ``reused`` (already in the database),
    ``computed`` now, of which ``failed``; ``keys`` of every point, in order."""

    db: str
    total: int
    reused: int
    computed: int
    converged: int
    failed: int
    seconds: float
    chains: int
    workers: int
    backend: str
    keys: list[str] = field(default_factory=list, repr=False)

    @property
    def points_per_second(self) -> float:
        return self.computed / self.seconds if self.seconds > 0 else math.nan

    def summary(self) -> dict:
        return {"db": self.db, "points": self.total, "reused": self.reused,
                "computed": self.computed, "converged": self.converged,
                "failed": self.failed, "seconds": self.seconds,
                "points_per_second": self.points_per_second, "chains": self.chains,
                "workers": self.workers, "backend": self.backend}

    def results(self, **filters):
        """This sweep's points as a DataFrame (:func:`vesfem.sweeps.results.load_results`)."""
        df = _results.load_results(self.db, **filters)
        order = {k: i for i, k in enumerate(self.keys)}
        df = df[df["key"].isin(order)]
        return df.iloc[df["key"].map(order).argsort()].reset_index(drop=True)


def plan(model: str = "sc", branch: str = "prolate", grid: Mapping | None = None,
         points: Iterable[Mapping] | None = None, *, chain: str | None = None,
         chain_length: int | None = None, tol: float | None = None, labels=None):
    """(points, chains, settings) of a sweep, validated; see :func:`sweep`."""
    from vesfem.core.defaults import DEFAULT_TOL

    if (grid is None) == (points is None):
        raise ParameterError("give a sweep either a grid or a list of points")
    tol = DEFAULT_TOL if tol is None else tol
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and 0 < tol < 1e-2):
        raise ParameterError(f"tol must lie in (0, 1e-2), got {tol!r}")
    pts = (_grid.grid_points(model, branch, grid, labels) if grid is not None
           else _grid.list_points(model, branch, points, labels))
    if chain is None:
        chain = "excess_area" if "volume" in pts[0] else "v"
    return pts, _grid.chains(pts, chain, chain_length, labels), {"tol": float(tol)}


def sweep(model: str = "sc", branch: str = "prolate", grid: Mapping | None = None,
          points: Iterable[Mapping] | None = None, *, db="results.sqlite",
          chain: str | None = None, chain_length: int | None = None,
          workers: int | None = None, dask: bool = False, scheduler: str | None = None,
          max_seconds: float | None = DEFAULT_MAX_SECONDS, tol: float | None = None,
          retry_failed: bool = False, progress: Callable[[dict], None] | None = None,
          labels: Mapping[str, str] | None = None) -> SweepReport:
    """Solve ``branch`` of ``model`` at every point of ``grid`` or ``points`` and store
    each in the SQLite database ``db``.

    ``grid``: ``{parameter: values}``, values a number, a list or ``"START:STOP:N"``
    (``{"v": "0.95:0.6:36", "c0": [0, 1]}``); ``points``: a list of
    ``{parameter: value}``.  Parameters: v, c0, m or delta_a, m0, alpha (R_A = 1 units)
    or volume, excess_area (C0 = 1 units).  ``chain``: the parameter chains continue in
    (default v, or excess_area with volume); ``chain_length``: at most this many points
    per chain (more chains, more parallel, more direct solves).  ``workers``: processes
    (default all cores; 1 runs here), ``dask``/``scheduler``: run on dask.distributed.
    ``max_seconds``: time budget of each point.  ``tol``: collocation tolerance (a
    solver setting, part of each point's key).  ``progress(row)`` is called after each
    point is stored.  Points already done by this code are not recomputed.

    >>> report = vesfem.sweep("sc", "prolate", {"v": "0.9:0.8:3", "c0": [0, 1]},
    ...                       db="r.sqlite")                      # doctest: +SKIP
    >>> vesfem.load_results("r.sqlite", c0=1.0)                    # doctest: +SKIP
    """
    from vesfem.core.budget import time_budget
    from vesfem.sweeps.pool import default_workers, run_tasks

    pts, chain_list, settings = plan(model, branch, grid, points, chain=chain,
                                     chain_length=chain_length, tol=tol, labels=labels)
    if max_seconds is not None:
        with time_budget(max_seconds):   # validates it
            pass
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise ParameterError(f"workers must be an integer >= 1, got {workers!r}")
    keys = [_grid.point_key(model, branch, p, settings) for p in pts]
    t0 = time.perf_counter()
    conn = open_db(db)
    try:
        done = _results.done_keys(conn, retry_failed=retry_failed)
        jobs = []
        for c in chain_list:
            todo = [(pos, keys[i], pts[i]) for pos, i in enumerate(c.indices)
                    if keys[i] not in done]
            if todo:
                jobs.append(({"model": model, "branch": branch, "chain": c.name,
                              "parameter": c.parameter, "points": todo, "settings": settings,
                              "max_seconds": max_seconds},))
        by_key = dict(zip(keys, pts, strict=True))
        counts = {"converged": 0, "failed": 0}

        def store(record: dict):
            row = _row(model, branch, by_key[record["key"]], settings, record)
            _results.write_record(conn, row)
            counts[row["status"]] += 1
            if progress is not None:
                progress(row)

        n = min(len(jobs), workers or default_workers()) if jobs else 0
        run_tasks(run_chain, jobs, workers=workers, dask=dask, scheduler=scheduler,
                  on_message=store, preload=PRELOAD)
    finally:
        conn.close()
    backend = "dask" if (dask or scheduler) else ("pool" if n > 1 else "serial")
    return SweepReport(str(db), len(pts), len(pts) - sum(len(j[0]["points"]) for j in jobs),
                       counts["converged"] + counts["failed"], counts["converged"],
                       counts["failed"], time.perf_counter() - t0, len(chain_list),
                       max(n, 1), backend, keys)


def _row(model: str, branch: str, point: dict, settings: dict, record: dict) -> dict:
    import json

    summary = record.get("summary") or {}
    row = {"model": model, "branch": branch, "units": "C0" if "volume" in point else "R_A",
           "settings": json.dumps(settings, sort_keys=True), **_grid.derived(point),
           "m": point.get("m"), "m0": point.get("m0"), "alpha": point.get("alpha")}
    row.update({c: summary.get(c) for c in RESULT_COLUMNS})
    row.update({k: record.get(k) for k in ("key", "status", "message", "summary", "contour",
                                           "chain", "position", "route", "seconds",
                                           "finished_at", "worker", "vesfem_version",
                                           "code_hash")})
    return row


# --------------------------------------------------------------------------
# worker side: one chain
# --------------------------------------------------------------------------
def _runs(points: list) -> list[list]:
    """Split (position, key, point) items into runs of consecutive positions."""
    runs: list[list] = []
    for item in points:
        if runs and item[0] == runs[-1][-1][0] + 1:
            runs[-1].append(item)
        else:
            runs.append([item])
    return runs


def _follow(start, model: str, point: dict, parameter: str, values: list, settings: dict):
    """Continuation from ``start`` (solved at ``point``) through ``values`` of
    ``parameter``: :func:`follow` for a model parameter, follow_path in C0 = 1 units."""
    from vesfem.solver.collocation import solve
    from vesfem.solver.continuation import follow, follow_path

    if parameter not in ("volume", "excess_area"):
        return follow(start, _grid.model_of(model, point), parameter, values,
                      on_failure="raise", solve_kwargs=settings)
    kw = dict(branch=start.branch, junction=start.state.junction,
              max_nodes=max(5000, 4 * start.nodes), remesh=True, **settings)

    def solve_at(value, guess):
        return solve(_grid.model_of(model, {**point, parameter: value}), guess, **kw)

    return follow_path(start, solve_at, point[parameter], values, on_failure="raise",
                       name=parameter.replace("_", " "))


def _solve_point(follower, want, job: dict, run: list, i: int, notes: list):
    """(shape, route, follower) at ``run[i]``: the next shape of the continuation when
    there is one, else (or when it fails) a direct solve that starts a new continuation
    through the rest of the run.  Raises what the direct solve raises."""
    from vesfem.core.budget import BudgetExceeded
    from vesfem.solver.branches import solve_shape

    if follower is not None:
        try:
            return next(follower), "continued", follower
        except BudgetExceeded:
            raise
        except (StopIteration, *FAILURES) as e:
            notes.append(f"continuation failed ({type(e).__name__}: {e}); ")
    _, _, point = run[i]
    parameter, settings = job["parameter"], job["settings"]
    shape = solve_shape(want, job["branch"], **settings)
    rest = [p[parameter] for _, _, p in run[i + 1:]]
    follower = None
    if rest and job["branch"] != "sphere":   # spheres are exact: no continuation
        follower = _follow(shape, job["model"], point, parameter, rest, settings)
    return shape, "direct", follower


def run_chain(job: dict) -> int:
    """Solve the points of one chain job (see :func:`sweep`), emitting one record per
    point as soon as it is done; returns the number of points."""
    from vesfem.core.budget import BudgetExceeded, remaining, time_budget
    from vesfem.solver.checks import checked
    from vesfem.sweeps.pool import emit

    version, code = current_code()
    worker = worker_name()
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        for run in _runs(job["points"]):
            follower = None
            for i, (position, key, point) in enumerate(run):
                t0 = time.perf_counter()
                want = _grid.model_of(job["model"], point)
                shape, route, notes = None, "direct" if follower is None else "continued", []
                try:
                    with time_budget(job["max_seconds"]):
                        shape, route, follower = _solve_point(follower, want, job, run, i,
                                                              notes)
                    checked(shape, job["settings"]["tol"], want)
                except FAILURES as e:
                    if isinstance(e, BudgetExceeded) and (remaining() or 1.0) <= 0.0:
                        raise   # the whole sweep's budget, not the point's: not a failure
                    follower, shape = None, None
                    notes.append(f"{type(e).__name__}: {e}")
                ok = shape is not None
                emit({"key": key, "position": position, "chain": job["chain"],
                      "route": route, "status": "converged" if ok else "failed",
                      "message": "".join(notes).rstrip("; "),
                      "summary": shape.summary() if ok else None,
                      "contour": _results.encode_contour(shape.contour) if ok else None,
                      "seconds": time.perf_counter() - t0, "finished_at": time.time(),
                      "worker": worker, "vesfem_version": version, "code_hash": code})
    return len(job["points"])

