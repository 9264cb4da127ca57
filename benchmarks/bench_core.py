"""Core solver benchmark: cold solve, warm step, whole prolate branch, CLI start to end.

Run:  python benchmarks/bench_core.py [--no-cli]
Goals on a 2-core machine (issue "Sweeps at scale and speed"): cold solve < 0.3 s,
warm step < 15 ms, prolate branch v = 0.99 → 0.6 in steps of 0.01 < 1 s,
`vesfem solve --model sc --v 0.8 --c0 0 --branch prolate --json` < 1 s wall,
energy accurate to 1e-8.  Each line gives the best and median wall time and, in
brackets, the best CPU time of the process (less sensitive to a shared machine).
"""
import shutil
import subprocess
import sys
import time

import numpy as np

from vesfem.core.model import Model
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow

CLI = ["solve", "--model", "sc", "--v", "0.8", "--c0", "0", "--branch", "prolate", "--json"]


def best_of(fn, repeat=5):
    walls, cpus, out = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return min(walls), float(np.median(walls)), min(cpus), out


def cli_wall(repeat=3):
    """Wall time of the command line, start-up included (best, median)."""
    exe = shutil.which("vesfem")
    cmd = [exe, *CLI] if exe else [sys.executable, "-m", "vesfem.cli", *CLI]
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        walls.append(time.perf_counter() - t0)
    return min(walls), float(np.median(walls))


def main():
    model = Model("sc", v=0.8)
    t_cold, med_cold, cpu_cold, cold = best_of(lambda: solve_shape(model, "prolate"))
    ref = solve_shape(model, "prolate", tol=1e-10)
    print(f"cold solve v=0.8 prolate: best {t_cold * 1e3:.1f} ms, median {med_cold * 1e3:.1f} ms "
          f"[cpu {cpu_cold * 1e3:.1f} ms], {cold.nodes} nodes, "
          f"|E - E_ref|/E = {abs(cold.energy - ref.energy) / ref.energy:.1e}")

    warm = cold.state.warm
    nxt = Model("sc", v=0.79)
    t_warm, med_warm, cpu_warm, step = best_of(lambda: solve(nxt, warm, branch="prolate"),
                                               repeat=10)
    print(f"warm step 0.80 -> 0.79: best {t_warm * 1e3:.1f} ms, median {med_warm * 1e3:.1f} ms "
          f"[cpu {cpu_warm * 1e3:.1f} ms], {step.nodes} nodes")

    def whole_branch():
        start_model = Model("sc", v=0.99)
        start = solve_shape(start_model, "prolate")
        values = np.round(np.arange(0.98, 0.6 - 1e-9, -0.01), 10)
        return [start] + list(follow(start, start_model, "v", values))

    t_branch, med_branch, cpu_branch, shapes = best_of(whole_branch, repeat=3)
    end_ref = solve_shape(Model("sc", v=0.6), "prolate", tol=1e-10)
    err = abs(shapes[-1].energy - end_ref.energy) / end_ref.energy
    print(f"prolate branch v=0.99 -> 0.60 ({len(shapes)} shapes): best {t_branch:.2f} s, "
          f"median {med_branch:.2f} s [cpu {cpu_branch:.2f} s], "
          f"|E - E_ref|/E at v=0.6 = {err:.1e}")

    if "--no-cli" not in sys.argv:
        best, med = cli_wall()
        print(f"vesfem {' '.join(CLI)}: best {best:.2f} s, median {med:.2f} s wall")


if __name__ == "__main__":
    main()
