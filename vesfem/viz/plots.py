"""matplotlib line plots: r–z contours, generic curves, the E(Δ) phase sequence.

Lengths in R_A = 1 units unless the data say otherwise (``docs/CONVENTIONS.md``).
Figures are drawn on an Agg canvas (no global backend switch) and saved as files.
"""
from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from vesfem.core.shape import Shape
from vesfem.io.surface import resample_contour

__all__ = ["plot_contour", "plot_curve", "plot_phase_sequence", "plot_budding_diagram",
           "plot_section", "draw_section"]


def _save(fig: Figure, path) -> str:
    FigureCanvasAgg(fig)
    fig.savefig(os.fspath(path), dpi=fig.dpi)
    return os.fspath(path)


def plot_contour(
    shapes: Shape | Sequence[Shape],
    path,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = None,
    mirror: bool = True,
    figsize: tuple[float, float] = (5.0, 6.0),
    dpi: int = 120,
) -> str:
    """r–z contours (R_A units), equal aspect, mirrored to r < 0 to show the full cross-section.

    Curves are drawn through the shape's Hermite interpolant
    (:func:`vesfem.io.surface.resample_contour`), so coarse node sets look smooth.
    """
    if isinstance(shapes, Shape):
        shapes = [shapes]
    if labels is not None and len(labels) != len(shapes):
        raise ValueError("plot_contour needs one label per shape")
    fig = Figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot()
    for k, sh in enumerate(shapes):
        try:   # smooth curve through the nodes (Hermite, curvature-adapted; keeps necks)
            c = resample_contour(sh, max_angle=0.01)
            r, z = c["r"], c["z"]
        except (ValueError, AttributeError, TypeError):
            r, z = np.asarray(sh.r), np.asarray(sh.z)
        lab = labels[k] if labels is not None else (
            sh.branch if isinstance(sh, Shape) else None)
        (line,) = ax.plot(r, z, "-", lw=1.5, label=lab)
        if mirror:
            ax.plot(-r, z, "-", lw=1.5, color=line.get_color())
    ax.axvline(0.0, color="0.7", lw=0.6, ls=":")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("r / R_A")
    ax.set_ylabel("z / R_A")
    if title:
        ax.set_title(title)
    if any(l.get_label() and not l.get_label().startswith("_") for l in ax.get_lines()):
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_curve(
    x,
    y,
    labels: Sequence[str] | str | None = None,
    path=None,
    *,
    xlabel: str = "",
    ylabel: str = "",
    title: str | None = None,
    styles: Sequence[str] | str | None = None,
    logx: bool = False,
    logy: bool = False,
    marks: Sequence[tuple[float, float, str]] | None = None,
    figsize: tuple[float, float] = (6.0, 4.5),
    dpi: int = 120,
) -> str:
    """Generic line plot: one curve (1-D x, y) or several (sequences of arrays).

    For E(Δ) curves, (σ, p) trajectories, phase diagrams.  ``styles`` are
    matplotlib format strings per curve; ``marks`` are labelled points
    (x, y, text), e.g. phase boundaries.  Returns the path.
    """
    if path is None:
        raise ValueError("plot_curve needs an output path")

    def _curves(a):
        if isinstance(a, np.ndarray) and a.ndim == 1:
            return [a]
        if len(a) and np.ndim(a[0]) == 0:
            return [np.asarray(a, float)]
        return [np.asarray(c, float) for c in a]

    xs, ys = _curves(x), _curves(y)
    if len(xs) == 1 and len(ys) > 1:
        xs = xs * len(ys)
    if len(xs) != len(ys):
        raise ValueError(f"plot_curve: {len(xs)} x arrays for {len(ys)} y arrays")
    if isinstance(labels, str):
        labels = [labels]
    if isinstance(styles, str):
        styles = [styles] * len(ys)
    fig = Figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot()
    for k, (xx, yy) in enumerate(zip(xs, ys, strict=True)):
        if len(xx) != len(yy):
            raise ValueError(f"plot_curve: curve {k} has {len(xx)} x and {len(yy)} y values")
        lab = labels[k] if labels is not None and k < len(labels) else None
        ax.plot(xx, yy, styles[k] if styles else "-", label=lab)
    for mx, my, text in marks or ():
        ax.plot([mx], [my], "ko", ms=4)
        ax.annotate(text, (mx, my), textcoords="offset points", xytext=(4, 4), fontsize=8)
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if labels:
        ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


def plot_phase_sequence(result: dict, path, *, excess_area: tuple[float, float] | None = None,
                        figsize: tuple[float, float] = (7.0, 5.0), dpi: int = 120) -> str:
    """E(Δ) at fixed V (Fig. 3.7): every candidate thin, the lowest curve thick,
    first-order transitions as open circles and second-order ones filled, and crosses
    where a candidate phase loses or regains stability to some m ≥ 1 (labelled with m).

    ``result`` is what :func:`vesfem.phases.fixed_volume.sequence.fixed_volume_sequence` returns.
    """
    fig = Figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot()
    for label, points in result["candidates"].items():
        if len(points) > 1:
            ax.plot([q.excess_area for q in points], [q.energy for q in points], lw=0.8,
                    alpha=0.6, label=label)
    low = result["points"]
    ax.plot([q.excess_area for q in low], [q.energy for q in low], "k-", lw=2.0,
            label="lowest")
    for t in result["transitions"]:
        ax.plot([t.delta], [t.energy], "o", ms=7, mec="k",
                mfc="white" if t.order == 1 else "k", zorder=5)
        ax.annotate(f"{t.before}→{t.after}", (t.delta, t.energy), textcoords="offset points",
                    xytext=(4, 6), fontsize=7)
    for o in result.get("nonaxisymmetric_onsets", []):
        if o.get("delta") is None or o.get("energy") is None:
            continue
        ax.plot([o["delta"]], [o["energy"]], "x", color="C3", ms=7, zorder=6)
        ax.annotate(f"{o['branch']} m={o['m']}", (o["delta"], o["energy"]),
                    textcoords="offset points", xytext=(4, -10), fontsize=7, color="C3")
    if excess_area is not None:
        ax.set_xlim(*excess_area)
    ax.set_xlabel("excess area Δ")
    ax.set_ylabel("E (κ)")
    ax.set_title(f"V = {result['volume']:g} (R_V = {result['radius_v']:.3f}), C0 = 1 units")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return _save(fig, path)


def plot_budding_diagram(diagram: dict, path, trajectories: dict | None = None) -> str:
    """The (v, m0) budding diagram of the ADE model (Fig. 4.2) from
    :func:`vesfem.phases.budding.ade_diagram.budding_diagram`: C^pear, M^pro, D^pear, M^pear and
    L^pear (computed dots on the closed-form line), T and E, and dashed the lines where
    a branch becomes unstable to some m ≥ 1 (labelled with m); ``trajectories`` maps a
    label to m̂0 of a temperature trajectory m0 = m̂0/v (4.48), drawn thin (Fig. 4.6)."""
    fig = Figure(figsize=(6.4, 4.8))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    from vesfem.theory.vesiculation import limit_m0, limit_volume

    delta_a = np.linspace(1.0 + 1e-3, np.sqrt(2.0), 300)
    ax.plot(limit_volume(delta_a), limit_m0(delta_a, diagram["alpha"], diagram["c0"]), "k-",
            lw=1.0, label="L^pear (4.26)")
    styles = {"C_pear": ("C^pear", "C0", "-o"), "M_pro": ("M^pro", "C0", ":o"),
              "D_pear": ("D^pear", "C3", "-s"), "M_pear": ("M^pear", "C3", ":^"),
              "L_pear_computed": ("L^pear computed", "k", "x")}
    for key, (label, colour, fmt) in styles.items():
        pts = np.array(diagram[key], float).reshape(-1, 2)
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], fmt, color=colour, label=label)
    for i, line in enumerate(diagram.get("nonaxisymmetric_onsets", [])):
        pts = np.array(line["points"], float).reshape(-1, 2)
        if not len(pts) or line["kind"] != "loses":
            continue
        ax.plot(pts[:, 0], pts[:, 1], "--x", color=f"C{4 + i % 6}", lw=0.9, ms=5,
                label=f"{line['branch']} unstable to m = {line['m']}")
        ax.annotate(f"m={line['m']}", tuple(pts[-1]), fontsize=7, color=f"C{4 + i % 6}")
    if diagram["tricritical"] is not None:
        ax.plot(*diagram["tricritical"], "o", mfc="white", mec="k", ms=9, label="T")
    ax.plot(*diagram["E"], "D", color="k", ms=6, label="E")
    v = np.linspace(diagram["E"][0], 1.0, 200)
    for label, m0_hat in (trajectories or {}).items():
        ax.plot(v, m0_hat / v, "-", lw=0.7, color="0.5")
        ax.annotate(label, (v[-1], m0_hat), fontsize=7, color="0.3")
    computed = [p[1] for key in styles for p in diagram[key]]
    if computed:   # the closed-form L^pear climbs to E: keep the computed lines in view
        ax.set_ylim(min(computed) - 1.5, max(computed) + 1.5)
    ax.set_xlabel("reduced volume v")
    ax.set_ylabel("m0")
    ax.set_title(f"ADE budding, α = {diagram['alpha']:g}, c0 = {diagram['c0']:g}")
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_section(section: dict, path) -> str:
    """F(v) = E/8π of every branch of a fixed-c0 SC section
    (:func:`vesfem.phases.plane.section.traced_section`) in a file (:func:`draw_section`)."""
    fig = Figure(figsize=(6.4, 4.8))
    FigureCanvasAgg(fig)
    draw_section(fig.add_subplot(), section)
    return _save(fig, path)


def draw_section(ax, section: dict) -> None:
    """F(v) = E/8π of the prolate, pear, budded, oblate and stomatocyte branches of a
    fixed-c0 SC section on the matplotlib axes ``ax``, with its transitions (solid
    verticals, stars) and branch points (dotted, circles), as in the classic SC
    diagrams; the L^pear and L^sto stars are the energies of the two limiting spheres.  Dashed red
    verticals: where a branch loses or regains stability to an azimuthal number m ≥ 1
    (``nonaxisymmetric_onsets``)."""
    styles = {"prolate": ("C0", "-o"), "pear": ("C2", "--^"), "budded": ("C3", "-s"),
              "oblate": ("C1", "-d"), "stomatocyte": ("C4", "-v")}
    for name, (colour, fmt) in styles.items():
        pts = np.array(section["branches"].get(name, []), float).reshape(-1, 2)
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], fmt, color=colour, ms=4, label=name)
    for t in section["transitions"]:
        ax.axvline(t["v"], color="k", lw=0.8)
        ax.plot(t["v"], t["energy_over_8pi"], "k*", ms=8)
        ax.annotate(" " + t["name"], (t["v"], t["energy_over_8pi"]), fontsize=8)
    for b in section["branch_points"]:
        ax.axvline(b["v"], color="0.5", lw=0.8, ls=":")
        ax.plot(b["v"], b["energy_over_8pi"], "o", mfc="white", mec="0.3", ms=6)
        ax.annotate(" " + b["name"], (b["v"], b["energy_over_8pi"]), fontsize=8, color="0.3")
    for o in section.get("nonaxisymmetric_onsets", []):
        ax.axvline(o["v"], color="C3", lw=0.8, ls="--")
        ax.annotate(f" {o['branch']}: m={o['m']} {o['kind']}", (o["v"], ax.get_ylim()[0]),
                    fontsize=7, color="C3", rotation=90, va="bottom")
    ax.set_xlabel("reduced volume v")
    ax.set_ylabel("E / 8π")
    ax.set_title(f"SC model, c0 = {section['c0']:g} (R_A = 1 units)")
    ax.legend(fontsize=8)


PLANE_PHASES = {"prolate": "C0", "oblate": "C1", "stomatocyte": "C4", "pear": "C2",
                "budded": "C3"}


def plot_plane(diagram: dict, path) -> str:
    """The SC (v, c0) phase diagram (:func:`vesfem.phases.plane.diagram.plane_diagram`)
    in a file (:func:`draw_plane`)."""
    fig = Figure(figsize=(6.4, 5.2))
    FigureCanvasAgg(fig)
    draw_plane(fig.add_subplot(), diagram)
    return _save(fig, path)


def draw_plane(ax, diagram: dict) -> None:
    """The SC (v, c0) diagram on the matplotlib axes ``ax``: each solved grid point
    coloured by its lowest-energy branch, the first-order lines solid, the continuous
    ones dashed, folds dotted and bifurcations dash-dotted, each named at its end."""
    for phase, colour in PLANE_PHASES.items():
        pts = np.array([[r["v"], r["c0"]] for r in diagram["regions"] if r["phase"] == phase],
                       float).reshape(-1, 2)
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], "s", color=colour, alpha=0.35, ms=7, label=phase)
    styles = {"first-order": "-", "continuous": "--", "fold": ":", "bifurcation": "-."}
    for line in diagram["lines"]:
        pts = np.array(line["points"], float).reshape(-1, 2)
        ax.plot(pts[:, 0], pts[:, 1], styles.get(line["kind"], "-"), color="k", lw=1.2,
                marker="o" if len(pts) == 1 else None, ms=3)
        ax.annotate(line["name"], pts[-1], fontsize=8, xytext=(3, 3),
                    textcoords="offset points")
    ax.set_xlabel("reduced volume v")
    ax.set_ylabel("reduced spontaneous curvature c0 (R_A = 1)")
    ax.set_title("SC phase diagram (lowest-energy branch)")
    ax.legend(fontsize=8, loc="best")
