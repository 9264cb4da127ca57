"""Thesis Fig. 3.9: (σ, p) trajectory of the phase sequence at V = 272 (R_V = 4.02).

SC model, C0 = 1 units: σ = Σ/(κC0²), p = P/(κC0³).  From the computed sweep of
fig_3_7_energy_v272.py (``vesfem.phases.fixed_volume.sequence.fixed_volume_sequence``, shared
through
MESHES/phases.sqlite), the multipliers (σ, p) of the lowest-energy phase as Δ goes
from 0 to 0.35 (thick, coloured by phase; dots: computed samples, the multiplets
S+s, S+2s analytic), with the thin lines of the (σ, p) plane (Sec. 3.3):

* the sphere-existence parabola p = (1 + 2σ)²/8 (3.30), no spheres above it;
* the l = 2 threshold (σ_2(R0), p_2(R0)) of (3.38) (``vesfem.theory.bifurcation_line``),
  with the point of the sphere R0 = R_V where (S) turns into (E);
* σ = 1/2 (p < 1/2), the kissing line of unequal spheres, where (N) vesiculates;
* σ = p, the Helfrich spheres, where the neck of (S+d2) closes.

A second-order transition is one point on the trajectory (filled circle); a
first-order one jumps, so its point appears twice (open circles) joined by a dashed
tie line from the σ (Transition.sigma_before/after) and the p of the two candidate
branches at the transition's Δ.  Point 3 is the thesis's "jump along the (σ, p) line of
a sphere of radius R1 = R2" from the parabola to the l = 2 threshold: that sphere
line, p = (1 + 2σ)/R − 2/R² (3.28), is drawn dotted under its tie line.  Numbers as
in Fig. 3.7.  Insets: the (N) → (S+s) end on σ = 1/2 (the tie line of point 1 runs
almost along (N): both sides lie close to the sphere line of the large sphere,
R ≈ 4), and the (S+d2) → (S+2s) end on σ = p.

    python examples/fig_3_9_sigma_p_v272.py
    python examples/fig_3_9_sigma_p_v272.py --quick
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, save_figure
from fig_3_7_energy_v272 import (
    COLOURS,
    VOLUME,
    branches,
    intervals,
    point_labels,
    print_table,
    side_values,
    sweep,
)
from matplotlib.figure import Figure

from vesfem.theory.multiplets import multiplet
from vesfem.theory.perturbation import bifurcation_line


def draw(ax, res, br, ivals, num, inset=False):
    trs = res["transitions"]
    s = np.linspace(-3.0, 3.0, 2000)
    ax.fill_between(s, (1 + 2 * s) ** 2 / 8, 10.0, color="0.92", lw=0, zorder=0)
    ax.plot(s, (1 + 2 * s) ** 2 / 8, "k-", lw=0.9,
            label=None if inset else "p = (1+2σ)²/8 (3.30): no spheres above")
    r0 = np.geomspace(1.0, 1e4, 4000)
    s2, p2 = bifurcation_line(2, r0)
    ax.plot(s2, p2, "-", color="0.35", lw=0.9, label=None if inset else "l = 2 threshold (3.38)")
    ax.plot([0.5, 0.5], [-10.0, 0.5], "--", color="0.35", lw=0.9,
            label=None if inset else "σ = 1/2 (kissing, unequal spheres)")
    ax.plot(s, s, "-.", color="0.35", lw=0.9, label=None if inset else "σ = p (Helfrich spheres)")

    for ph, lo, hi in ivals:
        if ph not in br:
            continue
        b = br[ph]
        if hi > lo:
            d = np.linspace(max(lo, b.lo), min(hi, b.hi), num)
            f = b(d)
            ax.plot(f[:, 1], f[:, 2], "-", color=COLOURS.get(ph, "k"), lw=2.4, zorder=3,
                    label=None if inset else f"({ph})")
            pts = [q for q in b.points if lo <= q.excess_area <= hi and q.phase == ph]
            ax.plot([q.sigma for q in pts], [q.pressure for q in pts], ".",
                    color=COLOURS.get(ph, "k"), ms=4, zorder=4)
    first_order = [t for t in trs if t.order == 1] or [None]
    for name, t in zip(point_labels(trs), trs, strict=True):
        before, after = side_values(br, t)
        if t.before == "S":   # S is one point: the l = 2 point of the sphere R0 = R_V
            before = np.array([t.energy, t.sigma_before, br["S"].points[0].pressure])
        # σ from the transition, p from the candidate curves
        a = (t.sigma_before, before[2])
        z = (t.sigma_after, after[2])
        if t.order == 1:
            ax.plot([a[0], z[0]], [a[1], z[1]], "--", color="0.15", lw=0.9, zorder=2.5,
                    label=None if (inset or t is not first_order[0]) else
                    "first-order tie line (dashed)")
            for xy in (a, z):
                ax.plot(*xy, "o", ms=7, mfc="white", mec="k", mew=1.3, zorder=6)
        else:
            ax.plot(*z, "o", ms=7, mfc="k", mec="k", zorder=6)
        for xy, ha, off in ((a, "right", (-6, 5)), (z, "left", (6, 5))):
            if t.order == 2 and xy is a:
                continue
            ax.annotate(name, xy, xytext=off, textcoords="offset points", ha=ha,
                        fontsize=8 if inset else 10, fontweight="bold", zorder=7)
        if (t.before, t.after) == ("S+s", "E+s") and not inset:
            # the sphere of radius R1 = R2 (the parabola point), (3.28)
            m = multiplet(VOLUME, t.delta, 1)
            sig = np.linspace(-1.0, 1.0, 50)
            ax.plot(sig, (1 + 2 * sig) / m.R2 - 2 / m.R2**2, ":", color="C1", lw=1.0, zorder=2,
                    label=f"sphere line R = {m.R2:.2f} (3.28)")


def main(argv=None):
    args = parse_args(__doc__, argv)
    res = sweep(args)
    print_table(res)
    br = branches(res)
    ivals = intervals(res)
    num = 200 if args.quick else 800
    for name, t in zip(point_labels(res["transitions"]), res["transitions"], strict=True):
        before, after = side_values(br, t)
        if t.before == "S":
            before = np.array([t.energy, t.sigma_before, br["S"].points[0].pressure])
        print(f"  point {name:>4s}: (σ, p) {t.before:>5s} ({t.sigma_before:7.4f}, {before[2]:7.4f})"
              f"  ->  {t.after:5s} ({t.sigma_after:7.4f}, {after[2]:7.4f})"
              f"   [σ of the candidate curves: {before[1]:7.4f}, {after[1]:7.4f}]")

    fig = Figure(figsize=(9.5, 9.0), dpi=100 if args.quick else 150)
    ax = fig.add_subplot()
    draw(ax, res, br, ivals, num)
    ax.set_xlim(-0.7, 0.75)
    ax.set_ylim(-0.3, 0.6)
    ax.set_xlabel("σ = Σ/κC0²")
    ax.set_ylabel("p = P/κC0³")
    ax.grid(alpha=0.25)
    ax.set_title(f"Fig. 3.9: (σ, p) trajectory, V = {VOLUME:g} (R_V = {res['radius_v']:.2f}), "
                 "0 ≤ Δ ≤ 0.35.  Open circles + dashed tie lines: first order; "
                 "filled: second order",
                 fontsize=9)
    ax.legend(fontsize=8, loc="upper center", ncol=3, bbox_to_anchor=(0.5, -0.08))

    zooms = (([0.64, 0.05, 0.34, 0.36], (0.47, 0.60), (0.36, 0.42),
              "(E) → (N) → (S+s): (N) ends on σ = 1/2\n(tie line 1 runs along (N))"),
             ([0.04, 0.56, 0.34, 0.36], (0.25, 0.32), (0.255, 0.295),
              "(E+s) → (S+d2) → (S+2s): (S+d2) ends on σ = p"))
    for box, xlim, ylim, title in zooms:
        ins = ax.inset_axes(box)
        draw(ins, res, br, ivals, num, inset=True)
        ins.set_xlim(*xlim)
        ins.set_ylim(*ylim)
        ins.tick_params(labelsize=7)
        ins.grid(alpha=0.25)
        ins.set_title(title, fontsize=8)
        ax.indicate_inset_zoom(ins, edgecolor="0.5")
    save_figure(fig, args.out / "fig_3_9_sigma_p_v272.png")


if __name__ == "__main__":
    main()
