"""The sweep runner, vesfem.sweeps.runner, and its database (R_A = 1 units unless C0 named).

Sweeps against direct solve_shape calls, workers and dask against the serial run, failed
points, per-point budgets and restarts that recompute only what is missing.
"""
from __future__ import annotations

import json
import sqlite3

import pandas as pd
import pytest

from vesfem.core.model import Model
from vesfem.solver.branches import solve_shape
from vesfem.sweeps.grid import model_of
from vesfem.sweeps.results import load_results
from vesfem.sweeps.runner import sweep

GRID = {"c0": [0.0, 1.5], "v": "0.95:0.8:4"}           # 8 points, 2 chains along v
# the columns that must agree between runs; timing and worker ids differ
SAME = ["key", "status", "message", "route", "chain", "position", "energy", "sigma",
        "pressure", "reduced_area_difference", "nodes", "residual", "code_hash"]


def _point(key: str) -> dict:
    return json.loads(key)["point"]


def test_sweep_gives_the_energies_of_direct_solves(tmp_path):
    # at tol 1e-9 the continued shapes agree with direct solves to ~1e-12 (at the
    # default 1e-7 the path dependence of the mesh is ~1e-9 in E)
    db = tmp_path / "r.sqlite"
    report = sweep("sc", "prolate", GRID, db=db, workers=1, tol=1e-9)
    assert (report.total, report.computed, report.converged, report.failed) == (8, 8, 8, 0)
    df = report.results()
    assert list(df["route"]) == ["direct"] + ["continued"] * 3 + ["direct"] + ["continued"] * 3
    for row in df.itertuples():
        direct = solve_shape(model_of("sc", _point(row.key)), "prolate", tol=1e-9)
        assert abs(row.energy - direct.energy) < 1e-10
        assert row.sigma == pytest.approx(direct.sigma, abs=1e-8)
        assert row.pressure == pytest.approx(direct.pressure, abs=1e-8)


def test_sweep_in_c0_units_follows_the_excess_area(tmp_path):
    grid = {"volume": 272.0, "excess_area": "0.05:0.15:3"}
    report = sweep("sc", "oblate", grid, db=tmp_path / "r.sqlite", workers=1, tol=1e-9)
    df = report.results()
    assert report.converged == 3 and list(df["units"]) == ["C0"] * 3
    assert list(df["excess_area"]) == [0.05, 0.1, 0.15] and (df["volume"] == 272.0).all()
    for row in df.itertuples():
        direct = solve_shape(Model("sc", v=row.v, c0=row.c0), "oblate", tol=1e-9)
        assert abs(row.energy - direct.energy) < 1e-10


@pytest.mark.slow
def test_one_and_two_workers_give_identical_records(tmp_path):
    one = sweep("sc", "prolate", GRID, db=tmp_path / "1.sqlite", workers=1).results()
    two_report = sweep("sc", "prolate", GRID, db=tmp_path / "2.sqlite", workers=2)
    two = two_report.results()
    assert two_report.backend == "pool" and two_report.workers == 2
    pd.testing.assert_frame_equal(one[SAME], two[SAME])
    assert two["worker"].nunique() == 2


@pytest.mark.slow
def test_dask_local_cluster_gives_identical_records(tmp_path):
    try:
        import distributed  # noqa: F401
    except ImportError:  # the test extra installs it: its absence is a failure, not a skip
        pytest.fail("dask.distributed is not installed: pip install -e '.[test]' (or .[dask])")
    one = sweep("sc", "prolate", GRID, db=tmp_path / "1.sqlite", workers=1).results()
    report = sweep("sc", "prolate", GRID, db=tmp_path / "d.sqlite", workers=2, dask=True)
    assert report.backend == "dask" and report.computed == 8
    pd.testing.assert_frame_equal(one[SAME], report.results()[SAME])


def test_failed_points_are_recorded_with_their_reason_and_not_retried(tmp_path):
    # each point has its own budget: one far too small fails every point
    db = tmp_path / "r.sqlite"
    grid = {"v": "0.9:0.8:3"}
    report = sweep("sc", "prolate", grid, db=db, workers=1, max_seconds=1e-4)
    assert (report.computed, report.failed) == (3, 3)
    df = load_results(db)
    assert (df["status"] == "failed").all() and df["energy"].isna().all()
    assert df["message"].str.contains("BudgetExceeded: time budget of 0.0001 s").all()
    again = sweep("sc", "prolate", grid, db=db, workers=1)
    assert (again.reused, again.computed) == (3, 0)
    retried = sweep("sc", "prolate", grid, db=db, workers=1, retry_failed=True)
    assert (retried.computed, retried.converged) == (3, 3)
    assert len(load_results(db)) == 3 and (load_results(db)["status"] == "converged").all()


def test_a_rerun_computes_only_missing_and_stale_points(tmp_path):
    db = tmp_path / "r.sqlite"
    first = sweep("sc", "prolate", GRID, db=db, workers=1)
    with sqlite3.connect(db) as conn:
        conn.execute("DELETE FROM points WHERE position = 3")          # lost in a kill
        conn.execute("UPDATE points SET code_hash = 'other' WHERE position = 1")  # old code
    again = sweep("sc", "prolate", GRID, db=db, workers=1)
    assert (again.reused, again.computed, again.converged) == (4, 4, 4)
    df = load_results(db)
    assert len(df) == 8 and df["key"].is_unique and df["current"].all()
    assert set(df["key"]) == set(first.keys)
    # a new run of a chain starts with a direct solve after a point that is kept
    assert list(df[df["c0"] == 0.0]["route"]) == ["direct", "direct", "continued", "direct"]


def test_load_results_columns_and_filters(tmp_path):
    db = tmp_path / "r.sqlite"
    sweep("sc", "prolate", GRID, db=db, workers=1)
    # no stomatocyte converges at c0 = 4 from the guess at v = 0.5
    sweep("sc", "stomatocyte", {"c0": 4.0, "v": 0.5}, db=db, workers=1)
    df = load_results(db)
    assert isinstance(df, pd.DataFrame) and len(df) == 9
    for c in ("key", "model", "branch", "units", "v", "c0", "m", "m0", "alpha", "volume",
              "excess_area", "settings", "status", "message", "energy", "energy_over_8pi",
              "sigma", "pressure", "sigma_c0", "pressure_c0", "reduced_area_difference",
              "neck_radius", "nodes", "residual", "hamiltonian_max", "chain", "position",
              "route", "seconds", "finished_at", "worker", "vesfem_version", "code_hash",
              "current"):
        assert c in df.columns, c
    assert "contour" not in df.columns and "summary" not in df.columns
    assert len(load_results(db, c0=1.5)) == 4
    assert len(load_results(db, c0=[0.0, 4.0], v=[0.95, 0.5])) == 2
    (failed,) = load_results(db, status="failed").itertuples()
    assert failed.v == 0.5 and failed.branch == "stomatocyte"
    assert failed.message.startswith("ConvergenceError: solve_bvp")
    assert len(load_results(db, model="da")) == 0 and len(load_results(db, m=None)) == 9
    assert len(load_results(db, current=True)) == 9
    assert load_results(db, c0=0.0)["volume"].isna().all()              # C0 = 1 needs c0 > 0
    with_c = load_results(db, contours=True, status="converged", v=0.8, c0=0.0)
    (contour,) = with_c["contour"]
    assert contour.r[0] == pytest.approx(0.0, abs=1e-12) and contour.length > 3.0
    from vesfem.core.errors import ParameterError
    with pytest.raises(ParameterError, match="unknown filter 'temperature'"):
        load_results(db, temperature=300)
    with pytest.raises(ParameterError, match="no such results database"):
        load_results(tmp_path / "missing.sqlite")


def test_a_file_that_is_not_a_results_database_is_refused(tmp_path):
    from vesfem.core.errors import ParameterError

    text = tmp_path / "notes.sqlite"
    text.write_text("not a database, just text that is long enough to have a header " * 4)
    with pytest.raises(ParameterError, match="not a results database"):
        sweep("sc", "prolate", {"v": 0.9}, db=text, workers=1)
    other = tmp_path / "other.sqlite"
    with sqlite3.connect(other) as conn:
        conn.execute("CREATE TABLE t (x)")
    with pytest.raises(ParameterError, match="not a vesfem results database"):
        load_results(other)
