"""Speed of ``vesfem fit`` (issue #22, item 6): one frame and a 100-frame series.

Run:  python benchmarks/fit_speed.py [--rounds N]

Synthetic outlines (examples/fit_outline.py's kind: posed, wiggled, noised, 300 points
a frame) of a prolate (SC, c0 = 0, v = 0.83) and of a ΔA pear (v = 0.85, Δa = 1.165),
written as CSV and fitted by the command line in a fresh process (start-up, the
family's load, every branch tried on the first frame, the solve at the fitted state,
the stability against m = 0 … 6: everything a user waits for), best and median of
``--rounds`` (default 3) wall times.  Goals: one frame < 2 s, 100 frames < 60 s.
"""
import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from vesfem.core.model import Model
from vesfem.fitting.synthetic import section_of_shape, synthetic_outline
from vesfem.io.outlines import write_outlines
from vesfem.solver.area_difference import da_pear
from vesfem.solver.branches import solve_shape

GOALS = {1: 2.0, 100: 60.0}


def shapes():
    return {"prolate v=0.83": solve_shape(Model("sc", v=0.83, c0=0.0), "prolate"),
            "ΔA pear v=0.85 Δa=1.165": da_pear(Model("da", v=0.85, m=4 * math.pi * 1.165))}


def frames(shape, n: int):
    sec = section_of_shape(shape)
    return [(f"t{k:03d}", synthetic_outline(sec, centre=(20 + 0.05 * k, 18.0), radius=8.0,
                                            angle=0.6 + 0.01 * k, n_points=300, wiggle=0.004,
                                            noise=0.03, rng=k)) for k in range(n)]


def timed(path: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "vesfem.cli", "fit", str(path), "--json"],
                   check=True, capture_output=True, text=True)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        for name, shape in shapes().items():
            for n, goal in GOALS.items():
                path = write_outlines(Path(d) / f"{n}.csv", frames(shape, n))
                t = [timed(path) for _ in range(args.rounds)]
                verdict = "ok" if min(t) < goal else "over"
                print(f"{name:>24}, {n:3d} frame{'s' if n > 1 else ' '}: best {min(t):6.2f} s, "
                      f"median {np.median(t):6.2f} s (goal < {goal:g} s: {verdict})")


if __name__ == "__main__":
    main()
