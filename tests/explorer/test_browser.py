"""The explorer page in a real browser: the system Chromium, headless, driven by
playwright (nothing downloads a browser).  The page loads without console errors; a
mouse click on a point of the budding diagram shows that point's energy, W of the stored
shape as an ADE shape (4.14), computed here from the database; the slider steps to the
next shape of the branch; every diagram draws with its first shape; a screenshot of the
page is not blank."""
from __future__ import annotations

import math
import sqlite3
from pathlib import Path

import pytest

from tests.cli.helpers import assert_not_blank
from tests.explorer.conftest import ALPHA, V
from vesfem.io.shape_codec import decode_shapes
from vesfem.phases.budding.point import EnergyBranch

CHROMIUM = Path("/usr/bin/chromium")

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not CHROMIUM.exists(), reason="no system Chromium")]


@pytest.fixture(scope="module")
def page(explorer_page):
    sync = pytest.importorskip("playwright.sync_api")
    with sync.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), headless=True)
        tab = browser.new_page(viewport={"width": 1400, "height": 1000})
        tab.errors = []
        tab.on("console", lambda m: tab.errors.append(m.text) if m.type == "error" else None)
        tab.on("pageerror", lambda e: tab.errors.append(str(e)))
        tab.goto(explorer_page.resolve().as_uri())
        tab.wait_for_function("document.body.dataset.ready === '0'")
        yield tab
        browser.close()


def _pear_energies(db) -> list[float]:
    """W (κ) of the stored pear shapes at v = 0.82 as ADE shapes at α = 20, c0 = 0."""
    with sqlite3.connect(db) as conn:
        blob, = conn.execute("SELECT shapes FROM branches WHERE kind = 'pear' AND v = ? "
                             "ORDER BY finished_at DESC LIMIT 1", (V,)).fetchone()
    return list(EnergyBranch.of(V, "pear", decode_shapes(blob)).mapped(ALPHA, 0.0)[1])


def _pixels(page) -> dict[str, list[tuple[float, float]]]:
    """Where the points of each clickable trace of the diagram are on the screen."""
    box = page.locator("#diagram").bounding_box()
    found = page.evaluate("""() => {
      const gd = document.getElementById("diagram"), out = {};
      for (const t of gd.data.filter((d) => d.customdata)) {
        const xa = gd._fullLayout[(t.xaxis || "x").replace("x", "xaxis")];
        const ya = gd._fullLayout[(t.yaxis || "y").replace("y", "yaxis")];
        out[t.name] = t.x.map((x, k) => [xa._offset + xa.l2p(x), ya._offset + ya.l2p(t.y[k])]);
      }
      return out; }""")
    return {name: [(box["x"] + x, box["y"] + y) for x, y in points]
            for name, points in found.items()}


def _clear_point(pixels: dict, name: str, candidates) -> int:
    """The point among ``candidates`` of trace ``name`` farthest on the screen from every
    other point."""
    others = [q for n, points in pixels.items() for k, q in enumerate(points)]

    def room(k):
        x, y = pixels[name][k]
        return min(math.hypot(x - a, y - b) for a, b in others if (a, b) != (x, y))

    return max(candidates, key=room)


def _shown_energy(page) -> float:
    return float(page.locator("#shape-energy").get_attribute("data-value"))


def test_the_page_loads_without_console_errors(page):
    assert page.evaluate("DATA.diagrams[0].kind") == "budding"
    assert page.locator("#diagram .scatterlayer .trace").count() > 0
    assert page.errors == []


def test_a_click_on_a_budding_point_shows_its_energy(page, explorer_db):
    energies = _pear_energies(explorer_db)
    pixels = _pixels(page)
    name = f"pear, v = {V:g}"
    # a point where another stored branch competes (the prolate branch spans its m0; which
    # of the pear's points it spans depends on which stored prolate row the run shares)
    competing = page.evaluate("DATA.diagrams[0].branches[0].competitors.map((c) => c.length)")
    k = _clear_point(pixels, name, [i for i, c in enumerate(competing) if c > 0 and i > 0])
    assert len(pixels[name]) == len(energies) and k > 0
    x, y = pixels[name][k]
    page.mouse.move(x, y)                        # plotly clicks the point it hovers
    page.wait_for_selector("#diagram .hoverlayer .hovertext")
    page.mouse.click(x, y)
    page.wait_for_function(f"window.vesfemExplorer.state.p === {k}")
    assert page.evaluate("window.vesfemExplorer.state.b") == 0
    assert _shown_energy(page) == pytest.approx(energies[k], rel=1e-9)
    assert page.locator("#shape-branch").inner_text() == f"pear, v = {V:g}"
    assert page.locator("#shape-command").inner_text().startswith("vesfem solve --model ade")
    assert page.locator("#competitors .card").count() == 1 + competing[k] >= 2
    assert page.errors == []


def test_the_slider_steps_along_the_branch(page, explorer_db):
    energies = _pear_energies(explorer_db)
    start = page.evaluate("window.vesfemExplorer.state.p")
    page.locator("#slider").focus()
    page.keyboard.press("ArrowLeft")
    page.wait_for_function(f"window.vesfemExplorer.state.p === {start - 1}")
    assert _shown_energy(page) == pytest.approx(energies[start - 1], rel=1e-9)
    assert not math.isclose(energies[start - 1], energies[start], rel_tol=1e-9)
    assert page.locator("#slider-label").inner_text().startswith(
        f"point {start} of {len(energies)}")
    assert page.errors == []


def test_every_diagram_draws_with_its_first_shape(page):
    kinds = page.evaluate("DATA.diagrams.map((d) => d.kind)")
    shaped = page.evaluate("DATA.diagrams.map((d) => d.branches.length > 0)")
    for d in [*range(1, len(kinds)), 0]:
        page.select_option("#diagram-select", str(d))
        if not shaped[d]:   # the sections and the (v, c0) diagram store no shapes
            page.wait_for_function(f"document.body.dataset.ready === '{d}'")
            assert page.locator("#shape-panel").is_hidden()
            continue
        page.wait_for_function(f"document.body.dataset.ready === '{d}' && "
                               "window.vesfemExplorer.state.p === 0")
        first = page.evaluate("DATA.shapes[DATA.diagrams[window.vesfemExplorer.state.d]"
                              ".branches[0].shapes[0]].energy")
        page.wait_for_function(f"Number(document.getElementById('shape-energy')"
                               f".dataset.value) === {first!r}")
    assert sorted(kinds) == ["budding", "plane", "section", "section", "sequence", "sweep"]
    assert page.errors == []


def test_a_screenshot_is_not_blank(page, tmp_path):
    page.wait_for_timeout(300)       # the revolved surface is drawn by WebGL
    path = tmp_path / "explorer.png"
    page.screenshot(path=str(path), full_page=True)
    assert_not_blank(path)
    surface = tmp_path / "surface.png"
    page.locator("#surface").screenshot(path=str(surface))
    assert_not_blank(surface)
