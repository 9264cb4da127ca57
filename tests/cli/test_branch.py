"""vesfem.cli.branch: following an SC branch in v, one JSON line per shape."""
from __future__ import annotations

import json

import pytest

from tests.cli.helpers import assert_one_line_error, run


def test_branch_json(tmp_path):
    out = tmp_path / "b.jsonl"
    r = run("branch", "--branch", "prolate", "--v-from", 0.95, "--v-to", 0.85, "--step", 0.05,
            "--output", out, "--json")
    assert r.exit_code == 0, r.stderr
    rows = json.loads(r.stdout)
    assert [round(x["v"], 10) for x in rows] == [0.95, 0.9, 0.85]
    lines = out.read_text().splitlines()
    assert [json.loads(line)["v"] for line in lines] == [x["v"] for x in rows]


@pytest.mark.parametrize("args,name", [
    (["--step", "-0.01"], "step"),
    (["--v-from", "1.3"], "v"),
    (["--v-to", "0"], "v"),
    (["--branch", "necked"], "--branch"),
])
def test_bad_input_exits_2_and_writes_nothing(args, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert_one_line_error(run("branch", *args), 2, name)
    assert not any(tmp_path.iterdir())
