"""vesfem.cli.common: JSON-safe values, output paths, help epilogs, exit codes."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import pytest
import typer

from vesfem.cli.common import check_output, epilog, plain
from vesfem.cli.guard import Failure, guarded
from vesfem.core.errors import ConvergenceError, ParameterError


@dataclass
class _Row:
    x: float
    _hidden: int = 0


def test_plain_makes_json_safe_values():
    out = plain({"a": np.float64(1.5), "b": np.array([1, 2]), "c": math.nan, "d": np.bool_(True),
                 "e": (np.int64(3), None), "row": _Row(2.0), "_private": 1, "p": object})
    assert out == {"a": 1.5, "b": [1, 2], "c": None, "d": True, "e": [3, None],
                   "row": {"x": 2.0}, "p": str(object)}
    json.dumps(out, allow_nan=False)
    assert type(out["a"]) is float and type(out["b"][0]) is int and out["d"] is True


def test_check_output(tmp_path):
    assert check_output(tmp_path / "a.PNG", (".png",), "image") == tmp_path / "a.PNG"
    with pytest.raises(ParameterError, match=r"--output image must end in one of \.png"):
        check_output(tmp_path / "a.txt", (".png",), "image")
    (tmp_path / "d.png").mkdir()
    with pytest.raises(ParameterError, match="is a directory"):
        check_output(tmp_path / "d.png", (".png",), "image", "--picture")


def test_epilog_rewraps_paragraphs_but_not_examples():
    assert epilog("Examples:\n\nvesfem solve\n  --json\n\n\nend  line") == \
        "Examples:\n\n\b\nvesfem solve --json\n\nend line"   # \b: click keeps the line


@pytest.mark.parametrize("error, code, words", [
    (ParameterError("v must lie in (0, 1]"), 2, "v must lie in (0, 1]"),
    (ConvergenceError("solve_bvp gave up"), 1,
     "not converged, no shape returned: solve_bvp gave up"),
    (Failure(1, "cannot render:\n no GL"), 1, "cannot render: no GL"),
])
def test_guarded_maps_errors_to_exit_codes(error, code, words, capsys):
    @guarded
    def command():
        raise error

    with pytest.raises(typer.Exit) as e:
        command()
    assert e.value.exit_code == code
    err = capsys.readouterr().err
    assert err == f"vesfem: {words}\n"
