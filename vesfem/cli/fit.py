"""``vesfem fit``: a measured vesicle (outlines or microscope images) fitted to a model
state (:mod:`vesfem.fitting`)."""
from __future__ import annotations

import math
from pathlib import Path

import typer

from vesfem.cli.common import ModelName, check_output, dumps, epilog, prepare, results_db
from vesfem.cli.guard import exit_status, guarded
from vesfem.core.errors import ParameterError

__all__ = ["register", "fit_command"]

BUDGET = 300.0   # default --max-seconds

FIT_EPILOG = """Examples:

vesfem fit outlines.csv --json

vesfem fit frames.tif --pixel-size 0.16 --outlines found.csv --picture fit.png

vesfem fit outlines.csv --model ade --alpha 4 --branch pear --json

Outlines: CSV with the columns frame,x,y (one closed outline per frame, points in order
along it, any start and direction; a missing arc is allowed), JSON or NumPy with the same
content; lengths as given (micrometres), times --pixel-size when they are pixels.
Images: a TIFF stack, a PNG/TIFF file, a folder or a glob pattern of them; the membrane
outline is found with sub-pixel accuracy (scikit-image), the vesicle is the largest
closed outline; --pixel-size is the pixel's size in micrometres (default 1: pixels).

Each frame: centre, axis and R_A, and the section of the --branch (auto: the best of
prolate, oblate, stomatocyte, pear, budded) nearest to the outline by least squares;
a series is fitted warm from frame to frame, broken and outlier frames are rejected with
their reason, and the series' state is the fit of its pooled, normalised outlines; the
state reported is the solved shape there.  JSON keys: model, branch, v, delta_a, m
(= 4πΔa), c0_bar, c0 (sc), m0 (with --alpha, (4.13)), radius (R_A), area, volume,
axis_angle (degrees; the bud's or mouth's direction for pear, budded, stomatocyte),
centre, rms_distance (input units), uncertainty (one sigma of v, delta_a, c0_bar,
radius: the larger of the fit's Jacobian and the spread over frames / √n; both kept;
c0_bar none on prolates, oblates and stomatocytes, whose outline hardly depends on it),
frames (per frame: accepted, rejected with the reason, its values), stable and stability
(the fitted shape in the model against m = 0..6), phase and distance_to (m0 minus the
D^pear / L^pear line of Fig. 4.2 at --alpha; D^pear only with --budding, about 45 s).

""" + exit_status("fit", "done", "no frame could be fitted, the solve at the fitted state "
                  f"failed or the time budget (--max-seconds, default {BUDGET:g} s) ran out")


def _frames(path: str, pixel_size: float | None, contrast: str, outlines: Path | None):
    """[(label, points or the ParameterError of a frame with no outline)], the images by
    label (None for outline files)."""
    from vesfem.io.images import find_outline, is_image_path, read_frames
    from vesfem.io.outlines import read_outlines, write_outlines

    if not is_image_path(path):
        if outlines is not None:
            raise ParameterError("--outlines writes the outlines found in images; PATH is an "
                                 "outline file")
        return read_outlines(path, pixel_size), None
    size = 1.0 if pixel_size is None else pixel_size
    frames, images = [], {"_pixel_size": size}
    for label, img in read_frames(path):
        images[label] = img
        try:
            frames.append((label, find_outline(img, size, contrast=contrast, name=label)))
        except ParameterError as e:
            frames.append((label, e))
    if outlines is not None:
        write_outlines(prepare(outlines), [f for f in frames
                                           if not isinstance(f[1], ParameterError)])
    return frames, images


def _text(out: dict) -> None:
    u = out["uncertainty"]

    def pm(key):
        s = u.get(key)
        return f"{out[key]:.5f}" + ("" if s is None else f" ± {s:.5f}")
    typer.echo(f"{out['model'].upper()} {out['branch']}: v = {pm('v')}, Δa = {pm('delta_a')}, "
               f"c̄0 = {pm('c0_bar')}, R_A = {pm('radius')}")
    typer.echo(f"  axis {out['axis_angle']:.2f}°, centre ({out['centre'][0]:.5g}, "
               f"{out['centre'][1]:.5g}), rms distance {out['rms_distance']:.4g}, "
               f"stable: {out['stable']}")
    if out["m0"] is not None:
        d = out["distance_to"]
        typer.echo(f"  m0 = {out['m0']:.5f}, phase {out['phase']}, m0 - L^pear = "
                   f"{d['L_pear']}, m0 - D^pear = {d['D_pear']}")
    used = u["frames_used"]
    typer.echo(f"  {used} of {len(out['frames'])} frames used")
    for f in out["frames"]:
        if f["rejected"]:
            typer.echo(f"  frame {f['frame']} rejected: {f['rejected']}")


@guarded(max_seconds_default=BUDGET)
def fit_command(
    path: str = typer.Argument(..., help="outline file (.csv, .json, .npy, .npz) or images "
                               "(.tif stack, .png/.tif file, folder or glob)"),
    model: ModelName = typer.Option("da", help="da (ΔA), sc or ade (needs --alpha)"),
    branch: str = typer.Option("auto", help="auto, prolate, oblate, stomatocyte, pear or "
                               "budded"),
    alpha: float | None = typer.Option(None, help="α = κ̄/κ > 0 (4.12): ADE m0 and the "
                                       "budding lines"),
    c0: float = typer.Option(0.0, help="ADE spontaneous curvature c0 = C0 R_A (--model ade)"),
    pixel_size: float | None = typer.Option(None, help="micrometres per pixel (> 0): "
                                            "outline lengths are multiplied by it"),
    contrast: str = typer.Option("auto", help="images: auto, dark (phase contrast) or "
                                 "bright (fluorescence) membrane"),
    outlines: Path | None = typer.Option(None, help="images: write the found outlines "
                                         "(.csv frame,x,y)"),
    picture: Path | None = typer.Option(None, help="draw the fit and the (v, Δa) diagram "
                                        "(.png)"),
    budding: bool = typer.Option(False, help="with --alpha: the distance to D^pear too "
                                 "(the ΔA branches at v, about 45 s)"),
    db: Path | None = typer.Option(None, help="SQLite results database for --budding"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
):
    """Fit measured outlines or images of a vesicle to a model state (v, Δa, c̄0, m0)."""
    model = getattr(model, "value", model)
    if pixel_size is not None and not (math.isfinite(pixel_size) and pixel_size > 0):
        raise ParameterError(f"pixel-size must be a finite number > 0, got {pixel_size}")
    if budding and alpha is None:
        raise ParameterError("--budding needs --alpha (α = κ̄/κ > 0)")
    if picture is not None:
        check_output(picture, (".png",), "picture", "--picture")
    if outlines is not None:
        check_output(outlines, (".csv",), "outlines", "--outlines")
    results_db(db)
    from vesfem.fitting.ensemble import check_request, fit_outlines

    check_request(model, branch, alpha, c0)
    frames, images = _frames(path, pixel_size, contrast, outlines)
    result = fit_outlines(frames, model=model, branch=branch, alpha=alpha, c0=c0,
                          budding=budding, db=db)
    out = result.to_json()
    if picture is not None:
        from vesfem.viz.fit_plots import plot_fit

        out["picture"] = str(plot_fit(result, prepare(picture), images))
    if outlines is not None:
        out["outlines"] = str(outlines)
    if as_json:
        typer.echo(dumps(out))
    else:
        _text(out)


def register(app: typer.Typer) -> None:
    """Add fit to ``app``."""
    app.command("fit", epilog=epilog(FIT_EPILOG))(fit_command)
