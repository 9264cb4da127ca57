"""Thesis Fig. 4.2: the ADE budding diagram in the (v, m0) plane at α = 4, c0 = 0.

Every line comes from solved shapes (R_A = 1 units): at each v the ΔA pear branch is
followed in m by pseudo-arclength from its lower end to a narrow neck, the symmetric
branch in c0, and both are mapped onto m0 by (4.13)-(4.14)
(vesfem.phases.budding.ade_diagram.budding_diagram), and C by branch switching at the FEM loss
of stability of the symmetric branch.  C^pear (continuous, (4.22)) turns into the
prolate spinodal M^pro beyond the tricritical point T where G_a''(m_C) = −α (4.25);
D^pear is the equal-W line (4.39)-(4.40), M^pear the pear spinodal (4.23)-(4.24), and
L^pear the vesiculation limit, drawn in closed form (4.26) with the values extrapolated
from the computed necks on it; E is its end point.  Thin lines: temperature trajectories
m0 = m̂0/v (4.48), among them those through T and E (4.49) (Fig. 4.6).  The script
prints T and, per v, how far the computed L^pear lies from (4.26).

    python examples/fig_4_2_ade_budding.py
    python examples/fig_4_2_ade_budding.py --quick
    python examples/fig_4_2_ade_budding.py --db branches.sqlite   # branches kept for a rerun
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, wrote

from vesfem.phases.budding.ade_diagram import budding_diagram
from vesfem.phases.budding.tricritical import special_trajectories
from vesfem.viz.plots import plot_budding_diagram

ALPHA = 4.0


def compute(quick: bool, db=None) -> dict:
    """The diagram at α = 4 (two volumes in the quick form); its ΔA branches from, or
    to, the results database ``db``."""
    volumes = [0.8, 0.85] if quick else list(np.linspace(0.76, 0.92, 9))
    return budding_diagram(volumes, ALPHA, db=db)


def main(argv=None):
    args = parse_args(__doc__, argv)
    diagram = compute(args.quick, args.db)
    for r in diagram["rows"]:
        print(f"v = {r['v']:.4f}  lower end: {r['lower_end']}  G_a''(m_C) = {r['g2_C']:.4f}  "
              f"L computed − (4.26) = {r['L_computed'] - r['L']:.2e}")
    print("tricritical point T:", diagram["tricritical"])
    trajectories = {f"m̂0 = {m:g}": m for m in (13.0, 13.5, 14.0)}
    e_hat = special_trajectories(ALPHA, [])["E"]
    trajectories["E"] = e_hat
    if diagram["tricritical"] is not None:
        trajectories["T"] = diagram["tricritical"][0] * diagram["tricritical"][1]
    wrote(plot_budding_diagram(diagram, args.out / "fig_4_2_ade_budding.png", trajectories))
    return diagram


if __name__ == "__main__":
    main()
