"""Rows of the ADE budding diagram in the results database (kind ``budding-row``,
vesfem.phases.budding.ade_diagram.budding_row): a stored row is, key for key and bit for
bit, what computing it gives, verdicts included; it is read instead of computed, and
still reported as progress; a row of other α, c0, solve options or code is never
reused."""
from __future__ import annotations

import json
import math
import struct
from types import SimpleNamespace

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from vesfem.core.errors import ParameterError
from vesfem.io import diagram_store
from vesfem.io.diagram_store import load_diagrams, save_diagram
from vesfem.phases.budding import ade_diagram
from vesfem.phases.budding.ade_diagram import budding_diagram, budding_row, computed_row

# the row that tests/phases/budding/test_ade_diagram.py and examples/fig_4_2_ade_budding.py
# --quick also need from the run's database: computed once, by whichever comes first
V, ALPHA, C0 = 0.8, 4.0, 0.0


class Recomputed(Exception):
    """computed_row was called: the row was not read from the database."""


def _recomputed(*args, **kwargs):
    raise Recomputed(args)


def assert_identical(a, b, where="row"):
    """The same plain JSON value: the same types (lists, not tuples), keys in the same
    order, floats bit for bit."""
    assert type(a) is type(b), f"{where}: {type(a).__name__} vs {type(b).__name__}"
    if isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            assert_identical(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_identical(x, y, f"{where}[{i}]")
    elif isinstance(a, float):
        assert struct.pack("<d", a) == struct.pack("<d", b), f"{where}: {a!r} vs {b!r}"
    else:
        assert a == b, where


@pytest.fixture()
def stored_row(branch_db):
    """The row at (V, α, c0) in the run's database, one BLAS thread as in a pool task."""
    with threadpool_limits(1):
        return budding_row(V, ALPHA, C0, {}, branch_db)


def _stored(db):
    """The stored document of the row at (V, α, c0) without solve options in ``db``."""
    return next(d for d in load_diagrams(db, "budding-row")
                if d.current and d.params["v"] == V and d.params["alpha"] == ALPHA
                and d.params["c0"] == C0 and d.params["settings"] == {})


@pytest.fixture()
def row_db(branch_db, stored_row, tmp_path):
    """A database holding that row alone (the run's database may hold rows of other α,
    e.g. tests/cli/test_budding.py's at α = 2)."""
    d, db = _stored(branch_db), tmp_path / "row.sqlite"
    save_diagram(db, "budding-row", d.params, d.document, d.command)
    return db


@pytest.mark.slow
def test_a_stored_row_is_what_computing_it_gives_verdicts_included(branch_db, stored_row,
                                                                     monkeypatch):
    with threadpool_limits(1):   # the verdicts solved again on the stored branches
        fresh = computed_row(V, ALPHA, C0, {}, branch_db)
    assert_identical(fresh, json.loads(json.dumps(fresh, allow_nan=False)))   # plain JSON
    assert_identical(stored_row, fresh)
    for key in ("verdict_C", "verdict_L"):   # v = 0.8 at α = 4: C and the neck are stable
        assert fresh[key]["stable_all_m"] is True
        assert fresh[key]["lowest_nonaxisymmetric"]["eigenvalue"] > 0
    assert_identical(_stored(branch_db).document, fresh)
    monkeypatch.setattr(ade_diagram, "computed_row", _recomputed)
    assert_identical(budding_row(V, ALPHA, C0, {}, branch_db), fresh)   # read, not computed


@pytest.mark.slow
def test_a_row_read_from_the_database_is_reported_as_progress(branch_db, stored_row,
                                                               monkeypatch):
    monkeypatch.setattr(ade_diagram, "computed_row", _recomputed)
    seen = []
    out = budding_diagram([V], ALPHA, C0, progress=seen.append, workers=1, db=branch_db)
    assert_identical(seen, [stored_row])
    assert_identical(out["rows"], [stored_row])
    # g2_C > −α at v = 0.8 (continuous budding): the row's C is on C^pear
    assert out["C_pear"] == [[V, stored_row["m0_C"]]] and out["M_pro"] == []


@pytest.mark.slow
@pytest.mark.parametrize("alpha, c0, settings", [
    (2.0, C0, {}), (ALPHA, 0.5, {}), (ALPHA, C0, {"tol": 1e-9}), (ALPHA, C0, {"max_nodes": 4000}),
])
def test_other_alpha_c0_or_solve_options_are_computed_not_reused(row_db, stored_row,
                                                                 monkeypatch, alpha, c0,
                                                                 settings):
    monkeypatch.setattr(ade_diagram, "computed_row", _recomputed)
    with pytest.raises(Recomputed):
        budding_row(V, alpha, c0, settings, row_db)
    with pytest.raises(Recomputed):
        budding_row(V + 0.01, ALPHA, C0, {}, row_db)
    assert_identical(budding_row(V, ALPHA, -0.0, {}, row_db), stored_row)   # c0 = −0 is 0


@pytest.mark.slow
def test_a_row_of_other_code_is_not_reused(row_db, stored_row, monkeypatch):
    """Other code (the code hash, which covers the verdicts' vesfem/fem too: its test is
    tests/io/test_database.py) recomputes the row."""
    monkeypatch.setattr(ade_diagram, "computed_row", _recomputed)
    assert_identical(budding_row(V, ALPHA, C0, {}, row_db), stored_row)   # this code: read
    monkeypatch.setattr(diagram_store, "current_code", lambda: ("0.0.0", "f" * 64))
    with pytest.raises(Recomputed):
        budding_row(V, ALPHA, C0, {}, row_db)


def test_a_computed_row_is_plain_json_and_read_back_identical(tmp_path, monkeypatch):
    """numpy numbers, tuples and NaN of the parts become floats, lists and None in the
    computed row itself, so the row read back is the same (stubbed parts: no solving)."""
    monkeypatch.setattr(ade_diagram, "pear_energy_branch", lambda v, db=None: "pear")
    monkeypatch.setattr(ade_diagram, "budding_point", lambda *a, **k: SimpleNamespace(
        m0_discontinuous=np.float64(17.25), m0_pear_spinodal=None,
        m0_limit_extrapolated=np.float64(math.nan), prolate="prolate"))
    monkeypatch.setattr(ade_diagram, "end_of", lambda pear: {"kind": "fold"})
    monkeypatch.setattr(ade_diagram, "bifurcation_or_end", lambda v, pear, db=None: {
        "m_C": np.float64(14.1), "c0_bar_C": 3.9, "g2_C": np.float64(-5.5)})
    monkeypatch.setattr(ade_diagram, "budding_verdicts", lambda row, *a: row.update(
        nonaxisymmetric_onsets=[{"m": np.int64(2), "bracket": (0.25, 0.5),
                                 "eigenvalues": [np.nan, 1.5]}]) or row)
    row = computed_row(0.85, ALPHA, C0, {}, None)
    assert_identical(row, json.loads(json.dumps(row, allow_nan=False)))
    assert row["L_computed"] is None and row["D"] == 17.25 and row["g2_C"] == -5.5
    assert row["nonaxisymmetric_onsets"] == [{"m": 2, "bracket": [0.25, 0.5],
                                              "eigenvalues": [None, 1.5]}]
    db = tmp_path / "r.sqlite"
    assert_identical(budding_row(0.85, ALPHA, C0, {}, db), row)       # computed, stored
    monkeypatch.setattr(ade_diagram, "computed_row", _recomputed)
    assert_identical(budding_row(0.85, ALPHA, C0, {}, db), row)       # read back


@pytest.mark.parametrize("v, alpha, c0, name", [
    (V, float("nan"), C0, "alpha"), (V, 0.0, C0, "alpha"), (V, ALPHA, float("inf"), "c0"),
    (float("nan"), ALPHA, C0, "v"),
])
def test_bad_input_names_the_parameter_before_the_database(tmp_path, monkeypatch, v, alpha,
                                                           c0, name):
    monkeypatch.setattr(ade_diagram, "computed_row", _recomputed)
    with pytest.raises(ParameterError, match=f"^{name} must be"):
        budding_row(v, alpha, c0, {}, tmp_path / "r.sqlite")
    assert not (tmp_path / "r.sqlite").exists()
