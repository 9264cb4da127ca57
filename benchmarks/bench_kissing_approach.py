"""Necked shapes at fixed (A, V) approaching the S+s kissing point (issue "Necks all the
way to the kissing point", item 2): for V = 272 and 2723, each Δ_L − Δ solved on its
own from the matched asymptotics of Appendix C
(:func:`vesfem.phases.fixed_volume.necked.necked_near_kissing`).

Prints per state: the neck radius, σ − ½, the (C.16) law ratio, K = (1 − ratio) ln(1/a),
E_N − E_S+s at the same (A, V), the collocation nodes, the number of solves (the first
from the catenoid guess, the walk in from a wider neck where that start fails, then the
secant steps in ln a) and the wall time.

Run:  python benchmarks/bench_kissing_approach.py [--gaps 1e-3,3e-4,1e-4,3e-5,1e-5]
      python benchmarks/bench_kissing_approach.py --gaps 1e-3,1e-4,1e-5,3e-6,1e-6
"""
import argparse
import time

import numpy as np

import vesfem.phases.fixed_volume.necked as necked
from vesfem.phases.fixed_volume.candidates import kissing_point
from vesfem.theory.kissing import kissing_law_ratio
from vesfem.theory.multiplets import multiplet_energies


def counting_solves():
    """Wrap the solver that necked_near_kissing calls to count its solves."""
    calls = [0]
    solve = necked.solve

    def counted(*args, **kwargs):
        calls[0] += 1
        return solve(*args, **kwargs)

    necked.solve = counted
    return calls


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--volumes", default="272,2723")
    parser.add_argument("--gaps", default="1e-3,3e-4,1e-4,3e-5,1e-5")
    args = parser.parse_args()
    calls = counting_solves()
    print("| V | Δ_L − Δ | neck a | σ − ½ | ratio (C.16) | K | E_N − E_S+s | nodes | solves "
          "| time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for volume in (float(v) for v in args.volumes.split(",")):
        kiss = kissing_point(volume, 1)
        for gap in (float(g) for g in args.gaps.split(",")):
            calls[0] = 0
            t0 = time.perf_counter()
            q = necked.necked_near_kissing(volume, kiss.excess_area - gap)
            seconds = time.perf_counter() - t0
            a = q.neck_radius
            ratio = kissing_law_ratio(a, q.sigma, q.pressure)
            gap_energy = q.energy - float(multiplet_energies(volume, q.excess_area, 1))
            print(f"| {volume:g} | {kiss.excess_area - q.excess_area:.3e} | {a:.4e} "
                  f"| {q.sigma - 0.5:.4e} | {ratio:.5f} | {(1 - ratio) * np.log(1 / a):.4f} "
                  f"| {gap_energy:.3e} | {q.shape.nodes} | {calls[0]} | {seconds:.2f} |")


if __name__ == "__main__":
    main()
