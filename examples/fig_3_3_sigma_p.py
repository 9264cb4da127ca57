"""Thesis Fig. 3.3: the (σ, p) diagram of spheres (SC model, C0 = 1 units).

Drawn from the analytic results of Section 3.3 (vesfem.theory.spheres, .perturbation):

* the parabola p = (1 + 2σ)²/8 (3.30), above which no sphere is stationary
  (below it the two radii R± of (3.29));
* the bifurcation lines (σ_l(R0), p_l(R0)) of (3.38) for l = 2 and l = 3, where a
  small l-th harmonic grows smoothly from a sphere of radius R0; all of them
  emerge from (−1/2, 0) as R0 → ∞ (the inset);
* σ = 1/2, the kissing boundary of unequal spheres (drawn for p < 1/2), and
  σ = p, the line of Helfrich spheres (R = 2, where (3.28) gives p = σ).

On top, as a numerical check of the caption's "for l = 2, prolate ellipses lie to
the right of the bifurcation line": the multipliers (σ, p) of prolate shapes solved
by collocation at V = 272 (R_V = 4.02, the volume of Figs. 3.4(a), 3.7-3.9) for
small excess areas Δ, starting next to the l = 2 point of the sphere R0 = R_V.

    python examples/fig_3_3_sigma_p.py            # full resolution
    python examples/fig_3_3_sigma_p.py --quick    # CI
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, progress, save_figure
from matplotlib.figure import Figure

from vesfem.core.model import Model
from vesfem.core.units import from_chapter3, radius_of_volume
from vesfem.solver.branches import solve_shape
from vesfem.theory.perturbation import bifurcation_line, ellipse_multipliers

VOLUME = 272.0


def prolate_multipliers(deltas):
    pts = []
    for d in progress(deltas, desc="prolate at V = 272"):
        v, c0 = from_chapter3(VOLUME, d)
        s = solve_shape(Model("sc", v=v, c0=c0), "prolate")
        pts.append((d, s.sigma_c0, s.pressure_c0))
    return np.array(pts)


def draw(ax, n, pts, sigma_range, p_range, inset=False):
    s = np.linspace(*sigma_range, n)
    ax.fill_between(s, (1 + 2 * s) ** 2 / 8, p_range[1] + 10, color="0.88", lw=0,
                    label=None if inset else "no spheres (above 3.30)")
    ax.plot(s, (1 + 2 * s) ** 2 / 8, "k-", lw=1.4, label=None if inset else "p = (1+2σ)²/8 (3.30)")
    r0 = np.geomspace(0.3, 1e4, 40 * n)
    for l, style in ((2, "C0-"), (3, "C3-")):
        sl, pl = bifurcation_line(l, r0)
        ax.plot(sl, pl, style, lw=1.3, label=None if inset else f"l = {l} (3.38)")
    ax.plot([0.5, 0.5], [p_range[0] - 10, 0.5], "C2--", lw=1.0,
            label=None if inset else "σ = 1/2, p < 1/2 (kissing, unequal spheres)")
    ax.plot(s, s, "C1-.", lw=1.0, label=None if inset else "σ = p (Helfrich spheres)")
    s2, p2 = bifurcation_line(2, radius_of_volume(VOLUME))
    ax.plot([s2], [p2], "ks", ms=4, mfc="white",
            label=None if inset
            else f"l = 2 point of the sphere R0 = {radius_of_volume(VOLUME):.2f}")
    d = np.linspace(0.0, pts[-1, 0], n)
    e = np.array([ellipse_multipliers(radius_of_volume(VOLUME), x) for x in d])
    ax.plot(e[:, 0], e[:, 1], ":", color="C4", lw=1.2,
            label=None if inset else "ellipse, V = 272, perturbative (D.38)")
    ax.plot(pts[:, 1], pts[:, 2], "o", color="C4", ms=3.5,
            label=None if inset else "prolate, V = 272, collocation")
    ax.plot([-0.5], [0.0], "k+", ms=7)
    ax.set_xlim(*sigma_range)
    ax.set_ylim(*p_range)


def main(argv=None):
    args = parse_args(__doc__, argv)
    n = 200 if args.quick else 2000
    deltas = ([0.002, 0.01, 0.04] if args.quick
              else [0.001, 0.0025, 0.005, 0.01, 0.02, 0.03, 0.045, 0.06])
    pts = prolate_multipliers(deltas)

    fig = Figure(figsize=(7.0, 6.0), dpi=110 if args.quick else 160)
    ax = fig.add_subplot()
    draw(ax, n, pts, (-2.5, 1.5), (-2.0, 1.5))
    ax.set_xlabel("σ = Σ/κC0²")
    ax.set_ylabel("p = P/κC0³")
    ax.set_title("Fig. 3.3: (σ, p) diagram of spheres (SC model, C0 = 1 units)", fontsize=10)
    ax.legend(loc="upper left", fontsize=7.5, framealpha=0.95)
    ax.grid(alpha=0.25)
    ins = ax.inset_axes([0.58, 0.05, 0.40, 0.36])
    draw(ins, n, pts, (-0.62, -0.2), (-0.16, 0.1), inset=True)
    ins.tick_params(labelsize=7)
    ins.set_title("near (−1/2, 0)", fontsize=8, pad=2)
    ax.indicate_inset_zoom(ins, edgecolor="0.4")
    save_figure(fig, args.out / "fig_3_3_sigma_p.png", tight=False)
    # the check stated in the caption, printed for the record
    s2 = np.array([bifurcation_line(2, radius_of_volume(VOLUME))[0]])
    print(f"prolate σ at V = 272 for Δ = {deltas[0]} … {deltas[-1]}: "
          f"{pts[0, 1]:.5f} … {pts[-1, 1]:.5f} (l = 2 point σ2 = {s2[0]:.5f})")


if __name__ == "__main__":
    main()
