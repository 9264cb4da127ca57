"""The first commands a newcomer runs (issue #24, item 6): wall time, start-up included.

Run:  python benchmarks/bench_first_command.py [--rounds N] [--no-old] [--picture]

Each pear command runs by the atlas route (:mod:`vesfem.solver.atlas`, the default)
and by the old route (the ΔA pear branch followed from the SC pear on every call:
``pears(..., use_atlas=False)``), alternately, ``--rounds`` times (default 3), in fresh
processes; the prolate command runs as it is.  Each line gives the best and median wall
time; the old/new ratio is of the best times of this one run.  Both routes print the
same pears (the energies are compared).  ``--picture`` adds ``--picture`` to the main
job, as the README runs it.  Goals: every pear command < 2 s, the prolate < 0.6 s.
"""
import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

PEARS = {
    "sc v=0.8 c0=3 (README main job)": ["--model", "sc", "--v", "0.8", "--c0", "3"],
    "da v=0.85 Δa=1.25": ["--model", "da", "--v", "0.85", "--delta-a", "1.25"],
    "ade v=0.85 m0=17.04 α=4": ["--model", "ade", "--v", "0.85", "--c0", "0", "--m0",
                                "17.04", "--alpha", "4"],
}
PROLATE = ["--model", "sc", "--v", "0.8", "--c0", "0", "--branch", "prolate"]
# the command line with pears() patched to follow the branch (the route before the atlas)
OLD = ("import functools, sys; import vesfem.solver.area_difference as ad; "
       "ad.pears = functools.partial(ad.pears, use_atlas=False); "
       "from vesfem.cli import main; sys.argv[0] = 'vesfem'; main()")


def run(argv: list[str], old: bool) -> tuple[float, dict]:
    head = [sys.executable, "-c", OLD] if old else [sys.executable, "-m", "vesfem.cli"]
    t0 = time.perf_counter()
    out = subprocess.run([*head, "solve", *argv, "--json"], check=True, capture_output=True,
                         text=True)
    return time.perf_counter() - t0, json.loads(out.stdout)


def energies(summary: dict) -> list[float]:
    return [summary["energy"], *(p["energy"] for p in summary.get("other_pears", []))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--no-old", action="store_true", help="skip the old route (slow)")
    ap.add_argument("--picture", action="store_true", help="the main job with --picture")
    args = ap.parse_args()
    picture = Path(tempfile.mkdtemp()) / "budded.png"
    for name, argv in PEARS.items():
        argv = [*argv, "--branch", "pear"]
        if args.picture and name.startswith("sc"):
            argv += ["--picture", str(picture)]
        times, found = {"new": [], "old": []}, {}
        for _ in range(args.rounds):
            for route in ("new",) if args.no_old else ("new", "old"):
                wall, summary = run(argv, route == "old")
                times[route].append(wall)
                found[route] = energies(summary)
        new = min(times["new"])
        line = f"{name:34s} atlas {new:6.2f} s (median {np.median(times['new']):.2f})"
        if not args.no_old:
            old = min(times["old"])
            err = max(abs(a - b) / abs(b) for a, b in zip(found["new"], found["old"],
                                                           strict=True))
            line += (f" | followed {old:6.2f} s (median {np.median(times['old']):.2f}) | "
                     f"x{old / new:.1f} | {len(found['new'])} pear(s), energies agree to "
                     f"{err:.1e}")
        print(line, flush=True)
    walls = [run(PROLATE, False)[0] for _ in range(max(args.rounds, 5))]
    print(f"{'sc prolate v=0.8 c0=0':34s} {min(walls):6.2f} s (median {np.median(walls):.2f})")


if __name__ == "__main__":
    main()
