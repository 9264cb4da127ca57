"""The candidate phases of fixed-volume sequences in the results database.

One row of the ``candidates`` table (:mod:`vesfem.io.database`) per candidate phase
of a sweep: the ``volume`` V (C0 = 1 units), the sweep's ``settings`` (canonical JSON of
plain numbers: how the candidates were computed), the phase ``label``, its
:class:`~vesfem.phases.fixed_volume.candidates.PhasePoint` samples (``points``: zlib-compressed JSON
with their outlines, C0 = 1 units; ``count`` of them), ``finished_at`` (Unix time),
``worker`` (host:pid), ``vesfem_version`` and ``code_hash``.  One file holds the sweeps
of any number of volumes and settings, beside the points of ``vesfem sweep``.

:func:`save_candidates` commits each candidate as soon as it is done, so an interrupted
:func:`vesfem.phases.fixed_volume.sequence.fixed_volume_sequence` resumes without recomputing a
finished candidate; several processes may save to one file at once.  Rows of another
vesfem version or solver code are ignored with a :class:`CheckpointWarning` and
replaced by the next save of their label.  :func:`load_phase_points` reads the samples
into a pandas DataFrame.
"""
from __future__ import annotations

import json
import time
import warnings
import zlib
from collections.abc import Mapping
from pathlib import Path

from vesfem.core.errors import CheckpointWarning
from vesfem.io.database import current_code, open_db, transaction, worker_name
from vesfem.phases.fixed_volume.candidates import PhasePoint

__all__ = ["load_candidates", "save_candidates", "load_phase_points"]

VOLUME_TOL = 1e-12   # relative: the volumes of one sweep


def _settings_text(settings: Mapping | None) -> str:
    return json.dumps(dict(settings or {}), sort_keys=True, allow_nan=False)


def _encode(points: list[PhasePoint]) -> bytes:
    return zlib.compress(json.dumps([q.summary(contour=True) for q in points]).encode())


def _decode(blob: bytes) -> list[PhasePoint]:
    return [PhasePoint.from_summary(d) for d in json.loads(zlib.decompress(blob))]


def _select(path: Path, columns: str, volume: float | None, order: str, *,
            create: bool = True) -> list:
    """Rows of the candidates table at ``volume`` (any volume when None), in ``order``."""
    where, params = "", ()
    if volume is not None:
        where, params = " WHERE abs(volume - ?) <= ?", (volume, VOLUME_TOL * abs(volume))
    conn = open_db(path, create=create)
    try:
        return conn.execute(f"SELECT {columns} FROM candidates{where} ORDER BY {order}",
                            params).fetchall()
    finally:
        conn.close()


def load_candidates(path, volume: float, settings: Mapping | None = None
                    ) -> dict[str, list[PhasePoint]]:
    """The stored candidates of the sweep at ``volume`` with ``settings`` (any settings
    when None; the latest row per label), as saved by :func:`save_candidates`; empty
    when ``path`` does not exist.

    Candidates of other code, or that cannot be read, are left out with a
    :class:`CheckpointWarning`; so are the candidates of this volume made with other
    settings when none match (they are never reused).  A file that is not a results
    database raises :class:`~vesfem.core.errors.ParameterError`.
    """
    path, volume = Path(path), float(volume)
    if not path.exists():
        return {}
    rows = _select(path, "settings, label, points, vesfem_version, code_hash", volume,
                   "finished_at")
    want = None if settings is None else _settings_text(settings)
    here = (version, code) = current_code()
    out, stale = {}, []
    for text, label, blob, row_version, row_code in rows:
        if want is not None and text != want:
            continue
        if (row_version, row_code) != here:
            stale.append(f"{label} (vesfem {row_version}, solver code {row_code[:12]})")
            continue
        try:
            out[label] = _decode(blob)
        except (zlib.error, ValueError, KeyError, TypeError) as e:
            stale.append(f"{label} (cannot be read: {type(e).__name__} {e})")
    where = f"ignoring candidates of V = {volume:g} in {path}"
    if stale:
        warnings.warn(f"{where}: {', '.join(stale)}; this is vesfem {version} with solver "
                      f"code {code[:12]}; a new run replaces them", CheckpointWarning,
                      stacklevel=2)
    if not out and want is not None and rows:
        others = sorted({text for text, *_ in rows} - {want})
        if others:
            warnings.warn(f"{where}: made with settings {', '.join(others)}, not {want}",
                          CheckpointWarning, stacklevel=2)
    return out


def save_candidates(path, volume: float, candidates: Mapping[str, list[PhasePoint]],
                    settings: Mapping | None = None) -> None:
    """Store ``candidates`` ({label: samples, with outlines}) of the sweep at ``volume``
    with ``settings`` (plain numbers: how they were computed), one row per label replacing
    that label's row, in one transaction; the other labels' rows are kept."""
    version, code = current_code()
    text, worker, now = _settings_text(settings), worker_name(), time.time()
    rows = [(float(volume), text, label, _encode(points), len(points), now, worker,
             version, code) for label, points in candidates.items()]
    conn = open_db(path)
    try:
        with transaction(conn):
            conn.executemany(
                "INSERT INTO candidates (volume, settings, label, points, count, finished_at, "
                "worker, vesfem_version, code_hash) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?) "
                "ON CONFLICT (volume, settings, label) DO UPDATE SET points = excluded.points, "
                "count = excluded.count, finished_at = excluded.finished_at, "
                "worker = excluded.worker, vesfem_version = excluded.vesfem_version, "
                "code_hash = excluded.code_hash", rows)
    finally:
        conn.close()


def load_phase_points(path, *, volume: float | None = None, current: bool = False):
    """The stored candidate samples as a pandas DataFrame, one row per
    :class:`~vesfem.phases.fixed_volume.candidates.PhasePoint` (C0 = 1 units): ``volume``,
    ``settings`` (JSON), ``label``, ``delta``, ``energy``, ``sigma``, ``p``,
    ``neck_radius``, ``radii``, ``finished_at``, ``vesfem_version``, ``code_hash`` and
    ``current`` (computed by this vesfem and solver code; only those with ``current``).
    ``volume`` keeps one sweep volume.

    >>> df = load_phase_points("phases.sqlite", volume=272)  # doctest: +SKIP
    """
    import pandas as pd

    rows = _select(Path(path), "volume, settings, label, points, finished_at, vesfem_version, "
                   "code_hash", None if volume is None else float(volume),
                   "volume, settings, label", create=False)
    here = current_code()
    records = []
    for V, text, label, blob, finished, version, code in rows:
        if current and (version, code) != here:
            continue
        for q in _decode(blob):
            records.append({"volume": V, "settings": text, "label": label,
                            "delta": q.excess_area, "energy": q.energy, "sigma": q.sigma,
                            "p": q.pressure, "neck_radius": q.neck_radius,
                            "radii": q.radii, "finished_at": finished,
                            "vesfem_version": version, "code_hash": code,
                            "current": (version, code) == here})
    columns = ["volume", "settings", "label", "delta", "energy", "sigma", "p", "neck_radius",
               "radii", "finished_at", "vesfem_version", "code_hash", "current"]
    return pd.DataFrame.from_records(records, columns=columns)
