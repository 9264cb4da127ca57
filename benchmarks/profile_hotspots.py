"""Where the time goes: cProfile of the solver's typical work, top functions by own time.

Run:  python benchmarks/profile_hotspots.py [--top N] [CASE ...]
Cases: ``warm`` (20 warm continuation steps of the SC prolate, v = 0.80 → 0.79),
``cold`` (10 cold prolate solves at v = 0.8), ``pear`` (the ΔA pear energy branch at
v = 0.85, ds = 0.1), ``tests`` (tests/phases/budding/test_point.py in this process).  Each case
prints its wall time and the top functions by own time (tottime) with their cumulative
time, which is what BENCHMARKS.md ("Where the time goes") quotes.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time


def warm():
    from vesfem.core.model import Model
    from vesfem.solver.branches import solve_shape
    from vesfem.solver.collocation import solve

    start = solve_shape(Model("sc", v=0.8), "prolate").state.warm
    nxt = Model("sc", v=0.79)
    return lambda: [solve(nxt, start, branch="prolate") for _ in range(20)]


def cold():
    from vesfem.core.model import Model
    from vesfem.solver.branches import solve_shape

    solve_shape(Model("sc", v=0.8), "prolate")   # imports and first-call set-up
    return lambda: [solve_shape(Model("sc", v=0.8), "prolate") for _ in range(10)]


def pear():
    import vesfem.fem.stability  # noqa: F401  (imports outside the profile)
    from vesfem.phases.budding.point import pear_energy_branch

    return lambda: pear_energy_branch(0.85)


def tests():
    import pytest

    return lambda: pytest.main(["-q", "-p", "no:xdist", "-p", "no:cacheprovider",
                                "tests/phases/budding/test_point.py"])


CASES = {"warm": warm, "cold": cold, "pear": pear, "tests": tests}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="*", default=list(CASES), help=", ".join(CASES))
    ap.add_argument("--top", type=int, default=12)
    args = ap.parse_args()
    unknown = set(args.cases) - set(CASES)
    if unknown:
        ap.error(f"unknown case(s) {', '.join(sorted(unknown))}; choose from {', '.join(CASES)}")
    for name in args.cases:
        work = CASES[name]()
        profile = cProfile.Profile()
        t0 = time.perf_counter()
        profile.runcall(work)
        wall = time.perf_counter() - t0
        out = io.StringIO()
        pstats.Stats(profile, stream=out).strip_dirs().sort_stats("tottime").print_stats(
            args.top)
        body = out.getvalue()
        table = body[body.index("ncalls"):] if "ncalls" in body else body
        print(f"## {name}: {wall:.2f} s under cProfile\n{table}")


if __name__ == "__main__":
    main()
