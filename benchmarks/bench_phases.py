"""Phase-sequence benchmark (issue 4): the whole V = 272 sequence up to Δ = 0.35.

Times each candidate phase of :func:`vesfem.phases.fixed_volume.sequence.fixed_volume_sequence` (no
results database, computed from scratch) at the default and at the small (CI)
resolution, and prints the transitions of both, so the effect of the
resolution on the transition points is seen in the same run.

Run:  python benchmarks/bench_phases.py
"""
import time
import warnings

import numpy as np

from vesfem.phases.fixed_volume.sequence import fixed_volume_sequence

VOLUME, DELTA_MAX = 272.0, 0.35
RESOLUTIONS = {"default": {}, "small (CI)": {"step": 0.01, "necks": np.geomspace(0.3, 1e-3, 8)}}


def run(settings):
    times, last = {}, [time.perf_counter()]

    def progress(label, points):
        now = time.perf_counter()
        times[label] = (now - last[0], len(points))
        last[0] = now

    t0 = time.perf_counter()
    result = fixed_volume_sequence(VOLUME, DELTA_MAX, progress=progress, **settings)
    return result, times, time.perf_counter() - t0


def main():
    warnings.simplefilter("ignore", RuntimeWarning)
    for name, settings in RESOLUTIONS.items():
        result, times, total = run(settings)
        print(f"\n{name} resolution: whole sequence in {total:.1f} s")
        print("| candidate | samples | time (s) |\n|---|---|---|")
        for label, (dt, n) in times.items():
            print(f"| {label} | {n} | {dt:.1f} |")
        print("\n| Δ | from | to | order | neck radius |\n|---|---|---|---|---|")
        for t in result["transitions"]:
            neck = t.neck_after if t.neck_after else t.neck_before
            print(f"| {t.delta:.6f} | {t.before} | {t.after} | {t.order} | "
                  f"{'' if not neck else f'{neck:.4f}'} |")
        if result["failed"]:
            print("failed:", result["failed"])


if __name__ == "__main__":
    main()
