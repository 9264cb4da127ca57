"""JSON checkpoints of the candidate phases, vesfem.phases.store (C0 = 1 units).

Without solving: a round trip, the merge of two writers' candidates, stale, corrupt
and foreign files (ignored with a CheckpointWarning, then overwritten), the scope
of the code hash, and a fixed-volume sequence whose slow candidate is replaced by
a stand-in, resumed from its checkpoint (a rerun that computes nothing does not
write).  With the V = 272 sweep of tests/conftest.py (shared with
test_sequence.py, about 30 s; marked slow): a rerun resumes without recomputing a
finished candidate, and a checkpoint of other settings or another volume is not
reused.  Processes writing one file at once, and killed ones: test_store_processes.py.
"""
from __future__ import annotations

import json
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

import vesfem
from vesfem.core.errors import ConvergenceError
from vesfem.phases import candidates as landscape
from vesfem.phases import necked, store
from vesfem.phases import sequence as phase
from vesfem.phases.candidates import PhasePoint, multiplet_points
from vesfem.phases.store import CheckpointWarning, code_hash, load_candidates, save_candidates

VOLUME = 272.0
SEQUENCE = ["S", "E", "N", "S+s", "E+s", "S+d2", "S+2s"]
SETTINGS = {"delta_max": 0.1, "step": 0.01, "necks": None}


def _necked(delta=0.08, energy=25.1):
    outline = (np.linspace(0.0, 1.0, 5), np.linspace(1.0, -1.0, 5))
    return PhasePoint("N", VOLUME, delta, energy, 0.52, 0.31, (), 0.01, outline=outline)


def _summaries(candidates):
    return {label: [q.summary(contour=True) for q in points]
            for label, points in candidates.items()}


def _siblings(path):
    """Files beside ``path`` other than itself (temporary or lock files)."""
    return sorted(p.name for p in path.parent.iterdir() if p != path)


def test_round_trip(tmp_path):
    path = tmp_path / "ck.json"
    candidates = {"S+s": multiplet_points(VOLUME, [0.01, 0.05]), "N": [_necked()]}
    save_candidates(path, VOLUME, candidates, SETTINGS)
    assert _siblings(path) == []                  # no temporary or lock file is left
    data = json.loads(path.read_text())
    assert (data["format"], data["vesfem"], data["code"]) == (
        store.FORMAT, vesfem.__version__, code_hash())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = load_candidates(path, VOLUME, SETTINGS)
        assert load_candidates(tmp_path / "missing.json", VOLUME) == {}   # no warning
    assert list(back) == ["S+s", "N"]
    assert _summaries(back) == _summaries(candidates)
    np.testing.assert_array_equal(back["N"][0].outline[1], candidates["N"][0].outline[1])


def test_other_volume_or_settings_is_not_reused(tmp_path):
    path = tmp_path / "ck.json"
    save_candidates(path, VOLUME, {"N": [_necked()]}, SETTINGS)
    with pytest.warns(CheckpointWarning, match=r"ck\.json: made for V = 272"):
        assert load_candidates(path, VOLUME * (1 + 1e-9), SETTINGS) == {}
    with pytest.warns(CheckpointWarning, match=r"ck\.json: made with settings"):
        assert load_candidates(path, VOLUME, {**SETTINGS, "step": 0.005}) == {}
    assert set(load_candidates(path)) == {"N"}          # no volume, no settings asked


def test_saves_merge_the_candidates_of_other_writers(tmp_path):
    path = tmp_path / "ck.json"
    multiplets = {"S+s": multiplet_points(VOLUME, [0.01, 0.05])}
    save_candidates(path, VOLUME, multiplets, SETTINGS)              # writer 1
    save_candidates(path, VOLUME, {"N": [_necked()]}, SETTINGS)      # writer 2
    assert _summaries(load_candidates(path, VOLUME, SETTINGS)) == _summaries(
        {**multiplets, "N": [_necked()]})
    # a writer's own candidates replace those in the file, the others' are kept
    save_candidates(path, VOLUME, {"N": [_necked(0.09, 26.0)]}, SETTINGS)
    back = load_candidates(path, VOLUME, SETTINGS)
    assert _summaries(back) == _summaries({**multiplets, "N": [_necked(0.09, 26.0)]})
    # a save for other settings replaces the file instead of mixing two sweeps
    save_candidates(path, VOLUME, {"N": [_necked()]}, {**SETTINGS, "step": 0.02})
    assert list(load_candidates(path, VOLUME, {**SETTINGS, "step": 0.02})) == ["N"]
    assert _siblings(path) == []


def _stale(data, why):
    if why == "format 1":                    # the layout before the format was recorded
        return {key: data[key] for key in ("volume", "settings", "candidates")}
    if why == "code":
        return {**data, "code": "0" * 64}
    return {**data, "vesfem": "0.0.1"}


@pytest.mark.parametrize("why, message", [
    ("format 1", "format none recorded, this vesfem reads format 2"),
    ("code", "with solver code 000000000000"),
    ("version", "written by vesfem 0.0.1"),
])
def test_stale_checkpoint_is_ignored_then_overwritten(tmp_path, why, message):
    path = tmp_path / "ck.json"
    save_candidates(path, VOLUME, {"N": [_necked()]}, SETTINGS)
    path.write_text(json.dumps(_stale(json.loads(path.read_text()), why)))
    with pytest.warns(CheckpointWarning, match=rf"ignoring checkpoint .*ck\.json: .*{message}"):
        assert load_candidates(path, VOLUME, SETTINGS) == {}
    save_candidates(path, VOLUME, {"S+s": multiplet_points(VOLUME, [0.01])}, SETTINGS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert list(load_candidates(path, VOLUME, SETTINGS)) == ["S+s"]   # stale N dropped


@pytest.mark.parametrize("text, message", [
    (None, "not valid JSON"),                                   # truncated by a crash
    ("", "not valid JSON"),
    (b"\xff\xfe{", "not valid JSON"),
    ("[1, 2]", "wrong structure"),
    ('{"volume": 272.0, "candidates": []}', "wrong structure"),
    ("BAD CANDIDATE", "bad candidate: KeyError"),
])
def test_corrupt_checkpoint_is_ignored_then_overwritten(tmp_path, text, message):
    path = tmp_path / "ck.json"
    save_candidates(path, VOLUME, {"N": [_necked()]}, SETTINGS)
    good = path.read_text()
    if text is None:
        path.write_text(good[: len(good) // 2])
    elif text == "BAD CANDIDATE":
        data = json.loads(good)
        del data["candidates"]["N"][0]["energy"]
        path.write_text(json.dumps(data))
    elif isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    with pytest.warns(CheckpointWarning, match=rf"ck\.json: .*{message}"):
        assert load_candidates(path, VOLUME, SETTINGS) == {}
    save_candidates(path, VOLUME, {"S+s": multiplet_points(VOLUME, [0.01])}, SETTINGS)
    assert list(load_candidates(path, VOLUME, SETTINGS)) == ["S+s"]


def test_leftovers_of_a_killed_writer_are_removed(tmp_path):
    path = tmp_path / "ck.json"
    (tmp_path / "ck.json.k1ll3d_x.tmp").write_text('{"volume": 27')   # killed mid-write
    (tmp_path / "ck.json.lock").touch()                              # killed holding the lock
    (tmp_path / "other.json.abc.tmp").touch()                        # not this checkpoint's
    save_candidates(path, VOLUME, {"N": [_necked()]}, SETTINGS)
    assert _siblings(path) == ["other.json.abc.tmp"]
    assert list(load_candidates(path, VOLUME, SETTINGS)) == ["N"]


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


# --- the checkpoint of a fixed-volume sequence ------------------------------

def _fake_necked(volume, necks, start=0.07):
    """A stand-in N (the real one takes about 20 s) just above S+s."""
    return [PhasePoint("N", volume, q.excess_area, q.energy + 1.0, q.sigma, q.pressure,
                       (), 0.1) for q in multiplet_points(volume, [0.07, 0.075, 0.08])]


def _refuse(*args, **kwargs):
    raise AssertionError("a candidate in the checkpoint was recomputed, or saved again")


def test_sequence_resumes_and_does_not_rewrite_a_complete_checkpoint(tmp_path, monkeypatch):
    path = tmp_path / "ck.json"
    kw = {"step": 0.04, "necks": [0.3, 0.1, 0.03, 0.01], "checkpoint": path}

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

    before, stat = path.read_bytes(), path.stat()
    monkeypatch.setattr(necked, "necked_branch", _refuse)
    monkeypatch.setattr(phase, "save_candidates", _refuse)
    third = phase.fixed_volume_sequence(VOLUME, 0.12, **kw)
    assert path.read_bytes() == before and path.stat().st_mtime_ns == stat.st_mtime_ns
    assert [t.summary() for t in third["transitions"]] == [
        t.summary() for t in second["transitions"]]
    assert _siblings(path) == []


@pytest.mark.slow
def test_checkpoint_resumes_without_solving(sweep272, monkeypatch):
    result, path = sweep272
    for name in ("ellipse_branch", "ellipse_plus_spheres", "dumbbell_plus_sphere"):
        monkeypatch.setattr(landscape, name, _refuse)
    monkeypatch.setattr(necked, "necked_branch", _refuse)
    before, mtime = path.read_bytes(), path.stat().st_mtime_ns
    again = phase.fixed_volume_sequence(VOLUME, 0.35, checkpoint=path, step=0.01,
                                        necks=np.geomspace(0.3, 1e-3, 8))
    assert [t.summary()["delta"] for t in again["transitions"]] == pytest.approx(
        [t.delta for t in result["transitions"]], abs=1e-12)
    assert path.read_bytes() == before and path.stat().st_mtime_ns == mtime   # not rewritten


@pytest.mark.slow
def test_checkpoint_of_other_settings_is_not_reused(sweep272):
    _, path = sweep272
    other = {"delta_max": 0.35, "step": 0.005, "necks": None}
    with pytest.warns(CheckpointWarning, match="made with settings"):
        assert load_candidates(path, VOLUME, other) == {}
    with pytest.warns(CheckpointWarning, match="made for V = 272"):
        assert load_candidates(path, 2723.0) == {}
    assert set(load_candidates(path, VOLUME)) >= set(SEQUENCE) - {"S+2s"}


@pytest.mark.slow
def test_resume_before_the_crossings_were_solved(tmp_path):
    """A run stopped after its last candidate was saved but before its crossings were
    solved resumes to the same transitions: the candidates of an unsolved crossing come
    back without warm starts, so they are recomputed and the crossing is solved."""
    path = tmp_path / "ck.json"
    kw = {"step": 0.04, "necks": [float(a) for a in np.geomspace(0.3, 1e-3, 4)],
          "checkpoint": path}
    first = phase.fixed_volume_sequence(VOLUME, 0.12, **kw)
    budding = next(t for t in first["transitions"] if (t.before, t.after) == ("E", "N"))
    assert budding.located == "solved"
    settings = {"delta_max": 0.12, "step": 0.04, "necks": kw["necks"]}
    stored = load_candidates(path, VOLUME, settings)
    unsolved = {label: [q for q in pts if abs(q.excess_area - budding.delta) > 1e-7]
                for label, pts in stored.items()}
    assert sum(map(len, unsolved.values())) == sum(map(len, stored.values())) - 2
    path.unlink()
    save_candidates(path, VOLUME, unsolved, settings)
    again = phase.fixed_volume_sequence(VOLUME, 0.12, **kw)
    assert [t.summary() for t in again["transitions"]] == [
        t.summary() for t in first["transitions"]]
