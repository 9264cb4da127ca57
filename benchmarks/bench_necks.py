"""Neck benchmark (issue 3): the σ = 1/2 kissing family down to a = 1e-5, the time of
one neck solve, and the nodes needed for a 1e-8 energy accuracy, curvature-adapted
mesh against a uniform one.

Run:  python benchmarks/bench_necks.py
"""
import time

import numpy as np
from scipy.interpolate import interp1d

from vesfem.core.model import SC_C0_UNITS
from vesfem.core.state import Ensemble, Guess
from vesfem.solver.collocation import solve
from vesfem.solver.necks import kissing_family, prepared
from vesfem.theory.kissing import kissing_law_ratio
from vesfem.theory.spheres import sphere_radii

P = 0.3
NECKS = [1e-2, 1e-3, 1e-4, 1e-5]


def family():
    t0 = time.perf_counter()
    shapes = list(kissing_family(P, sphere_radii(0.6, P), NECKS))
    return shapes, time.perf_counter() - t0


def neck_solve(shape, tol):
    a = shape.neck_radius_c0
    return solve(SC_C0_UNITS, prepared(shape.state.warm), junction="neck",
                 ensemble=Ensemble("neck", p=P, neck_radius=a), tol=tol,
                 max_nodes=100000)


def uniform_nodes(shape, reference, limit=2**13):
    """Smallest uniform mesh (doubling) whose energy is within 1e-8 of the reference."""
    w = shape.state.warm
    n = 256
    while n <= limit:
        x = np.linspace(0, 1, n)
        g = Guess(x, interp1d(w.x, w.y, kind="cubic")(x), w.lengths, w.sigma_hat, w.p, w.q)
        try:
            s = solve(SC_C0_UNITS, g, junction="neck", tol=1.0, max_nodes=n,
                      ensemble=Ensemble("neck", p=P, neck_radius=shape.neck_radius_c0),
                      hamiltonian_tol=1.0)
            if abs(s.energy - reference) / reference < 1e-8:
                return str(n)
        except Exception:
            pass
        n *= 2
    return f"> {limit}"


def main():
    shapes, total = family()
    print(f"sigma = 1/2 family at p = {P}: {len(shapes)} target necks in {total:.1f} s (all steps)")
    print(f"{'a':>8} {'sigma':>12} {'ratio (C.16)':>13} {'nodes':>6} {'solve s':>8} "
          f"{'nodes 1e-8 adapted':>19} {'nodes 1e-8 uniform':>19}")
    for s in shapes:
        a, sigma = s.neck_radius_c0, s.sigma_c0
        ratio = kissing_law_ratio(a, sigma, P)
        t0 = time.perf_counter()
        neck_solve(s, 1e-6)
        dt = time.perf_counter() - t0
        ref = neck_solve(s, 1e-8).energy
        adapted_nodes = "-"
        for tol in (1e-4, 1e-5, 1e-6, 1e-7):
            r = neck_solve(s, tol)
            if abs(r.energy - ref) / ref < 1e-8:
                adapted_nodes = str(r.nodes // 2)
                break
        print(f"{a:8.1e} {sigma:12.8f} {ratio:13.5f} {s.nodes // 2:6d} {dt:8.2f} "
              f"{adapted_nodes:>19} {uniform_nodes(s, ref):>19}")


if __name__ == "__main__":
    main()
