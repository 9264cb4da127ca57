"""Fixed-c0 sections of the SC model in v at c0 = 2.4 and c0 = 3 (R_A = 1 units): F(v) of
the prolate, pear and budded branches, as in the classic SC budding diagrams (the
thesis's Ref. [27]; chapter 4's α → 0 limit).

Each branch is traced in v by pseudo-arclength through its folds
(vesfem.phases.plane.section): the pear path leaves the prolates at M^pro (a pitchfork:
the prolates lose stability there), rises to its fold M^pear and comes back as the
budded shapes, whose neck closes towards L^pear (the kissing spheres, c̄0_L(v) = c0,
(4.26)).  D^pear (budded and prolate energies cross, first order) is located on solved
shapes by Brent's method.  The script prints the rows and the located points.

    python examples/fig_sc_sections.py
    python examples/fig_sc_sections.py --quick
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure

from vesfem.phases.plane.section import traced_section
from vesfem.viz.plots import draw_section

C0 = (2.4, 3.0)
BRANCHES = ("prolate", "pear")


def compute(quick: bool) -> dict:
    """Both sections (two volumes in the quick form), by c0."""
    volumes = [0.78, 0.84] if quick else list(np.round(np.arange(0.72, 0.961, 0.02), 3))
    return {c0: traced_section(c0, volumes, branches=BRANCHES) for c0 in C0}


def main(argv=None):
    args = parse_args(__doc__, argv)
    sections = compute(args.quick)
    fig = Figure(figsize=(12.8, 4.8), dpi=100 if args.quick else 150)
    names = ("prolate", "pear", "budded")
    for i, (c0, s) in enumerate(sections.items()):
        print(f"c0 = {c0:g}")
        print("  v       prolate   pear      budded    (E/8π)")
        for row in s["rows"]:
            print(f"  {row['v']:.3f}  " + "  ".join(
                "   —    " if row.get(k) is None else f"{row[k]:.5f}" for k in names))
        for t in s["transitions"]:
            print(f"  {t['name']:<7} v = {t['v']:.5f}  {t['from']} -> {t['to']}, order "
                  f"{t['order']}, E/8π = {t['energy_over_8pi']:.5f}")
        for b in s["branch_points"]:
            print(f"  {b['name']:<7} v = {b['v']:.5f}  {b['kind']} ({b['branch']}), "
                  f"E/8π = {b['energy_over_8pi']:.5f}")
        for name, reason in s["missing"].items():
            print(f"  no {name}: {reason}")
        draw_section(fig.add_subplot(1, len(sections), i + 1), s)
    save_figure(fig, args.out / "fig_sc_sections.png")
    return sections


if __name__ == "__main__":
    main()
