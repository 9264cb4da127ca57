"""The candidate phases in the results database, vesfem.phases.fixed_volume.store (C0 = 1 units).

Without solving: a round trip, one file holding several sweeps, a save replacing only
its own labels, stale and unreadable rows (ignored with a CheckpointWarning, then
replaced), files that are not results databases, the schema upgrade, the pandas
export, the scope of the code hash, and a fixed-volume sequence whose slow candidate is
replaced by a stand-in, resumed from the database (a rerun that computes nothing does
not write).  With the V = 272 sweep of tests/conftest.py (shared with
test_sequence.py, about 30 s; marked slow): a rerun resumes without recomputing a
finished candidate, and the candidates of other settings or another volume are not
reused.  Processes writing one file at once, and killed ones: test_store_processes.py.
"""
from __future__ import annotations

import shutil
import sqlite3
import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest

import vesfem
from vesfem.core.errors import CheckpointWarning, ConvergenceError, ParameterError
from vesfem.io import database
from vesfem.io.database import code_hash, open_db
from vesfem.phases.fixed_volume import candidates as landscape
from vesfem.phases.fixed_volume import necked
from vesfem.phases.fixed_volume import sequence as phase
from vesfem.phases.fixed_volume.candidates import PhasePoint, multiplet_points
from vesfem.phases.fixed_volume.store import (
    load_candidates,
    load_phase_points,
    save_candidates,
)

VOLUME = 272.0
SEQUENCE = ["S", "E", "N", "S+s", "E+s", "S+d2", "S+2s"]
SETTINGS = {"delta_max": 0.1, "step": 0.01, "necks": None}


def _necked(delta=0.08, energy=25.1):
    outline = (np.linspace(0.0, 1.0, 5), np.linspace(1.0, -1.0, 5))
    return PhasePoint("N", VOLUME, delta, energy, 0.52, 0.31, (), 0.01, outline=outline)


def _summaries(candidates):
    return {label: [q.summary(contour=True) for q in points]
            for label, points in candidates.items()}


def _rows(path):
    """(volume, settings, label, finished_at) of every stored candidate."""
    with sqlite3.connect(path) as conn:
        return sorted(conn.execute("SELECT volume, settings, label, finished_at "
                                   "FROM candidates"))


def _sql(path, statement, *params):
    conn = sqlite3.connect(path, isolation_level=None)
    try:
        conn.execute(statement, params)
    finally:
        conn.close()


def test_round_trip(tmp_path):
    path = tmp_path / "phases.sqlite"
    candidates = {"S+s": multiplet_points(VOLUME, [0.01, 0.05]), "N": [_necked()]}
    save_candidates(path, VOLUME, candidates, SETTINGS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = load_candidates(path, VOLUME, SETTINGS)
        assert load_candidates(tmp_path / "missing.sqlite", VOLUME) == {}   # no warning
    assert not (tmp_path / "missing.sqlite").exists()                      # nor a file
    assert set(back) == {"S+s", "N"}
    assert _summaries(back) == _summaries(candidates)
    np.testing.assert_array_equal(back["N"][0].outline[1], candidates["N"][0].outline[1])
    with sqlite3.connect(path) as conn:
        rows = dict(conn.execute("SELECT label, count FROM candidates"))
        (version, code), = set(conn.execute("SELECT vesfem_version, code_hash FROM candidates"))
    assert rows == {"S+s": 2, "N": 1}
    assert (version, code) == (vesfem.__version__, code_hash())


def test_one_file_holds_several_sweeps(tmp_path):
    path = tmp_path / "phases.sqlite"
    other = {**SETTINGS, "step": 0.005}
    save_candidates(path, VOLUME, {"N": [_necked()]}, SETTINGS)
    save_candidates(path, VOLUME, {"N": [_necked(0.09, 26.0)]}, other)
    save_candidates(path, 2723.0, {"S+s": multiplet_points(2723.0, [0.01])}, SETTINGS)
    assert _summaries(load_candidates(path, VOLUME, SETTINGS)) == _summaries({"N": [_necked()]})
    assert _summaries(load_candidates(path, VOLUME, other)) == _summaries(
        {"N": [_necked(0.09, 26.0)]})
    assert list(load_candidates(path, 2723.0, SETTINGS)) == ["S+s"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_candidates(path, VOLUME * (1 + 1e-9), SETTINGS) == {}   # another volume
    assert load_candidates(path, VOLUME)["N"][0].energy == 26.0   # any settings: the latest
    with pytest.warns(CheckpointWarning, match=r"V = 272 .*made with settings"):
        assert load_candidates(path, VOLUME, {**SETTINGS, "step": 0.02}) == {}


def test_a_save_replaces_only_its_own_labels(tmp_path):
    path = tmp_path / "phases.sqlite"
    multiplets = {"S+s": multiplet_points(VOLUME, [0.01, 0.05])}
    save_candidates(path, VOLUME, multiplets, SETTINGS)              # writer 1
    save_candidates(path, VOLUME, {"N": [_necked()]}, SETTINGS)      # writer 2
    assert _summaries(load_candidates(path, VOLUME, SETTINGS)) == _summaries(
        {**multiplets, "N": [_necked()]})
    kept = [r for r in _rows(path) if r[2] == "S+s"]
    save_candidates(path, VOLUME, {"N": [_necked(0.09, 26.0)]}, SETTINGS)
    back = load_candidates(path, VOLUME, SETTINGS)
    assert _summaries(back) == _summaries({**multiplets, "N": [_necked(0.09, 26.0)]})
    assert [r for r in _rows(path) if r[2] == "S+s"] == kept      # not rewritten
    assert len(_rows(path)) == 2                                  # one row per label


@pytest.mark.parametrize("column, value, message", [
    ("code_hash", "0" * 64, r"N \(vesfem .*, solver code 000000000000\)"),
    ("vesfem_version", "0.0.1", r"N \(vesfem 0\.0\.1, "),
    ("points", b"\x00not zlib", r"N \(cannot be read: error"),          # torn bytes
    ("points", zlib.compress(b"[1]"), r"N \(cannot be read: TypeError"),  # not samples
    ("points", zlib.compress(b"[{}]"), r"N \(cannot be read: KeyError"),
])
def test_stale_or_unreadable_rows_are_ignored_then_replaced(tmp_path, column, value, message):
    path = tmp_path / "phases.sqlite"
    save_candidates(path, VOLUME, {"N": [_necked()], "S+s": multiplet_points(VOLUME, [0.01])},
                    SETTINGS)
    _sql(path, f"UPDATE candidates SET {column} = ? WHERE label = 'N'", value)
    with pytest.warns(CheckpointWarning, match=rf"ignoring candidates of V = 272 in .*"
                                               rf"phases\.sqlite: {message}"):
        assert list(load_candidates(path, VOLUME, SETTINGS)) == ["S+s"]
    save_candidates(path, VOLUME, {"N": [_necked()]}, SETTINGS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert set(load_candidates(path, VOLUME, SETTINGS)) == {"N", "S+s"}


def test_a_file_that_is_not_a_results_database_is_refused(tmp_path):
    text = tmp_path / "notes.txt"
    text.write_text("my notes\n" * 100)
    with pytest.raises(ParameterError, match=r"notes\.txt.* is not a results database"):
        load_candidates(text, VOLUME)
    with pytest.raises(ParameterError, match="is not a results database"):
        save_candidates(text, VOLUME, {"N": [_necked()]})
    assert text.read_text() == "my notes\n" * 100                     # left alone
    foreign = tmp_path / "other.sqlite"
    _sql(foreign, "CREATE TABLE t (x)")
    with pytest.raises(ParameterError, match="SQLite file but not a vesfem results database"):
        save_candidates(foreign, VOLUME, {"N": [_necked()]})
    with pytest.raises(ParameterError, match="is a directory"):
        save_candidates(tmp_path, VOLUME, {"N": [_necked()]})


def test_schema_1_is_upgraded_and_a_newer_schema_refused(tmp_path):
    path = tmp_path / "results.sqlite"
    open_db(path).close()
    _sql(path, "DROP TABLE candidates")                   # what schema 1 held: points only
    _sql(path, "PRAGMA user_version = 1")
    newest = f"has schema 1, this vesfem writes schema {database.SCHEMA}"
    with pytest.raises(ParameterError, match=newest):
        open_db(path, create=False)
    save_candidates(path, VOLUME, {"N": [_necked()]}, SETTINGS)     # upgrades it
    assert list(load_candidates(path, VOLUME, SETTINGS)) == ["N"]
    open_db(path, create=False).close()
    _sql(path, f"PRAGMA user_version = {database.SCHEMA + 1}")
    with pytest.raises(ParameterError, match=f"has schema {database.SCHEMA + 1}"):
        load_candidates(path, VOLUME)


def test_phase_points_load_into_pandas(tmp_path):
    path = tmp_path / "phases.sqlite"
    save_candidates(path, VOLUME, {"S+s": multiplet_points(VOLUME, [0.01, 0.05]),
                                   "N": [_necked()]}, SETTINGS)
    save_candidates(path, 2723.0, {"S+s": multiplet_points(2723.0, [0.02])}, SETTINGS)
    _sql(path, "UPDATE candidates SET code_hash = 'old' WHERE volume = 2723")
    df = load_phase_points(path)
    assert len(df) == 4 and df["current"].tolist() == [True, True, True, False]
    here = df[df["volume"] == VOLUME]
    assert here["label"].tolist() == ["N", "S+s", "S+s"]
    assert here["delta"].tolist() == [0.08, 0.01, 0.05]
    s1 = multiplet_points(VOLUME, [0.05])[0]
    assert here["energy"].iloc[2] == s1.energy and here["sigma"].iloc[2] == s1.sigma
    assert len(load_phase_points(path, current=True)) == 3
    assert load_phase_points(path, volume=2723.0)["label"].tolist() == ["S+s"]
    with pytest.raises(ParameterError, match="no such results database"):
        load_phase_points(tmp_path / "missing.sqlite")


def test_code_hash_covers_the_solver_sources(tmp_path, monkeypatch):
    assert len(code_hash()) == 64 and code_hash() == code_hash()       # computed once
    root = tmp_path / "vesfem"
    shutil.copytree(Path(vesfem.__file__).parent, root,
                    ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(vesfem, "__file__", str(root / "__init__.py"))
    copy = code_hash.__wrapped__()
    (root / "cli" / "__init__.py").write_text("# not solver code\n")
    (root / "solver" / "notes.txt").write_text("not a source\n")
    assert code_hash.__wrapped__() == copy
    source = root / "theory" / "spheres.py"
    source.write_text(source.read_text() + "\n")
    assert code_hash.__wrapped__() != copy


# --- the stored candidates of a fixed-volume sequence --------------------------

def _fake_necked(volume, necks, start=0.07):
    """A stand-in N (the real one takes about 20 s) just above S+s."""
    return [PhasePoint("N", volume, q.excess_area, q.energy + 1.0, q.sigma, q.pressure,
                       (), 0.1) for q in multiplet_points(volume, [0.07, 0.075, 0.08])]


def _refuse(*args, **kwargs):
    raise AssertionError("a stored candidate was recomputed, or saved again")


def test_sequence_resumes_and_does_not_rewrite_complete_candidates(tmp_path, monkeypatch):
    path = tmp_path / "phases.sqlite"
    kw = {"step": 0.04, "necks": [0.3, 0.1, 0.03, 0.01], "db": path}

    def fail(*args, **kwargs):
        raise ConvergenceError("N stopped")

    monkeypatch.setattr(necked, "necked_branch", fail)
    first = phase.fixed_volume_sequence(VOLUME, 0.12, **kw)
    assert set(first["failed"]) == {"N"}
    assert set(load_candidates(path, VOLUME)) == {"S", "S+s", "S+2s", "E"}

    monkeypatch.setattr(landscape, "ellipse_branch", _refuse)         # E comes from the file
    monkeypatch.setattr(necked, "necked_branch", _fake_necked)
    second = phase.fixed_volume_sequence(VOLUME, 0.12, **kw)
    assert not second["failed"]
    assert set(load_candidates(path, VOLUME)) == {"S", "S+s", "S+2s", "E", "N"}

    before = _rows(path)
    monkeypatch.setattr(necked, "necked_branch", _refuse)
    monkeypatch.setattr(phase, "save_candidates", _refuse)
    third = phase.fixed_volume_sequence(VOLUME, 0.12, **kw)
    assert _rows(path) == before
    assert [t.summary() for t in third["transitions"]] == [
        t.summary() for t in second["transitions"]]


@pytest.mark.slow
def test_stored_sweep_resumes_without_solving(sweep272, monkeypatch):
    result, path = sweep272
    for name in ("ellipse_branch", "ellipse_plus_spheres", "dumbbell_plus_sphere"):
        monkeypatch.setattr(landscape, name, _refuse)
    monkeypatch.setattr(necked, "necked_branch", _refuse)
    before = _rows(path)
    again = phase.fixed_volume_sequence(VOLUME, 0.35, db=path, step=0.01,
                                        necks=np.geomspace(0.3, 1e-3, 8))
    assert [t.summary()["delta"] for t in again["transitions"]] == pytest.approx(
        [t.delta for t in result["transitions"]], abs=1e-12)
    assert _rows(path) == before                                      # not rewritten


@pytest.mark.slow
def test_candidates_of_other_settings_are_not_reused(sweep272):
    _, path = sweep272
    other = {"delta_max": 0.35, "step": 0.005, "necks": None}
    with pytest.warns(CheckpointWarning, match="made with settings"):
        assert load_candidates(path, VOLUME, other) == {}
    assert load_candidates(path, 2723.0) == {}
    assert set(load_candidates(path, VOLUME)) >= set(SEQUENCE) - {"S+2s"}


@pytest.mark.slow
def test_resume_before_the_crossings_were_solved(tmp_path):
    """A run stopped after its last candidate was saved but before its crossings were
    solved resumes to the same transitions: the candidates of an unsolved crossing come
    back without warm starts, so they are recomputed and the crossing is solved."""
    path = tmp_path / "phases.sqlite"
    kw = {"step": 0.04, "necks": [float(a) for a in np.geomspace(0.3, 1e-3, 4)], "db": path}
    first = phase.fixed_volume_sequence(VOLUME, 0.12, **kw)
    budding = next(t for t in first["transitions"] if (t.before, t.after) == ("E", "N"))
    assert budding.located == "solved"
    settings = {"delta_max": 0.12, "step": 0.04, "necks": kw["necks"]}
    stored = load_candidates(path, VOLUME, settings)
    unsolved = {label: [q for q in pts if abs(q.excess_area - budding.delta) > 1e-7]
                for label, pts in stored.items()}
    assert sum(map(len, unsolved.values())) == sum(map(len, stored.values())) - 2
    stopped = tmp_path / "stopped.sqlite"
    save_candidates(stopped, VOLUME, unsolved, settings)
    again = phase.fixed_volume_sequence(VOLUME, 0.12, **{**kw, "db": stopped})
    assert [t.summary() for t in again["transitions"]] == [
        t.summary() for t in first["transitions"]]
