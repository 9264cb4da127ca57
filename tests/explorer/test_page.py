"""The explorer page (vesfem.explorer.page, figures): one self-contained HTML file whose
embedded data is what the database gave, within the size the issue allows (500 shapes
under 20 MB), and the outputs it refuses."""
from __future__ import annotations

import json
import re

import pytest
from plotly.offline import get_plotlyjs

import vesfem
from vesfem.core.errors import ParameterError
from vesfem.explorer.figures import diagram_figure
from vesfem.explorer.gather import gather
from vesfem.explorer.page import page_html

#: The issue's limit: a page of 500 stored shapes stays under 20 MB.
LIMIT_500 = 20e6


@pytest.fixture(scope="module")
def text(explorer_page):
    return explorer_page.read_text(encoding="utf-8")


def _data(text: str) -> dict:
    found = re.search(r'<script id="vesfem-data" type="application/json">(.*?)</script>', text,
                      re.S)
    assert found
    return json.loads(found.group(1))


def test_the_page_needs_no_network(text):
    assert get_plotlyjs() in text                                   # plotly.js inline
    assert not re.search(r"<script[^>]*\bsrc=", text)
    assert not re.search(r"<link[^>]*\bhref=", text)


def test_the_page_carries_the_gathered_data_and_figures(text, explorer_db):
    data, gathered = _data(text), gather(explorer_db)
    assert data["diagrams"] == gathered["diagrams"] and data["shapes"] == gathered["shapes"]
    assert data["figures"] == [diagram_figure(d) for d in gathered["diagrams"]]
    budding = next(f for f, d in zip(data["figures"], data["diagrams"], strict=True)
                   if d["kind"] == "budding")
    clickable = [t for t in budding["data"] if "customdata" in t]
    assert [t["xaxis"] for t in clickable] == ["x2", "x2"]           # W(m0) beside (v, m0)
    assert [t["name"] for t in budding["data"][-2:]] == ["selected", "selected-at"]


def test_500_shapes_stay_under_the_size_limit(text):
    shapes = len(_data(text)["shapes"])
    per_shape = (len(text.encode()) - len(get_plotlyjs().encode())) / shapes
    assert len(get_plotlyjs().encode()) + 500 * per_shape < LIMIT_500


def test_text_cannot_end_the_data_script(explorer_db):
    data = gather(explorer_db)
    data["shapes"][0]["note"] = "</script><script>alert(1)</script>"
    text = page_html(data)
    assert text.count("</script>") == 3 and _data(text)["shapes"][0]["note"] == \
        "</script><script>alert(1)</script>"


def test_bad_outputs_are_refused(explorer_db, tmp_path):
    with pytest.raises(ParameterError, match="output must end in .html"):
        vesfem.explore(explorer_db, tmp_path / "page.png")
    (tmp_path / "dir.html").mkdir()
    with pytest.raises(ParameterError, match="is a directory"):
        vesfem.explore(explorer_db, tmp_path / "dir.html")
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(ParameterError, match="cannot be written"):
        vesfem.explore(explorer_db, blocker / "page.html")
