"""The ΔA (v, Δa) diagram beyond budding (Fig. 4.1 completed) and the ADE (v, m0)
diagrams at α = 1.4 and 4 (c0 = 0) with the oblates, discocytes and stomatocytes.

At each v the SC prolate, oblate and stomatocyte branches are followed in c0 by
pseudo-arclength through their folds; each is a ΔA branch G(m) (4.3)-(4.4), and an ADE
branch W(m0) by (4.13)-(4.15) (vesfem.phases.ade_plane).  The lowest branch labels the
regions; the transitions are solved: D^ob (prolate/oblate) and D^sto by Brent's method
on the energy difference of shapes solved at that m (ΔA) or m0 (ADE), C^sto where the
stomatocytes leave the oblates.  In the full form the pear branch adds the budding
lines (D^pear, M^pear, L^pear) above v = 0.72.  The script prints the numbers.

    python examples/fig_ade_plane.py
    python examples/fig_ade_plane.py --quick
    python examples/fig_ade_plane.py --db branches.sqlite   # branches kept for a rerun
"""
from __future__ import annotations

import math

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure

from vesfem.phases.ade_plane.ade_plane import ade_plane
from vesfem.phases.ade_plane.da_plane import da_plane
from vesfem.theory.vesiculation import inner_limit_volume, limit_volume

ALPHAS = (1.4, 4.0)
COLOURS = {"prolate": "tab:blue", "oblate": "tab:green", "stomatocyte": "tab:red",
           "pear": "tab:purple", "none": "0.85"}


def compute(quick: bool, db=None) -> dict:
    """The ΔA diagram and the ADE diagrams at :data:`ALPHAS` (one volume, necks closed
    to 0.05 R_A, in the quick form); the branches from, or to, the database ``db``."""
    if quick:
        volumes, kw, pear = [0.64], {"family_kwargs": {"neck_end": 0.05}}, False
    else:
        volumes, kw, pear = [0.6, 0.64, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95], {}, True
    workers = 1 if quick else None
    return {"da": da_plane(volumes, db=db, workers=workers, **kw),
            "ade": {a: ade_plane(volumes, a, db=db, workers=workers, with_pear=pear, **kw)
                    for a in ALPHAS}}


def _regions(ax, rows, key_scale=1.0):
    for r in rows:
        for g in r["regions"]:
            lo, hi = (x * key_scale for x in g["range"])
            ax.plot([r["v"], r["v"]], [lo, hi], color=COLOURS.get(g["branch"], "k"), lw=6,
                    solid_capstyle="butt", alpha=0.5)


def main(argv=None):
    args = parse_args(__doc__, argv)
    out = compute(args.quick, args.db)
    print("ΔA: v, C^sto Δa, first-order transitions (Δa, from -> to)")
    for r in out["da"]["rows"]:
        c = r["C_sto"]
        print(f"  {r['v']:.3f}  C^sto {c['delta_a'] if c else None}  " + "  ".join(
            f"{t['delta_a']} {t['from']}->{t['to']}" for t in r["transitions"]))
    for a, d in out["ade"].items():
        print(f"ADE α = {a:g}: v, transitions (name m0)")
        for r in d["rows"]:
            print(f"  {r['v']:.3f}  " + "  ".join(f"{t['name']} {t['m0']}"
                                                  for t in r["transitions"]))
    fig = Figure(figsize=(15.0, 5.0), dpi=100 if args.quick else 150)
    ax = fig.add_subplot(1, 3, 1)
    _regions(ax, out["da"]["rows"])
    da = np.linspace(1.0, math.sqrt(2.0), 100)
    ax.plot(limit_volume(da), da, "k-", lw=1, label="L^pear (4.26)")
    inner = np.linspace(0.0, 1.0, 100)
    ax.plot(inner_limit_volume(inner), inner, "k--", lw=1, label="L^sto")
    if out["da"]["C_sto_computed"]:
        pts = np.array(out["da"]["C_sto_computed"])
        ax.plot(pts[:, 0], pts[:, 1], "s-", color="tab:red", label="C^sto")
    for name, pts in out["da"]["transitions"].items():
        pts = np.array(pts)
        ax.plot(pts[:, 0], pts[:, 1], "o-", label=f"D {name}")
    ax.set_xlabel("reduced volume v")
    ax.set_ylabel("Δa")
    ax.set_title("ΔA model (v, Δa)")
    ax.set_xlim(0.55, 1.0)
    ax.set_ylim(0.4, 1.5)
    for i, (a, d) in enumerate(out["ade"].items()):
        ax = fig.add_subplot(1, 3, 2 + i)
        _regions(ax, d["rows"])
        for name, pts in d["lines"].items():
            pts = np.array(pts)
            ax.plot(pts[:, 0], pts[:, 1], "o-", ms=3, label=name)
        ax.set_xlabel("reduced volume v")
        ax.set_ylabel("m0")
        ax.set_title(f"ADE model, α = {a:g}, c0 = 0")
        ax.set_xlim(0.55, 1.0)
        ax.set_ylim(6.0, 22.0)
        ax.legend(fontsize=7, loc="upper left")
    for name, colour in COLOURS.items():
        fig.axes[0].plot([], [], color=colour, lw=6, alpha=0.5, label=f"lowest: {name}")
    fig.axes[0].legend(fontsize=7, loc="lower right")
    save_figure(fig, args.out / "fig_ade_plane.png")
    return out


if __name__ == "__main__":
    main()
