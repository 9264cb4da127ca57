"""Energy branches at fixed v in the results database: every branch computed once.

One row of the ``branches`` table (:mod:`vesfem.io.database`) per branch: its ``kind``
(:data:`KINDS`: ``pear``, the ΔA pear branch of
:func:`vesfem.phases.budding.point.pear_energy_branch`, ``prolate``, the symmetric branch
of :func:`~vesfem.phases.budding.point.prolate_energy_branch`, and the families in c0 of
:mod:`vesfem.phases.ade_plane.branches`),
``v``, ``settings`` (canonical JSON of everything else that decides it: the step, the
c0 range, the solve options), its solved ``shapes`` exactly as computed
(:mod:`vesfem.io.shape_codec`, warm starts included), ``count``, ``finished_at``,
``worker``, ``vesfem_version`` and ``code_hash``.

:func:`stored_branch` returns the stored shapes when a row of this code and these
settings exists, else computes them and saves the row, so the budding diagrams, the
fixed-c0 sections, the ADE sheets, their commands (``--db``), the examples and the tests
share one computation of each branch, also when they run at the same time (a lock per
branch).  A row of other code or settings is never reused:
other code is ignored with a :class:`~vesfem.core.errors.CheckpointWarning` and replaced.
"""
from __future__ import annotations

import json
import time
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path

from vesfem.core.errors import CheckpointWarning
from vesfem.core.shape import Shape
from vesfem.io.database import computed_once, current_code, open_db, transaction, worker_name
from vesfem.io.shape_codec import decode_shapes, encode_shapes

__all__ = ["KINDS", "load_branch", "save_branch", "stored_branch"]

#: The ΔA pear branch and the symmetric branch in c0 of the budding diagrams, and the
#: prolate, oblate and stomatocyte families followed in c0 of the (v, Δa) and (v, m0)
#: planes (:mod:`vesfem.phases.ade_plane.branches`).
KINDS = ("pear", "prolate", "c0-prolate", "c0-oblate", "c0-stomatocyte")


def _key(kind: str, v: float, settings: Mapping) -> tuple[str, float, str]:
    if kind not in KINDS:
        raise ValueError(f"branch kind must be one of {', '.join(KINDS)}, got {kind!r}")
    return kind, float(v), json.dumps(dict(settings), sort_keys=True, allow_nan=False)


def load_branch(path, kind: str, v: float, settings: Mapping) -> list[Shape] | None:
    """The stored shapes of the ``kind`` branch at ``v`` computed with ``settings`` by this
    code, or None (no such row, or one of other code or that cannot be read, which is
    reported with a CheckpointWarning)."""
    path, key = Path(path), _key(kind, v, settings)
    if not path.exists():
        return None
    conn = open_db(path)
    try:
        row = conn.execute("SELECT shapes, vesfem_version, code_hash FROM branches "
                           "WHERE kind = ? AND v = ? AND settings = ?", key).fetchone()
    finally:
        conn.close()
    if row is None:
        return None
    blob, row_version, row_code = row
    version, code = current_code()
    where = f"ignoring the stored {kind} branch at v = {v:g} in {path}"
    if (row_version, row_code) != (version, code):
        warnings.warn(f"{where}: made by vesfem {row_version} with solver code "
                      f"{row_code[:12]}, this is vesfem {version} with solver code "
                      f"{code[:12]}; it is computed again", CheckpointWarning, stacklevel=2)
        return None
    try:
        return decode_shapes(blob)
    except ValueError as e:
        warnings.warn(f"{where}: {e}; it is computed again", CheckpointWarning, stacklevel=2)
        return None


def save_branch(path, kind: str, v: float, settings: Mapping, shapes: list[Shape]) -> None:
    """Store the shapes of the ``kind`` branch at ``v`` with ``settings``, replacing the
    row of that key (one transaction)."""
    version, code = current_code()
    row = (*_key(kind, v, settings), encode_shapes(shapes), len(shapes), time.time(),
           worker_name(), version, code)
    conn = open_db(path)
    try:
        with transaction(conn):
            conn.execute(
                "INSERT INTO branches (kind, v, settings, shapes, count, finished_at, worker, "
                "vesfem_version, code_hash) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?) "
                "ON CONFLICT (kind, v, settings) DO UPDATE SET shapes = excluded.shapes, "
                "count = excluded.count, finished_at = excluded.finished_at, "
                "worker = excluded.worker, vesfem_version = excluded.vesfem_version, "
                "code_hash = excluded.code_hash", row)
    finally:
        conn.close()


def stored_branch(db, kind: str, v: float, settings: Mapping,
                  compute: Callable[[], list[Shape]]) -> list[Shape]:
    """The shapes of the ``kind`` branch at ``v``: from the database ``db`` when it holds
    them for ``settings`` and this code, else ``compute()``, saved to ``db`` (no
    database when ``db`` is None: just ``compute()``).  A process that finds the branch
    being computed by another waits for it and reads it
    (:func:`~vesfem.io.database.computed_once`)."""
    if db is None:
        return compute()
    return computed_once(db, repr(_key(kind, v, settings)),
                         lambda: load_branch(db, kind, v, settings), compute,
                         lambda shapes: save_branch(db, kind, v, settings, shapes))
