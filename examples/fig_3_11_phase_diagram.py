"""Thesis Fig. 3.11: the large-volume phase diagram of the SC model, with Table 3.1.

SC model, C0 = 1 units; Δ (A = 4πR_V²(1+Δ)) on the x axis, R_V (V = 4πR_V³/3)
on the y axis, from V = 2V_H (R_V = 2^(4/3)) to R_V = 10, Δ up to 0.7, as in the
thesis.  Everything comes from ``vesfem.phases.fixed_volume.diagram.phase_diagram``:

* lines: the quasi-analytic boundaries of Sec. 3.5 through the fourth
  vesiculation -- dashed first order ((E)→(N); (S+ns)→(E+ns) at
  Δ = (n+1)^(1/3) − 1; the crossings into (S+d_n) or (S+ns)), solid second
  order ((N)→(S+s) on σ = 1/2; (S+d_n)→(S+ns) on σ = p), dotted the (E+ns)
  kissing boundaries C_E + C_s = 1 (H_(n+1) to N_(n+1)); the (E+ns) curves use
  the perturbative ellipse energy (3.40)+(D.39);
* grey: Δ ≳ R_V/2 − 1, where the arguments of Sec. 3.5 do not apply;
* points: H_n (exact, filled), E_n, N_n, D_n^(u)/(l) computed here (open),
  with the thesis's Table 3.1 values as small crosses;
* coloured dots: transitions of the numerical fixed-volume sweeps
  (``vesfem.phases.fixed_volume.sequence.fixed_volume_sequence``), open = first order, filled =
  second
  order, at V = 272 (R_V = 4.02), R_V = 3.0, 3.5, 5.0, 6.0 and V = 2723 (R_V = 8.66);
  first-order transitions are solved crossings (``vesfem.phases.fixed_volume.crossings``).  A volume
  whose sweep fails is listed in the printed report and left out; the legend names the
  candidate phases that did not converge at a volume ("no ...") and the necked
  families that do not close onto their multiplet ("suspect").

The special points and the numerical transitions are printed.  Sweeps are stored
in the results database ``--meshes``/phases.sqlite (V = 272 is the sweep of
fig_3_7_energy_v272.py, same settings, so it is shared), so a rerun resumes; the full
run takes several minutes, ``--quick`` uses one volume, V = 272, at low resolution (about a minute).

    python examples/fig_3_11_phase_diagram.py
    python examples/fig_3_11_phase_diagram.py --quick
"""
from __future__ import annotations

import math

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure

from vesfem.phases.fixed_volume.diagram import R_V_MIN, phase_diagram


def _v(r):
    return round(4.0 * math.pi * r**3 / 3.0, 3)


# (V, Δ_max of the sweep).  The V = 272 sweep is the one of fig_3_7_energy_v272.py
# (same Δ_max, step and necks), shared through the database MESHES/phases.sqlite.
QUICK_SWEEP = {"step": 0.01, "necks": np.geomspace(0.3, 1e-3, 8)}
FULL_SWEEP = {"step": 0.005, "necks": None}


def volumes(quick):
    if quick:
        return [(272.0, 0.35)]
    return [(272.0, 0.35), (_v(3.5), 0.35), (_v(3.0), 0.35), (_v(5.0), 0.3), (_v(6.0), 0.3),
            (2723.0, 0.3)]


COLOURS = ["C3", "C0", "C2", "C1", "C4", "C5"]

# phase labels: (text, R_V, left boundary, right boundary, text position or None).
# The label goes midway between the two boundaries at that R_V (a number is a
# fixed Δ); thin phases get an arrow from the text position.
LABELS = [("(E)", 3.3, 0.0, "E-N", None),
          ("(N)", 2.75, "E-N", "N-S+s", (0.06, 2.62)),
          ("(S+s)", 4.3, "N-S+s", 2 ** (1 / 3) - 1, None),
          ("(E+s)", 4.0, 2 ** (1 / 3) - 1, "E+s-S+d2", (0.30, 3.05)),
          ("(S+d2)", 6.0, "S+s-S+d2", "S+d2-S+2s", (0.06, 6.7)),
          ("(S+2s)", 5.0, "S+d2-S+2s", "S+2s-S+3s", None),
          ("(E+2s)", 4.4, 3 ** (1 / 3) - 1, "E+2s-S+3s", (0.50, 3.35)),
          ("(S+d3)", 8.8, "S+2s-S+d3", "S+d3-S+3s (upper)", (0.24, 9.4)),
          ("(S+3s)", 5.3, "S+2s-S+3s", "S+3s-S+4s", None),
          ("(E+3s)", 4.5, 4 ** (1 / 3) - 1, "E+3s-S+4s", (0.635, 3.45)),
          ("(S+4s)", 5.1, "S+3s-S+4s", 0.7, None)]


def between(diagram, name, radius_v):
    """Δ of the boundary ``name`` at ``radius_v`` (linear interpolation)."""
    b = diagram.boundary(name)
    order = np.argsort(b.radius_v)
    return float(np.interp(radius_v, b.radius_v[order], b.delta[order]))


def report(d):
    print("special points (Δ, R_V): computed | thesis Table 3.1")
    for p in d.points:
        t = "" if p.thesis is None else (f"| ({p.thesis[0]:.3f} ± {p.thesis[2]:.3f}, "
                                         f"{p.thesis[1]:.2f} ± {p.thesis[3]:.2f})")
        print(f"  {p.name:8s} ({p.delta:.4f}, {p.radius_v:.3f}) {p.kind:15s} {t}")
    print("numerical transitions (R_V, Δ, from -> to, order):")
    for nv in d.numeric:
        head = f"  V = {nv.volume:g} (R_V = {nv.radius_v:.3f}), Δ <= {nv.delta_max:g}:"
        if nv.status == "failed":
            print(head, "FAILED:", nv.message)
            continue
        print(head, f"{nv.seconds:.0f} s", "" if nv.status == "ok" else f"PARTIAL: {nv.message}")
        for t in nv.transitions:
            print(f"    Δ = {t.delta:.6f}  {t.before} -> {t.after}  (order {t.order}, "
                  f"{t.located})")
        for t in nv.dropped:
            print(f"    (dropped: Δ = {t.delta:.4f} {t.before} -> {t.after} at the sweep's end)")
        for w in nv.warnings:
            print(f"    warning: {w}")


def main(argv=None):
    args = parse_args(__doc__, argv)
    if args.quick:
        radii, sweep, n_pert = np.linspace(R_V_MIN, 10.0, 60), QUICK_SWEEP, 8
    else:
        radii, sweep, n_pert = np.linspace(R_V_MIN, 10.0, 300), FULL_SWEEP, 24
    d = phase_diagram(radii, 0.7, volumes_numeric=volumes(args.quick), sweep_options=sweep,
                      n_perturbative=n_pert, db=args.meshes / "phases.sqlite",
                      progress=None if args.quick else print)
    report(d)

    fig = Figure(figsize=(8.0, 8.6), dpi=100 if args.quick else 150)
    ax = fig.add_subplot()
    ax.fill(d.grey["delta"], d.grey["radius_v"], color="0.82", lw=0, zorder=0)
    ax.text(0.58, 2.75, "Δ ≳ R_V/2 − 1", fontsize=8, color="0.35")
    style = {1: {"ls": "--", "lw": 1.2}, 2: {"ls": "-", "lw": 1.4}, 0: {"ls": ":", "lw": 1.2}}
    for b in d.boundaries:
        ax.plot(b.delta, b.radius_v, color="k", zorder=2, **style[b.order])
    for text, r, left, right, at in LABELS:
        x = 0.5 * sum(between(d, b, r) if isinstance(b, str) else b for b in (left, right))
        if at is None:
            ax.text(x, r, text, fontsize=9, ha="center", va="center", zorder=3,
                    bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7})
        else:
            ax.annotate(text, (x, r), xytext=at, fontsize=9, zorder=3,
                        arrowprops={"arrowstyle": "->", "lw": 0.7})
    ax.text(0.69, 7.7, "further vesiculations (S+5s, ...) fall\nin this Δ range at large R_V; "
            "as in\nFig. 3.11 only the first four are drawn", fontsize=7, ha="right", va="top",
            color="0.3")
    for p in d.points:
        filled = p.kind == "analytic"
        ax.plot(p.delta, p.radius_v, "o", ms=5, color="k", mfc="k" if filled else "white", zorder=4,
                clip_on=False)
        ax.annotate(p.name.replace("^", ""), (p.delta, p.radius_v), xytext=(4, 3),
                    textcoords="offset points", fontsize=7, zorder=4)
        if p.thesis is not None and not filled:
            ax.plot(p.thesis[0], p.thesis[1], "x", ms=5, color="0.45", mew=1.0, zorder=4)
    for k, nv in enumerate(d.numeric):
        if nv.status == "failed":
            continue
        c = COLOURS[k % len(COLOURS)]
        for t in nv.transitions:
            ax.plot(t.delta, t.radius_v, "o", ms=6, color=c, mfc="white" if t.order == 1 else c,
                    mew=1.4, zorder=5)
        suspect = sorted({w.split(":")[0] for w in nv.warnings if "did not converge" not in w})
        missing = sorted({w.split(" ")[0] for w in nv.warnings if "did not converge" in w})
        note = (f"; {', '.join(suspect)} family suspect" if suspect else "") + \
               (f"; no {', '.join(missing)}" if missing else "")
        ax.plot([], [], "o", color=c, ms=6,
                label=f"numerical, V = {nv.volume:g} (R_V = {nv.radius_v:.2f}){note}")
    ax.plot([], [], "k--", lw=1.2, label="first order")
    ax.plot([], [], "k-", lw=1.4, label="second order")
    ax.plot([], [], "k:", lw=1.2, label="(E+ns) kissing boundary")
    ax.plot([], [], "ko", ms=5, label="H_n (exact)")
    ax.plot([], [], "o", color="k", mfc="white", ms=5, label="E_n, N_n, D_n (computed)")
    ax.plot([], [], "x", color="0.45", ms=5, label="thesis Table 3.1")
    ax.plot([], [], "o", color="0.5", mfc="white", ms=6, label="dots: open 1st / filled 2nd order")
    ax.set_xlim(0.0, 0.7)
    ax.set_ylim(R_V_MIN, 10.15)
    ax.set_xlabel("Δ   (A = 4πR_V²(1 + Δ))")
    ax.set_ylabel("R_V   (V = 4πR_V³/3, C0 = 1 units)")
    ax.set_title("Fig. 3.11: SC phase diagram at large volume "
                 "(quasi-analytic boundaries, Sec. 3.5)",
                 fontsize=10)
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    ax.grid(alpha=0.2)
    save_figure(fig, args.out / "fig_3_11_phase_diagram.png")


if __name__ == "__main__":
    main()
