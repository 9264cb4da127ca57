"""Outline files: one closed outline per frame, points in order along it.

* CSV with a header naming the columns ``frame,x,y`` (extra columns are ignored);
* JSON: ``{"frame": [...], "x": [...], "y": [...]}``, a list of such objects per frame
  (``{"frame": F, "x": [...], "y": [...]}``), or ``{"frames": [...]}`` holding that list;
* NumPy: ``.npy`` of shape (n, 3) (frame, x, y) or (n, 2) (one frame), ``.npz`` with
  arrays ``frame``, ``x``, ``y``.

Lengths are as given (micrometres by default); ``pixel_size`` multiplies them.  Anything
else is a ParameterError naming the file and the problem.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from vesfem.core.errors import ParameterError

__all__ = ["OUTLINE_SUFFIXES", "read_outlines", "write_outlines"]

OUTLINE_SUFFIXES = (".csv", ".json", ".npy", ".npz")


def _columns(frame, x, y, path: Path) -> list[tuple[str, np.ndarray]]:
    try:
        xy = np.column_stack([np.asarray(x, float), np.asarray(y, float)])
    except (TypeError, ValueError) as e:
        raise ParameterError(f"{path}: x and y must be numbers ({e})") from None
    frame = np.asarray(frame).astype(str)
    if len(frame) != len(xy):
        raise ParameterError(f"{path}: frame, x and y must have the same length, got "
                             f"{len(frame)}, {len(xy)}")
    if len(xy) == 0:
        raise ParameterError(f"{path}: the file holds no outline points")
    out, seen = [], {}
    for label, p in zip(frame, xy, strict=True):
        if label not in seen:
            seen[label] = []
            out.append((label, seen[label]))
        seen[label].append(p)
    return [(label, np.array(p)) for label, p in out]


def _csv(path: Path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise ParameterError(f"{path}: the file is empty")
    head = [c.strip().lower() for c in rows[0]]
    if not {"frame", "x", "y"} <= set(head):
        raise ParameterError(f"{path}: the CSV header must name the columns frame,x,y, got "
                             f"{','.join(head)!r}")
    i = [head.index(k) for k in ("frame", "x", "y")]
    body = rows[1:]
    if any(len(r) <= max(i) for r in body):
        raise ParameterError(f"{path}: every row needs frame, x and y")
    return [r[i[0]].strip() for r in body], [r[i[1]] for r in body], [r[i[2]] for r in body]


def _json(path: Path):
    data = json.loads(path.read_text(encoding="utf-8"))
    if isinstance(data, dict) and "frames" in data:
        data = data["frames"]
    if isinstance(data, dict):
        data = [data] if np.ndim(data.get("frame", 0)) == 0 else data
    if isinstance(data, dict):
        return data["frame"], data["x"], data["y"]
    if not isinstance(data, list) or not all(isinstance(d, dict) for d in data):
        raise ParameterError(f"{path}: JSON outlines must be objects with frame, x, y")
    frame, x, y = [], [], []
    for k, d in enumerate(data):
        xs, ys = d["x"], d["y"]
        frame += [str(d.get("frame", k))] * len(xs)
        x += list(xs)
        y += list(ys)
    return frame, x, y


def _numpy(path: Path):
    if path.suffix == ".npz":
        with np.load(path, allow_pickle=False) as f:
            if not {"frame", "x", "y"} <= set(f.files):
                raise ParameterError(f"{path}: the .npz must hold arrays frame, x, y, got "
                                     f"{', '.join(f.files)}")
            return f["frame"], f["x"], f["y"]
    a = np.load(path, allow_pickle=False)
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ParameterError(f"{path}: the .npy must have shape (n, 3) (frame, x, y) or "
                             f"(n, 2), got {a.shape}")
    if a.shape[1] == 2:
        return np.zeros(len(a), int), a[:, 0], a[:, 1]
    return a[:, 0].astype(int), a[:, 1], a[:, 2]


def read_outlines(path, pixel_size: float | None = None) -> list[tuple[str, np.ndarray]]:
    """The outlines of ``path``, [(frame label, points (n, 2))] in file order, lengths times
    ``pixel_size`` when given; ParameterError for a missing, empty or unreadable file."""
    path = Path(path)
    if path.suffix.lower() not in OUTLINE_SUFFIXES:
        raise ParameterError(f"{path}: outline files are {', '.join(OUTLINE_SUFFIXES)}, got "
                             f"{path.suffix or 'no suffix'!r}")
    if not path.is_file():
        raise ParameterError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise ParameterError(f"{path}: the file is empty")
    reader = {".csv": _csv, ".json": _json}.get(path.suffix.lower(), _numpy)
    try:
        frame, x, y = reader(path)
    except ParameterError:
        raise
    except (OSError, ValueError, KeyError, TypeError, UnicodeDecodeError) as e:
        raise ParameterError(f"{path}: unreadable outline file ({type(e).__name__}: "
                             f"{' '.join(str(e).split())})") from None
    frames = _columns(frame, x, y, path)
    scale = 1.0 if pixel_size is None else float(pixel_size)
    return [(label, p * scale) for label, p in frames]


def write_outlines(path, frames) -> Path:
    """Write [(label, points (n, 2))] as CSV with the header frame,x,y."""
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["frame", "x", "y"])
        for label, p in frames:
            for x, y in np.asarray(p, float):
                w.writerow([label, repr(float(x)), repr(float(y))])
    return path
