"""Every azimuthal number of one shape: time and accuracy (issue 21, item 7).

Run:  python benchmarks/bench_azimuthal.py

For each shape: its collocation nodes, the Hermite elements of the mode mesh, the
time of :func:`vesfem.fem.spectrum.stability_spectrum` for m = 0 … 6 (best of
``REPEAT``), the time of the existing axisymmetric ``stability_report`` (m = 0 only,
P2 FEM solve plus dense eigenproblem) measured in the same run, the largest rigid
zero mode and the lowest eigenvalue with its m.  Then the mesh convergence of the
lowest m = 2 eigenvalue of the v = 0.8 prolate (differences to the finest mesh).
Goal: every m <= 6 of a 600-node shape in under 1 s.

Scan a branch (issue 24):  python benchmarks/bench_azimuthal.py --compare REV [REPEAT]

:func:`vesfem.fem.onsets.scan_branch` (m = 1 … 6, no refinement) of a symmetric SC
branch in c0 (v = 0.85, c0 = 0 … 1.6, step 0.1, 17 shapes: a budding diagram's
symmetric branch), the same pickled shapes scanned by this checkout and by REV (a git
worktree), each in its own subprocess, alternately, best of REPEAT (default 3), wall
and CPU time, and the largest difference of the eigenvalues relative to max(1, |λ|).
"""
import json
import os
import pickle
import platform
import subprocess
import sys
import tempfile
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


SCAN = """
import json, pickle, sys, time, warnings
warnings.simplefilter("ignore")
from vesfem.fem.onsets import scan_branch
shapes = pickle.load(open(sys.argv[1], "rb"))
t, c = time.perf_counter(), time.process_time()
scan = scan_branch(shapes, "c0", refine=False)
t, c = time.perf_counter() - t, time.process_time() - c
print(json.dumps({"wall": t, "cpu": c, "lowest": [list(scan.lowest(m)) for m in range(1, 7)]}))
"""


def branch_shapes():
    from vesfem.solver.continuation import follow

    model = Model("sc", v=0.85, c0=0.0)
    start = solve_shape(model, "prolate")
    c0s = [round(0.1 * i, 3) for i in range(1, 17)]
    return [start, *follow(start, model, "c0", c0s, on_failure="raise")]


def scan_in(root: str, path: str) -> dict:
    env = dict(os.environ, PYTHONPATH=root)
    out = subprocess.run([sys.executable, "-c", SCAN, path], cwd=root, env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def compare(rev: str, repeat: int):
    here = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
    with tempfile.TemporaryDirectory() as tmp:
        old = os.path.join(tmp, "old")
        subprocess.run(["git", "worktree", "add", "--detach", old, rev], cwd=here, check=True,
                       capture_output=True)
        try:
            path = os.path.join(tmp, "branch.pkl")
            with open(path, "wb") as fh:
                pickle.dump(branch_shapes(), fh)
            runs = {"old": [], "new": []}
            for _ in range(repeat):
                runs["old"].append(scan_in(old, path))
                runs["new"].append(scan_in(here, path))
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", old], cwd=here,
                           check=False, capture_output=True)
    a, b = (np.array(runs[k][0]["lowest"]) for k in ("old", "new"))
    diff = float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(a))))
    print(f"# scan_branch, 17 shapes x m = 1 … 6, best of {repeat}, {rev} vs this checkout")
    print("| code | wall (s) | CPU (s) |\n|---|---|---|")
    for k in ("old", "new"):
        print(f"| {k} | {min(r['wall'] for r in runs[k]):.2f} | "
              f"{min(r['cpu'] for r in runs[k]):.2f} |")
    w = min(r["wall"] for r in runs["old"]) / min(r["wall"] for r in runs["new"])
    c = min(r["cpu"] for r in runs["old"]) / min(r["cpu"] for r in runs["new"])
    print(f"ratio old/new: wall {w:.2f}, CPU {c:.2f}; largest eigenvalue difference "
          f"{diff:.1e} (relative to max(1, |λ|))")


if __name__ == "__main__":
    if "--compare" in sys.argv:
        i = sys.argv.index("--compare")
        rest = sys.argv[i + 2:]
        compare(sys.argv[i + 1], int(rest[0]) if rest else REPEAT)
    else:
        main()
