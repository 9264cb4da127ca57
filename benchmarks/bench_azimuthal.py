"""Every azimuthal number of one shape: time and accuracy (issue 21, item 7).

Run:  python benchmarks/bench_azimuthal.py

For each shape: its collocation nodes, the Hermite elements of the mode mesh, the
time of :func:`vesfem.fem.spectrum.stability_spectrum` for m = 0 … 6 (best of
``REPEAT``), the time of the existing axisymmetric ``stability_report`` (m = 0 only,
P2 FEM solve plus dense eigenproblem) measured in the same run, the largest rigid
zero mode and the lowest eigenvalue with its m.  Then the mesh convergence of the
lowest m = 2 eigenvalue of the v = 0.8 prolate (differences to the finest mesh).
Goal: every m <= 6 of a 600-node shape in under 1 s.
"""
import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from vesfem.core.model import Model  # noqa: E402
from vesfem.fem.azimuthal import azimuthal_modes  # noqa: E402
from vesfem.fem.cross_check import stability_report  # noqa: E402
from vesfem.fem.spectrum import stability_spectrum  # noqa: E402
from vesfem.solver.branches import solve_shape  # noqa: E402

REPEAT = 3
SHAPES = [
    ("SC prolate v=0.8 c0=0", Model("sc", v=0.8, c0=0.0), "prolate", {}),
    ("SC prolate v=0.8 c0=0, tol 1e-10", Model("sc", v=0.8, c0=0.0), "prolate", {"tol": 1e-10}),
    ("SC oblate v=0.8 c0=0", Model("sc", v=0.8, c0=0.0), "oblate", {}),
    ("SC stomatocyte v=0.6 c0=0", Model("sc", v=0.6, c0=0.0), "stomatocyte", {}),
    ("SC pear v=0.8 c0=3", Model("sc", v=0.8, c0=3.0), "pear", {}),
]


def best(fn, repeat=REPEAT):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    print(f"# {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print("| shape | nodes | elements | all m <= 6 (ms) | m = 0 P2 report (ms) | ratio | "
          "max abs zero mode | lowest (m, λ) |")
    print("|---|---|---|---|---|---|---|---|")
    for name, model, branch, kw in SHAPES:
        shape = solve_shape(model, branch, **kw)
        t_all, spec = best(lambda s=shape: stability_spectrum(s, 6))
        t_m0, _ = best(lambda s=shape: stability_report(s))
        zero = max(abs(x) for _, x in spec.zero_modes)
        m, lam = spec.lowest
        print(f"| {name} | {shape.nodes} | {spec.n_elements} | {t_all * 1e3:.0f} | "
              f"{t_m0 * 1e3:.0f} | {t_all / t_m0:.2f} | {zero:.1e} | ({m}, {lam:.6g}) |",
              flush=True)
    shape = solve_shape(Model("sc", v=0.8, c0=0.0), "prolate", tol=1e-10)
    ns = [32, 64, 128, 256, 512]
    lams = [azimuthal_modes(shape, 2, 1, n_elements=n).eigenvalues[0] for n in ns]
    ref = azimuthal_modes(shape, 2, 1, n_elements=2048).eigenvalues[0]
    print("\n| elements | λ_min(m = 2) | difference to 2048 elements | observed order |")
    print("|---|---|---|---|")
    err = np.abs(np.array(lams) - ref)
    for i, n in enumerate(ns):
        order = "" if i == 0 else f"{np.log2(err[i - 1] / err[i]):.2f}"
        print(f"| {n} | {lams[i]:.12g} | {err[i]:.2e} | {order} |")


if __name__ == "__main__":
    main()
