"""The explorer page of a ~500-shape results database: its size, the time to write it and
the time it takes to open in a browser.

Run:  python benchmarks/bench_explorer.py [--db FILE] [--loads 3]
Without --db it first fills a fresh database with a sweep of 500 SC prolates
(``vesfem sweep --v 0.95:0.66:50 --c0 0:1.8:10``, every point a stored contour); then
``vesfem explore DB --output FILE`` (wall time, page size, the part of it that is
plotly.js) and, in the system Chromium (headless, playwright), the time from the start
of the navigation to the page until the diagram is drawn and until the first shape's
panel (the meridian and the revolved WebGL surface) is drawn, as the page marks them
(performance.mark), each in a fresh browser, ``--loads`` times.
"""
from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def vesfem(*args) -> float:
    exe = shutil.which("vesfem")
    cmd = [exe] if exe else [sys.executable, "-m", "vesfem.cli"]
    t0 = time.perf_counter()
    subprocess.run([*cmd, *map(str, args)], check=True, capture_output=True, text=True)
    return time.perf_counter() - t0


def open_times(page: Path) -> tuple[float, float]:
    """(s to the drawn diagram, s to the drawn first shape) from the start of the
    navigation, as the page marks them, in a fresh headless Chromium."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True)
        tab = browser.new_page(viewport={"width": 1400, "height": 1000})
        tab.goto(page.resolve().as_uri())
        tab.wait_for_function("performance.getEntriesByName('vesfem-shape').length > 0")
        marks = tab.evaluate("['vesfem-diagram', 'vesfem-shape'].map("
                             "(n) => performance.getEntriesByName(n)[0].startTime)")
        browser.close()
    return marks[0] / 1e3, marks[1] / 1e3


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--db", type=Path, help="an existing results database")
    ap.add_argument("--loads", type=int, default=3)
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp())
    db = args.db
    if db is None:
        db = work / "sweep.sqlite"
        built = vesfem("sweep", "--model", "sc", "--branch", "prolate", "--v", "0.95:0.66:50",
                       "--c0", "0:1.8:10", "--db", db)
        print(f"sweep of 500 prolates into {db}: {built:.1f} s")
    from plotly.offline import get_plotlyjs

    from vesfem.explorer.gather import gather

    shapes = len(gather(db)["shapes"])
    page = work / "explorer.html"
    wrote = vesfem("explore", db, "--output", page)
    size, plotly = page.stat().st_size, len(get_plotlyjs().encode())
    print(f"vesfem explore: {shapes} shapes, {wrote:.2f} s, page {size / 1e6:.2f} MB "
          f"(plotly.js {plotly / 1e6:.2f} MB, {(size - plotly) / shapes / 1e3:.1f} kB a shape)")
    times = [open_times(page) for _ in range(args.loads)]
    for name, values in (("diagram drawn", [t[0] for t in times]),
                         ("first shape drawn", [t[1] for t in times])):
        print(f"open in Chromium, {name}: median {statistics.median(values):.2f} s "
              f"(each: {', '.join(f'{x:.2f}' for x in values)})")


if __name__ == "__main__":
    main()
