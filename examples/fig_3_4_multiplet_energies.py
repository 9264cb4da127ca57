"""Thesis Fig. 3.4: energy E(Δ) of the sphere multiplets S+ns at fixed volume.

Panel (a) V = 272 (R_V = 4.02), panel (b) V = 2723 (R_V = 8.66), SC model in
C0 = 1 units, E in units of κ.  Each S+ns is one large sphere R1 plus n equal
small spheres R2 with common (σ, p) (3.27), R1³ + nR2³ = R_V³,
R1² + nR2² = R_V²(1 + Δ), E = 2π(2 − R1)² + n·2π(2 − R2)² (3.25, 3.32); the
curve ends where all radii are equal, Δ = (n+1)^(1/3) − 1 (open circle).  Marked on
each curve: the kissing points σ = 1/2 (unequal spheres, (3.24)) and σ = p (a Helfrich
sphere, R = 2) (vesfem.theory.multiplets.multiplet_special_points).  The sphere S,
E = 2π(2 − R_V)², sits at Δ = 0 (black square).

As the caption says: for the small volume the curves of successive n do not
intersect; for the larger volume they do.  The script prints the crossings it finds.

    python examples/fig_3_4_multiplet_energies.py
    python examples/fig_3_4_multiplet_energies.py --quick
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure

from vesfem.core.units import radius_of_volume
from vesfem.theory.multiplets import multiplet_energy_curve, multiplet_special_points
from vesfem.theory.spheres import sphere_energy

VOLUMES = (272.0, 2723.0)
N_MAX = 6


def crossings(curves, n1, n2):
    """Δ where the S+n1s and S+n2s curves cross (common Δ range, linear interpolation)."""
    a, b = curves[n1], curves[n2]
    hi = min(a["excess_area"].max(), b["excess_area"].max())
    lo = max(a["excess_area"].min(), b["excess_area"].min())
    d = np.linspace(lo, hi, 4000)
    diff = np.interp(d, a["excess_area"], a["energy"]) - np.interp(d, b["excess_area"], b["energy"])
    k = np.nonzero(np.sign(diff[:-1]) != np.sign(diff[1:]))[0]
    return d[k]


def main(argv=None):
    args = parse_args(__doc__, argv)
    num = 120 if args.quick else 1500
    fig = Figure(figsize=(11.0, 4.6), dpi=100 if args.quick else 150)
    for panel, volume in enumerate(VOLUMES):
        ax = fig.add_subplot(1, 2, panel + 1)
        r_v = radius_of_volume(volume)
        curves = {}
        for n in range(1, N_MAX + 1):
            c = multiplet_energy_curve(volume, n=n, num=num)
            curves[n] = c
            (line,) = ax.plot(c["excess_area"], c["energy"], "-", lw=1.4,
                              label=f"S+{n}s" if n > 1 else "S+s")
            ax.plot(c["excess_area"][-1:], c["energy"][-1:], "o", color=line.get_color(),
                    mfc="white", ms=5)
            sp = multiplet_special_points(volume, n=n, num_scan=400 if args.quick else 4001)
            for m in sp["sigma_half"]:
                ax.plot([m.excess_area], [m.energy], "v", color="k", ms=5)
            for m in sp["sigma_eq_p"]:
                ax.plot([m.excess_area], [m.energy], "D", color="k", ms=4, mfc="white")
        e0 = sphere_energy(r_v)
        ax.plot([0.0], [e0], "ks", ms=5)
        ax.plot([], [], "kv", ms=5, label="σ = 1/2")
        ax.plot([], [], "kD", ms=4, mfc="white", label="σ = p")
        ax.plot([], [], "ks", ms=5, label="sphere S")
        ax.set_xlim(0.0, (N_MAX + 1) ** (1 / 3) - 1 + 0.02)
        if panel == 1:   # zoom on the crossings
            lo = min(c["energy"].min() for c in curves.values())
            ax.set_ylim(lo - 5.0, e0 + 45.0)
        ax.set_xlabel("Δ (excess area, A = 4πR_V²(1+Δ))")
        ax.set_ylabel("E / κ")
        ax.set_title(f"({'ab'[panel]}) V = {volume:g}  (R_V = {r_v:.2f})", fontsize=10)
        ax.grid(alpha=0.25)
        ax.legend(fontsize=7.5, ncol=2, loc="upper right")
        found = {(n, n + 1): crossings(curves, n, n + 1) for n in range(1, N_MAX)}
        text = ", ".join(f"S+{a}s×S+{b}s at Δ = {x[0]:.4f}"
                         for (a, b), x in found.items() if len(x))
        print(f"V = {volume:g}: successive curves cross: {text or 'none'}")
    fig.suptitle("Fig. 3.4: sphere-multiplet energies E(Δ) at fixed volume "
                 "(SC, C0 = 1 units)",
                 fontsize=11)
    save_figure(fig, args.out / "fig_3_4_multiplet_energies.png")


if __name__ == "__main__":
    main()
