"""FEM cross-check and stability benchmark (issue 5).

Run:  python benchmarks/bench_fem.py [--necked]

For each shape: the collocation solve (``solve_shape``, what ``vesfem solve``
does), the FEM cross-check (``cross_check.fem_report``, ``--check-fem``) and the
stability solve (``cross_check.stability_report``, ``--stability``) of the same shape,
best of ``REPEAT`` runs each, and the ratios to the collocation time, measured
in this one run.  Then C^pear of the SC prolate branch at v = 0.9 and 0.85 by both
methods of ``vesfem.fem.stability`` (``pear_instability``, the eigenvalue crossing,
and ``locate_bifurcation_by_continuation``).  ``--necked`` adds a necked shape with
a ≈ 1.7e-3 R_A from the fixed-p neck family of ``vesfem.solver.necks``.
"""
import argparse
import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from vesfem.core.model import Model  # noqa: E402
from vesfem.fem.cross_check import fem_report, stability_report  # noqa: E402
from vesfem.fem.stability import (  # noqa: E402
    locate_bifurcation_by_continuation,
    pear_instability,
    pear_seed,
)
from vesfem.solver.branches import solve_shape  # noqa: E402

REPEAT = 3


def best(fn, repeat=REPEAT):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def row(name, solve, repeat=REPEAT):
    t_col, shape = best(solve, repeat)
    t_fem, rep = best(lambda: fem_report(shape), repeat)
    t_stab, st = best(lambda: stability_report(shape), repeat)
    neck = shape.neck_radius
    print(f"| {name} | {'—' if neck is None else f'{neck:.1e}'} | {shape.nodes} | "
          f"{rep['fem_elements']} | {t_col * 1e3:.0f} | {t_fem * 1e3:.0f} | {t_stab * 1e3:.0f} | "
          f"{t_fem / t_col:.2g} | {t_stab / t_col:.2g} | {rep['fem_energy_difference']:.1e} | "
          f"{max(abs(rep['fem_sigma_difference']), abs(rep['fem_pressure_difference'])):.1e} | "
          f"{'stable' if st['stable'] else 'saddle'} |", flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--necked", action="store_true", help="add a necked shape (a ≈ 1.7e-3 R_A)")
    args = ap.parse_args()
    print(f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cores")
    print()
    print("| shape | neck a | collocation nodes | FEM elements | collocation ms | fem_report ms "
          "| stability_report ms | fem / col | stability / col | ΔE/E | max(Δσ, Δp) | label |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    row("prolate v=0.8 c0=0", lambda: solve_shape(Model("sc", v=0.8), "prolate"))
    row("oblate v=0.6 c0=0", lambda: solve_shape(Model("sc", v=0.6), "oblate"))
    row("prolate v=0.9 c0=6.5", lambda: solve_shape(Model("sc", v=0.9, c0=6.5), "prolate"))
    row("pear v=0.9 c0=6.5", lambda: pear_seed(0.9, 6.5))
    row("stomatocyte v=0.5 c0=0", lambda: solve_shape(Model("sc", v=0.5), "stomatocyte"))
    if args.necked:
        from tests.shapes import necked_kissing_shape

        row("necked, p=0.3 family (C0 = 1), a_C0=1e-2", necked_kissing_shape, repeat=1)
    print()
    print("| C^pear, SC | eigenvalue crossing c0 | evaluations | s | pear continuation c0 "
          "| shapes | extrapolation spread | s | difference |")
    print("|---|---|---|---|---|---|---|---|---|")
    # grids bracketing the crossing; pear starts where pear_seed converges to a pear
    for v, grid, start in ((0.9, (6.5, 7.0), 6.5), (0.85, (4.5, 5.0, 5.5), 4.9)):
        t0 = time.perf_counter()
        ins = pear_instability(v, grid, xtol=1e-7)
        t_eig = time.perf_counter() - t0
        t0 = time.perf_counter()
        pear = pear_seed(v, start)
        bif = locate_bifurcation_by_continuation(pear, "c0", direction=+1.0)
        t_cont = time.perf_counter() - t0
        print(f"| v = {v} | {ins.value:.7f} | {ins.evaluations} | {t_eig:.1f} | {bif.value:.7f} "
              f"| {len(bif.shapes)} | {bif.spread:.1e} | {t_cont:.1f} | "
              f"{bif.value - ins.value:+.1e} |", flush=True)


if __name__ == "__main__":
    main()
