"""JSON checkpoints of the candidate phases, vesfem.phases.store (C0 = 1 units).

A round trip without solving, and the V = 272 sweep of tests/conftest.py (shared
with test_sequence.py, about 30 s; those tests are marked slow): a rerun resumes
from its checkpoint without recomputing a finished candidate, and a checkpoint made
with other settings or for another volume is not reused.
"""
from __future__ import annotations

import numpy as np
import pytest

from vesfem.phases import candidates as landscape
from vesfem.phases import sequence as phase
from vesfem.phases.candidates import PhasePoint, multiplet_points
from vesfem.phases.store import load_candidates, save_candidates

VOLUME = 272.0
SEQUENCE = ["S", "E", "N", "S+s", "E+s", "S+d2", "S+2s"]


def test_round_trip(tmp_path):
    path = tmp_path / "ck.json"
    outline = (np.linspace(0.0, 1.0, 5), np.linspace(1.0, -1.0, 5))
    necked = PhasePoint("N", VOLUME, 0.08, 25.1, 0.52, 0.31, (), 0.01, outline=outline)
    candidates = {"S+s": multiplet_points(VOLUME, [0.01, 0.05]), "N": [necked]}
    settings = {"delta_max": 0.1, "step": 0.01, "necks": None}
    save_candidates(path, VOLUME, candidates, settings)
    assert not path.with_name(path.name + ".tmp").exists()      # written atomically
    back = load_candidates(path, VOLUME, settings)
    assert list(back) == ["S+s", "N"]
    for label, points in candidates.items():
        assert [q.summary(contour=True) for q in back[label]] == [
            q.summary(contour=True) for q in points]
    np.testing.assert_array_equal(back["N"][0].outline[1], outline[1])
    assert load_candidates(path, VOLUME * (1 + 1e-9), settings) == {}   # another volume
    assert load_candidates(path, VOLUME, {**settings, "step": 0.005}) == {}
    assert load_candidates(tmp_path / "missing.json", VOLUME) == {}


@pytest.mark.slow
def test_checkpoint_resumes_without_solving(sweep272, monkeypatch):
    result, path = sweep272

    def refuse(*a, **k):
        raise AssertionError("a finished candidate was recomputed")

    for name in ("ellipse_branch", "necked_branch", "ellipse_plus_spheres",
                 "dumbbell_plus_sphere"):
        monkeypatch.setattr(landscape, name, refuse)
    again = phase.fixed_volume_sequence(VOLUME, 0.35, checkpoint=path, step=0.01,
                                        necks=np.geomspace(0.3, 1e-3, 8))
    assert [t.summary()["delta"] for t in again["transitions"]] == pytest.approx(
        [t.delta for t in result["transitions"]], abs=1e-12)


@pytest.mark.slow
def test_checkpoint_of_other_settings_is_not_reused(sweep272):
    _, path = sweep272
    other = {"delta_max": 0.35, "step": 0.005, "necks": None}
    assert load_candidates(path, VOLUME, other) == {}
    assert load_candidates(path, 2723.0) == {}
    assert set(load_candidates(path, VOLUME)) >= set(SEQUENCE) - {"S+2s"}
