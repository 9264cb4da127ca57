"""Energy branches in the results database (vesfem.phases.budding.branch_store): a stored branch is
the computed one bit for bit and is read instead of computed; a row of other settings or
other code, or one that cannot be read, is never reused."""
from __future__ import annotations

import json

import numpy as np
import pytest

from tests.cli.helpers import run
from tests.io.test_shape_codec import assert_same
from vesfem.core.errors import CheckpointWarning
from vesfem.phases.budding import branch_store
from vesfem.phases.budding import point as budding_module
from vesfem.phases.budding.branch_store import load_branch, save_branch, stored_branch
from vesfem.phases.budding.point import budding_point, pear_energy_branch, prolate_energy_branch

V, C0_RANGE = 0.9, (-1.0, 2.0)


def _no_solving(*args, **kwargs):
    raise AssertionError("a stored branch was computed again")


@pytest.fixture()
def stored(tmp_path):
    db = tmp_path / "branches.sqlite"
    return db, prolate_energy_branch(V, C0_RANGE, db=db)


def test_a_stored_branch_is_read_back_without_solving_and_equals_the_computed(
        stored, monkeypatch):
    db, first = stored
    monkeypatch.setattr(budding_module, "follow", _no_solving)
    monkeypatch.setattr(budding_module, "solve_shape", _no_solving)
    again = prolate_energy_branch(V, C0_RANGE, db=db)
    fresh = stored_branch(None, "prolate", V, {}, lambda: first.shapes)   # no db: compute
    assert fresh is first.shapes
    for a, b in zip(first.shapes, again.shapes, strict=True):
        assert_same(a, b)
        assert_same(a.state, b.state)
    for name in ("m", "energy", "c0_bar", "second_derivative", "sc_energy"):
        assert np.array_equal(getattr(first, name), getattr(again, name))


def test_other_settings_are_computed_not_reused(stored):
    db, first = stored
    other = prolate_energy_branch(V, C0_RANGE, step=0.25, db=db)
    assert len(other.shapes) > len(first.shapes)
    assert load_branch(db, "prolate", V, {"c0_range": list(C0_RANGE), "step": 0.5})
    assert load_branch(db, "prolate", V, {"c0_range": list(C0_RANGE), "step": 0.5,
                                          "tol": 1e-9}) is None
    assert load_branch(db, "prolate", 0.91, {"c0_range": list(C0_RANGE), "step": 0.5}) is None


def test_a_row_of_other_code_is_ignored_with_a_warning_and_replaced(stored, monkeypatch):
    db, first = stored
    settings = {"c0_range": list(C0_RANGE), "step": 0.5}
    monkeypatch.setattr(branch_store, "current_code", lambda: ("0.0.0", "f" * 64))
    with pytest.warns(CheckpointWarning, match="computed again"):
        assert load_branch(db, "prolate", V, settings) is None
    save_branch(db, "prolate", V, settings, first.shapes[:1])
    assert len(load_branch(db, "prolate", V, settings)) == 1


def test_an_unreadable_row_is_ignored_with_a_warning(stored):
    import sqlite3

    db, _ = stored
    conn = sqlite3.connect(db)
    with conn:
        conn.execute("UPDATE branches SET shapes = ?", (b"garbage",))
    conn.close()
    with pytest.warns(CheckpointWarning, match="not a shape record"):
        assert load_branch(db, "prolate", V, {"c0_range": list(C0_RANGE), "step": 0.5}) is None


def _slowly_computed(db, calls, started):
    """A pool task: the prolate branch of this file through stored_branch, whose compute
    step records its process, says it started and takes a while."""
    import os
    import time

    from vesfem.core.model import Model
    from vesfem.solver.branches import solve_shape

    def compute():
        with open(calls, "a") as f:
            f.write(f"{os.getpid()}\n")
        open(started, "w").close()
        time.sleep(1.0)
        return [solve_shape(Model("sc", v=V, c0=0.0), "prolate")]
    return stored_branch(db, "prolate", V, {"test": "race"}, compute)[0].energy


def test_two_processes_needing_one_branch_compute_it_once(tmp_path):
    """The second process waits on the branch's lock while the first computes it and
    then reads the stored branch: one computation, the same shape for both."""
    import multiprocessing
    import time

    db, calls, started = tmp_path / "b.sqlite", tmp_path / "calls", tmp_path / "started"
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2) as pool:
        first = pool.apply_async(_slowly_computed, (db, calls, started))
        while not started.exists():
            time.sleep(0.02)
        second = pool.apply_async(_slowly_computed, (db, calls, started))
        energies = first.get(timeout=120), second.get(timeout=120)
    assert len(calls.read_text().split()) == 1
    assert energies[0] == energies[1]


def test_an_unknown_kind_is_refused(tmp_path):
    with pytest.raises(ValueError, match="kind must be one of pear, prolate"):
        load_branch(tmp_path / "b.sqlite", "oblate", V, {})


@pytest.mark.slow
def test_budding_with_db_reads_the_pear_branch_the_library_stored(branch_db, monkeypatch):
    """`vesfem budding --db` (one volume: in this process) takes the pear branch that
    pear_energy_branch stored in the same file, the shared database of the test run,
    computes no pear path, and gives the budding point of that branch."""
    pear = pear_energy_branch(0.82, db=branch_db)
    point = budding_point(0.82, 20.0, pear=pear)
    monkeypatch.setattr(budding_module, "pear_path", _no_solving)
    monkeypatch.setattr(budding_module, "lower_part", _no_solving)
    r = run("budding", "--alpha", "20", "--v", "0.82", "--db", branch_db, "--json")
    assert r.exit_code == 0, r.stderr
    row, = json.loads(r.stdout)["rows"]
    assert row["L_computed"] == point.m0_limit_extrapolated
    assert row["D"] == point.m0_discontinuous and row["M_pear"] == point.m0_pear_spinodal


def test_budding_db_that_is_not_a_results_database_is_exit_2(tmp_path):
    foreign = tmp_path / "notes.txt"
    foreign.write_text("not sqlite")
    r = run("budding", "--v", "0.8", "--db", foreign, "--json")
    assert r.exit_code == 2 and "not a results database" in r.stderr
