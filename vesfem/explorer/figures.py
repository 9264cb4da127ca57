"""The page's diagram figures: one plotly figure (data and layout as plain JSON) per
gathered diagram (:mod:`vesfem.explorer.gather`).

A gathered line (:func:`drawn_line`) is ``name``, ``x``, ``y``, ``text`` (hover) and how it is
drawn (``mode``, ``symbol``, ``dash``, ``colour``); None in ``x`` and ``y`` breaks it.
The ``lines`` become scatter traces drawn as in the PNG figures (lines with markers,
transitions and branch points as markers; black unless a line names its ``colour``, as
the regions of the ΔA/ADE planes do), hover showing the state and energy; each
branch becomes a clickable trace whose points carry ``customdata`` [branch, point],
drawn beside the lines when the diagram has its own ``panel`` for them (the budding
diagram: W/8π against m0 at each v, right of the (v, m0) plane); the ``selected``
trace rings the selected point (and ``selected-at`` its place in the lines' plot).
The shape panel's figures (the meridian section and the revolved surface) are made in
the page from the shape records (:mod:`vesfem.explorer.script`).
"""
from __future__ import annotations

from vesfem.explorer.records import number

__all__ = ["drawn_line", "verdict_text", "diagram_figure"]

_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
            "#7f7f7f", "#bcbd22", "#17becf")


def drawn_line(name: str, points, text, *, mode: str = "lines+markers",
               symbol: str = "circle", dash: str = "solid", colour: str | None = None
               ) -> dict:
    """A line through ``points`` ([x, y, ...] each, those with a None left out), ``text``
    the hover text of each."""
    kept = [(p, t) for p, t in zip(points, text, strict=True)
            if p is not None and None not in p[:2]]
    return {"name": name, "x": [number(p[0]) for p, _ in kept],
            "y": [number(p[1]) for p, _ in kept], "text": [t for _, t in kept],
            "mode": mode, "symbol": symbol, "dash": dash, "colour": colour}


def verdict_text(entry: dict, suffix: str = "") -> str:
    """The hover line of an entry's m ≥ 1 verdict ``stable_all_m{suffix}`` ("" without)."""
    stable = entry.get(f"stable_all_m{suffix}")
    return "" if stable is None else f"<br>stable to every m ≥ 1: {'yes' if stable else 'no'}"


def _line_trace(line: dict) -> dict:
    colour = line.get("colour") or "#222"
    return {"type": "scatter", "name": line["name"], "x": line["x"], "y": line["y"],
            "mode": line["mode"], "text": line["text"], "hoverinfo": "text",
            "line": {"color": colour, "width": 2.5 if line["mode"] == "lines" else 1.5,
                     "dash": line["dash"]},
            "marker": {"symbol": line["symbol"], "size": 11, "color": colour,
                       "line": {"width": 1.5, "color": colour}}}


def _branch_trace(branch: dict, index: int, axes: dict) -> dict:
    colour = _COLOURS[index % len(_COLOURS)]
    return {"type": "scatter", "name": branch["name"], "x": branch["x"], "y": branch["y"],
            "mode": "lines+markers", "text": branch["text"], "hoverinfo": "text",
            "customdata": [[index, k] for k in range(len(branch["x"]))],
            "line": {"color": colour, "width": 1}, "opacity": 0.85,
            "marker": {"size": 7, "color": colour}, **axes}


def _ring(name: str, axes: dict) -> dict:
    return {"type": "scatter", "name": name, "x": [], "y": [], "mode": "markers",
            "hoverinfo": "skip", "showlegend": False, **axes,
            "marker": {"size": 20, "color": "rgba(0,0,0,0)",
                       "line": {"width": 3, "color": "#e6007e"}}}


def _axis(label: str, **extra) -> dict:
    return {"title": {"text": label}, "zeroline": False, **extra}


def diagram_figure(diagram: dict) -> dict:
    """The plotly figure of one diagram: its lines, its branches, the selection rings."""
    panel = diagram.get("panel")
    axes = {"xaxis": "x2", "yaxis": "y2"} if panel else {}
    data = [_line_trace(line) for line in diagram["lines"]]
    data += [_branch_trace(b, i, axes) for i, b in enumerate(diagram["branches"])]
    data.append(_ring("selected", axes))
    layout = {"title": {"text": diagram["title"], "font": {"size": 15}},
              "xaxis": _axis(diagram["x_label"]), "yaxis": _axis(diagram["y_label"]),
              "hovermode": "closest", "margin": {"l": 60, "r": 10, "t": 40, "b": 50},
              "legend": {"font": {"size": 10}}, "uirevision": diagram["id"]}
    if panel:
        data.append(_ring("selected-at", {}))
        layout["xaxis"]["domain"] = [0.0, 0.42]
        layout["xaxis2"] = _axis(panel["x_label"], domain=[0.55, 1.0], anchor="y2")
        layout["yaxis2"] = _axis(panel["y_label"], anchor="x2")
        layout["legend"].update(orientation="h", y=-0.18)
        layout["annotations"] = [{"text": panel["title"], "showarrow": False, "x": 0.775,
                                  "xref": "paper", "y": 1.0, "yref": "paper",
                                  "xanchor": "center", "yanchor": "bottom",
                                  "font": {"size": 12}}]
    return {"data": data, "layout": layout}
