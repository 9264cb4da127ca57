"""Outline files: CSV, JSON and NumPy give the same frames; bad files are one
ParameterError naming the file and the problem."""
from __future__ import annotations

import json

import numpy as np
import pytest

from vesfem.core.errors import ParameterError
from vesfem.io.outlines import read_outlines, write_outlines

FRAMES = [("a", np.column_stack([np.cos(t := np.linspace(0, 6, 25)), 2 * np.sin(t)])),
          ("b", np.column_stack([np.cos(t) + 0.5, np.sin(t)]))]


def _same(got, want=FRAMES, scale=1.0):
    assert [k for k, _ in got] == [k for k, _ in want]
    for (_, p), (_, q) in zip(got, want, strict=True):
        assert np.array_equal(p, q * scale)


def test_csv_round_trip_and_pixel_size(tmp_path):
    path = write_outlines(tmp_path / "o.csv", FRAMES)
    assert path.read_text().splitlines()[0] == "frame,x,y"
    _same(read_outlines(path))
    _same(read_outlines(path, pixel_size=0.25), scale=0.25)


def test_csv_columns_in_any_order_with_extra_columns(tmp_path):
    rows = ["y,id,frame,x"] + [f"{float(y)!r},{i},{k},{float(x)!r}" for k, p in FRAMES
                               for i, (x, y) in enumerate(p)]
    (tmp_path / "o.csv").write_text("\n".join(rows) + "\n")
    _same(read_outlines(tmp_path / "o.csv"))


def test_json_and_numpy_hold_the_same_content(tmp_path):
    frame = np.concatenate([[k] * len(p) for k, p in FRAMES])
    xy = np.vstack([p for _, p in FRAMES])
    flat = {"frame": frame.tolist(), "x": xy[:, 0].tolist(), "y": xy[:, 1].tolist()}
    (tmp_path / "flat.json").write_text(json.dumps(flat))
    per = [{"frame": k, "x": p[:, 0].tolist(), "y": p[:, 1].tolist()} for k, p in FRAMES]
    (tmp_path / "per.json").write_text(json.dumps({"frames": per}))
    np.savez(tmp_path / "o.npz", frame=frame, x=xy[:, 0], y=xy[:, 1])
    for name in ("flat.json", "per.json", "o.npz"):
        _same(read_outlines(tmp_path / name))
    np.save(tmp_path / "one.npy", FRAMES[0][1])
    (label, p), = read_outlines(tmp_path / "one.npy")
    assert np.array_equal(p, FRAMES[0][1])


@pytest.mark.parametrize("name, text, said", [
    ("empty.csv", "", "the file is empty"),
    ("head.csv", "a,b,c\n1,2,3\n", "must name the columns frame,x,y"),
    ("words.csv", "frame,x,y\n0,one,2\n", "x and y must be numbers"),
    ("short.csv", "frame,x,y\n0,1\n", "every row needs frame, x and y"),
    ("bad.json", "{not json", "unreadable outline file"),
    ("bad.npy", "not numpy at all", "unreadable outline file"),
    ("o.txt", "frame,x,y\n", "outline files are .csv, .json, .npy, .npz"),
])
def test_a_bad_file_is_one_error_naming_it(tmp_path, name, text, said):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ParameterError, match=said) as e:
        read_outlines(path)
    assert str(path) in str(e.value) and "\n" not in str(e.value)


def test_a_missing_file(tmp_path):
    with pytest.raises(ParameterError, match="no such file"):
        read_outlines(tmp_path / "none.csv")
