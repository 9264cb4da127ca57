"""Fixed-c0 sections of the SC model in v at c0 = 2.4 and c0 = 3 (R_A = 1 units): F(v) of
the prolate, pear and budded branches, as in the classic SC budding diagrams (the
thesis's Ref. [27]; chapter 4's α → 0 limit).

At every v the ΔA pear branch of the vesiculation limit is computed once and its roots
c̄0(m) = c0 are solved with the SC equations (vesfem.phases.budding.section): "budded" where
c̄0 rises with m, "pear" (the saddle) where it falls.  Marked: D^pear (budded and
prolate energies cross, first order), L^pear (the budded neck closes, c̄0_L(v) = c0,
(4.26)), M^pro (the pear branch leaves the prolates, FEM loss of stability) and M^pear
(pear and budded merge at the minimum of c̄0).  The script prints the tables.

    python examples/fig_sc_sections.py
    python examples/fig_sc_sections.py --quick
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure

from vesfem.phases.budding.section import fixed_c0_sections
from vesfem.viz.plots import draw_section

C0 = (2.4, 3.0)


def compute(quick: bool) -> dict:
    """Both sections (two volumes in the quick form)."""
    volumes = [0.80, 0.86] if quick else list(np.round(np.arange(0.72, 0.961, 0.02), 3))
    return fixed_c0_sections(C0, volumes)


def main(argv=None):
    args = parse_args(__doc__, argv)
    sections = compute(args.quick)
    fig = Figure(figsize=(12.8, 4.8), dpi=100 if args.quick else 150)
    for i, (c0, s) in enumerate(sections.items()):
        print(f"c0 = {c0:g}")
        print("  v       prolate   pear      budded    (E/8π)")
        lines = {k: dict(map(tuple, s["branches"][k])) for k in ("prolate", "pear", "budded")}
        for v in sorted(lines["prolate"]):
            row = [lines[k].get(v) for k in ("prolate", "pear", "budded")]
            print(f"  {v:.3f}  " + "  ".join("   —    " if x is None else f"{x:.5f}"
                                             for x in row))
        for t in s["transitions"]:
            print(f"  {t['name']:<7} v = {t['v']:.5f}  {t['from']} -> {t['to']}, order "
                  f"{t['order']}, E/8π = {t['energy_over_8pi']:.5f}")
        for b in s["branch_points"]:
            print(f"  {b['name']:<7} v = {b['v']:.5f}  {b['kind']} ({b['branch']}), "
                  f"E/8π = {b['energy_over_8pi']:.5f}")
        draw_section(fig.add_subplot(1, len(sections), i + 1), s)
    save_figure(fig, args.out / "fig_sc_sections.png")
    return sections


if __name__ == "__main__":
    main()
