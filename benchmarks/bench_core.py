"""Core solver benchmark (issue 2): cold solve, warm step, whole prolate branch.

Run:  python benchmarks/bench_core.py
Goals on a 2-core machine: cold solve < 0.3 s, warm step < 30 ms,
prolate branch v = 1 → 0.6 in steps of 0.01 < 2 s, energy accurate to 1e-8.
"""
import time

import numpy as np

from vesfem.core.model import Model
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow


def best_of(fn, repeat=5):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), float(np.median(times)), out


def main():
    model = Model("sc", v=0.8)
    t_cold, med_cold, cold = best_of(lambda: solve_shape(model, "prolate"))
    ref = solve_shape(model, "prolate", tol=1e-10)
    print(f"cold solve v=0.8 prolate: best {t_cold * 1e3:.1f} ms, median {med_cold * 1e3:.1f} ms, "
          f"{cold.nodes} nodes, |E - E_ref|/E = {abs(cold.energy - ref.energy) / ref.energy:.1e}")

    warm = cold.state.warm
    nxt = Model("sc", v=0.79)
    t_warm, med_warm, step = best_of(lambda: solve(nxt, warm, branch="prolate"), repeat=10)
    print(f"warm step 0.80 -> 0.79: best {t_warm * 1e3:.1f} ms, median {med_warm * 1e3:.1f} ms, "
          f"{step.nodes} nodes")

    def whole_branch():
        start_model = Model("sc", v=0.99)
        start = solve_shape(start_model, "prolate")
        values = np.round(np.arange(0.98, 0.6 - 1e-9, -0.01), 10)
        return [start] + list(follow(start, start_model, "v", values))

    t_branch, med_branch, shapes = best_of(whole_branch, repeat=3)
    end_ref = solve_shape(Model("sc", v=0.6), "prolate", tol=1e-10)
    err = abs(shapes[-1].energy - end_ref.energy) / end_ref.energy
    print(f"prolate branch v=0.99 -> 0.60 ({len(shapes)} shapes): best {t_branch:.2f} s, "
          f"median {med_branch:.2f} s, |E - E_ref|/E at v=0.6 = {err:.1e}")


if __name__ == "__main__":
    main()
