"""The README's picture of the explorer page: the ADE budding diagram at α = 4 over
v = 0.8, 0.85, 0.9 in ``vesfem explore``, a pear of v = 0.85 clicked, as the system
Chromium (headless, playwright) shows it.

Run:  python examples/explorer_screenshot.py [--db FILE] [--out DIR]
The database is computed first when FILE does not exist (``vesfem budding --alpha 4
--v 0.8,0.85,0.9 --db FILE --json``, about two minutes); the page is written beside
it (FILE with .html), the picture to DIR/explorer.png.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
VOLUMES, CLICKED = "0.8,0.85,0.9", "pear, v = 0.85"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--db", type=Path, default=Path("explorer.sqlite"))
    ap.add_argument("--out", type=Path, default=HERE / "figures")
    args = ap.parse_args()
    exe = shutil.which("vesfem")
    cmd = [exe] if exe else [sys.executable, "-m", "vesfem.cli"]
    if not args.db.exists():
        subprocess.run([*cmd, "budding", "--alpha", "4", "--v", VOLUMES, "--db", str(args.db),
                        "--json"], check=True, stdout=subprocess.DEVNULL)
    page = args.db.with_suffix(".html")
    subprocess.run([*cmd, "explore", str(args.db), "--output", str(page)], check=True)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True)
        tab = browser.new_page(viewport={"width": 1400, "height": 900})
        tab.goto(page.resolve().as_uri())
        tab.wait_for_function("document.body.dataset.ready === '0'")
        x, y = tab.evaluate("""(name) => {
          const gd = document.getElementById("diagram"), t = gd.data.find((d) => d.name === name);
          const k = Math.floor(0.6 * t.x.length);
          return [gd._fullLayout.xaxis2._offset + gd._fullLayout.xaxis2.l2p(t.x[k]),
                  gd._fullLayout.yaxis2._offset + gd._fullLayout.yaxis2.l2p(t.y[k])]; }""",
                            CLICKED)
        box = tab.locator("#diagram").bounding_box()
        tab.mouse.move(box["x"] + x, box["y"] + y)
        tab.wait_for_selector("#diagram .hoverlayer .hovertext")
        tab.mouse.click(box["x"] + x, box["y"] + y)
        tab.wait_for_timeout(1500)       # the revolved surface (WebGL)
        tab.mouse.move(5, 5)
        tab.screenshot(path=str(args.out / "explorer.png"), full_page=True)
        browser.close()
    print(args.out / "explorer.png")


if __name__ == "__main__":
    main()
