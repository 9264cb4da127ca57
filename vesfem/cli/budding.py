"""``vesfem budding``: the fixed-α section of the ADE budding diagram (Fig. 4.2)."""
from __future__ import annotations

import math
from pathlib import Path

import typer

from vesfem.cli.common import (
    check_output,
    dumps,
    epilog,
    pear_branch_volumes,
    plain,
    prepare,
    results_db,
    volume_ticks,
)
from vesfem.cli.guard import exit_status, guarded
from vesfem.core.errors import ParameterError

__all__ = ["register", "budding", "run_budding"]

BUDGET = 1800.0   # default --max-seconds

BUDDING_EPILOG = """Examples:

vesfem budding --alpha 4 --v 0.8,0.85,0.9 --json

vesfem budding --alpha 2 --c0 0.5 --v 0.78:0.9:4 --picture budding.png

The ADE model (R_A = 1 units, m0 = ΔA0/(2DR_A)): at every --v the ΔA pear branch is
followed in m by pseudo-arclength from its lower end to a neck of 0.005, the symmetric
branch in c0, and both are mapped onto m0 by (4.13)-(4.14); the bifurcation C comes from
branch switching at the FEM loss of stability of the symmetric branch.  About 45 s per v.
JSON keys: alpha, c0, rows (per v: lower_end, "bifurcation" where the pear branch of the
vesiculation limit ends at C or "fold", m_C, c0_bar_C, g2_C = G_a''(m_C), m0_C, D,
M_pear, L, L_computed; and against perturbations cos(m phi), m = 1..6: verdict_C, verdict_D
(both sides), verdict_M_pear, verdict_L with stable_all_m and lowest_nonaxisymmetric {m,
eigenvalue}, and nonaxisymmetric_onsets along that v's pear and symmetric branches),
C_pear, M_pro, D_pear, M_pear, L_pear, L_pear_computed (each a list of [v, m0]),
tricritical ([v, m0] where G_a''(m_C) = -alpha, or null), E, nonaxisymmetric_onsets (lines
{branch, m, kind, points [[v, m0], ...]} where a branch loses or regains stability to m).

""" + exit_status("budding", "done", "a branch could not be followed or the time budget "
                  f"(--max-seconds, default {BUDGET:g} s) ran out")


@guarded(max_seconds_default=BUDGET)
def budding(
    alpha: float = typer.Option(4.0, help="α = κ̄/κ > 0 (4.12)"),
    c0: float = typer.Option(0.0, help="reduced spontaneous curvature c0 = C0 R_A"),
    v: str = typer.Option("0.8,0.85,0.9", help="reduced volumes: VALUE, START:STOP:N or "
                          "V1,V2,... in (√2/2, 1)"),
    picture: Path | None = typer.Option(None, help="draw the (v, m0) diagram (.png)"),
    db: Path | None = typer.Option(None, help="SQLite results database: the ΔA branches "
                                   "are read from it when there, saved to it when computed"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
):
    """The ADE budding diagram in (v, m0) at fixed α and c0 (Fig. 4.2, (4.35)-(4.41))."""
    run_budding(alpha, c0, v, picture, as_json, db)


def run_budding(alpha: float, c0: float, v: str, picture: Path | None, as_json: bool,
                db: Path | None = None) -> None:
    """Validate, compute and print the diagram (also ``phase-diagram --model ade``)."""
    if not (math.isfinite(alpha) and alpha > 0):
        raise ParameterError(f"alpha must be a finite number > 0, got {alpha}")
    if not math.isfinite(c0):
        raise ParameterError(f"c0 must be finite, got {c0}")
    volumes = pear_branch_volumes(v)
    if picture is not None:
        check_output(picture, (".png",), "picture", "--picture")
    results_db(db)
    from vesfem.phases.budding.ade_diagram import budding_diagram

    with volume_ticks("budding", len(volumes)) as tick:
        out = budding_diagram(volumes, alpha, c0, progress=lambda row: tick(row["v"]), db=db)
    if db is not None:   # the diagram itself, for vesfem explore
        from vesfem.io.diagram_store import save_diagram

        save_diagram(db, "budding", {"alpha": alpha, "c0": c0, "v": volumes}, plain(out),
                     f"vesfem budding --alpha {alpha:.10g} --c0 {c0:.10g} --v "
                     + ",".join(f"{x:.10g}" for x in volumes) + " --json")
    if picture is not None:
        from vesfem.viz.plots import plot_budding_diagram

        out["picture"] = str(plot_budding_diagram(out, prepare(picture)))
    if as_json:
        typer.echo(dumps(out))
        return
    typer.echo(f"ADE budding, α = {alpha:g}, c0 = {c0:g} (R_A = 1 units)")
    for r in out["rows"]:
        d = "-" if r["D"] is None else f"{r['D']:.5f}"
        typer.echo(f"  v = {r['v']:.4f}  ({r['lower_end']})  m_C = {r['m_C']:.5f}  "
                   f"G_a''(m_C) = {r['g2_C']:.4f}  m0_C = {r['m0_C']:.5f}  D = {d}  "
                   f"L = {r['L']:.5f} (computed {r['L_computed']:.5f})")
        for o in r.get("nonaxisymmetric_onsets", []):
            if o.get("m0") is not None:
                typer.echo(f"    {o['branch']} {o['kind']} stability to m = {o['m']} at "
                           f"m0 = {o['m0']:.5f} (Δa = {o['delta_a']:.5f})")
    t = out["tricritical"]
    typer.echo("  tricritical: " + ("not inside the v range" if t is None else
                                    f"v = {t[0]:.4f}, m0 = {t[1]:.5f}"))


def register(app: typer.Typer) -> None:
    """Add budding to ``app``."""
    app.command(epilog=epilog(BUDDING_EPILOG))(budding)
