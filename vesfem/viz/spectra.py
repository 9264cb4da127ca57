"""matplotlib pictures of spectra: the second-variation eigenvalues of every azimuthal
number m (``vesfem stability --picture``) and the thermal fluctuation spectra
(``vesfem fluctuations --picture``).

Both draw from the JSON summaries the commands print (:meth:`vesfem.fem.spectrum.Spectrum.summary`,
:meth:`vesfem.fem.fluctuations.Fluctuations.summary`), in R_A = 1 units, on an Agg canvas
like :mod:`vesfem.viz.plots`.
"""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from vesfem.viz.plots import _save

__all__ = ["plot_stability_spectrum", "plot_fluctuation_spectra"]


def _title(summary: dict) -> str:
    text = f"{summary['model'].upper()} {summary['branch']}, v = {summary['v']:.4g}"
    if summary.get("c0"):
        text += f", c0 = {summary['c0']:.4g}"
    return text


def plot_stability_spectrum(summary: dict, path, *, figsize=(6.4, 4.8), dpi: int = 120) -> str:
    """The eigenvalues λ of each m (dots), negative ones as red triangles, the rigid
    zero modes as grey crosses; a symmetric-log axis shows both signs (λ in κ/R_A⁴ per
    ∫ δn² dA, a sphere gives C_l of (3.37))."""
    fig = Figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot()
    pos, neg = [], []
    for item in summary["modes"]:
        for lam in item["eigenvalues"]:
            (pos if lam > 0 else neg).append((item["m"], lam))
    if pos:
        ax.plot(*np.array(pos).T, "o", color="C0", ms=5, label="λ > 0")
    if neg:
        ax.plot(*np.array(neg).T, "v", color="C3", ms=8, label="λ ≤ 0 (unstable)")
    zero = [(z["m"], z["eigenvalue"]) for z in summary["zero_modes"]]
    if zero:
        ax.plot(*np.array(zero).T, "x", color="0.5", ms=7, label="rigid motions")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_yscale("symlog", linthresh=1.0)
    if not neg:
        ax.set_ylim(bottom=-1.0)
    ax.set_xticks(sorted({item["m"] for item in summary["modes"]}))
    ax.set_xlabel("azimuthal number m")
    ax.set_ylabel("eigenvalue λ")
    verdict = "stable" if summary["stable"] else "unstable"
    ax.set_title(f"{_title(summary)}: {verdict}")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_fluctuation_spectra(summary: dict, path, *, figsize=(10.0, 7.5), dpi: int = 110) -> str:
    """Four panels: ⟨a²⟩ against λ for every mode (one colour per m); the axis-section
    spectrum ⟨|h_q|²⟩; the equatorial spectrum ⟨|h_m|²⟩ with Milner–Safran's values
    where the shape is quasi-spherical; ⟨δn²⟩ along the contour (R_A² units)."""
    fig = Figure(figsize=figsize, dpi=dpi)
    axes = fig.subplots(2, 2)
    ax = axes[0, 0]
    for item in summary["modes"]:
        ax.loglog(item["eigenvalues"], item["mean_square_amplitudes"], "o", ms=3,
                  label=f"m = {item['m']}" if item["m"] < 8 else None)
    ax.axvline(summary["cutoff"], color="0.5", ls=":", lw=0.8)
    ax.set_xlabel("eigenvalue λ")
    ax.set_ylabel("⟨a²⟩ = k_BT/(2κλ)")
    ax.legend(fontsize=6, ncol=2)

    def spectrum(ax, x, y, theory, xlabel, ylabel):
        x, y = np.asarray(x), np.asarray(y, float)
        ok = y > 0
        ax.semilogy(x[ok], y[ok], "o-", ms=4, label="vesfem")
        if theory is not None:
            t = np.asarray(theory, float)
            ax.semilogy(x[t > 0], t[t > 0], "k--", lw=1.0, label="Milner–Safran")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=8)

    sec = summary["section_spectrum"]
    spectrum(axes[0, 1], sec["q"], sec["mean_square"], sec["milner_safran"],
             "order q (axis section)", "⟨|h_q|²⟩ / R_A²")
    axes[0, 1].axvline(sec["q_cutoff"], color="0.5", ls=":", lw=0.8)
    eq = summary["equatorial_spectrum"]
    if eq is None:
        axes[1, 0].text(0.5, 0.5, "not quasi-spherical:\nno equatorial spectrum",
                        ha="center", va="center", transform=axes[1, 0].transAxes)
        axes[1, 0].set_axis_off()
    else:
        spectrum(axes[1, 0], eq["m"], eq["mean_square"], eq["milner_safran"],
                 "azimuthal number m (equator)", "⟨|h_m|²⟩ / R_A²")
    ax = axes[1, 1]
    c = summary["contour"]
    ax.plot(c["s"], c["mean_square_normal"], "-", color="C2")
    ax.set_xlabel("arclength s from the north pole")
    ax.set_ylabel("⟨δn²⟩ / R_A²")
    for a in axes.flat:
        a.grid(alpha=0.3)
    fig.suptitle(f"{_title(summary)}, κ = {summary['kappa']:g} k_BT")
    fig.tight_layout()
    return _save(fig, path)
