"""``vesfem phases --model sc --c0 C --v A:B``: a fixed-c0 section of the SC model in v
(R_A = 1 units), with its transitions, branch points and F(v) picture."""
from __future__ import annotations

import math
from pathlib import Path

import typer

from vesfem.cli.common import (
    check_output,
    dumps,
    pear_branch_volumes,
    plain,
    prepare,
    results_db,
    volume_ticks,
)
from vesfem.core.errors import ParameterError

__all__ = ["run_section", "SECTION_HELP"]

SECTION_HELP = """With --c0 (and --v instead of --volume) it is a fixed-c0 section of the SC
model in R_A = 1 units: at every v the prolate and the pears of the ΔA pear branch at
c̄0 = c0 ("pear": the saddle, "budded": the minimum), about 45 s per v, in parallel.
JSON keys: model, c0, branches (prolate, pear, budded: lists of [v, E/8π]), transitions
(D^pear first order, L^pear the vesiculation: name, v, from, to, order,
energy_over_8pi), branch_points (M^pro bifurcation, M^pear fold: name, kind, branch, v,
energy_over_8pi), rows (per v), and against perturbations cos(m phi), m = 1..6: every
branch point stable_all_m and lowest_nonaxisymmetric {m, eigenvalue}, every transition
those of each side (..._from, ..._to), every root and prolate of rows its own, and
nonaxisymmetric_onsets (branch, m, kind, v) where a branch changes it between volumes.

With c0 <= 0 (0.5 <= v < 1) the section is traced instead: the prolate, oblate and
stomatocyte branches followed in v by pseudo-arclength through their folds (branches as
[v, E/8π] in path order, branch_ends: why each end stopped), D^ob and D^sto located on
solved shapes, L^sto (the nested spheres at the kissing multiplier), the folds (M^sto)
and the stomatocyte's bifurcation from the oblate branch (C^sto), and rows with every
branch solved at each --v, each with its verdict against cos(m phi), m = 1..6 (as
every transition and branch point); about 2-3 minutes, longer for narrow necks."""


def plane_volumes(text: str) -> list[float]:
    """The --v of a section at c0 <= 0 (VALUE, START:STOP:N or V1,V2,...), each in
    [0.5, 1); ParameterError naming --v."""
    from vesfem.sweeps.grid import parse_values

    volumes = parse_values(text, "--v")
    bad = [x for x in volumes if not 0.5 <= x < 1.0]
    if bad:
        raise ParameterError(f"--v must lie in [0.5, 1) for c0 <= 0, got {bad[0]:g}")
    return volumes


def run_section(c0: float, v: str, picture: Path | None, as_json: bool,
                db: Path | None = None) -> None:
    """Validate, compute and print one section (``vesfem phases --c0``)."""
    if not math.isfinite(c0):
        raise ParameterError(f"c0 must be a finite number, got {c0}")
    volumes = pear_branch_volumes(v) if c0 > 0.0 else plane_volumes(v)
    if len(volumes) < 2:
        raise ParameterError("--v needs at least two volumes (START:STOP:N or V1,V2,...)")
    if picture is not None:
        check_output(picture, (".png",), "picture", "--picture")
    results_db(db)
    with volume_ticks("section", len(volumes)) as tick:
        if c0 > 0.0:
            from vesfem.phases.budding.section import fixed_c0_sections

            out = fixed_c0_sections([c0], volumes, progress=tick, db=db)[c0]
        else:
            from vesfem.phases.plane.section import traced_section

            out = traced_section(c0, volumes)
    if db is not None:   # the section itself, for vesfem explore
        from vesfem.io.diagram_store import save_diagram

        save_diagram(db, "section", {"c0": c0, "v": volumes}, plain(out),
                     f"vesfem phases --model sc --c0 {c0:.10g} --v "
                     + ",".join(f"{x:.10g}" for x in volumes) + " --json")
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
    for o in out.get("nonaxisymmetric_onsets", []):
        typer.echo(f"  v = {o['v']:.5f}  the {o['branch']} branch {o['kind']} stability to "
                   f"m = {o['m']} (interpolated between volumes)")
