"""Sweep benchmark (issue "Sweeps at scale and speed"): throughput and kill/restart.

Run:  python benchmarks/bench_sweep.py [--quick]

1. Throughput (points/s) of a 200-point SC prolate sweep (v = 0.95 → 0.6 in 20 steps,
   c0 = 0 … 1.5 in 10 chains) with 1 and 2 workers on the local process pool, run
   alternately (the machine may be shared), and on a dask LocalCluster.  "wall" counts
   everything (process or cluster start included); "steady" counts from the start of
   the first point to the end of the last (from the database's timings); "points at
   once" is the sum of the points' solve times over that span (2 when both workers are
   busy all the time).  On a shared machine compare the pairs, the best-of numbers and
   the time per point: 2 workers on cores that other processes also use solve each point
   more slowly.
   Goal on 2 cores: 2 workers / 1 worker >= 1.7.
2. Kill/restart: ``vesfem sweep`` of the same 200 points killed with SIGKILL twice after
   a random number of points, then rerun: 200 records, none duplicated, integrity ok.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

GRID = {"v": "0.95:0.6:20", "c0": "0:1.5:10"}
QUICK = {"v": "0.95:0.6:10", "c0": "0:1.5:4"}


def _throughput(grid, workers: int, dask: bool, folder: Path, tag: str) -> dict:
    from vesfem.sweeps.results import load_results
    from vesfem.sweeps.runner import sweep

    db = folder / f"{tag}.sqlite"
    t0 = time.perf_counter()
    report = sweep("sc", "prolate", grid, db=db, workers=workers, dask=dask)
    wall = time.perf_counter() - t0
    df = load_results(db)
    span = float(df["finished_at"].max() - (df["finished_at"] - df["seconds"]).min())
    assert report.computed == len(df) and report.failed == 0, report
    return {"run": tag, "points": report.computed, "wall_s": wall,
            "wall_points_per_s": report.computed / wall,
            "steady_points_per_s": report.computed / span,
            "concurrency": float(df["seconds"].sum()) / span,
            "ms_per_point": 1e3 * float(df["seconds"].mean()), "energies": list(df["energy"])}


def throughput(grid, repeat: int, backends=("pool", "dask")) -> list[dict]:
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for backend in backends:
            for r in range(repeat if backend == "pool" else 1):   # alternate: 1, 2, 1, 2
                for w in (1, 2):
                    runs.append(_throughput(grid, w, backend == "dask", folder,
                                            f"{backend}{w}_{r}"))
                    _say(runs[-1])
    ref = runs[0]["energies"]
    for run in runs:
        run["same_energies"] = run.pop("energies") == ref
    return runs


def _say(run: dict) -> None:
    print(f"  {run['run']:<8} {run['points']} points  wall {run['wall_s']:6.2f} s  "
          f"{run['wall_points_per_s']:6.1f} points/s  steady "
          f"{run['steady_points_per_s']:6.1f} points/s  {run['ms_per_point']:5.1f} ms/point  "
          f"{run['concurrency']:.2f} points at once", flush=True)


def _count(db: Path) -> int:
    try:
        conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
        try:
            return conn.execute("SELECT count(*) FROM points").fetchone()[0]
        finally:
            conn.close()
    except sqlite3.Error:
        return 0


def kill_restart(grid, seed: int) -> dict:
    rng = random.Random(seed)
    exe = Path(sys.executable).with_name("vesfem")
    base = [str(exe)] if exe.exists() else [sys.executable, "-m", "vesfem.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "kill.sqlite"
        cmd = [*base, "sweep", "--v", grid["v"], "--c0", grid["c0"], "--db", str(db),
               "--workers", "2", "--json"]
        after = []
        for _ in range(2):
            target = _count(db) + rng.randint(10, 80)
            proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            while _count(db) < target and proc.poll() is None:
                time.sleep(0.02)
            time.sleep(rng.uniform(0.0, 0.3))
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            after.append(_count(db))
        done = subprocess.run(cmd, capture_output=True, text=True)
        out = json.loads(done.stdout)
        conn = sqlite3.connect(db)
        rows, distinct = conn.execute("SELECT count(*), count(DISTINCT key) FROM points").fetchone()
        integrity = conn.execute("PRAGMA integrity_check").fetchone()[0]
        converged = conn.execute("SELECT count(*) FROM points WHERE status = 'converged'"
                                 ).fetchone()[0]
        conn.close()
    return {"seed": seed, "rows_after_kills": after, "exit": done.returncode,
            "reused": out["reused"], "computed": out["computed"], "rows": rows,
            "distinct": distinct, "converged": converged, "integrity": integrity}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="40 points, one repeat")
    ap.add_argument("--repeat", type=int, default=4, help="alternating 1/2-worker pairs")
    ap.add_argument("--seed", type=int, default=None, help="seed of the kill moments")
    ap.add_argument("--backends", default="pool,dask", help="pool, dask or pool,dask")
    ap.add_argument("--no-kill", action="store_true", help="skip the kill/restart part")
    args = ap.parse_args()
    grid = QUICK if args.quick else GRID
    print(f"cores available: {len(os.sched_getaffinity(0))}, grid {grid}")
    n = 1 if args.quick else args.repeat
    backends = args.backends.split(",")
    runs = throughput(grid, n, backends)
    by = {r["run"]: r for r in runs}
    for key in ("wall_points_per_s", "steady_points_per_s"):
        for backend in backends:
            pairs = [(by[f"{backend}1_{i}"][key], by[f"{backend}2_{i}"][key])
                     for i in range(n if backend == "pool" else 1)]
            ratios = ", ".join(f"{b / a:.2f}" for a, b in pairs)
            best = max(b for _, b in pairs) / max(a for a, _ in pairs)
            print(f"2 workers / 1 worker, {backend} ({key}): pairs {ratios}; "
                  f"best-of {best:.2f}")
    print("energies identical in every run:", all(r["same_energies"] for r in runs))
    if not args.no_kill:
        seed = random.randrange(10**6) if args.seed is None else args.seed
        print("kill/restart:", json.dumps(kill_restart(grid, seed)))


if __name__ == "__main__":
    main()
