"""The SC phase diagram in the (v, c0) plane (Seifert, Berndl and Lipowsky 1991, Fig. 8;
R_A = 1 units) from traced fixed-c0 sections (vesfem.phases.plane): at every c0 the
prolate, oblate, stomatocyte and (c0 > 0) pear/budded branches are followed in v by
pseudo-arclength through their folds, the first-order lines D^ob, D^sto and D^pear are
located on solved shapes (Brent on the energy difference), L^pear and L^sto are the
kissing spheres, and the folds M^... and bifurcations C^sto, M^pro are solved where
they are.  Each grid point is coloured by its lowest-energy branch.  The script prints
the lines.

    python examples/fig_sbl_phase_diagram.py            # c0 = -2 ... 4, ~5 min on 2 cores
    python examples/fig_sbl_phase_diagram.py --quick    # c0 = 0: prolate and oblate only
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure

from vesfem.phases.plane.diagram import plane_diagram
from vesfem.viz.plots import draw_plane


def compute(quick: bool, db=None) -> dict:
    """The diagram (one c0 and the two symmetric branches in the quick form)."""
    if quick:
        return plane_diagram([0.0], [0.6, 0.65, 0.7], workers=1,
                             branches=("prolate", "oblate"))
    return plane_diagram(list(np.linspace(-2.0, 4.0, 13)),
                         list(np.round(np.linspace(0.5, 0.95, 10), 3)), db=db)


def main(argv=None):
    args = parse_args(__doc__, argv)
    diagram = compute(args.quick, db=args.meshes / "sbl_plane.sqlite")
    for line in diagram["lines"]:
        print(f"{line['name']:<7} {line['kind']:<12} " + ", ".join(
            f"(v = {v:.5f}, c0 = {c0:g})" for v, c0 in line["points"]))
    fig = Figure(figsize=(6.4, 5.2), dpi=100 if args.quick else 150)
    draw_plane(fig.add_subplot(), diagram)
    save_figure(fig, args.out / "fig_sbl_phase_diagram.png")
    return diagram


if __name__ == "__main__":
    main()
