"""The interactive phase-diagram explorer: one offline HTML page from a results database
(``vesfem explore DB --output explorer.html``, :func:`explore`).

* :mod:`vesfem.explorer.gather`: the drawables a database holds (diagrams, branches of
  stored shapes, the competing shapes at each state);
* :mod:`vesfem.explorer.planes`: the ΔA (v, Δa) and ADE (v, m0) plane diagrams;
* :mod:`vesfem.explorer.records`: one stored shape as the page draws it;
* :mod:`vesfem.explorer.figures`: the page's diagram figures (plotly);
* :mod:`vesfem.explorer.page`: the HTML assembly (plotly.js inline) and :func:`explore`;
* :mod:`vesfem.explorer.script`: the page's JavaScript.
"""
from vesfem.explorer.page import explore

__all__ = ["explore"]
