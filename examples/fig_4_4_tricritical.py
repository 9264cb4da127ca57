"""Thesis Figs. 4.4 and 4.7: the tricritical points of the ADE model.

At each v the bifurcation C of the pear branch from the up/down-symmetric branch is
found by branch switching (the FEM loss of stability of the symmetric branch, then a
pear seeded just past it followed in m down to C: vesfem.phases.budding.tricritical), and v is
the tricritical point of the α with α_T(v) = −G_a''(v, m_C) (4.25), at
m0_T = m_C + 2c̄0_C/α_T ((4.42), c0 = 0).
Left: α_T(v); right: the tricritical points (v_T, m0_T) in the (v, m0) plane, with the
thesis's α ∈ {1, 2, 4, 10, 50} marked where they fall inside the computed range.  The
script prints the table and α1, the α at which v_T = 0.72 (the thesis finds ≈ 1.2);
the thesis followed T up to α = 6.5.  Third panel (Fig. 4.7): m̂0 = m0 v of the
temperature trajectories through T and E (4.49) against α, which sort the budding
scenarios of Sec. 4.4.1; they cross at α2 (the thesis: 6.5 < α2 < ∞).  (C^pear in the
(v, Δa) plane of the ΔA model is drawn by fig_4_1_da_diagram.py.)

    python examples/fig_4_4_tricritical.py
    python examples/fig_4_4_tricritical.py --quick
    python examples/fig_4_4_tricritical.py --db results.sqlite   # C kept for a rerun
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure

from vesfem.phases.budding.tricritical import alpha_2, tricritical_line, tricritical_point

ALPHAS = (1.0, 2.0, 4.0, 10.0, 50.0)


def compute(quick: bool, db=None) -> dict:
    """The tricritical line and the points of :data:`ALPHAS` on it; each bifurcation C
    from, or to, the results database ``db``."""
    volumes = [0.76, 0.82, 0.87] if quick else [0.72, 0.74, 0.76, 0.78, 0.80, 0.82, 0.84,
                                                0.86, 0.88, 0.90, 0.92, 0.94, 0.96, 0.97, 0.971,
                                                0.972]
    line = tricritical_line(volumes, db=db)
    return {"line": line, "points": {a: tricritical_point(a, line) for a in ALPHAS},
            "alpha_2": alpha_2(line)}


def main(argv=None):
    args = parse_args(__doc__, argv)
    out = compute(args.quick, args.db)
    print("v        m_C        c̄0_C      α_T       m0_T")
    for r in out["line"]:
        tail = "" if r["alpha_T"] is None else f"{r['alpha_T']:8.4f}  {r['m0_T']:9.5f}"
        print(f"{r['v']:.4f}  {r['m_C']:9.5f}  {r['c0_bar_C']:8.5f}  {tail}")
    ends = [r for r in out["line"] if r["alpha_T"] is not None]
    if ends and ends[0]["v"] == 0.72:
        print(f"α1 (v_T = 0.72): {ends[0]['alpha_T']:.4f}")
    fig = Figure(figsize=(13.5, 4.2), dpi=100 if args.quick else 150)
    a1, a2, a3 = (fig.add_subplot(1, 3, k) for k in (1, 2, 3))
    v = np.array([r["v"] for r in ends])
    a1.plot(v, [r["alpha_T"] for r in ends], "o-", color="C0")
    a1.set_xlabel("reduced volume v")
    a1.set_ylabel("α_T = −G_a''(v, m_C)")
    a1.set_title("α at which v is the tricritical point (4.25)")
    a2.plot(v, [r["m0_T"] for r in ends], "o-", color="C0", label="T(α)")
    for alpha, point in out["points"].items():
        if point is not None:
            print(f"α = {alpha:g}: v_T = {point[0]:.4f}, m0_T = {point[1]:.5f}")
            a2.plot(*point, "s", ms=7, label=f"α = {alpha:g}")
        else:
            print(f"α = {alpha:g}: outside the computed range of α_T")
    a2.set_xlabel("reduced volume v")
    a2.set_ylabel("m0_T")
    a2.legend(fontsize=8)
    alpha = np.array([r["alpha_T"] for r in ends])
    a3.plot(alpha, [r["m0_T"] * r["v"] for r in ends], "o-", label="m̂0_T (through T)")
    grid = np.geomspace(alpha.min(), alpha.max(), 100)
    a3.plot(grid, 4 * np.pi + 4 / grid, "k-", label="m̂0_E = 4π + 4/α (through E)")
    if out["alpha_2"] is not None:
        a3.axvline(out["alpha_2"], color="0.5", ls=":", label=f"α2 = {out['alpha_2']:.2f}")
        print(f"α2 (m̂0_T = m̂0_E): {out['alpha_2']:.3f}")
    a3.set_xscale("log")
    a3.set_xlabel("α")
    a3.set_ylabel("m̂0 = m0 v")
    a3.legend(fontsize=8)
    save_figure(fig, args.out / "fig_4_4_tricritical.png")
    return out


if __name__ == "__main__":
    main()
