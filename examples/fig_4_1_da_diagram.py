"""Thesis Fig. 4.1: the phase diagram of the ΔA model in the (v, Δa) plane.

The lines of continuous up/down-symmetry breaking come from solved shapes: C^pear at
the bifurcation C of the pear branch from the prolates (dumbbells), Δa_C = m_C/4π, and
C^sto where the oblates lose stability to stomatocytes, both where the FEM second
variation of the SC symmetric branch at c0 = c̄0 first has a negative antisymmetric
mode (vesfem.phases.budding.da_diagram).  The vesiculation lines are closed forms: L^pear (4.26),
two spheres joined by a vanishing neck (external bud), and L^sto, a sphere holding an
inverted one (internal bud), both v = (3Δa − Δa³)/2.  The sphere is the point
(v, Δa) = (1, 1).  The script prints the computed points.

    python examples/fig_4_1_da_diagram.py
    python examples/fig_4_1_da_diagram.py --quick
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure

from vesfem.phases.budding.da_diagram import da_diagram


def compute(quick: bool) -> dict:
    """The diagram (three volumes per line in the quick form)."""
    if quick:
        return da_diagram([0.76, 0.87], [0.7, 0.9])
    return da_diagram([0.72, 0.76, 0.80, 0.84, 0.88, 0.92, 0.96],
                      [0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 0.97])


def main(argv=None):
    args = parse_args(__doc__, argv)
    out = compute(args.quick)
    print("C^pear: v, Δa_C, c̄0_C")
    for r in out["rows"]["pear"]:
        print(f"  {r['v']:.3f}  {r['m_C'] / (4 * np.pi):.6f}  {r['c0_bar_C']:.5f}")
    print("C^sto: v, Δa, c̄0")
    for r in out["rows"]["stomatocyte"]:
        print(f"  {r['v']:.3f}  {r['delta_a']:.6f}  {r['c0_bar']:.5f}")
    fig = Figure(figsize=(6.0, 5.0), dpi=100 if args.quick else 150)
    ax = fig.add_subplot()
    for key, label, fmt in (("L_pear", "L^pear (4.26)", "k-"), ("L_sto", "L^sto", "k--")):
        pts = np.array(out[key])
        ax.plot(pts[:, 0], pts[:, 1], fmt, lw=1.0, label=label)
    for key, label, fmt in (("C_pear", "C^pear (computed)", "o-"),
                            ("C_sto", "C^sto (computed)", "s-")):
        pts = np.array(out[key])
        ax.plot(pts[:, 0], pts[:, 1], fmt, label=label)
    ax.plot([1.0], [1.0], "k*", ms=9, label="sphere")
    ax.text(0.9, 1.2, "pears, budded", fontsize=8)
    ax.text(0.74, 1.06, "up/down symmetric:\nprolates, dumbbells, oblates", fontsize=8)
    ax.text(0.62, 0.95, "stomatocytes", fontsize=8)
    ax.set_xlim(0.55, 1.02)
    ax.set_ylim(0.75, 1.45)
    ax.set_xlabel("reduced volume v")
    ax.set_ylabel("reduced area difference Δa")
    ax.set_title("ΔA model (Fig. 4.1)")
    ax.legend(fontsize=8, loc="upper left")
    save_figure(fig, args.out / "fig_4_1_da_diagram.png")
    return out


if __name__ == "__main__":
    main()
