"""Speed of ``vesfem fit`` (issue #22, item 6): one frame and a 100-frame series.

Run:  python benchmarks/fit_speed.py [--rounds N]

Synthetic outlines (examples/fit_outline.py's kind: posed, wiggled, noised, 300 points
a frame) of a prolate (SC, c0 = 0, v = 0.83) and of a ΔA pear (v = 0.85, Δa = 1.165),
written as CSV and fitted by the command line in a fresh process (start-up, the
family's load, every branch tried on the first frame, the solve at the fitted state,
the stability against m = 0 … 6: everything a user waits for), best and median of
``--rounds`` (default 3) wall times, with the process's CPU time (user + system: less
sensitive to a busy machine) and the fit alone in this process (``fit_outlines`` on the
read frames, imports and the family's load done).  Goals: one frame < 2 s, 100 frames
< 60 s.
"""
import argparse
import math
import resource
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


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(path: Path) -> tuple[float, float]:
    """(wall, CPU) seconds of ``vesfem fit PATH --json`` in a fresh process."""
    t0, c0 = time.perf_counter(), _children_cpu()
    p = subprocess.run([sys.executable, "-m", "vesfem.cli", "fit", str(path), "--json"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"vesfem fit {path} failed ({p.returncode}): {p.stderr.strip()}")
    return time.perf_counter() - t0, _children_cpu() - c0


def in_process(path: Path) -> float:
    from vesfem.fitting.ensemble import fit_outlines
    from vesfem.io.outlines import read_outlines

    frames = read_outlines(path)
    t0 = time.perf_counter()
    fit_outlines(frames)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        for name, shape in shapes().items():
            for n, goal in GOALS.items():
                path = write_outlines(Path(d) / f"{n}.csv", frames(shape, n))
                wall, cpu = np.array([timed(path) for _ in range(args.rounds)]).T
                fit = min(in_process(path) for _ in range(args.rounds))
                verdict = "ok" if wall.min() < goal else "over"
                print(f"{name:>24}, {n:3d} frame{'s' if n > 1 else ' '}: wall best "
                      f"{wall.min():6.2f} s, median {np.median(wall):6.2f} s (goal < {goal:g} s: "
                      f"{verdict}); CPU {cpu.min():6.2f} s; the fit alone {fit:6.2f} s")


if __name__ == "__main__":
    main()
