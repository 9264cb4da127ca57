"""``vesfem phases --model sc --c0 C --v A:B``: a fixed-c0 section of the SC model in v
(R_A = 1 units), with its transitions, branch points and F(v) picture."""
from __future__ import annotations

import math
from pathlib import Path

import typer

from vesfem.cli.common import check_output, dumps, plain, prepare, results_db, volume_ticks
from vesfem.core.errors import ParameterError

__all__ = ["run_section", "SECTION_HELP"]

SECTION_HELP = """With --c0 (and --v instead of --volume) it is a fixed-c0 section of the SC
model in R_A = 1 units (any finite c0, 0.5 <= v < 1): the prolate, oblate, stomatocyte
and (c0 > 0) pear branches, each followed in v by pseudo-arclength through its folds;
the pear path's sheet up to its fold is "pear" (the saddle), beyond it "budded".
JSON keys: model, c0, branches (lists of [v, E/8π] in path order), branch_ends (why
each end stopped: range, bifurcation, neck, points, stalled), missing (branches that
could not be started, and why), transitions (D^ob, D^sto, D^pear first order, located
on solved shapes; L^pear, L^sto the kissing spheres: name, v, from, to, order,
energy_over_8pi), branch_points (the folds M^sto, M^pear, F^pro, F^ob and the
bifurcations C^sto, M^pro, C^dumbbell: name, kind, branch, v, energy_over_8pi) and rows (every
branch solved at each --v). Every row shape, transition (both sides) and branch point
carries its verdict against cos(m phi), m = 1..6: stable_all_m and
lowest_nonaxisymmetric {m, eigenvalue}. About half a minute at c0 = 3, 2-3 minutes
where stomatocytes are traced; with --db the section is stored and a rerun reads it."""


def plane_volumes(text: str) -> list[float]:
    """The --v of a section (VALUE, START:STOP:N or V1,V2,...), each in [0.5, 1);
    ParameterError naming --v."""
    from vesfem.sweeps.grid import parse_values

    volumes = parse_values(text, "--v")
    bad = [x for x in volumes if not 0.5 <= x < 1.0]
    if bad:
        raise ParameterError(f"--v must lie in [0.5, 1), got {bad[0]:g}")
    return sorted(volumes)


def run_section(c0: float, v: str, picture: Path | None, as_json: bool,
                db: Path | None = None) -> None:
    """Validate, compute and print one section (``vesfem phases --c0``)."""
    if not math.isfinite(c0):
        raise ParameterError(f"c0 must be a finite number, got {c0}")
    volumes = plane_volumes(v)
    if len(volumes) < 2:
        raise ParameterError("--v needs at least two volumes (START:STOP:N or V1,V2,...)")
    if picture is not None:
        check_output(picture, (".png",), "picture", "--picture")
    results_db(db)
    from vesfem.phases.plane.diagram import save_section, stored_sections

    out = stored_sections(db, volumes).get(c0)
    if out is None:
        from vesfem.phases.plane.section import branches_at, traced_section

        with volume_ticks("section", len(branches_at(c0)), what="branch") as tick:
            out = traced_section(c0, volumes, progress=tick)
        if db is not None:   # the section itself, for phase-diagram and vesfem explore
            save_section(db, plain(out), volumes)
    if picture is not None:
        from vesfem.viz.plots import plot_section

        out["picture"] = str(plot_section(out, prepare(picture)))
    if as_json:
        typer.echo(dumps(out))
        return
    typer.echo(f"SC, c0 = {c0:g} (R_A = 1 units), v in [{min(volumes):g}, {max(volumes):g}]")
    for t in out["transitions"]:
        typer.echo(f"  {t['name']:<7} v = {t['v']:.5f}  {t['from']} -> {t['to']}  "
                   f"order {t['order']}  E/8π = {t['energy_over_8pi']:.5f}")
    for b in out["branch_points"]:
        typer.echo(f"  {b['name']:<7} v = {b['v']:.5f}  {b['kind']} of the {b['branch']} "
                   f"branch  E/8π = {b['energy_over_8pi']:.5f}")
    for name, reason in out["missing"].items():
        typer.echo(f"  no {name} branch: {reason}")
