"""``vesfem explore``: the interactive explorer page of a results database (one offline
HTML file, :mod:`vesfem.explorer`)."""
from __future__ import annotations

from pathlib import Path

import typer

from vesfem.cli.common import epilog
from vesfem.cli.guard import exit_status, guarded

__all__ = ["register", "explore_command"]

BUDGET = 300.0   # default --max-seconds

EXPLORE_EPILOG = """Examples:

vesfem explore results.sqlite --output explorer.html

vesfem explore phases.sqlite --output phases.html --open

One self-contained HTML file (plotly.js embedded: it opens offline, e-mail it or put it on
a web page) with every diagram the results database holds: the budding diagrams (vesfem
budding --db), fixed-c0 sections (vesfem phases --c0 --db), fixed-volume sequences
(vesfem phases --volume --db), the stored energy branches and the sweeps (vesfem sweep).
Click a point for its shape (meridian section and rotatable 3D surface coloured by the
mean curvature H, its energy, multipliers, Δa, neck radius, stability where computed and
the vesfem command that solves it again); a slider steps along the branch; the
competing shapes at the selected state are drawn side by side.  Nothing is solved: the
shapes are read from the database.

""" + exit_status("explore", "the page is written", "the time budget (--max-seconds, "
                  f"default {BUDGET:g} s) ran out")


@guarded(max_seconds_default=BUDGET)
def explore_command(
    db: Path = typer.Argument(..., help="SQLite results database (of vesfem sweep, phases, "
                              "budding --db)"),
    output: Path = typer.Option(Path("explorer.html"), help="the page to write (.html)"),
    open_: bool = typer.Option(False, "--open", help="open the page in a browser when one "
                               "exists"),
):
    """The interactive phase-diagram explorer: one offline HTML page from a results
    database."""
    from vesfem.explorer import explore

    path = explore(db, output, open_browser=open_)
    typer.echo(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")


def register(app: typer.Typer) -> None:
    """Add explore to ``app``."""
    app.command("explore", epilog=epilog(EXPLORE_EPILOG))(explore_command)
