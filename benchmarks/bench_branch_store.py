"""Every branch once: a budding diagram from an empty results database, then again.

Run:  python benchmarks/bench_branch_store.py [--v 0.8,0.85,0.9] [--alpha 4]
Runs ``vesfem budding --alpha A --v ... --db FILE --json`` twice on a fresh database and
then once more at another α (the same ΔA branches, other m0), printing the wall time of
each, the rows of the branches table, the diagrams stored by kind (one ``budding-row``
per v and α: the second run reads every row), the file size, and whether the two runs at
the same α printed the same diagram (the same JSON text).
"""
from __future__ import annotations

import argparse
import json
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def budding(alpha: str, volumes: str, db: Path) -> tuple[float, str]:
    exe = shutil.which("vesfem")
    cmd = [exe] if exe else [sys.executable, "-m", "vesfem.cli"]
    cmd += ["budding", "--alpha", alpha, "--v", volumes, "--db", str(db), "--json"]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    json.loads(out)
    return time.perf_counter() - t0, out   # compared as text: NaN != NaN once parsed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--v", default="0.8,0.85,0.9")
    ap.add_argument("--alpha", default="4")
    ap.add_argument("--other-alpha", default="2")
    args = ap.parse_args()
    db = Path(tempfile.mkdtemp()) / "branches.sqlite"
    first_s, first = budding(args.alpha, args.v, db)
    again_s, again = budding(args.alpha, args.v, db)
    other_s, _ = budding(args.other_alpha, args.v, db)
    conn = sqlite3.connect(db)
    rows = conn.execute("SELECT kind, v, count FROM branches ORDER BY kind, v").fetchall()
    kinds = dict(conn.execute("SELECT kind, COUNT(*) FROM diagrams GROUP BY kind "
                              "ORDER BY kind").fetchall())
    conn.close()
    print(f"budding --alpha {args.alpha} --v {args.v}, empty database: {first_s:.1f} s")
    print(f"  the same again from the database:            {again_s:.1f} s "
          f"(same diagram: {first == again})")
    print(f"  --alpha {args.other_alpha} over the same volumes:        {other_s:.1f} s")
    print(f"  branches stored: {rows}; diagrams stored: {kinds}")
    print(f"  file {db} {db.stat().st_size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
