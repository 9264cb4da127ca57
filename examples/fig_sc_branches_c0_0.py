"""Energies of the prolate, oblate and stomatocyte branches of the SC model at c0 = 0.

The c0 = 0 section of the SC phase diagram of Seifert, Berndl and Lipowsky (the
thesis's Ref. [27], summarised in its Sections 1 and 5): E/8π against the reduced
volume v in R_A = 1 units, each branch followed by continuation in v
(vesfem.solver.continuation.follow), the crossings located by Brent's method on the
energy difference (vesfem.phases.fixed_volume.sequence.energy_crossing).  The prolate → oblate
transition
is discontinuous (first order): the branches cross with different slopes
dE/dv = (4π/3) p (3.22).  Near v = 1 both leave the sphere (E = 8π) as
E ≈ 8π + 24πΔ, Δ = v^(−2/3) − 1 (the C0 → 0 limit of (3.40), dashed).
Right: contours of the branches at the crossings.  (``--quick`` leaves out the
stomatocyte branch, whose solves take seconds each.)

    python examples/fig_sc_branches_c0_0.py
    python examples/fig_sc_branches_c0_0.py --quick

Writes examples/figures/fig_sc_branches_c0_0.png and the contour meshes of the
prolate and the oblate at their crossing, meshes/sc_c0_0_<branch>_v<v>.vtu
(R_A = 1 units; they seed ``vesfem solve --seed``).
"""
from __future__ import annotations

import math

import numpy as np
from _common import parse_args, progress, save_figure, wrote
from matplotlib.figure import Figure

from vesfem.core.model import Model
from vesfem.io.files import write_contour
from vesfem.io.surface import resample_contour
from vesfem.phases.fixed_volume.sequence import energy_crossing
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow

COLOURS = {"prolate": "C0", "oblate": "C3", "stomatocyte": "C2"}


def follow_branch(name, v_start, v_end, step):
    model = Model("sc", v=v_start)
    start = solve_shape(model, name)
    n = int(round(abs(v_end - v_start) / step))
    values = np.round(np.linspace(v_start, v_end, n + 1)[1:], 10)
    shapes = [start]
    for s in progress(follow(start, model, "v", values), total=n, desc=name):
        shapes.append(s)
    return shapes


def shape_at(shapes, v):
    near = min(shapes, key=lambda s: abs(s.v - v))
    return solve(Model("sc", v=v), near.state.warm, branch=near.branch,
                 junction=near.state.junction)


def main(argv=None):
    args = parse_args(__doc__, argv)
    if args.quick:   # no stomatocyte: its solves take seconds each
        plan = {"prolate": (0.95, 0.6, 0.05), "oblate": (0.95, 0.55, 0.05)}
    else:
        plan = {"prolate": (0.99, 0.55, 0.01), "oblate": (0.99, 0.5, 0.01),
                "stomatocyte": (0.5, 0.64, 0.01)}
    branches = {name: follow_branch(name, *p) for name, p in plan.items()}
    v_po = energy_crossing(branches["prolate"], branches["oblate"], Model("sc", v=0.9))
    print(f"prolate/oblate crossing v = {v_po:.6f}")
    crossings = [(v_po, "prolate", "oblate")]
    if "stomatocyte" in branches:
        v_os = energy_crossing(branches["oblate"], branches["stomatocyte"], Model("sc", v=0.6))
        print(f"oblate/stomatocyte crossing v = {v_os:.6f}")
        crossings.append((v_os, "oblate", "stomatocyte"))

    fig = Figure(figsize=(11.0, 4.8), dpi=100 if args.quick else 150)
    ax = fig.add_subplot(1, 2, 1)
    for name, shapes in branches.items():
        v = np.array([s.v for s in shapes])
        e = np.array([s.energy for s in shapes]) / (8 * math.pi)
        ax.plot(v, e, "-" if not args.quick else ".-", color=COLOURS[name], lw=1.5, label=name)
    vv = np.linspace(0.9, 1.0, 50)
    ax.plot(vv, 1 + 3 * (vv ** (-2 / 3) - 1), "k--", lw=0.9, label="8π + 24πΔ (3.40, C0 → 0)")
    ax.plot([1.0], [1.0], "ko", ms=4)
    for vc, a, b in crossings:
        text = f"{a} | {b}"
        ax.axvline(vc, color="0.5", lw=0.8, ls=":")
        ax.annotate(f"{text}\nv = {vc:.4f}", (vc, 1.05), rotation=90, fontsize=7.5,
                    ha="right", va="bottom")
    ax.set_xlabel("v = V / (4πR_A³/3)")
    ax.set_ylabel("E / 8πκ")
    ax.set_xlim(0.48, 1.005)
    ax.set_title("SC model, c0 = 0: branch energies", fontsize=10)
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.25)

    ax2 = fig.add_subplot(1, 2, 2)
    picks = [(name, vc) for vc, a, b in crossings for name in (a, b)]
    saved = {"prolate": v_po, "oblate": v_po}   # meshes of the prolate/oblate crossing only
    x0, r_prev = 0.0, None
    for name, v in picks:
        s = shape_at(branches[name], v)
        c = resample_contour(s, max_angle=0.01)
        r_max = float(c["r"].max())
        x0 = 0.0 if r_prev is None else x0 + r_prev + r_max + 0.3
        r_prev = r_max
        zc = 0.5 * (c["z"].max() + c["z"].min())
        ax2.plot(x0 + c["r"], c["z"] - zc, "-", color=COLOURS[name], lw=1.3)
        ax2.plot(x0 - c["r"], c["z"] - zc, "-", color=COLOURS[name], lw=1.3)
        ax2.text(x0, -2.35, f"{name}\nv = {v:.4f}\nE/8π = {s.energy / (8 * math.pi):.4f}",
                 ha="center", va="top", fontsize=7.5)
        if saved.get(name) == v:
            out = args.meshes / f"sc_c0_0_{name}_v{v:.4f}.vtu"
            write_contour(s, out)
            wrote(out)
    ax2.set_aspect("equal")
    ax2.set_ylim(-3.3, 2.6)
    ax2.axis("off")
    ax2.set_title("shapes at the crossings (R_A = 1)", fontsize=10)
    save_figure(fig, args.out / "fig_sc_branches_c0_0.png")


if __name__ == "__main__":
    main()
