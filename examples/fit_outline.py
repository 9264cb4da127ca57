"""Fitting a measured vesicle: a synthetic thermal series of a pear, fitted to its ΔA / ADE
state (vesfem.fitting, ``vesfem fit``).

The "microscope" sees the ΔA pear at v = 0.85, Δa = 1.165 (solved here) in every frame,
drifting and turning a little, wiggled by thermal-like modes and noised; one frame is a
broken outline (a few points) and one is not a vesicle (a square).  The series is fitted
(``branch="auto"``: every family is tried on the first frame, then each frame is warm-started
from the previous one), the two bad frames rejected with their reasons, and the series'
state (the fit of the pooled, normalised outlines, on solved shapes) compared with the
truth.  One frame is also rendered as a phase-contrast image (halo, blur, noise), its
outline found (scikit-image) and fitted.  Writes fit_outline.png (outline over the fitted
section; the state and the frames' trajectory on the (v, Δa) diagram) and
fit_outline.json (truth, fit, rejections).

    python examples/fit_outline.py
    python examples/fit_outline.py --quick
"""
from __future__ import annotations

import json
import math

import numpy as np
from _common import parse_args, wrote

from vesfem.core.model import Model
from vesfem.fitting.ensemble import fit_outlines
from vesfem.fitting.synthetic import render_image, section_of_shape, synthetic_outline
from vesfem.io.images import find_outline
from vesfem.solver.area_difference import da_pear
from vesfem.viz.fit_plots import plot_fit

V, DELTA_A, ALPHA = 0.85, 1.165, 4.0
RADIUS = 8.0            # µm
PIXEL = 0.25            # µm per pixel of the rendered image


def truth():
    """The ΔA pear the microscope sees."""
    return da_pear(Model("da", v=V, m=4.0 * math.pi * DELTA_A))


def series(shape, n: int, rng=0) -> list[tuple[str, np.ndarray]]:
    """``n`` frames of ``shape`` (drifting, turning, wiggled, noised), a broken frame after
    the second and a square after the fourth."""
    rng = np.random.default_rng(rng)
    sec = section_of_shape(shape)
    frames = [(f"t{k:03d}", synthetic_outline(
        sec, centre=(20.0 + 0.05 * k, 18.0 - 0.03 * k), radius=RADIUS, angle=0.6 + 0.01 * k,
        n_points=300, wiggle=0.004, noise=0.03, rng=rng)) for k in range(n)]
    t = np.linspace(0.0, 1.0, 60, endpoint=False)[:, None]
    square = 14.0 + 10.0 * np.vstack([np.hstack([t, 0 * t]), np.hstack([1 + 0 * t, t]),
                                      np.hstack([1 - t, 1 + 0 * t]), np.hstack([0 * t, 1 - t])])
    frames.insert(2, ("broken", frames[0][1][:15]))
    frames.insert(5, ("square", square))
    return frames


def image_fit(shape) -> dict:
    """One phase-contrast frame: rendered, its outline found, fitted."""
    sec = section_of_shape(shape)
    pts = synthetic_outline(sec, centre=(70.0, 64.0), radius=RADIUS / PIXEL, angle=2.0,
                            n_points=600, rng=7)
    img = render_image(pts, (130, 140), kind="phase", blur=1.3, noise=0.02, rng=7)
    out = fit_outlines(find_outline(img, PIXEL), alpha=ALPHA).to_json()
    return {k: out[k] for k in ("branch", "v", "delta_a", "c0_bar", "radius", "uncertainty")}


def run(quick: bool) -> tuple[dict, object]:
    shape = truth()
    fit = fit_outlines(series(shape, 8 if quick else 40), model="ade", alpha=ALPHA)
    out = fit.to_json()
    record = {
        "truth": {"branch": "pear", "v": shape.v, "delta_a": shape.reduced_area_difference,
                  "c0_bar": shape.c0_bar, "radius": RADIUS},
        "fit": {k: out[k] for k in ("model", "branch", "v", "delta_a", "m", "c0_bar", "m0",
                                    "radius", "axis_angle", "rms_distance", "uncertainty",
                                    "stable", "phase", "distance_to")},
        "rejected": {f["frame"]: f["rejected"] for f in out["frames"] if f["rejected"]},
        "frames": len(out["frames"]),
        "image": image_fit(shape),
    }
    return record, fit


def main(argv=None):
    args = parse_args(__doc__, argv)
    record, fit = run(args.quick)
    path = args.out / ("fit_outline_quick.json" if args.quick else "fit_outline.json")
    path.write_text(json.dumps(record, indent=1))
    wrote(path)
    wrote(plot_fit(fit, args.out / "fit_outline.png"))
    f, t = record["fit"], record["truth"]
    for key in ("v", "delta_a", "c0_bar", "radius"):
        print(f"{key:>8}: fit {f[key]:.5f} ± {f['uncertainty'][key]:.5f}, truth {t[key]:.5f}")


if __name__ == "__main__":
    main()
