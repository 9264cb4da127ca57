"""Thesis Fig. 3.7: energy E(Δ) of the phase sequence at V = 272 (R_V = 4.02).

SC model, C0 = 1 units, E in units of κ, Δ the excess area (A = 4πR_V²(1 + Δ)).
Everything drawn comes from one computed sweep,
``vesfem.phases.fixed_volume.sequence.fixed_volume_sequence``
(V = 272, 0 ≤ Δ ≤ 0.35): the candidate phases S, E, N, S+s, E+s, S+d2, S+2s (Euler
shapes by collocation, multiplets analytic), the lowest-energy curve among them and
its transitions.

* Top: E(Δ) of every candidate (thin lines, the computed samples as dots) and the
  lowest curve (thick black); transitions as circles, open for first order (σ jumps),
  filled for second order, numbered S(0), 1, 2, ... in sequence as in the thesis.
  Inset: the budding region Δ ∈ [0.06, 0.09], E → N → S+s.
* Bottom: the same curves minus the analytic S+s energy (left, budding region) and
  minus S+2s (right, Δ > 2^(1/3) − 1), on a symlog scale, which shows what the top
  panel cannot: N lies below S+s by 1e-5 ... 1e-1 and closes onto it at the
  σ = 1/2 kissing point (2), and S+d2 lies below S+2s until the σ = p point (5).

The transitions table is printed with the thesis's values (Sec. 3.4) beside the
computed ones.  The sweep (~1 min) is stored in the results database
``MESHES/phases.sqlite`` (``--quick`` is another sweep in the same file, keyed by its
step and necks) and shared with fig_3_8_sequence.py, fig_3_9_sigma_p_v272.py and
fig_3_11_phase_diagram.py; delete that file to recompute.

    python examples/fig_3_7_energy_v272.py
    python examples/fig_3_7_energy_v272.py --quick
"""
from __future__ import annotations

import sys
import time

import numpy as np
from _common import parse_args, save_figure
from matplotlib.figure import Figure
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

from vesfem.phases.fixed_volume import sequence as phase
from vesfem.theory.multiplets import max_multiplet_excess_area, multiplet

VOLUME = 272.0
DELTA_MAX = 0.35

# The thesis's numbers (Sec. 3.4), typed in for comparison only; every computed
# value printed or drawn comes from the sweep.
THESIS_DELTA = {("S", "E"): 0.0, ("E", "N"): 0.07, ("N", "S+s"): 0.086,
                ("S+s", "E+s"): 0.260, ("E+s", "S+d2"): 0.2857, ("S+d2", "S+2s"): 0.327}
THESIS_NECK_AT_BUDDING = 0.03      # "necked phase (N) with small neck radius (a = 0.03)"
THESIS_VESICLE_RADII = (3.97, 1.34)  # S+s at point 2: R1, R2
THESIS_ES_S2S_CROSSING = 0.2866    # "(E+s) energy curve crosses the (S+2s) ... at Δ = 0.2866"

COLOURS = {"S": "k", "E": "C0", "N": "C3", "S+s": "C1", "E+s": "C2", "S+d2": "C4",
           "S+2s": "C5", "S+3s": "C8"}
MULTIPLETS = {"S+s": 1, "S+2s": 2, "S+3s": 3}


# --- the sweep, shared by the three V = 272 scripts ------------------------------

def sweep(args) -> dict:
    """The fixed-volume sequence at V = 272 (stored in ``args.meshes``/phases.sqlite)."""
    if args.quick:
        kw = {"step": 0.01, "necks": np.geomspace(0.3, 1e-3, 8)}
    else:
        kw = {"step": 0.005, "necks": None}
    path = args.meshes / "phases.sqlite"
    t0 = time.perf_counter()

    def progress(label, points):
        print(f"  candidate {label:5s} {len(points):3d} points  "
              f"({time.perf_counter() - t0:5.1f} s)",
              file=sys.stderr, flush=True)

    res = phase.fixed_volume_sequence(VOLUME, DELTA_MAX, db=path, progress=progress, **kw)
    print(f"sweep V = {VOLUME:g}, 0 <= Δ <= {DELTA_MAX}: {time.perf_counter() - t0:.1f} s "
          f"(stored in {path})", file=sys.stderr)
    return res


def point_labels(transitions) -> list[str]:
    """The thesis's names of the phase-boundary points: S(0), 1, 2, ..."""
    return ["S(0)" if (i == 0 and t.before == "S" and t.delta == 0.0) else str(i)
            for i, t in enumerate(transitions)]


def print_table(res) -> None:
    trs = res["transitions"]
    print(f"transitions at V = {VOLUME:g} (R_V = {res['radius_v']:.4f}), C0 = 1 units:")
    print(f"  {'pt':>4s} {'Δ':>9s}  {'from':>5s} -> {'to':5s} {'order':>5s} {'E':>9s} "
          f"{'σ before':>9s} {'σ after':>9s} {'neck a':>8s}  thesis Δ")
    for name, t in zip(point_labels(trs), trs, strict=True):
        neck = t.neck_after if t.neck_after is not None else t.neck_before
        thesis = THESIS_DELTA.get((t.before, t.after))
        print(f"  {name:>4s} {t.delta:9.5f}  {t.before:>5s} -> {t.after:5s} {t.order:5d} "
              f"{t.energy:9.4f} {t.sigma_before:9.4f} {t.sigma_after:9.4f} "
              f"{'-' if neck is None else f'{neck:.4f}':>8s}  "
              f"{'-' if thesis is None else thesis}")
    print(f"  (thesis: neck a = {THESIS_NECK_AT_BUDDING} at the budding point 1; S+s radii "
          f"R1, R2 = {THESIS_VESICLE_RADII} at the vesiculation point 2)")
    split = [t for t in trs if (t.before, t.after) == ("N", "S+s")]
    if split:
        m = multiplet(VOLUME, split[0].delta, 1)
        print(f"  computed S+s radii at point 2: R1 = {m.R1:.3f}, R2 = {m.R2:.3f}")


# --- interpolation of the candidate branches ---------------------------------

class Branch:
    """E, σ, p of one candidate phase as functions of Δ on its sampled range.

    Multiplets are evaluated exactly (vesfem.theory.multiplets); an Euler branch is
    interpolated (PCHIP) through its samples, its energy as the difference to
    the multiplet it closes onto (vesfem.phases.fixed_volume.sequence.energy_references), as
    vesfem.phases.fixed_volume.sequence.lowest_sequence does, so small differences keep their sign.
    """

    def __init__(self, label: str, points, reference=None):
        self.label, self.points = label, sorted(points, key=lambda q: q.excess_area)
        d = np.array([q.excess_area for q in self.points])
        self.lo, self.hi = float(d[0]), float(d[-1])
        self.n = MULTIPLETS.get(label)
        self.reference = reference if reference is not None else (lambda x: 0.0)
        if self.n is None and d.size > 1:
            order = np.array([q.excess_area for q in points])
            if not (np.all(np.diff(order) > 0) or np.all(np.diff(order) < 0)):
                raise ValueError(f"candidate {label} folds back in Δ; this script expects "
                                 "a Δ-monotone branch")
            f = [[q.energy - self.reference(q.excess_area), q.sigma, q.pressure]
                 for q in self.points]
            self._f = PchipInterpolator(d, np.array(f), axis=0)

    def __call__(self, delta):
        """(E, σ, p) at Δ (arrays for an array Δ), clipped to the sampled range."""
        x = np.clip(np.asarray(delta, dtype=float), self.lo, self.hi)
        if self.n is not None:
            out = np.array([[m.energy, m.sigma, m.p] for m in
                            (multiplet(VOLUME, float(v), self.n) for v in np.ravel(x))])
            return out.reshape(np.shape(x) + (3,))
        if self.lo == self.hi:
            q = self.points[0]
            return np.broadcast_to([q.energy, q.sigma, q.pressure], np.shape(x) + (3,)).copy()
        f = self._f(x)
        ref = np.vectorize(lambda v: self.reference(float(v)))(x)
        f[..., 0] += ref
        return f

    def grid(self, lo=None, hi=None, num=300):
        lo = self.lo if lo is None else max(lo, self.lo)
        hi = self.hi if hi is None else min(hi, self.hi)
        d = np.linspace(lo, hi, num)
        return d, self(d)


def branches(res) -> dict[str, Branch]:
    refs = phase.energy_references(VOLUME)
    cands = res["candidates"]
    out = {}
    for label, points in cands.items():
        if label == "E" and "S" in cands:   # the ellipse starts from the sphere at Δ = 0
            points = list(cands["S"]) + list(points)
        out[label] = Branch(label, points, None if label in MULTIPLETS else refs.get(label))
    return out


def intervals(res) -> list[tuple[str, float, float]]:
    """(phase, Δ_start, Δ_end) of each phase of the lowest sequence."""
    trs = res["transitions"]
    out = []
    for i, t in enumerate(trs):
        end = trs[i + 1].delta if i + 1 < len(trs) else DELTA_MAX
        if i == 0:
            out.append((t.before, 0.0, t.delta))
        out.append((t.after, t.delta, end))
    return out


def side_values(br: dict[str, Branch], t) -> tuple[np.ndarray, np.ndarray]:
    """(E, σ, p) of the phases before and after transition ``t``, at its Δ."""
    return br[t.before](t.delta), br[t.after](t.delta)


def multiplet_energy(n):
    """E(Δ) of S+ns (analytic; NaN where it does not exist), a reference curve."""
    top = max_multiplet_excess_area(n)

    def energy(delta):
        delta = np.atleast_1d(np.asarray(delta, dtype=float))
        return np.array([multiplet(VOLUME, d, n).energy if 0 < d <= top else np.nan
                         for d in delta])
    return energy


# --- the figure ----------------------------------------------------------------

def draw_curves(ax, br, ivals, transitions, labels, num, ref=None, lo=0.0, hi=DELTA_MAX,
                markers=True, legend=False):
    """Thin candidate curves, the thick lowest curve and the transition points."""
    ref = ref or (lambda d: np.zeros_like(np.asarray(d, dtype=float)))
    for label, b in br.items():
        if b.lo == b.hi or b.hi < lo or b.lo > hi:
            continue
        d, f = b.grid(lo, hi, num)
        ax.plot(d, f[:, 0] - ref(d), "-", color=COLOURS.get(label, "0.5"), lw=1.1, zorder=3,
                label=label if legend else None)
        if markers and b.n is None:
            pd = np.array([q.excess_area for q in b.points if lo <= q.excess_area <= hi])
            if pd.size:
                ax.plot(pd, b(pd)[:, 0] - ref(pd), ".", color=COLOURS.get(label, "0.5"), ms=3,
                        zorder=3)
    first = True
    for ph, a, z in ivals:
        if z <= a or ph not in br or z < lo or a > hi:
            continue
        d = np.linspace(max(a, lo), min(z, hi), num)
        ax.plot(d, br[ph](d)[:, 0] - ref(d), "-", color="k", lw=3.2, alpha=0.8, zorder=2,
                solid_capstyle="butt", label="lowest energy" if (legend and first) else None)
        first = False
    for t in transitions:
        if not lo <= t.delta <= hi:
            continue
        y = t.energy - float(np.ravel(ref(np.array([t.delta])))[0])
        ax.plot([t.delta], [y], "o", ms=7, mec="k", mew=1.3, zorder=5,
                mfc="white" if t.order == 1 else "k")
    return ax


def main(argv=None):
    args = parse_args(__doc__, argv)
    res = sweep(args)
    print_table(res)
    br = branches(res)
    trs = res["transitions"]
    labels = point_labels(trs)
    ivals = intervals(res)
    num = 200 if args.quick else 800

    es = [t for t in trs if (t.before, t.after) == ("E+s", "S+d2")]
    if "E+s" in br and "S+2s" in br:
        def f(d):
            return br["E+s"](d)[0] - br["S+2s"](d)[0]

        d = np.linspace(br["E+s"].lo + 1e-6, br["E+s"].hi, 200)
        s = np.sign([f(x) for x in d])
        k = np.nonzero(s[:-1] != s[1:])[0]
        if k.size:
            x = brentq(f, d[k[0]], d[k[0] + 1], xtol=1e-10)
            print(f"  E+s crosses S+2s at Δ = {x:.5f} (thesis {THESIS_ES_S2S_CROSSING})"
                  + (f"; S+d2 takes over first, at Δ = {es[0].delta:.5f}" if es else ""))

    fig = Figure(figsize=(10.0, 10.0), dpi=100 if args.quick else 150)
    gs = fig.add_gridspec(2, 2, height_ratios=[1.5, 1.0])
    ax = fig.add_subplot(gs[0, :])
    draw_curves(ax, br, ivals, trs, labels, num, legend=True)
    for name, t in zip(labels, trs, strict=True):
        ax.annotate(name, (t.delta, t.energy), xytext=(-4, 8), textcoords="offset points",
                    ha="right", fontsize=10, fontweight="bold")
    ax.set_xlim(-0.005, DELTA_MAX)
    ax.set_ylim(15.0, 36.0)
    ax.set_xlabel("Δ   (A = 4πR_V²(1 + Δ))")
    ax.set_ylabel("E / κ")
    ax.grid(alpha=0.25)
    ax.set_title(f"Fig. 3.7: energy vs excess area, V = {VOLUME:g} (R_V = {res['radius_v']:.2f}), "
                 "C0 = 1 units.  Open circles: first order, filled: second order", fontsize=10)
    handles, names = ax.get_legend_handles_labels()
    handles += [ax.plot([], [], "o", ms=7, mec="k", mfc="white")[0],
                ax.plot([], [], "o", ms=7, mec="k", mfc="k")[0]]
    names += ["first-order transition", "second-order transition"]
    ax.legend(handles, names, fontsize=8, loc="upper right", ncol=2)
    # phase names along the lowest curve
    for ph, a, z in ivals:
        if z > a and ph in br and z - a > 0.01:
            m = 0.5 * (a + z)
            ax.annotate(f"({ph})", (m, br[ph](m)[0]), xytext=(0, -16), textcoords="offset points",
                        ha="center", fontsize=9, color=COLOURS.get(ph, "k"))

    ins = ax.inset_axes([0.045, 0.05, 0.28, 0.36])
    lo, hi = 0.06, 0.09
    draw_curves(ins, br, ivals, trs, labels, num, lo=lo, hi=hi)
    for name, t in zip(labels, trs, strict=True):
        if lo <= t.delta <= hi:
            ins.annotate(name, (t.delta, t.energy), xytext=(5, 4), textcoords="offset points",
                         fontsize=9, fontweight="bold")
    ins.set_xlim(lo, hi)
    ins.set_ylim(26.9, 29.6)
    ins.tick_params(labelsize=7)
    ins.grid(alpha=0.25)
    ins.set_title("budding: (E) → (N) → (S+s)", fontsize=8)
    ax.indicate_inset_zoom(ins, edgecolor="0.5")

    # bottom: E − E(S+s) and E − E(S+2s), symlog
    d_equal = max_multiplet_excess_area(1)
    for col, (lo, hi, ref_name) in enumerate(((0.05, 0.10, "S+s"),
                                              (d_equal - 0.005, DELTA_MAX, "S+2s"))):
        bx = fig.add_subplot(gs[1, col])
        ref = multiplet_energy(MULTIPLETS[ref_name])
        draw_curves(bx, br, ivals, trs, labels, num, ref=ref, lo=lo, hi=hi)
        for name, t in zip(labels, trs, strict=True):
            if lo <= t.delta <= hi:
                y = t.energy - ref(t.delta)[0]
                bx.annotate(name, (t.delta, y), xytext=(5, 5), textcoords="offset points",
                            fontsize=9, fontweight="bold")
        bx.axhline(0.0, color="0.3", lw=0.6)
        bx.set_yscale("symlog", linthresh=1e-5, linscale=0.6)
        bx.set_ylim(-5.0, 5.0)
        bx.set_yticks([-1, -1e-2, -1e-4, 0, 1e-4, 1e-2, 1])
        bx.set_xlim(lo, hi)
        bx.set_xlabel("Δ")
        bx.set_ylabel(f"E − E({ref_name})")
        bx.grid(alpha=0.25)
        bx.tick_params(labelsize=8)
        bx.set_title("(N) below (S+s), closing onto it at σ = 1/2" if col == 0 else
                     "(S+d2) below (S+2s), closing onto it at σ = p", fontsize=9)
    save_figure(fig, args.out / "fig_3_7_energy_v272.png")


if __name__ == "__main__":
    main()
