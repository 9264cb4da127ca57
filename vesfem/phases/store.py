"""JSON checkpoints of the candidate phases of a fixed-volume sweep.

A checkpoint holds the volume, the settings the candidates were computed with
and every :class:`~vesfem.phases.candidates.PhasePoint` (with its outline, C0 = 1
units), so that an interrupted :func:`vesfem.phases.sequence.fixed_volume_sequence`
resumes without recomputing a finished candidate.

It also records the checkpoint ``FORMAT``, the vesfem version and
:func:`code_hash`.  A file written by another format, version or solver code, or
one that is not a valid checkpoint, is ignored with a :class:`CheckpointWarning`
and replaced by the next save.

Several processes may save to one file: a save takes an advisory lock
(``fcntl.flock`` on the sibling ``<name>.lock``, removed afterwards), merges
into the file the candidates of the same volume and settings that it does not
hold itself, writes a uniquely named temporary file in the same directory,
fsyncs it and renames it over the checkpoint (atomic), so that a reader, or a
writer killed at any moment, never sees or leaves a partial file.  Loading
takes no lock.
"""
from __future__ import annotations

import fcntl
import functools
import glob
import hashlib
import json
import os
import tempfile
import warnings
from contextlib import contextmanager
from pathlib import Path

import vesfem
from vesfem.phases.candidates import PhasePoint

__all__ = ["FORMAT", "CheckpointWarning", "code_hash", "load_candidates", "save_candidates"]

FORMAT = 2
# The subpackages whose sources decide the candidates a sweep computes.
SOLVER_CODE = ("core", "theory", "solver", "phases")


class CheckpointWarning(UserWarning):
    """A checkpoint file was ignored (and will be overwritten by the next save)."""


class _Ignored(Exception):
    """Why a checkpoint file cannot be used."""


@functools.cache
def code_hash() -> str:
    """sha256 over the paths and contents of the ``.py`` files of the installed
    vesfem/core, theory, solver and phases, in sorted order (once per process)."""
    root = Path(vesfem.__file__).resolve().parent
    digest = hashlib.sha256()
    for sub in SOLVER_CODE:
        for path in sorted((root / sub).rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode() + b"\0")
            digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def _read(path: Path, volume: float | None, settings: dict | None
          ) -> dict[str, list[PhasePoint]]:
    """The candidates of the checkpoint at ``path``, ``{}`` when there is none;
    raises :class:`_Ignored` when it is corrupt, stale or made for another sweep."""
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        return {}
    except ValueError as e:
        raise _Ignored(f"not valid JSON ({e})") from None
    if not (isinstance(data, dict) and isinstance(data.get("candidates"), dict)
            and isinstance(data.get("volume"), (int, float))):
        raise _Ignored("not a checkpoint (wrong structure)")
    if data.get("format") != FORMAT:
        raise _Ignored(f"format {data.get('format', 'none recorded')}, this vesfem reads "
                       f"format {FORMAT}")
    if (data.get("vesfem"), data.get("code")) != (vesfem.__version__, code_hash()):
        raise _Ignored(f"written by vesfem {data.get('vesfem')} with solver code "
                       f"{str(data.get('code'))[:12]}, this is vesfem {vesfem.__version__} "
                       f"with {code_hash()[:12]}")
    if volume is not None and abs(data["volume"] - volume) > 1e-12 * volume:
        raise _Ignored(f"made for V = {data['volume']}, not {volume}")
    if settings is not None and data.get("settings") != settings:
        raise _Ignored(f"made with settings {data.get('settings')}, not {settings}")
    try:
        return {label: [PhasePoint.from_summary(d) for d in points]
                for label, points in data["candidates"].items()}
    except (AttributeError, KeyError, TypeError, ValueError) as e:
        raise _Ignored(f"not a checkpoint (bad candidate: {type(e).__name__} {e})") from None


def load_candidates(path, volume: float | None = None, settings: dict | None = None
                    ) -> dict[str, list[PhasePoint]]:
    """Candidates from a checkpoint of :func:`save_candidates`; empty when the file
    is missing, and empty with a :class:`CheckpointWarning` when it is corrupt,
    stale, or was computed for another ``volume`` or other ``settings``."""
    path = Path(path)
    try:
        return _read(path, volume, settings)
    except _Ignored as e:
        warnings.warn(f"ignoring checkpoint {path}: {e}; a new run overwrites it",
                      CheckpointWarning, stacklevel=2)
        return {}


def save_candidates(path, volume: float, candidates: dict[str, list[PhasePoint]],
                    settings: dict | None = None) -> None:
    """Write candidates (with outlines) to a JSON checkpoint, atomically, keeping
    those already in the file for the same volume and ``settings`` (plain
    numbers: how they were computed) that ``candidates`` does not hold."""
    path = Path(path)
    with _locked(path):
        try:
            kept = _read(path, volume, settings or {})
        except _Ignored:
            kept = {}
        merged = {**kept, **candidates}
        data = {"format": FORMAT, "vesfem": vesfem.__version__, "code": code_hash(),
                "volume": float(volume), "settings": settings or {},
                "candidates": {label: [q.summary(contour=True) for q in points]
                               for label, points in merged.items()}}
        _replace(path, json.dumps(data))


@contextmanager
def _locked(path: Path):
    """Hold an exclusive flock on ``<path>.lock``; it is unlinked on release, so
    a lock taken on a file that another holder has since unlinked is retaken."""
    lock = path.with_name(path.name + ".lock")
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        fcntl.flock(fd, fcntl.LOCK_EX)
        try:
            if os.path.samestat(os.fstat(fd), os.stat(lock)):
                break
        except FileNotFoundError:
            pass
        os.close(fd)
    try:
        yield
    finally:
        os.unlink(lock)
        os.close(fd)


def _replace(path: Path, text: str) -> None:
    """Write ``text`` to a new temporary file beside ``path``, fsync it and rename it
    over ``path``.  Temporary files of writers killed before their rename are
    removed first (only the lock holder writes one)."""
    for orphan in path.parent.glob(glob.escape(path.name) + ".*.tmp"):
        orphan.unlink(missing_ok=True)
    tmp = tempfile.NamedTemporaryFile("w", dir=path.parent, prefix=path.name + ".",
                                      suffix=".tmp", delete=False)
    try:
        with tmp:
            os.fchmod(tmp.fileno(), 0o644)
            tmp.write(text)
            tmp.flush()
            os.fsync(tmp.fileno())
        os.replace(tmp.name, path)
    except BaseException:
        Path(tmp.name).unlink(missing_ok=True)
        raise
