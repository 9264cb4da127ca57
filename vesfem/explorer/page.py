"""The explorer page: one self-contained HTML file from a results database.

:func:`explore` gathers the drawables (:mod:`vesfem.explorer.gather`), makes one figure
per diagram (:mod:`vesfem.explorer.figures`) and writes plotly.js (embedded inline, so
the page needs no network), the data as JSON and the page's script
(:mod:`vesfem.explorer.script`) into one file.
"""
from __future__ import annotations

import html
import json
import webbrowser
from pathlib import Path

from vesfem.core.errors import ParameterError

__all__ = ["explore", "page_html"]

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 0.6em 1em; color: #222; }
header { display: flex; gap: 1.5em; align-items: baseline; flex-wrap: wrap; }
h1 { font-size: 1.25em; margin: 0.2em 0; }
#layout { display: grid; grid-template-columns: minmax(420px, 1.25fr) minmax(380px, 1fr);
          gap: 1em; }
#diagram { height: 520px; }
#controls { margin: 0.4em 0; display: flex; gap: 0.8em; align-items: center; flex-wrap: wrap; }
#slider { width: 320px; }
#plots { display: grid; grid-template-columns: 1fr 1fr; gap: 0.5em; }
#meridian, #surface { height: 330px; }
table { border-collapse: collapse; font-size: 0.85em; }
th { text-align: left; font-weight: normal; color: #555; padding-right: 1em; }
code { background: #f3f3f3; padding: 0.15em 0.3em; font-size: 0.85em; word-break: break-all; }
#competitors { display: flex; gap: 0.6em; flex-wrap: wrap; }
.card { border: 1px solid #ccc; border-radius: 4px; padding: 0.2em; cursor: pointer; }
.card.chosen { border-color: #e6007e; }
.small-plot { width: 190px; height: 170px; }
.caption { font-size: 0.75em; max-width: 190px; }
.note { color: #666; font-size: 0.8em; }
"""

_BODY = """
<header><h1>vesfem explorer</h1><span class="note">{source}: {counts}</span></header>
<div><label>diagram <select id="diagram-select"></select></label>
<div class="note">computed by <code id="diagram-command"></code></div></div>
<div id="layout">
 <div>
  <div id="diagram"></div>
  <div id="controls"><label>branch <select id="branch-select"></select></label>
   <input type="range" id="slider" min="0" max="0" value="0" step="1">
   <span id="slider-label" class="note"></span></div>
  <h3 id="competitors-title" style="font-size:1em"></h3>
  <div id="competitors"></div>
 </div>
 <div id="shape-panel">
  <div><b id="shape-branch"></b></div>
  <div>energy <span id="shape-energy-name"></span> = <b id="shape-energy"></b></div>
  <div id="plots"><div id="meridian"></div><div id="surface"></div></div>
  <table id="shape-numbers"></table>
  <div><b>stability against cos mφ:</b> <span id="shape-stability"></span></div>
  <div>reproduce: <code id="shape-command"></code></div>
  <div id="shape-note" class="note"></div>
 </div>
</div>
"""


def _inline_json(obj) -> str:
    """JSON that cannot end its ``<script>`` element."""
    return json.dumps(obj, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")


def page_html(data: dict) -> str:
    """The whole page for gathered ``data`` (``db``, ``diagrams``, ``shapes``)."""
    from plotly.offline import get_plotlyjs

    from vesfem.explorer.figures import diagram_figure
    from vesfem.explorer.script import SCRIPT

    page = dict(data, figures=[diagram_figure(d) for d in data["diagrams"]])
    counts = (f"{len(data['diagrams'])} diagrams, {len(data['shapes'])} stored shapes; "
              "click a point for its shape")
    body = _BODY.format(source=html.escape(Path(data["db"]).name), counts=counts)
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>vesfem explorer: {html.escape(Path(data['db']).name)}</title>"
            f"<style>{_STYLE}</style>"
            f"<script>{get_plotlyjs()}</script></head><body>{body}"
            f"<script id=\"vesfem-data\" type=\"application/json\">{_inline_json(page)}</script>"
            f"<script>{SCRIPT}</script></body></html>\n")


def explore(db, path, *, open_browser: bool = False) -> Path:
    """Write the explorer page of the results database ``db`` to ``path`` (.html) and
    return it; with ``open_browser`` also open it in a browser where one exists.
    ParameterError for a file that is not a results database, a database with nothing
    drawable, or an output that is not an .html file or cannot be written.

    >>> vesfem.explore("results.sqlite", "explorer.html")  # doctest: +SKIP
    """
    from vesfem.explorer.gather import gather

    path = Path(path)
    if path.suffix.lower() not in (".html", ".htm"):
        raise ParameterError(f"output must end in .html or .htm, got {str(path)!r}")
    if path.is_dir():
        raise ParameterError(f"output {str(path)!r} is a directory")
    text = page_html(gather(db))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    except OSError as e:
        raise ParameterError(f"output {str(path)!r} cannot be written ({e.strerror or e})") \
            from None
    if open_browser:
        webbrowser.open(path.resolve().as_uri())
    return path
