"""Pictures of solved shapes: pyvista renderings of the revolved surface and
matplotlib (Agg) line plots of contours and curves.

Lengths are in R_A = 1 units and curvatures in 1/R_A (``../shared/docs/CONVENTIONS.md``).
pyvista/vtk are imported lazily, inside the functions that render.  With no
OpenGL library at all vtk dies with a segmentation fault instead of raising,
so every rendering function calls :func:`check_gl` first; it looks for the
libraries and renders a tiny scene in a subprocess (once per process).
"""
from __future__ import annotations

import ctypes.util
import os
import subprocess
import sys
from typing import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from vesfem.core.shape import Shape
from vesfem.io.meshes import Surface, resample_contour, revolve

__all__ = [
    "check_gl", "render_shape", "render_gallery", "export_html", "show",
    "plot_contour", "plot_curve", "plot_phase_sequence", "FIELD_LABELS",
]

GL_PACKAGES = "libgl1 libegl1"
_INSTALL_HINT = (f"install an OpenGL stack, on Debian/Ubuntu: "
                 f"apt-get install -y --no-install-recommends {GL_PACKAGES} "
                 f"(or libosmesa6 with VTK_DEFAULT_OPENGL_WINDOW=vtkOSOpenGLRenderWindow)")

# scalar-bar titles (vtk's default font has no Greek letters)
FIELD_LABELS = {
    "mean_curvature": "H (1/R_A)",
    "c_meridional": "C_m (1/R_A)",
    "c_parallel": "C_p (1/R_A)",
    "bending_energy_density": "e_b (kappa/R_A^2)",
    "s": "s (R_A)",
}
_SIGNED_FIELDS = ("mean_curvature", "c_meridional", "c_parallel")

_GL_STATE: dict | None = None

_PROBE = r"""
import numpy as np, pyvista as pv
pl = pv.Plotter(off_screen=True, window_size=(1, 1))
pl.add_mesh(pv.Sphere(theta_resolution=8, phi_resolution=8), color="red")
img = pl.screenshot(return_img=True)
pl.close()
print("GLPROBE", img.shape[0], img.shape[1], int(np.asarray(img).max()))
"""


def _choose_window(libs: dict) -> None:
    """Without a display, point vtk straight at EGL (or OSMesa) instead of trying X first."""
    if os.environ.get("VTK_DEFAULT_OPENGL_WINDOW") or has_display():
        return
    if libs.get("EGL"):
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"
    elif libs.get("OSMesa"):
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkOSOpenGLRenderWindow"


def check_gl(probe: bool = True, timeout: float = 120.0) -> dict:
    """Make sure off-screen OpenGL rendering works; raise RuntimeError if not.

    Looks for libEGL / libGL / libOSMesa (ctypes.util.find_library) and, with
    ``probe``, renders a 1-pixel scene with pyvista in a subprocess so that a
    crash (vtk segfaults without GL) cannot take this process down.  The
    successful result is cached for the process.  Returns a dict with the
    libraries found and the probe's output.
    """
    global _GL_STATE
    if _GL_STATE is not None and (_GL_STATE["probe"] is not None or not probe):
        return dict(_GL_STATE)
    libs = {name: ctypes.util.find_library(name) for name in ("EGL", "GL", "OSMesa")}
    if not any(libs.values()):
        raise RuntimeError(
            "no OpenGL library found (looked for libEGL, libGL, libOSMesa); vtk would "
            "crash with a segmentation fault when rendering. To fix: " + _INSTALL_HINT)
    _choose_window(libs)
    result = None
    if probe:
        try:
            proc = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True,
                                  text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"the OpenGL probe render did not finish in {timeout:.0f} s; "
                               + _INSTALL_HINT) from None
        line = [ln for ln in proc.stdout.splitlines() if ln.startswith("GLPROBE")]
        if proc.returncode != 0 or not line:
            why = ("crashed with a segmentation fault" if proc.returncode in (-11, 139)
                   else f"failed (exit status {proc.returncode})")
            tail = (proc.stderr or "").strip().splitlines()[-5:]
            raise RuntimeError(
                f"off-screen OpenGL rendering {why} (libraries found: "
                f"{ {k: v for k, v in libs.items() if v} }). To fix: {_INSTALL_HINT}"
                + ("\nprobe stderr:\n" + "\n".join(tail) if tail else ""))
        result = line[0]
    _GL_STATE = {"libraries": libs, "probe": result}
    return dict(_GL_STATE)


# --------------------------------------------------------------------------
# pyvista
# --------------------------------------------------------------------------
def _surface(shape: Shape | Surface, **mesh_kw) -> Surface:
    return shape if isinstance(shape, Surface) else revolve(shape, **mesh_kw)


def _field(surf: Surface, field: str) -> np.ndarray:
    if field not in surf.point_data:
        raise ValueError(f"unknown field {field!r}; available: {sorted(surf.point_data)}")
    return np.asarray(surf.point_data[field], float)


def _vertex_areas(surf: Surface) -> np.ndarray:
    w = np.zeros(surf.n_points)
    a = surf.triangle_areas() / 3.0
    for k in range(3):
        np.add.at(w, surf.triangles[:, k], a)
    return w


def _robust_clim(values: Sequence[np.ndarray], weights: Sequence[np.ndarray], signed: bool):
    """Area-weighted 1 %–99 % range (vertices crowd at necks; area weighting ignores that)."""
    v = np.concatenate(values)
    w = np.concatenate(weights)
    o = np.argsort(v)
    cw = np.cumsum(w[o]) / w.sum()
    lo = float(v[o][np.searchsorted(cw, 0.01)])
    hi = float(v[o][min(np.searchsorted(cw, 0.99), len(v) - 1)])
    if signed and lo < 0 < hi:
        m = max(-lo, hi)
        lo, hi = -m, m
    if hi <= lo:
        d = max(abs(hi), 1.0) * 1e-6
        lo, hi = lo - d, hi + d
    return lo, hi


def _default_cmap(field: str, clim) -> str:
    return "coolwarm" if field in _SIGNED_FIELDS and clim[0] < 0 < clim[1] else "viridis"


def _default_title(shape) -> str:
    if isinstance(shape, Shape):
        t = f"{shape.model.name} {shape.branch}  v = {shape.v:.4g}"
        if shape.c0:
            t += f"  c0 = {shape.c0:.4g}"
        return t
    return ""


def _poly(surf: Surface, field: str):
    poly = surf.to_pyvista()
    poly.set_active_scalars(field)
    return poly


def render_shape(
    shape: Shape | Surface,
    path,
    field: str = "mean_curvature",
    *,
    title: str | None = None,
    cmap: str | None = None,
    clim: tuple[float, float] | None = None,
    window_size: tuple[int, int] = (900, 900),
    show_edges: bool = False,
    background: str = "white",
    elevation: float = 15.0,
    **mesh_kw,
) -> str:
    """Render the revolved surface to a PNG, coloured by a point-data field.

    ``field`` is one of the surface fields of :mod:`vesfem.io.meshes`
    (mean_curvature H = (C_m+C_p)/2, c_meridional, c_parallel,
    bending_energy_density, s).  The colour range defaults to the
    area-weighted 1–99 % range, symmetric about 0 for signed curvatures.
    Seen from the side (z up), tilted by ``elevation`` degrees.  Extra
    keywords go to :func:`vesfem.io.meshes.revolve`.  Returns the path.
    """
    check_gl()
    import pyvista as pv

    surf = _surface(shape, **mesh_kw)
    vals = _field(surf, field)
    if clim is None:
        clim = _robust_clim([vals], [_vertex_areas(surf)], field in _SIGNED_FIELDS)
    pl = pv.Plotter(off_screen=True, window_size=list(window_size))
    try:
        pl.set_background(background)
        pl.add_mesh(_poly(surf, field), scalars=field, cmap=cmap or _default_cmap(field, clim),
                    clim=clim, show_edges=show_edges, smooth_shading=True,
                    scalar_bar_args={"title": FIELD_LABELS.get(field, field), "color": "black",
                                     "vertical": True, "position_x": 0.84, "position_y": 0.12,
                                     "height": 0.7, "width": 0.08, "title_font_size": 16,
                                     "label_font_size": 14, "fmt": "%.3g"})
        pl.add_title(_default_title(shape) if title is None else title, font_size=12, color="black")
        pl.view_xz()
        pl.camera.Elevation(float(elevation))
        pl.camera.OrthogonalizeViewUp()
        pl.reset_camera()
        pl.screenshot(os.fspath(path))
    finally:
        pl.close()
    return os.fspath(path)


def render_gallery(
    shapes: Sequence[Shape | Surface],
    labels: Sequence[str],
    path,
    field: str = "mean_curvature",
    *,
    title: str | None = None,
    cmap: str | None = None,
    clim: tuple[float, float] | None = None,
    panel_size: tuple[int, int] = (320, 480),
    background: str = "white",
    **mesh_kw,
) -> str:
    """Several shapes side by side at one common scale and colour range (cf. thesis Fig. 3.8).

    Each panel is a side view (z up, parallel projection) labelled with its
    entry of ``labels``; one shared scalar bar.  Returns the path.
    """
    if len(shapes) == 0 or len(shapes) != len(labels):
        raise ValueError("render_gallery needs as many labels as shapes (and at least one)")
    check_gl()
    import pyvista as pv

    surfs = [_surface(sh, **mesh_kw) for sh in shapes]
    vals = [_field(sf, field) for sf in surfs]
    if clim is None:
        clim = _robust_clim(vals, [_vertex_areas(sf) for sf in surfs], field in _SIGNED_FIELDS)
    cmap = cmap or _default_cmap(field, clim)
    half = max(max(0.5 * np.ptp(sf.points[:, 2]), np.abs(sf.points[:, :2]).max()) for sf in surfs)
    n = len(surfs)
    bar_w = 0.45  # relative width of the scalar-bar column
    pl = pv.Plotter(off_screen=True, shape=(1, n + 1), border=False,
                    col_weights=[1.0] * n + [bar_w],
                    window_size=[int(panel_size[0] * (n + bar_w)), panel_size[1]])
    try:
        actor = None
        for k, (sf, lab) in enumerate(zip(surfs, labels)):
            pl.subplot(0, k)
            pl.set_background(background)
            actor = pl.add_mesh(_poly(sf, field), scalars=field, cmap=cmap, clim=clim,
                                smooth_shading=True, show_scalar_bar=False)
            pl.add_text(str(lab), position="lower_edge", font_size=12, color="black")
            if k == 0 and title:
                pl.add_text(title, position="upper_left", font_size=10, color="black")
            pl.view_xz()
            pl.enable_parallel_projection()
            centre = 0.5 * (sf.points.min(axis=0) + sf.points.max(axis=0))
            cam = pl.camera
            cam.focal_point = tuple(centre)
            cam.position = (centre[0], centre[1] - 10.0 * half, centre[2])
            cam.up = (0.0, 0.0, 1.0)
            cam.parallel_scale = 1.15 * half * max(1.0, panel_size[1] / panel_size[0])
        pl.subplot(0, n)
        pl.set_background(background)
        pl.add_scalar_bar(title=FIELD_LABELS.get(field, field), mapper=actor.mapper, fmt="%.3g",
                          color="black", vertical=True, position_x=0.25, position_y=0.15,
                          height=0.7, width=0.35, title_font_size=14, label_font_size=12)
        pl.screenshot(os.fspath(path))
    finally:
        pl.close()
    return os.fspath(path)


def export_html(shape: Shape | Surface, path, field: str = "mean_curvature", **mesh_kw) -> str:
    """Write an interactive, self-contained HTML view (needs trame-pyvista)."""
    import pyvista as pv

    pl = pv.Plotter(off_screen=True)
    try:
        if getattr(pl, "trame", None) is None:
            raise ImportError(
                "export_html needs the trame plotter component of pyvista: "
                "pip install trame-pyvista nest_asyncio2")
        check_gl()
        surf = _surface(shape, **mesh_kw)
        pl.add_mesh(_poly(surf, field), scalars=field,
                    scalar_bar_args={"title": FIELD_LABELS.get(field, field)})
        pl.trame.export_html(os.fspath(path))
    finally:
        pl.close()
    return os.fspath(path)


def has_display() -> bool:
    """True where an interactive window can open (non-Linux, or DISPLAY/WAYLAND_DISPLAY set)."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def show(shape: Shape | Surface, field: str = "mean_curvature", **mesh_kw) -> None:
    """Open an interactive pyvista window; RuntimeError when there is no display."""
    if not has_display():
        raise RuntimeError("no display (DISPLAY/WAYLAND_DISPLAY unset): use render_shape(shape, "
                           "'shape.png') or export_html(shape, 'shape.html') instead")
    check_gl()
    import pyvista as pv

    surf = _surface(shape, **mesh_kw)
    pl = pv.Plotter()
    pl.add_mesh(_poly(surf, field), scalars=field, smooth_shading=True,
                scalar_bar_args={"title": FIELD_LABELS.get(field, field)})
    pl.add_title(_default_title(shape), font_size=12)
    pl.view_xz()
    pl.show()


# --------------------------------------------------------------------------
# matplotlib (Agg canvas, no global backend switch)
# --------------------------------------------------------------------------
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
    (:func:`vesfem.io.meshes.resample_contour`), so coarse node sets look smooth.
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
    for k, (xx, yy) in enumerate(zip(xs, ys)):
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
    first-order transitions as open circles and second-order ones filled.

    ``result`` is what :func:`vesfem.phases.sequence.fixed_volume_sequence` returns.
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
    if excess_area is not None:
        ax.set_xlim(*excess_area)
    ax.set_xlabel("excess area Δ")
    ax.set_ylabel("E (κ)")
    ax.set_title(f"V = {result['volume']:g} (R_V = {result['radius_v']:.3f}), C0 = 1 units")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    FigureCanvasAgg(fig)
    fig.savefig(path)
    return str(path)
