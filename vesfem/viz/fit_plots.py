"""The picture of a fit (matplotlib, Agg): the measured outline over the fitted section
(over the image, for images), and the state on the (v, Δa) diagram with the vesiculation
lines L^pear and L^sto ((4.26): v = (3Δa − Δa³)/2), the c0 = 0 branches and the pear
branch's span from the fit families; a series draws its per-frame trajectory."""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_fit"]


def _diagram(ax, result) -> None:
    from vesfem.fitting.family import load
    from vesfem.theory.vesiculation import inner_limit_volume, limit_volume

    a = np.linspace(1.0, np.sqrt(2.0), 100)
    ax.plot(limit_volume(a), a, "k-", lw=1.2, label="L$^{pear}$ (4.26)")
    b = np.linspace(0.0, 1.0, 100)
    ax.plot(inner_limit_volume(b), b, "k--", lw=1.2, label="L$^{sto}$")
    fams = load()
    for name, colour in (("prolate", "C0"), ("oblate", "C1"), ("stomatocyte", "C2")):
        f = fams[name]
        ax.plot(f.volumes, f.delta_a[:, 0], "-", color=colour, lw=0.8, label=f"{name} (c0 = 0)")
    for name, colour in (("pear", "C3"), ("budded", "C4")):
        f = fams[name]
        lo = [f.delta_a[k, 0] for k in range(len(f.volumes))]
        hi = [f.delta_a[k, f.counts[k] - 1] for k in range(len(f.volumes))]
        ax.fill_between(f.volumes, lo, hi, color=colour, alpha=0.15, label=f"{name} branch")
    acc = result.accepted
    if len(acc) > 1:
        v = [f.values()["v"] for f in acc]
        d = [f.values()["delta_a"] for f in acc]
        ax.plot(v, d, ".-", color="0.5", ms=3, lw=0.6, label="frames")
    u = result.uncertainty
    ax.errorbar([result.values["v"]], [result.values["delta_a"]], xerr=[u["v"] or 0.0],
                yerr=[u["delta_a"] or 0.0], fmt="o", color="C3", ms=6, capsize=3,
                label=f"fit ({result.branch})")
    ax.set_xlabel("reduced volume v")
    ax.set_ylabel("reduced area difference Δa")
    ax.set_xlim(0.3, 1.0)
    ax.set_ylim(0.2, 1.45)
    ax.legend(fontsize=7, loc="lower right")


def plot_fit(result, path, images: dict | None = None) -> Path:
    """Draw ``result`` (a :class:`~vesfem.fitting.ensemble.FitResult`) to ``path`` (.png):
    left the outline of the first accepted frame over its fitted section (and image, when
    ``images`` maps frame labels to images in the same coordinates), right the diagram."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vesfem.fitting.geometry import full_section, to_image
    from vesfem.fitting.synthetic import section_of_shape

    frame = result.accepted[0]
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 5))
    if images and frame.label in images:
        img = images[frame.label]
        scale = images.get("_pixel_size", 1.0)
        ax0.imshow(img, cmap="gray", extent=(-0.5 * scale, (img.shape[1] - 0.5) * scale,
                                             (img.shape[0] - 0.5) * scale, -0.5 * scale))
    f = frame.fit
    sec = to_image(full_section(section_of_shape(result.shape)), f.centre, f.radius, f.angle)
    interp = to_image(full_section(f.family.section(f.coords)), f.centre, f.radius, f.angle)
    pts = frame.outline.points
    ax0.plot(pts[:, 0], pts[:, 1], ".", ms=2.5, color="C1", label=f"outline {frame.label}")
    ax0.plot(*np.vstack([interp, interp[:1]]).T, "-", color="C0", lw=0.8,
             label="frame fit (family)")
    ax0.plot(*np.vstack([sec, sec[:1]]).T, "-", color="C3", lw=1.2,
             label="solved shape (series state)" if len(result.accepted) > 1 else "solved shape")
    ax0.set_aspect("equal")
    ax0.legend(fontsize=7)
    v = result.values
    ax0.set_title(f"{result.branch}: v = {v['v']:.4f}, Δa = {v['delta_a']:.4f}, "
                  f"R_A = {v['radius']:.4g}", fontsize=9)
    _diagram(ax1, result)
    n = len(result.frames)
    ax1.set_title(f"{len(result.accepted)} of {n} frame{'s' if n > 1 else ''} accepted",
                  fontsize=9)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
