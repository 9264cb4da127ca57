"""JSON checkpoints of the candidate phases of a fixed-volume sweep.

A checkpoint holds the volume, the settings the candidates were computed with
and every :class:`~vesfem.phases.candidates.PhasePoint` (with its outline, C0 = 1
units), so that an interrupted :func:`vesfem.phases.sequence.fixed_volume_sequence`
resumes without recomputing a finished candidate.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from vesfem.phases.candidates import PhasePoint

__all__ = ["load_candidates", "save_candidates"]


def save_candidates(path, volume: float, candidates: dict[str, list[PhasePoint]],
                    settings: dict | None = None) -> None:
    """Write candidates (with outlines) to a JSON checkpoint, atomically;
    ``settings`` (plain numbers) record how they were computed."""
    path = Path(path)
    data = {"volume": float(volume), "settings": settings or {},
            "candidates": {label: [q.summary(contour=True) for q in points]
                           for label, points in candidates.items()}}
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data))
    os.replace(tmp, path)


def load_candidates(path, volume: float | None = None, settings: dict | None = None
                    ) -> dict[str, list[PhasePoint]]:
    """Candidates from a checkpoint of :func:`save_candidates`; empty when the file
    is missing or was computed for another volume or other settings."""
    path = Path(path)
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    if volume is not None and abs(data["volume"] - volume) > 1e-12 * volume:
        return {}
    if settings is not None and data.get("settings") != settings:
        return {}
    return {label: [PhasePoint.from_summary(d) for d in points]
            for label, points in data["candidates"].items()}
