"""Thesis Fig. 4.5: the (α, c0, m0) budding and vesiculation sheets of the ADE model at
v = 0.8, and the SC (α → 0) and ΔA (α → ∞) limits of Secs. 4.2.2 and 4.3.

The ΔA branches at v = 0.8 are computed once (vesfem.phases.budding.ade_sheets.budding_sheets)
and mapped onto m0 for every α: the budding is continuous (C^pear, (4.22)) for
α > α_T(0.8) and discontinuous (D^pear, equal W (4.39)–(4.40)) below; vesiculation is
L^pear (4.26).  A c0 ≠ 0 shifts both by −2c0/α (4.38), (4.41), which makes the sheets.
Left: the sheets, clipped to an m0 window as in the thesis; the budding sheet splits
along c0 = c̄0_D, the SC budding point, computed from the same branches as the crossing
of their SC energies.  Middle: the ΔA limit, m0(α) against 1/α, reaching m_C and
m_L = 4πΔa_L.  Right: the SC limit, m0_D(α) − 2c̄0_D/α against α, reaching the m0 of the
point P, (m_s,D + m_a,D)/2 (4.31), linearly in α.  The script prints the table.

    python examples/fig_4_5_ade_sheets.py
    python examples/fig_4_5_ade_sheets.py --quick
    python examples/fig_4_5_ade_sheets.py --db branches.sqlite   # branches kept for a rerun
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure

from vesfem.phases.budding.ade_sheets import budding_sheets

V = 0.8
WINDOW = (10.0, 30.0)   # the m0 range drawn in the left panel


def compute(quick: bool, db=None) -> dict:
    """The sheets at v = 0.8 (four α in the quick form); the ΔA branches from, or to,
    the results database ``db``."""
    alphas = ([0.25, 0.5, 2.0, 10.0] if quick else
              [0.0625, 0.125, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 10.0, 20.0, 50.0])
    return budding_sheets(V, alphas, db=db)


def _sheet(ax, alpha, m0, c0, colour):
    """m0(α) − 2c0/α over the computed α and a c0 grid, drawn against log10 α, NaN
    outside the m0 window."""
    a, c = np.meshgrid(alpha, c0, indexing="ij")
    z = m0[:, None] - 2.0 * c / a
    z[(z < WINDOW[0]) | (z > WINDOW[1])] = np.nan
    ax.plot_surface(np.log10(a), c, z, color=colour, alpha=0.6, linewidth=0)


def main(argv=None):
    args = parse_args(__doc__, argv)
    out = compute(args.quick, args.db)
    sc = out["sc"]
    print(f"v = {V}: α_T = {out['alpha_T']:.4f}, m_C = {out['m_C']:.5f}, "
          f"m_L = {out['m_L']:.5f}, c̄0_L = {out['c0_bar_L']:.5f}")
    print(f"SC budding: c̄0_D = {sc['c0_bar_D']:.5f}, m_s,D = {sc['m_s_D']:.5f}, "
          f"m_a,D = {sc['m_a_D']:.5f}; P at m0 = {out['P'][2]:.5f}")
    print("α        kind  m0_budding   m0_limit   m0_D − 2c̄0_D/α − m0_P")
    for r in out["rows"]:
        gap = r["m0_budding"] - 2.0 * sc["c0_bar_D"] / r["alpha"] - out["P"][2]
        tail = f"{gap:+.5f}" if r["kind"] == "D" else ""
        print(f"{r['alpha']:<8g} {r['kind']}     {r['m0_budding']:9.5f}  {r['m0_limit']:9.5f}"
              f"   {tail}")
    alpha = np.array([r["alpha"] for r in out["rows"]])
    budding = np.array([r["m0_budding"] for r in out["rows"]])
    limit = np.array([r["m0_limit"] for r in out["rows"]])
    fig = Figure(figsize=(16.0, 5.0), dpi=100 if args.quick else 150)
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    c0 = np.linspace(0.0, 5.0, 101)
    drawn = alpha <= 10.0
    _sheet(ax, alpha[drawn], budding[drawn], c0, "C0")
    _sheet(ax, alpha[drawn], limit[drawn], c0, "C1")
    low = np.log10(alpha.min())
    ax.plot([low, low], [sc["c0_bar_D"]] * 2, [WINDOW[0], out["P"][2]], "k:", lw=1)
    ax.scatter([low], [sc["c0_bar_D"]], [out["P"][2]], color="k", s=20)
    ax.text(low, sc["c0_bar_D"], out["P"][2], " P (α → 0)")
    ax.set_xlabel("log10 α")
    ax.set_ylabel("c0")
    ax.set_zlabel("m0")
    ax.set_zlim(*WINDOW)
    ax.set_title(f"budding (blue) and vesiculation (orange), v = {V}")
    b = fig.add_subplot(1, 3, 2)
    shown = alpha >= 1.0
    b.plot(1.0 / alpha[shown], budding[shown], "o-", label="budding, c0 = 0")
    b.plot(1.0 / alpha[shown], limit[shown], "s-", label="vesiculation L^pear (4.26)")
    b.axhline(out["m_C"], color="C0", ls=":", label="ΔA: m_C")
    b.axhline(out["m_L"], color="C1", ls=":", label="ΔA: m_L = 4πΔa_L")
    if out["alpha_T"] is not None:
        b.axvline(1.0 / out["alpha_T"], color="0.5", lw=0.8, label="1/α_T")
    b.set_xlabel("1/α")
    b.set_ylabel("m0")
    b.set_title("the ΔA limit α → ∞")
    b.legend(fontsize=8)
    c = fig.add_subplot(1, 3, 3)
    d = np.array([r["kind"] == "D" for r in out["rows"]])
    c.plot(alpha[d], budding[d] - 2.0 * sc["c0_bar_D"] / alpha[d], "o-",
           label="m0_D − 2c̄0_D/α (computed)")
    c.axhline(out["P"][2], color="k", ls=":", label="(m_s,D + m_a,D)/2 (P)")
    c.set_xlabel("α")
    c.set_ylabel("m0")
    c.set_title("the SC limit α → 0 (4.31)")
    c.legend(fontsize=8)
    save_figure(fig, args.out / "fig_4_5_ade_sheets.png")
    return out


if __name__ == "__main__":
    main()
