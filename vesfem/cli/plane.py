"""``vesfem phase-diagram --model sc --plane v,c0``: the SC phase diagram in the (v, c0)
plane from traced fixed-c0 sections (R_A = 1 units), its lines, regions and picture."""
from __future__ import annotations

from pathlib import Path

import typer

from vesfem.cli.common import check_output, dumps, prepare, results_db, volume_ticks
from vesfem.cli.section import plane_volumes
from vesfem.core.errors import ParameterError

__all__ = ["PLANE_HELP", "run_plane"]

PLANE_HELP = """With --plane v,c0 (--model sc) it is the SC phase diagram in the (v, c0)
plane of Seifert, Berndl and Lipowsky (1991): one traced section per --c0 (the prolate,
oblate, stomatocyte and, for c0 > 0, pear and budded branches followed in v through
their folds, as vesfem phases --c0), the c0 values in parallel, each saved to --db as it
finishes and read back on a rerun.  JSON keys: model, plane, lines ({name, kind,
points: [[v, c0], ...]}: D^ob, D^sto, D^pear first-order, L^pear, L^sto continuous, the
folds M^sto, M^pear, F^pro, F^ob, the bifurcations C^sto, M^pro), regions ({v, c0,
phase, energy_over_8pi}: the lowest-energy branch solved at each grid point), sections
(per c0), reused (the c0 read from --db).  A few minutes per c0."""


def run_plane(v: str, c0: str, picture: Path | None, as_json: bool, db: Path | None,
              workers: int | None) -> None:
    """Validate, compute and print the (v, c0) diagram."""
    from vesfem.sweeps.grid import parse_values

    volumes = plane_volumes(v)
    if len(volumes) < 2:
        raise ParameterError("--v needs at least two volumes (START:STOP:N or V1,V2,...)")
    c0_values = parse_values(c0, "--c0")
    if workers is not None and workers < 1:
        raise ParameterError(f"--workers must be >= 1, got {workers}")
    if picture is not None:
        check_output(picture, (".png",), "picture", "--picture")
    results_db(db)
    from vesfem.phases.plane.diagram import plane_diagram

    with volume_ticks("the (v, c0) diagram", len(c0_values), what="c0") as tick:
        out = plane_diagram(c0_values, volumes, workers=workers, progress=tick, db=db)
    if picture is not None:
        from vesfem.viz.plots import plot_plane

        out["picture"] = str(plot_plane(out, prepare(picture)))
    if as_json:
        typer.echo(dumps(out))
        return
    typer.echo(f"SC (v, c0) diagram: c0 in [{min(c0_values):g}, {max(c0_values):g}], "
               f"v in [{min(volumes):g}, {max(volumes):g}] (R_A = 1 units)")
    for line in out["lines"]:
        points = ", ".join(f"({p[0]:.4f}, {p[1]:g})" for p in line["points"])
        typer.echo(f"  {line['name']:<7} {line['kind']:<12} {points}")
