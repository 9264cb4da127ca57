"""The results database: one SQLite file for the points of sweeps, the candidate
phases of fixed-volume sequences, the energy branches of the budding diagrams and the
computed diagrams themselves.

Four tables:

* ``points``: one row per sweep point (:mod:`vesfem.sweeps.results`);
* ``candidates``: one row per candidate phase of a fixed-volume sequence, keyed by the
  volume, the sweep's settings and the phase label (:mod:`vesfem.phases.fixed_volume.store`);
* ``branches``: one row per ΔA/SC energy branch at fixed v with its solved shapes, keyed
  by the branch kind, v and how it was computed (:mod:`vesfem.phases.budding.branch_store`);
* ``diagrams``: one row per computed diagram (a budding diagram, a fixed-c0 section, a
  fixed-volume sequence): the JSON document its command prints, keyed by its kind and
  parameters (:mod:`vesfem.io.diagram_store`), what ``vesfem explore`` draws.

Every row records the vesfem version and :func:`code_hash` of the code that computed it;
a row of other code counts as missing and is replaced by the next save.  The file is
marked by its ``application_id`` and ``user_version`` (:data:`SCHEMA`); opening an older
schema for writing adds the tables it lacks.  Writes are short ``BEGIN IMMEDIATE``
transactions (:func:`transaction`) in WAL mode, so several processes may write one file,
readers never block a writer, and a process killed at any moment leaves every committed
row intact.
"""
from __future__ import annotations

import functools
import hashlib
import os
import socket
import sqlite3
import time
import warnings
from contextlib import contextmanager
from pathlib import Path

from filelock import FileLock

from vesfem.core.errors import CheckpointWarning, ParameterError

__all__ = ["SCHEMA", "POINT_COLUMNS", "RESULT_COLUMNS", "open_db", "transaction",
           "code_hash", "source_hash", "current_code", "worker_name"]

SCHEMA = 4   # 1: points only; 2: and candidates; 3: and branches; 4: and diagrams
APPLICATION_ID = 0x76657366   # "vesf"
# The subpackages whose sources decide what a row holds (fem: the stability verdicts
# and the FEM instabilities that locate bifurcations).
SOLVER_CODE = ("core", "theory", "solver", "fem", "phases")

POINT_COLUMNS = ("v", "c0", "m", "m0", "alpha", "volume", "excess_area")
RESULT_COLUMNS = ("energy", "energy_over_8pi", "bending_energy", "sigma", "pressure",
                  "sigma_c0", "pressure_c0", "reduced_area_difference",
                  "mean_curvature_integral", "neck_radius", "neck_radius_c0", "nodes",
                  "residual", "hamiltonian_max")
_DDL = (f"""
CREATE TABLE IF NOT EXISTS points (
    key TEXT PRIMARY KEY,
    model TEXT NOT NULL, branch TEXT NOT NULL, units TEXT NOT NULL,
    {", ".join(f"{c} REAL" for c in POINT_COLUMNS)},
    settings TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('converged', 'failed')),
    message TEXT NOT NULL DEFAULT '',
    {", ".join(f"{c} {'INTEGER' if c == 'nodes' else 'REAL'}" for c in RESULT_COLUMNS)},
    summary TEXT, contour BLOB,
    chain TEXT, position INTEGER, route TEXT,
    seconds REAL, finished_at REAL, worker TEXT,
    vesfem_version TEXT NOT NULL, code_hash TEXT NOT NULL
)""", "CREATE INDEX IF NOT EXISTS points_by_model ON points (model, branch)", """
CREATE TABLE IF NOT EXISTS candidates (
    volume REAL NOT NULL, settings TEXT NOT NULL, label TEXT NOT NULL,
    points BLOB NOT NULL, count INTEGER NOT NULL,
    finished_at REAL NOT NULL, worker TEXT NOT NULL,
    vesfem_version TEXT NOT NULL, code_hash TEXT NOT NULL,
    PRIMARY KEY (volume, settings, label)
)""", """
CREATE TABLE IF NOT EXISTS branches (
    kind TEXT NOT NULL, v REAL NOT NULL, settings TEXT NOT NULL,
    shapes BLOB NOT NULL, count INTEGER NOT NULL,
    finished_at REAL NOT NULL, worker TEXT NOT NULL,
    vesfem_version TEXT NOT NULL, code_hash TEXT NOT NULL,
    PRIMARY KEY (kind, v, settings)
)""", """
CREATE TABLE IF NOT EXISTS diagrams (
    kind TEXT NOT NULL, params TEXT NOT NULL,
    document BLOB NOT NULL, command TEXT NOT NULL,
    finished_at REAL NOT NULL, worker TEXT NOT NULL,
    vesfem_version TEXT NOT NULL, code_hash TEXT NOT NULL,
    PRIMARY KEY (kind, params)
)""")


def _digest(packages) -> str:
    """sha256 over the paths and contents of the ``.py`` files of the named vesfem
    subpackages of the installed vesfem, in sorted order."""
    import vesfem

    root = Path(vesfem.__file__).resolve().parent
    digest = hashlib.sha256()
    for sub in packages:
        if not (root / sub).is_dir():
            raise ValueError(f"packages: no vesfem subpackage {sub!r}")
        for path in sorted((root / sub).rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode() + b"\0")
            digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


@functools.cache
def source_hash(*packages: str) -> str:
    """The sha256 of the sources of the named vesfem subpackages (once per process)."""
    return _digest(packages)


@functools.cache
def code_hash() -> str:
    """The sha256 of :data:`SOLVER_CODE`'s sources, the code that decides what a row
    holds (once per process)."""
    return _digest(SOLVER_CODE)


def current_code() -> tuple[str, str]:
    """(vesfem version, solver code hash) of this process."""
    import vesfem

    return vesfem.__version__, code_hash()


def worker_name() -> str:
    """``host:pid`` of this process, as rows record who computed them."""
    return f"{socket.gethostname()}:{os.getpid()}"


def open_db(path, *, create: bool = True) -> sqlite3.Connection:
    """A connection (autocommit; write with :func:`transaction`) to the results database
    at ``path``, created or brought to :data:`SCHEMA` when ``create``; ParameterError
    when it is not one, or is missing and not ``create``."""
    path = Path(path)
    if path.is_dir():
        raise ParameterError(f"db {str(path)!r} is a directory")
    if not create and not path.exists():
        raise ParameterError(f"db {str(path)!r}: no such results database")
    if create:
        path.parent.mkdir(parents=True, exist_ok=True)
    try:
        conn = sqlite3.connect(path, timeout=60.0, isolation_level=None)
        conn.execute("PRAGMA busy_timeout = 60000")
        # one read transaction: a writer creating the schema commits between the three
        # reads otherwise, and its tables would be seen without its application id
        conn.execute("BEGIN")
        app, = conn.execute("PRAGMA application_id").fetchone()
        version, = conn.execute("PRAGMA user_version").fetchone()
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        conn.execute("COMMIT")
    except sqlite3.DatabaseError as e:
        raise ParameterError(f"db {str(path)!r} is not a results database ({e})") from None
    problem = None
    if tables and (app != APPLICATION_ID or "points" not in tables):
        problem = "is an SQLite file but not a vesfem results database"
    elif tables and (version > SCHEMA or (version < SCHEMA and not create)):
        problem = f"has schema {version}, this vesfem writes schema {SCHEMA}"
    if problem is not None:
        conn.close()
        raise ParameterError(f"db {str(path)!r} {problem}")
    if create and (version != SCHEMA or not tables):
        with transaction(conn):
            for statement in _DDL:
                conn.execute(statement)
            conn.execute(f"PRAGMA application_id = {APPLICATION_ID}")
            conn.execute(f"PRAGMA user_version = {SCHEMA}")
        _use_wal(conn)
    conn.execute("PRAGMA synchronous = NORMAL")
    return conn


def _use_wal(conn: sqlite3.Connection, wait: float = 60.0) -> None:
    """Switch the file to the WAL journal (kept by the file).  The switch needs the file
    to itself and SQLite does not wait for that, so it is retried for ``wait`` seconds
    while another process holds it."""
    deadline = time.monotonic() + wait
    while conn.execute("PRAGMA journal_mode").fetchone()[0] != "wal":
        try:
            conn.execute("PRAGMA journal_mode = WAL")
        except sqlite3.OperationalError as e:
            if "locked" not in str(e) or time.monotonic() > deadline:
                raise
            time.sleep(0.01)


@contextmanager
def transaction(conn: sqlite3.Connection):
    """One ``BEGIN IMMEDIATE`` … ``COMMIT`` (rolled back on any exception)."""
    conn.execute("BEGIN IMMEDIATE")
    try:
        yield conn
    except BaseException:
        conn.execute("ROLLBACK")
        raise
    conn.execute("COMMIT")


def key_lock(path, key: str) -> FileLock:
    """The lock of one stored result ``key`` of the database ``path`` (a file beside
    it): held while the result is computed, so that another process that needs it waits
    for it and reads it instead of computing it too."""
    return FileLock(f"{path}.{hashlib.sha1(key.encode()).hexdigest()[:16]}.lock")


def computed_once(path, key: str, load, compute, save):
    """``load()`` when it finds the stored result (not None), else, holding
    :func:`key_lock` of ``key``, ``load()`` again (another process may have stored it
    while this one waited; a CheckpointWarning of that second look was given by the
    first), else ``compute()``, passed to ``save`` and returned."""
    found = load()
    if found is not None:
        return found
    with key_lock(path, key):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", CheckpointWarning)
            found = load()
        if found is None:
            found = compute()
            save(found)
    return found
