"""Thesis Fig. 3.8: the shape in each phase of the sequence at V = 272 (R_V = 4.02).

SC model, C0 = 1 units.  From the computed sweep of fig_3_7_energy_v272.py
(``vesfem.phases.fixed_volume.sequence.fixed_volume_sequence``, shared through
MESHES/phases.sqlite):
for each phase of the lowest-energy sequence, S, E, N, S+s, E+s, S+d2, S+2s, the
state in the middle of the phase's Δ-interval is drawn as a meridian cross-section,
all to one scale (lengths in units of 1/C0; the bar is the Helfrich radius 2/C0):

* the Euler body (E, N, E+s, S+d2) from its computed outline ``PhasePoint.outline``,
  r mirrored to −r, with the symmetry axis vertical (dash-dotted);
* the spherical components ``PhasePoint.radii`` as circles beside it, largest first.

An Euler phase shows its computed sample nearest the middle of its interval (the
Δ in the title); a multiplet (S+s, S+2s) is evaluated analytically at the middle.
S is the sphere of radius R_V at Δ = 0.  The last interval is cut at the end of the
sweep, Δ = 0.35.

    python examples/fig_3_8_sequence.py
    python examples/fig_3_8_sequence.py --quick
"""
from __future__ import annotations

import numpy as np
from _common import parse_args, save_figure
from fig_3_7_energy_v272 import COLOURS, MULTIPLETS, VOLUME, intervals, print_table, sweep
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from vesfem.theory.multiplets import multiplet

GAP = 0.8        # between components of one state (1/C0)
SPACING = 3.0    # between states in a row
ROWS = (("S", "E", "N", "S+s"), ("E+s", "S+d2", "S+2s"))


def representative(res, ph, lo, hi):
    """(Δ, outline or None, radii, point or None) of phase ``ph`` in the middle of [lo, hi]."""
    mid = 0.5 * (lo + hi)
    if ph in MULTIPLETS:
        m = multiplet(VOLUME, mid, MULTIPLETS[ph])
        return mid, None, (m.R1,) + (m.R2,) * m.n, None
    pts = [q for q in res["candidates"][ph]
           if (q.outline is not None or ph == "S") and lo - 1e-12 <= q.excess_area <= hi + 1e-12]
    if not pts:   # nothing sampled inside the interval: the nearest sample at all
        pts = [q for q in res["candidates"][ph] if q.outline is not None or ph == "S"]
    q = min(pts, key=lambda q: abs(q.excess_area - mid))
    return q.excess_area, q.outline, tuple(q.radii), q


def layout(outline, radii):
    """Components as ('body', x, y) or ('circle', (cx, cy), R), the state's left edge at
    x = 0, centred on y = 0; returns them and the state's width and height."""
    parts, x, height = [], 0.0, 0.0
    if outline is not None:
        r, z = outline
        xs = np.concatenate([r, -r[::-1]])
        ys = np.concatenate([z, z[::-1]])
        ys = ys - 0.5 * (ys.max() + ys.min())
        w = 2.0 * r.max()
        parts.append(("body", xs + 0.5 * w, ys))
        x, height = w, ys.max() - ys.min()
    for R in sorted(radii, reverse=True):
        if x > 0:
            x += GAP
        parts.append(("circle", (x + R, 0.0), R))
        x += 2.0 * R
        height = max(height, 2.0 * R)
    return parts, x, height


def main(argv=None):
    args = parse_args(__doc__, argv)
    res = sweep(args)
    print_table(res)
    ivals = {ph: (lo, hi) for ph, lo, hi in intervals(res)}
    states = {}
    for ph, (lo, hi) in ivals.items():
        delta, outline, radii, q = representative(res, ph, lo, hi)
        parts, w, h = layout(outline, radii)
        states[ph] = {"delta": delta, "lo": lo, "hi": hi, "parts": parts, "width": w,
                      "height": h, "point": q}
        neck = "" if q is None or q.neck_radius is None or ph in ("E", "E+s") \
            else f", neck a = {q.neck_radius:.3f}"
        print(f"  ({ph}) drawn at Δ = {delta:.4f} (phase interval {lo:.4f} ... {hi:.4f}); "
              f"radii {', '.join(f'{r:.3f}' for r in radii) or '-'}{neck}")
    missing = [ph for ph in states if not any(ph in row for row in ROWS)]
    rows = [[ph for ph in row if ph in states] for row in ROWS] + ([missing] if missing else [])
    widths = [sum(states[ph]["width"] for ph in row) + SPACING * (len(row) - 1) for row in rows]
    height = max(s["height"] for s in states.values())
    span_x = max(widths) + 1.0
    span_y = height + 4.0                       # room for the titles
    fig_w = 12.0
    fig = Figure(figsize=(fig_w, fig_w * span_y / span_x * len(rows) + 0.8),
                 dpi=100 if args.quick else 150)
    for i, row in enumerate(rows):
        ax = fig.add_subplot(len(rows), 1, i + 1)
        x = 0.5 * (span_x - widths[i])
        for ph in row:
            s = states[ph]
            colour = COLOURS.get(ph, "0.4")
            for kind, a, b in s["parts"]:
                if kind == "body":
                    ax.add_patch(Polygon(np.column_stack([a + x, b]), closed=True, fc=colour,
                                         alpha=0.25, ec=colour, lw=1.6))
                    ax.add_patch(Polygon(np.column_stack([a + x, b]), closed=True, fill=False,
                                         ec=colour, lw=1.6))
                    cx = x + 0.5 * (a.max() + a.min())
                    ax.plot([cx, cx], [b.min() - 0.6, b.max() + 0.6], "-.", color="0.5", lw=0.6)
                else:
                    ax.add_patch(Circle((a[0] + x, a[1]), b, fc=colour, alpha=0.25, ec="none"))
                    ax.add_patch(Circle((a[0] + x, a[1]), b, fill=False, ec=colour, lw=1.6))
            q = s["point"]
            energy = q.energy if q is not None else (
                multiplet(VOLUME, s["delta"], MULTIPLETS[ph]).energy)
            extra = ""
            if q is not None and q.neck_radius is not None and ph not in ("E", "E+s"):
                extra = f", neck a = {q.neck_radius:.3f}"
            radii = [b for kind, _, b in s["parts"] if kind == "circle"]
            if radii:
                extra += "\nsphere" + ("s" if len(radii) > 1 else "") + " R = " + ", ".join(
                    f"{r:.2f}" for r in radii)
            interval = ("the sphere of volume V" if ph == "S"
                        else f"phase {s['lo']:.3f} ≤ Δ ≤ {s['hi']:.3f}")
            ax.text(x + 0.5 * s["width"], 0.5 * height + 0.4,
                    f"({ph})   Δ = {s['delta']:.4g}\n{interval}\nE = {energy:.3f}{extra}",
                    ha="center", va="bottom", fontsize=9)
            x += s["width"] + SPACING
        ax.set_xlim(0.0, span_x)
        ax.set_ylim(-0.5 * height - 0.6, 0.5 * height + 3.4)
        ax.set_aspect("equal")
        ax.axis("off")
        # scale bar: the Helfrich radius 2/C0
        ax.plot([0.3, 2.3], [-0.5 * height - 0.3] * 2, "k-", lw=2.5)
        ax.text(1.3, -0.5 * height - 0.2, "2/C0", ha="center", va="bottom", fontsize=8)
    fig.suptitle(f"Fig. 3.8: shapes along the sequence at V = {VOLUME:g} "
                 f"(R_V = {res['radius_v']:.2f}, C0 = 1 units), one scale; "
                 "each phase in the middle of its Δ-interval", fontsize=10)
    save_figure(fig, args.out / "fig_3_8_sequence.png")


if __name__ == "__main__":
    main()
