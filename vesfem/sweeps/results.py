"""The results database of sweeps: one SQLite row per point, committed as each point is done.

Table ``points``, keyed by ``key`` (:func:`vesfem.sweeps.grid.point_key`: model, branch,
unit system, the point's parameters and the solver settings, as canonical JSON):

* the point: ``model``, ``branch``, ``units``, ``v``, ``c0``, ``m``, ``m0``, ``alpha``,
  ``volume``, ``excess_area`` (both unit systems where defined), ``settings`` (JSON);
* the outcome: ``status`` ("converged" or "failed"), ``message`` (why it failed),
  the numbers of :meth:`vesfem.core.shape.Shape.summary` in :data:`RESULT_COLUMNS`
  (R_A = 1 units, with the ``*_c0`` C0 = 1 values), the whole ``summary`` as JSON and
  the ``contour`` as compressed npz bytes (s, r, z, psi, c_meridional);
* how: ``chain``, ``position`` in it, ``route`` ("direct": solved from the branch's
  guess; "continued": warm-started from the chain's previous point), ``seconds``,
  ``finished_at`` (Unix time), ``worker`` (host:pid), ``vesfem_version``, ``code_hash``
  (:func:`vesfem.io.database.code_hash` of the code that computed it).

The table lives in the results database of :mod:`vesfem.io.database`, beside the
candidate phases of fixed-volume sequences.  Only the sweep's parent process writes,
one short transaction per point (WAL journal, so readers never block it and a process
killed at any moment leaves the last committed point); a later sweep upserts, so a
point has one row whatever happened.  A row from another vesfem version or solver code
counts as missing and is replaced.
"""
from __future__ import annotations

import io
import json
import math
import sqlite3
from collections.abc import Iterable, Mapping

import numpy as np

from vesfem.core.errors import ParameterError
from vesfem.io.database import POINT_COLUMNS, RESULT_COLUMNS, current_code, open_db, transaction

__all__ = ["done_keys", "write_record", "read_rows", "load_results", "load_contour",
           "encode_contour", "decode_contour"]

_TEXT = ("key", "model", "branch", "units", "settings", "status", "message", "chain",
         "route", "worker", "vesfem_version", "code_hash")
COLUMNS = ("key", "model", "branch", "units", *POINT_COLUMNS, "settings", "status", "message",
           *RESULT_COLUMNS, "summary", "contour", "chain", "position", "route", "seconds",
           "finished_at", "worker", "vesfem_version", "code_hash")
_UPSERT = (f"INSERT INTO points ({', '.join(COLUMNS)}) VALUES "
           f"({', '.join('?' * len(COLUMNS))}) ON CONFLICT(key) DO UPDATE SET "
           + ", ".join(f"{c} = excluded.{c}" for c in COLUMNS[1:]))


def done_keys(conn: sqlite3.Connection, *, retry_failed: bool = False) -> set[str]:
    """Keys of the points this vesfem version and solver code have already done
    (converged, and failed unless ``retry_failed``)."""
    version, code = current_code()
    sql = "SELECT key FROM points WHERE vesfem_version = ? AND code_hash = ?"
    if retry_failed:
        sql += " AND status = 'converged'"
    return {r[0] for r in conn.execute(sql, (version, code))}


def encode_contour(contour) -> bytes:
    buf = io.BytesIO()
    np.savez_compressed(buf, **{f: np.asarray(getattr(contour, f), float)
                                for f in ("s", "r", "z", "psi", "c_meridional")})
    return buf.getvalue()


def decode_contour(blob: bytes):
    """The :class:`~vesfem.core.contour.Contour` of a row's ``contour`` bytes (R_A = 1)."""
    from vesfem.core.contour import Contour

    with np.load(io.BytesIO(blob)) as z:
        return Contour(z["s"], z["r"], z["z"], z["psi"], z["c_meridional"])


def write_record(conn: sqlite3.Connection, row: Mapping) -> None:
    """Upsert one point (``row`` maps :data:`COLUMNS` to values; ``summary`` may be a
    dict) in its own transaction."""
    values = dict(row)
    if isinstance(values.get("summary"), dict):
        values["summary"] = json.dumps(values["summary"], allow_nan=False,
                                       default=_plain)
    for c in (*POINT_COLUMNS, *RESULT_COLUMNS):
        x = values.get(c)
        values[c] = None if x is None or (isinstance(x, float) and not math.isfinite(x)) else x
    with transaction(conn):
        conn.execute(_UPSERT, [values.get(c) for c in COLUMNS])


def _plain(x):
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def read_rows(conn: sqlite3.Connection, keys: Iterable[str]) -> dict[str, dict]:
    """``{key: row}`` (without summary and contour) for the given keys that are stored."""
    cols = [c for c in COLUMNS if c not in ("summary", "contour")]
    out, keys = {}, list(keys)
    for lo in range(0, len(keys), 500):
        part = keys[lo:lo + 500]
        sql = (f"SELECT {', '.join(cols)} FROM points WHERE key IN "
               f"({', '.join('?' * len(part))})")
        for r in conn.execute(sql, part):
            out[r[0]] = dict(zip(cols, r, strict=True))
    return out


def _where(filters: Mapping) -> tuple[str, list]:
    clauses, params = [], []
    for name, want in filters.items():
        if name not in COLUMNS or name in ("summary", "contour"):
            names = ", ".join(c for c in COLUMNS if c not in ("summary", "contour"))
            raise ParameterError(f"load_results: unknown filter {name!r}; filter on {names}")
        values = list(want) if isinstance(want, (list, tuple, set, frozenset)) else [want]
        ors = []
        for x in values:
            if x is None:
                ors.append(f"{name} IS NULL")
            elif name in _TEXT:
                ors.append(f"{name} = ?")
                params.append(str(x))
            else:
                try:
                    x = float(x)
                except (TypeError, ValueError):
                    raise ParameterError(f"load_results: {name} must be a number, "
                                         f"got {x!r}") from None
                ors.append(f"abs({name} - ?) <= ?")
                params += [x, 1e-12 * max(1.0, abs(x))]
        clauses.append("(" + " OR ".join(ors or ["0"]) + ")")
    return (" WHERE " + " AND ".join(clauses)) if clauses else "", params


def load_results(path, *, contours: bool = False, current: bool = False, **filters):
    """The points of a results database as a pandas DataFrame, one row per point.

    Columns: those of the ``points`` table (see the module docstring) without the
    summary JSON, plus ``current`` (computed by this vesfem version and solver code);
    with ``contours`` also ``contour`` as :class:`~vesfem.core.contour.Contour` objects.
    ``current=True`` keeps only the current rows.  ``filters`` select rows by column:
    ``model="sc"``, ``c0=1.0`` (numbers to 1e-12), ``status=["failed"]`` (any of a list),
    ``m=None`` (no value).

    >>> df = load_results("results.sqlite", model="sc", branch="prolate")  # doctest: +SKIP
    """
    import pandas as pd

    conn = open_db(path, create=False)
    try:
        where, params = _where(filters)
        cols = [c for c in COLUMNS if c != "summary" and (contours or c != "contour")]
        rows = conn.execute(f"SELECT {', '.join(cols)} FROM points{where} "
                            "ORDER BY chain, position, key", params).fetchall()
    finally:
        conn.close()
    df = pd.DataFrame(rows, columns=cols)
    version, code = current_code()
    df["current"] = (df["vesfem_version"] == version) & (df["code_hash"] == code)
    if current:
        df = df[df["current"]].reset_index(drop=True)
    if contours:
        df["contour"] = [None if b is None else decode_contour(b) for b in df["contour"]]
    return df


def load_contour(path, key: str):
    """The contour of the point ``key`` (None for a failed point)."""
    conn = open_db(path, create=False)
    try:
        row = conn.execute("SELECT contour FROM points WHERE key = ?", (key,)).fetchone()
    finally:
        conn.close()
    if row is None:
        raise ParameterError(f"no point with key {key!r} in {str(path)!r}")
    return None if row[0] is None else decode_contour(row[0])
