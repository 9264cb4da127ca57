"""The candidates of a fixed-volume sequence in the results database (issue "Sweeps at
scale and speed", item 2): the V = 272 sequence at the CI resolution (step 0.01, 8 necks)
stored in a fresh SQLite file, then its size beside the JSON of the same samples, the
time to load the candidates and to read them into pandas, and a rerun that computes
nothing.

Run:  python benchmarks/bench_phase_store.py [DB]      (default /tmp/bench_phases.sqlite)
"""
import json
import os
import sys
import time

import numpy as np

from vesfem.phases.fixed_volume.sequence import fixed_volume_sequence
from vesfem.phases.fixed_volume.store import load_candidates, load_phase_points

if __name__ == "__main__":   # the workers import this file
    db = sys.argv[1] if len(sys.argv) > 1 else "/tmp/bench_phases.sqlite"
    if os.path.exists(db):
        os.remove(db)
    necks = [float(a) for a in np.geomspace(0.3, 1e-3, 8)]
    kw = {"step": 0.01, "necks": necks, "db": db}
    t0 = time.perf_counter()
    fixed_volume_sequence(272.0, 0.35, **kw)
    t1 = time.perf_counter()
    stored = load_candidates(db, 272.0, {"delta_max": 0.35, "step": 0.01, "necks": necks})
    t2 = time.perf_counter()
    frame = load_phase_points(db)
    t3 = time.perf_counter()
    fixed_volume_sequence(272.0, 0.35, **kw)
    t4 = time.perf_counter()
    samples = sum(map(len, stored.values()))
    as_json = json.dumps({label: [q.summary(contour=True) for q in points]
                          for label, points in stored.items()})
    print(f"sequence V = 272 from scratch: {t1 - t0:.1f} s; {len(stored)} candidates, "
          f"{samples} samples")
    print(f"database {os.path.getsize(db) / 1e6:.2f} MB (the same samples as JSON: "
          f"{len(as_json) / 1e6:.2f} MB)")
    print(f"load_candidates {1e3 * (t2 - t1):.0f} ms; load_phase_points {1e3 * (t3 - t2):.0f} ms "
          f"({len(frame)} rows, pandas import included); rerun computing nothing "
          f"{t4 - t3:.2f} s")
