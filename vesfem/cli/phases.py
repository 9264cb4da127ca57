"""``vesfem phases`` and ``vesfem phase-diagram``: the SC phase sequence at fixed volume
and the large-volume phase diagram, in C0 = 1 units (chapter 3, docs/CONVENTIONS.md).
"""
from __future__ import annotations

import math
from pathlib import Path

import typer

from vesfem.cli.ade_plane import (
    ADE_PLANE_HELP,
    NECK_END_RANGE,
    plane_of,
    run_ade_plane,
    run_da_plane,
)
from vesfem.cli.common import (
    ModelName,
    Steps,
    check_output,
    dumps,
    epilog,
    not_a_directory,
    plain,
    prepare,
    ticking,
)
from vesfem.cli.guard import Failure, exit_status, guarded, stage
from vesfem.cli.plane import PLANE_HELP
from vesfem.cli.section import SECTION_HELP
from vesfem.core.errors import ParameterError

__all__ = ["register", "phases", "phase_diagram_command"]

BUDGET = 1800.0   # default --max-seconds of both commands

PHASES_EPILOG = """Examples:

vesfem phases --model sc --volume 272 --excess-area 0:0.35 --json

vesfem phases --volume 272 --excess-area 0:0.35 --db phases.sqlite --picture v272.png

vesfem phases --volume 2723 --excess-area 0:0.3 --step 0.005

vesfem phases --model sc --c0 3 --v 0.72:0.94:12 --picture c0_3.png

The SC model at fixed volume V in C0 = 1 units (chapter 3): the candidate phases S, E, N,
S+ns, E+ns and S+d2 are computed, the lowest energy is taken at each Δ (3.23) and the
transitions between phases are located (first order: σ jumps; second order: it does not).
JSON keys: model, volume, radius_v, excess_area, transitions (a list of delta, from, to,
order, energy, sigma_from, sigma_to, neck_radius_from, neck_radius_to), points (the
lowest-energy curve: phase, delta, energy, sigma, p, radii, neck_radius; C0 = 1 units).
Against perturbations cos(mφ), m = 1..6: every point has stable_all_m and
lowest_nonaxisymmetric {m, eigenvalue} (null where no shape was at hand), every
transition the same for each side (..._from, ..._to) and stable_all_m of both, and
nonaxisymmetric_onsets lists where a candidate phase loses or regains stability to some
m (branch, m, kind, delta, energy, located).
With --db every finished candidate is committed at once to that SQLite results database
(one file for any number of volumes and settings, beside the points of 'vesfem sweep')
and a rerun with the same --excess-area HI, --step and --necks resumes from it; when the
time budget runs out or the command is killed, the candidates finished so far stay there
and a rerun goes on from there.

""" + SECTION_HELP + """

""" + exit_status("phases", "done", "a candidate did not converge (the sequence of the others "
                  "is still printed, with complete = false and the messages under failed) or "
                  f"the time budget (--max-seconds, default {BUDGET:g} s) ran out")


def _verdict_text(entry: dict) -> str:
    """'  unstable to m = 2 (from)' style note of a transition's m >= 1 verdict."""
    notes = []
    for side in ("from", "to"):
        low = entry.get(f"lowest_nonaxisymmetric_{side}")
        if entry.get(f"stable_all_m_{side}") is False and low:
            notes.append(f"{entry[side]} unstable to m = {low['m']}")
    return ("  [" + "; ".join(notes) + "]") if notes else ""


def _range(text: str, option: str, example: str) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise ParameterError(f"{option} must be a range LO:HI such as {example}, "
                             f"got {text!r}") from None
    return lo, hi


def _delta_range(text: str) -> tuple[float, float]:
    lo, hi = _range(text, "excess-area", "0:0.35")
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi <= 1.0):
        raise ParameterError(f"excess-area range must satisfy 0 <= LO < HI <= 1, got {text!r}")
    return lo, hi


@guarded(max_seconds_default=BUDGET)
def phases(
    model: ModelName = typer.Option(ModelName.sc, help="only sc: the chapter-3 sequence"),
    volume: float | None = typer.Option(None, help="volume V > 0 in C0 = 1 units (V = 272 is "
                                        "R_V = 4.02)"),
    c0: float | None = typer.Option(None, help="a fixed-c0 section in v instead (c0 = C0 R_A "
                                    "> 0, with --v)"),
    v: str | None = typer.Option(None, help="with --c0: reduced volumes START:STOP:N or "
                                 "V1,V2,... in (√2/2, 1)"),
    excess_area: str = typer.Option("0:0.35", help="range LO:HI of the excess area Δ"),
    step: float = typer.Option(0.005, help="Δ spacing of the Euler-branch and multiplet samples"),
    necks: int = typer.Option(15, help="neck radii sampled on each necked family, "
                              "geometric from 0.3 to 1e-3 (C0 = 1 units), 4..100"),
    db: Path | None = typer.Option(None, help="SQLite results database: commit candidates "
                                   "(with --c0: the ΔA branches) as they finish, resume "
                                   "from it"),
    picture: Path | None = typer.Option(None, help="PNG of E(Δ) with the transitions"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
):
    """The lowest-energy phase sequence at fixed volume as the area grows (Figs. 3.7-3.9),
    or with --c0 a fixed-c0 section in v (the classic SC budding diagrams)."""
    import numpy as np

    from vesfem.phases.fixed_volume.sequence import fixed_volume_sequence

    if model.value != "sc":
        raise ParameterError("model must be sc for the fixed-volume phase sequence, "
                             f"got {model.value!r}")
    if c0 is not None or v is not None:
        if volume is not None:
            raise ParameterError("give either --volume (the fixed-volume sequence) or --c0 "
                                 "with --v (a fixed-c0 section), not both")
        if c0 is None or v is None:
            raise ParameterError("a fixed-c0 section needs both --c0 and --v")
        from vesfem.cli.section import run_section

        return run_section(c0, v, picture, as_json, db)
    if volume is None:
        raise ParameterError("--volume is required (or --c0 with --v for a fixed-c0 section)")
    if not (math.isfinite(volume) and volume > 0):
        raise ParameterError(f"volume must be > 0 (C0 = 1 units), got {volume}")
    if not (math.isfinite(step) and 0 < step <= 0.05):
        raise ParameterError(f"step must lie in (0, 0.05], got {step}")
    if not 4 <= necks <= 100:
        raise ParameterError(f"necks must lie in 4..100, got {necks}")
    lo, hi = _delta_range(excess_area)
    if db is not None:
        not_a_directory(db, "--db")
    if picture is not None:
        check_output(picture, (".png",), "picture", "--picture")
    stage("candidates")
    with ticking(desc="phases", leave=False,
                 bar_format="{desc}: {n_fmt} candidates{postfix} [{elapsed}]") as bar:

        def progress(label, points):
            bar.set_postfix_str(label)
            bar.update()
            stage(f"candidates after {label}")

        result = fixed_volume_sequence(
            volume, hi, step=step, necks=np.geomspace(0.3, 1e-3, necks), db=db,
            progress=progress, workers=None)     # the candidates on every core
    transitions = [t.summary() for t in result["transitions"] if lo <= t.delta <= hi]
    points = [q.summary() for q in result["points"] if lo <= q.excess_area <= hi]
    onsets = [o for o in result.get("nonaxisymmetric_onsets", [])
              if o.get("delta") is not None and lo <= o["delta"] <= hi]
    out = {"model": "sc", "volume": result["volume"], "radius_v": result["radius_v"],
           "excess_area": [lo, hi], "transitions": transitions, "points": points,
           "complete": not result["failed"], "failed": result["failed"],
           "nonaxisymmetric_onsets": onsets}
    if db is not None:   # the sequence itself, for vesfem explore
        from vesfem.io.diagram_store import save_diagram

        save_diagram(db, "sequence", {"volume": volume, "excess_area": [lo, hi], "step": step,
                                      "necks": necks}, plain(out),
                     f"vesfem phases --model sc --volume {volume:.10g} --excess-area "
                     f"{lo:.10g}:{hi:.10g} --step {step:.10g} --necks {necks} --json")
    if picture is not None:
        from vesfem.viz.plots import plot_phase_sequence

        plot_phase_sequence(result, prepare(picture), excess_area=(lo, hi))
        out["picture"] = str(picture)
    if as_json:
        typer.echo(dumps(out))
    else:
        typer.echo(f"V = {out['volume']:g} (R_V = {out['radius_v']:.4f}), Δ in [{lo:g}, {hi:g}]")
        for t in transitions:
            kind = "first" if t["order"] == 1 else "second"
            neck = t["neck_radius_to"] if t["neck_radius_to"] is not None else t["neck_radius_from"]
            extra = f"  neck {neck:.4f}" if neck else ""
            typer.echo(f"  Δ = {t['delta']:.5f}  {t['from']:>5} -> {t['to']:<5} {kind:>6} order"
                       f"  E = {t['energy']:.5f}{extra}{_verdict_text(t)}")
        for o in onsets:
            typer.echo(f"  Δ = {o['delta']:.5f}  {o['branch']:>5} {o['kind']} stability to "
                       f"m = {o['m']} ({o['located']})")
    if result["failed"]:
        said = "; ".join(f"{label}: {msg}" for label, msg in result["failed"].items())
        raise Failure(1, f"incomplete: candidates that did not converge were left out ({said})")


DIAGRAM_EPILOG = """Examples:

vesfem phase-diagram --json

vesfem phase-diagram --radius-v 2.52:10 --delta-max 0.7 --n-max 4

vesfem phase-diagram --volume 272 --volume 113.1 --db phases.sqlite --json

vesfem phase-diagram --model ade --alpha 4 --c0 0 --v 0.76:0.92:9 --json

vesfem phase-diagram --model sc --plane v,c0 --v 0.5:0.95:10 --c0 -1:3:5 --db sbl.sqlite

vesfem phase-diagram --model da --plane v,delta-a --v 0.6,0.64,0.7 --db ade.sqlite

vesfem phase-diagram --model ade --plane v,m0 --alpha 1.4 --v 0.64 --picture m0.png --json

The SC phase diagram at large volume (Fig. 3.11, C0 = 1 units): the quasi-analytic
boundaries of section 3.5 as curves Δ(R_V) with their order, the special points of
Table 3.1 (H_n exact; E_n, D_n, N_n computed, each beside the thesis's value) and, for
every --volume, the transitions of a numerical sweep (vesfem phases; about a minute
each, resumable with --db).  JSON keys: units, radius_v_range, delta_max,
n_max, boundaries, special_points, grey_region, numeric, nonaxisymmetric_onsets (the
sweeps' dots where a phase loses or regains stability to some m >= 1; every numeric
transition carries the m >= 1 verdict of both sides).  With --model ade (and --alpha,
--c0, --v, --picture) it is 'vesfem budding' (see its --help).

""" + PLANE_HELP + """

""" + ADE_PLANE_HELP + """

""" + exit_status("phase-diagram", "done", "a numerical sweep was incomplete or failed, or a "
                  "--plane v,delta-a / v,m0 transition could not be solved (the rest is still "
                  "printed) or the time budget (--max-seconds, default "
                  f"{BUDGET:g} s) ran out")


@guarded(max_seconds_default=BUDGET)
def phase_diagram_command(
    model: ModelName = typer.Option(ModelName.sc, help="sc: Fig. 3.11 (C0 = 1 units); ade: "
                                    "the budding diagram of Fig. 4.2 (vesfem budding); "
                                    "da (and ade) with --plane: the diagrams beyond budding"),
    alpha: float = typer.Option(4.0, help="ade: α = κ̄/κ > 0"),
    c0: str = typer.Option("0", help="ade: reduced spontaneous curvature c0 = C0 R_A (0 with "
                           "--plane v,m0); --plane v,c0: the values START:STOP:N or "
                           "C1,C2,..."),
    v: str = typer.Option("0.8,0.85,0.9", help="ade, --plane: reduced volumes, VALUE, "
                          "START:STOP:N or V1,V2,... (--plane v,delta-a / v,m0: in "
                          "[0.5, 1))"),
    picture: Path | None = typer.Option(None, help="ade: draw the (v, m0) diagram; "
                                        "--plane: that plane's diagram (.png)"),
    plane: str | None = typer.Option(None, help="a diagram plane instead of Fig. 3.11: "
                                     "'v,c0' (--model sc, traced sections), 'v,delta-a' "
                                     "(--model da) or 'v,m0' (--model ade, at --alpha, "
                                     "c0 = 0), the last two beyond budding"),
    workers: int | None = typer.Option(None, help="--plane: processes (default: one per "
                                       "core)"),
    neck_end: float | None = typer.Option(None, help="--plane v,delta-a / v,m0: the neck "
                                          "radius (R_A = 1) where a family stops, in "
                                          f"[{NECK_END_RANGE[0]:g}, {NECK_END_RANGE[1]:g}] "
                                          "(default 0.005)"),
    pear: bool = typer.Option(False, "--pear", help="--plane v,m0: add the ΔA pear branch "
                              "and the budding lines (√2/2 < v < 1)"),
    radius_v: str = typer.Option("2.5198:10",
                                 help="range LO:HI of R_V (V = 4πR_V³/3, C0 = 1 units)"),
    delta_max: float = typer.Option(0.7, help="largest excess area Δ, in (0, 1]"),
    n_max: int = typer.Option(4, help="boundaries through the n_max-th vesiculation, 1..6"),
    volume: list[float] | None = typer.Option(None, help="a volume V for a numerical sweep "
                                              "(repeatable)"),
    db: Path | None = typer.Option(None, help="SQLite results database of the sweeps "
                                   "(ade: of the ΔA branches): commit what is computed as "
                                   "it finishes, resume from it"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
):
    """The large-volume phase diagram of the SC model (Fig. 3.11, Table 3.1), with
    --model ade the ADE budding diagram (Fig. 4.2), or with --plane the (v, c0), (v, Δa)
    or (v, m0) diagram."""
    if plane is not None:
        return _run_a_plane(model.value, plane, alpha, c0, v, picture, as_json, db, workers,
                            neck_end, pear)
    if neck_end is not None or pear:
        raise ParameterError("--neck-end and --pear need --plane v,delta-a (--model da) or "
                             "v,m0 (--model ade)")
    if model is ModelName.ade:
        from vesfem.cli.budding import run_budding

        return run_budding(alpha, _number(c0, "--c0"), v, picture, as_json, db)
    if model is not ModelName.sc:
        raise ParameterError(f"--model must be sc or ade for phase-diagram (da only with "
                             f"--plane v,delta-a), got {model.value}")
    import numpy as np

    from vesfem.phases.fixed_volume.diagram import phase_diagram

    lo, hi = _range(radius_v, "radius-v", "2.52:10")
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ParameterError(f"radius-v range must satisfy 0 < LO < HI, got {radius_v!r}")
    if not (math.isfinite(delta_max) and 0 < delta_max <= 1):
        raise ParameterError(f"delta-max must lie in (0, 1], got {delta_max}")
    if not 1 <= n_max <= 6:
        raise ParameterError(f"n-max must lie in 1..6, got {n_max}")
    for v in volume or []:
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"volume must be > 0 (C0 = 1 units), got {v}")
    if db is not None:
        not_a_directory(db, "--db")
    with Steps("phase diagram", 1 + len(volume or [])) as steps:

        def progress(line: str):
            steps.bar.set_postfix_str(line[-60:])
            stage(f"numerical sweep ({line[-60:]})")

        steps.step("boundaries")
        diagram = phase_diagram(np.linspace(lo, hi, 200), delta_max, n_max=n_max,
                                volumes_numeric=list(volume or []),
                                db=db,
                                progress=progress)
    out = diagram.summary()
    if as_json:
        typer.echo(dumps(out))
    else:
        typer.echo(f"R_V in [{lo:g}, {hi:g}], Δ <= {delta_max:g} (C0 = 1 units)")
        for p in out["special_points"]:
            typer.echo(f"  {p['name']:<8} Δ = {p['delta']:.4f}  R_V = {p['radius_v']:.3f}")
        for nv in diagram.numeric:
            for t in nv.transitions:
                typer.echo(f"  V = {nv.volume:g}: Δ = {t.delta:.5f}  {t.before} -> {t.after}"
                           f"  (order {t.order})")
    bad = [nv for nv in diagram.numeric if nv.status != "ok"]
    if bad:
        raise Failure(1, "incomplete numerical sweeps: " + "; ".join(
            f"V = {nv.volume:g} {nv.status}" for nv in bad))


def _run_a_plane(model: str, plane: str, alpha, c0, v, picture, as_json, db, workers,
                 neck_end, pear) -> None:
    """--plane: the (v, c0) diagram (vesfem.cli.plane) or the ΔA/ADE planes
    (vesfem.cli.ade_plane), by the plane that goes with ``model``."""
    which = plane_of(model, plane)
    if which == "v,c0":
        if neck_end is not None or pear:
            raise ParameterError("--neck-end and --pear are for --plane v,delta-a and v,m0, "
                                 "not v,c0")
        from vesfem.cli.plane import run_plane

        return run_plane(v, c0, picture, as_json, db, workers)
    if which == "v,delta-a":
        return run_da_plane(v, _number(c0, "--c0"), picture, as_json, db, workers, neck_end,
                            pear)
    return run_ade_plane(alpha, v, _number(c0, "--c0"), picture, as_json, db, workers,
                         neck_end, pear)


def _number(text: str, option: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ParameterError(f"{option} must be a number, got {text!r}") from None


def register(app: typer.Typer) -> None:
    """Add phases and phase-diagram to ``app``."""
    app.command(epilog=epilog(PHASES_EPILOG))(phases)
    app.command("phase-diagram", epilog=epilog(DIAGRAM_EPILOG))(phase_diagram_command)
