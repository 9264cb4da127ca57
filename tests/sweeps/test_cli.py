"""``vesfem sweep``: options, output, exit status, and restarts after SIGKILL.

The kill test runs the installed command in a subprocess and kills it (SIGKILL, no
clean-up) twice at random moments; the rerun must leave every point exactly once in an
intact database.
"""
from __future__ import annotations

import json
import os
import random
import signal
import sqlite3
import subprocess
import sys
import time

import pytest
from typer.testing import CliRunner

from vesfem.cli import app
from vesfem.sweeps.grid import point_key
from vesfem.sweeps.runner import plan


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args], prog_name="vesfem")


@pytest.mark.parametrize("args, match", [
    (["--v", "0.95:0.6"], "--v must be VALUE, START:STOP:N or V1,V2,..."),
    (["--v", "0.9", "--c0", "a,b"], "--c0 must be VALUE"),
    (["--v", "0.9:1.5:3"], "--v must be in (0, 1], got 1.2"),
    (["--v", "0.9", "--volume", "272", "--excess-area", "0.1"], "either --v/--c0"),
    (["--volume", "272"], "needs --excess-area"),
    (["--model", "da", "--v", "0.9"], "the da model needs --m"),
    (["--v", "0.9", "--m0", "13"], "--m0 does not belong to the sc model"),
    (["--v", "0.9", "--chain", "m0"], "chain parameter --m0"),
    (["--v", "0.9", "--workers", "0"], "workers must be >= 1"),
    (["--v", "0.9", "--tol", "0.5"], "tol must lie in (0, 1e-2)"),
    (["--v", "0.9", "--max-seconds", "-1"], "max-seconds must lie in"),
    ([], "give the points"),
])
def test_bad_input_exits_2_naming_the_option(tmp_path, args, match):
    result = run("sweep", *args, "--db", tmp_path / "r.sqlite")
    assert result.exit_code == 2, result.output
    assert match in result.stderr and result.stderr.count("\n") == 1


def test_bad_points_and_db_files(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    result = run("sweep", "--points", bad, "--db", tmp_path / "r.sqlite")
    assert result.exit_code == 2 and "--points" in result.stderr
    result = run("sweep", "--v", "0.9", "--db", tmp_path)
    assert result.exit_code == 2 and "--db" in result.stderr


def test_json_output_and_points_files(tmp_path):
    db = tmp_path / "r.sqlite"
    result = run("sweep", "--v", "0.9:0.85:2", "--c0", "0.5", "--db", db, "--workers", "1",
                 "--json")
    assert result.exit_code == 0, result.stderr
    out = json.loads(result.stdout)
    assert {"db", "points", "reused", "computed", "converged", "failed", "seconds",
            "points_per_second", "chains", "workers", "backend", "records"} <= set(out)
    assert (out["points"], out["computed"], out["failed"]) == (2, 2, 0)
    assert [r["v"] for r in out["records"]] == [0.9, 0.85]
    assert [r["route"] for r in out["records"]] == ["direct", "continued"]
    points = tmp_path / "points.csv"
    points.write_text("v,c0\n0.9,0.5\n0.85,0.5\n0.8,0.5\n")
    result = run("sweep", "--points", points, "--db", db, "--workers", "1", "--json")
    out = json.loads(result.stdout)
    assert (out["reused"], out["computed"]) == (2, 1)
    listed = tmp_path / "points.json"
    listed.write_text(json.dumps([{"v": 0.8, "c0": 0.5}]))
    result = run("sweep", "--points", listed, "--db", db, "--workers", "1")
    assert result.exit_code == 0 and "E/8π=" in result.stdout and "1 already in" in result.stdout


def test_failed_points_exit_1_and_are_kept(tmp_path):
    db = tmp_path / "r.sqlite"
    result = run("sweep", "--v", "0.9,0.8", "--db", db, "--workers", "1",
                 "--max-seconds", "0.0001")
    assert result.exit_code == 1
    assert "2 of 2 points failed" in result.stderr and "time budget" in result.stderr
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT count(*) FROM points WHERE status = 'failed'").fetchone() \
            == (2,)


def _vesfem():
    exe = os.path.join(os.path.dirname(sys.executable), "vesfem")
    return [exe] if os.path.exists(exe) else [sys.executable, "-m", "vesfem.cli"]


def _rows(db):
    conn = sqlite3.connect(db)
    try:
        assert conn.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        return conn.execute("SELECT key, status FROM points").fetchall()
    finally:
        conn.close()


def _count(db) -> int:
    try:
        conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
        try:
            return conn.execute("SELECT count(*) FROM points").fetchone()[0]
        finally:
            conn.close()
    except sqlite3.Error:   # not created yet
        return 0


@pytest.mark.slow
def test_a_sweep_killed_twice_then_rerun_has_every_point_once(tmp_path):
    # each kill lands after a random number of new points and a random delay, so
    # that it can hit the middle of a solve, of a commit, or of the pool start
    seed = random.randrange(10**6)
    rng = random.Random(seed)
    db = tmp_path / "r.sqlite"
    grid = {"v": "0.95:0.6:16", "c0": "0:1.5:3"}
    cmd = [*_vesfem(), "sweep", "--v", grid["v"], "--c0", grid["c0"], "--db", str(db),
           "--workers", "2", "--json"]
    pts, _, settings = plan("sc", "prolate", grid)
    want = {point_key("sc", "prolate", p, settings) for p in pts}
    seen = [0]
    for _ in range(2):
        # leave points for the second kill: the points are fast, and a kill can land
        # some points after its target
        target = min(seen[-1] + rng.randint(2, 14), len(want) - 24)
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 120
        while _count(db) < target and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(rng.uniform(0.0, 0.1))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        keys = [k for k, _ in _rows(db)]
        assert len(keys) == len(set(keys)) and set(keys) <= want, f"seed {seed}"
        seen.append(len(keys))
    print(f"kill test: seed {seed}, rows after each kill {seen[1:]} of {len(want)}")
    assert seen[-1] < len(want), f"seed {seed}: the sweep ended before the second kill"
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"seed {seed}: {done.stderr}"
    out = json.loads(done.stdout)
    assert out["reused"] == seen[-1] and out["reused"] + out["computed"] == len(want)
    rows = _rows(db)
    assert sorted(k for k, _ in rows) == sorted(want), f"seed {seed}"
    assert all(s == "converged" for _, s in rows)
