"""Thesis Fig. 3.7 (the part current code supports): E(Δ) at V = 272 (R_V = 4.02).

SC model, C0 = 1 units, E in units of κ.  Drawn:

* the sphere S at Δ = 0, E0 = 2π(2 − R_V)² (3.32);
* the prolate "ellipse" (E) solved by collocation along Δ (``vesfem solve --volume 272
  --excess-area Δ --branch prolate``), and its perturbative energy (3.40) + (D.39);
* the sphere multiplets S+s, S+2s, S+3s (3.25, 3.27; vesfem.analytic), with the
  S+s → E+s point Δ = 2^(1/3) − 1 where the two spheres become equal (Sec. 3.4).

The crossing of the numerical E curve with S+s is printed and marked: the thesis
approximates the first-order (E) → (N) budding boundary by exactly this crossing
(Sec. 3.5; the (N) energy lies just below S+s) and reports Δ = 0.07 for V = 272
(Sec. 3.4).  Not drawn, because vesfem cannot compute them yet: the necked phase
(N) and the (E+s), (S+d2) phases.

    python examples/fig_3_7_energy_v272.py
    python examples/fig_3_7_energy_v272.py --quick
"""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from scipy.optimize import brentq

from _common import parse_args, progress, save_figure
from vesfem import analytic
from vesfem.branches import solve_shape
from vesfem.models import Model, from_chapter3

VOLUME = 272.0
THESIS_BUDDING = 0.07   # Sec. 3.4: "(E), which persists until ... Δ = 0.07"


def ellipse_energy_numerical(d):
    v, c0 = from_chapter3(VOLUME, d)
    return solve_shape(Model("sc", v=v, c0=c0), "prolate").energy


def main(argv=None):
    args = parse_args(__doc__, argv)
    r_v = analytic.volume_radius(VOLUME)
    deltas = np.linspace(0.005, 0.15, 8 if args.quick else 40)
    e_num = np.array([ellipse_energy_numerical(d) for d in progress(deltas, desc="E branch")])
    s1 = lambda d: analytic.multiplet(VOLUME, d, 1).energy  # noqa: E731
    diff = e_num - np.array([s1(d) for d in deltas])
    k = int(np.nonzero(np.sign(diff[:-1]) != np.sign(diff[1:]))[0][0])
    d_cross = brentq(lambda d: ellipse_energy_numerical(d) - s1(d), deltas[k], deltas[k + 1],
                     xtol=1e-8)
    print(f"numerical ellipse energy = S+s energy at Δ = {d_cross:.5f} "
          f"(thesis: E persists until Δ = {THESIS_BUDDING}; perturbative crossing "
          f"{analytic.necking_boundary(r_v):.5f})")

    fig = Figure(figsize=(7.5, 5.2), dpi=100 if args.quick else 150)
    ax = fig.add_subplot()
    dd = np.linspace(0.0, 0.16, 400)
    ax.plot(deltas, e_num, "o-", color="C0", ms=3, lw=1.2, label="E (prolate), collocation")
    ax.plot(dd, [analytic.ellipse_energy(r_v, d) for d in dd], "--", color="C0", lw=1.0,
            label="E, perturbative (3.40)+(D.39)")
    for n, colour in ((1, "C3"), (2, "C1"), (3, "C2")):
        c = analytic.multiplet_energy_curve(VOLUME, n=n, num=200 if args.quick else 2000)
        ax.plot(c["excess_area"], c["energy"], "-", color=colour, lw=1.3,
                label="S+s" if n == 1 else f"S+{n}s")
    dmax = analytic.sphere_ellipse_boundary(1)
    ax.plot([dmax], [analytic.multiplet(VOLUME, dmax, 1).energy], "o", color="C3", mfc="white",
            label="S+s → E+s, Δ = 2^(1/3) − 1")
    ax.plot([0.0], [analytic.sphere_energy(r_v)], "ks", ms=5, label="S")
    ax.axvline(d_cross, color="0.4", lw=0.8, ls=":")
    ax.annotate(f"E = S+s at Δ = {d_cross:.4f}\n(thesis (E)→(N): {THESIS_BUDDING})",
                (d_cross, 31.5), xytext=(6, 0), textcoords="offset points", fontsize=8)
    ax.set_xlim(0.0, 0.3)
    ax.set_ylim(15.0, 40.0)
    ax.set_xlabel("Δ (A = 4πR_V²(1+Δ))")
    ax.set_ylabel("E / κ")
    ax.set_title(f"Fig. 3.7 (partial): energy vs excess area, V = {VOLUME:g} (R_V = {r_v:.2f})",
                 fontsize=10)
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.25)
    save_figure(fig, args.out / "fig_3_7_energy_v272.png")


if __name__ == "__main__":
    main()
