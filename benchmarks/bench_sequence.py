"""Fixed-volume phase sequences from scratch (issue "Necks all the way to the kissing
point", item 3): the time of `fixed_volume_sequence` with its Euler candidates on 1 or 2
processes, and the first-order transitions with how they were located.

Run:  python benchmarks/bench_sequence.py V WORKERS      (e.g. 2723 2)
"""
import sys
import time

from vesfem.phases.fixed_volume.sequence import fixed_volume_sequence

if __name__ == "__main__":   # the workers import this file
    volume, workers = float(sys.argv[1]), int(sys.argv[2])
    t0 = time.perf_counter()
    result = fixed_volume_sequence(volume, 0.3 if volume > 1000 else 0.35, workers=workers)
    print(f"V = {volume:g}, {workers} worker(s): {time.perf_counter() - t0:.1f} s")
    for t in result["transitions"]:
        print(f"  {t.before} -> {t.after}  Δ = {t.delta:.7f}  order {t.order}  {t.located}")
    print("failed:", result["failed"] or "none")
