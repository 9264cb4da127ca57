"""Chapter-4 benchmark (issue 11): every single ΔA and ADE pear solve in the range of
Fig. 4.2 returns a shape or a one-line reason within 30 s.

Solves ``--branch pear`` through the command line's own path (:func:`vesfem.solve_shape`
under a 30 s time budget) at seeded random points: ΔA at (v, Δa) with v in
[0.72, 0.95] and Δa between 1 and the vesiculation limit (4.26), ADE at (v, m0) with
α = 4, c0 = 0 and m0 in [13, 20] (Fig. 4.2), and prints each outcome, its time, and the
largest time.

Run:  python benchmarks/bench_chapter4.py [N]   (N points of each model, default 12)
"""
import math
import random
import sys
import time
import warnings

from vesfem.core.budget import BudgetExceeded, time_budget
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.solver.branches import solve_shape
from vesfem.theory.vesiculation import limit_area_difference

BUDGET = 30.0


def points(n: int, rng: random.Random):
    for _ in range(n):
        v = rng.uniform(0.72, 0.95)
        da = 1.0 + rng.uniform(0.05, 0.999) * (limit_area_difference(v) - 1.0)
        yield Model("da", v=v, m=4 * math.pi * da)
    for _ in range(n):
        yield Model("ade", v=rng.uniform(0.72, 0.95), c0=0.0, m0=rng.uniform(13.0, 20.0),
                    alpha=4.0)


def main(n: int = 12, seed: int = 11):
    warnings.simplefilter("ignore", RuntimeWarning)
    worst = 0.0
    for model in points(n, random.Random(seed)):
        state = (f"{model.name} v={model.v:.4f} " + (f"Δa={model.m / (4 * math.pi):.5f}"
                 if model.name == "da" else f"m0={model.m0:.4f} α={model.alpha:g}"))
        t0 = time.perf_counter()
        try:
            with time_budget(BUDGET):
                shape = solve_shape(model, "pear")
            outcome = f"pear, E/8π = {shape.energy / (8 * math.pi):.6f}"
        except (ConvergenceError, BudgetExceeded) as e:
            outcome = f"no shape: {str(e).splitlines()[0][:110]}"
        dt = time.perf_counter() - t0
        worst = max(worst, dt)
        print(f"{state:<36} {dt:6.1f} s  {outcome}", flush=True)
    print(f"largest time {worst:.1f} s (budget {BUDGET:g} s)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 12)
