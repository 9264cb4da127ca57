"""pyvista renderings of the revolved surface: PNGs, a gallery, HTML, a window.

Lengths in R_A = 1 units, curvatures in 1/R_A (``docs/CONVENTIONS.md``).  The surface
comes from :func:`vesfem.io.surface.revolve`.  pyvista is imported inside the functions
that render, after :func:`vesfem.viz.opengl.check_gl` has made sure vtk will not crash.
"""
from __future__ import annotations

import contextlib
import os
import sys
import warnings
from collections.abc import Sequence

import numpy as np

from vesfem.core.shape import Shape
from vesfem.io.surface import Surface, revolve
from vesfem.viz import opengl

__all__ = ["render_shape", "render_gallery", "export_html", "show", "default_title", "FIELD_LABELS"]

# scalar-bar titles (vtk's default font has no Greek letters)
FIELD_LABELS = {
    "mean_curvature": "H (1/R_A)",
    "c_meridional": "C_m (1/R_A)",
    "c_parallel": "C_p (1/R_A)",
    "bending_energy_density": "e_b (kappa/R_A^2)",
    "s": "s (R_A)",
}
_SIGNED_FIELDS = ("mean_curvature", "c_meridional", "c_parallel")
_BAR_STYLE = {"color": "black", "vertical": True, "fmt": "%.3g"}   # scalar bars of the PNGs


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


def _colour_range(surfs: Sequence[Surface], field: str, clim=None) -> tuple[float, float]:
    """``clim``, else the area-weighted 1 %–99 % range of ``field`` over all of ``surfs``
    (vertices crowd at necks; area weighting ignores that), symmetric about 0 for a
    signed curvature that changes sign.  ValueError for an unknown field."""
    values = [_field(sf, field) for sf in surfs]
    if clim is not None:
        return clim
    v = np.concatenate(values)
    w = np.concatenate([_vertex_areas(sf) for sf in surfs])
    o = np.argsort(v)
    cw = np.cumsum(w[o]) / w.sum()
    lo = float(v[o][np.searchsorted(cw, 0.01)])
    hi = float(v[o][min(np.searchsorted(cw, 0.99), len(v) - 1)])
    if field in _SIGNED_FIELDS and lo < 0 < hi:
        m = max(-lo, hi)
        lo, hi = -m, m
    if hi <= lo:
        d = max(abs(hi), 1.0) * 1e-6
        lo, hi = lo - d, hi + d
    return lo, hi


def _default_cmap(field: str, clim) -> str:
    return "coolwarm" if field in _SIGNED_FIELDS and clim[0] < 0 < clim[1] else "viridis"


def default_title(shape) -> str:
    """"<model> <branch>  v = …  c0 = …" for a Shape, "" for a Surface (the CLI uses it too)."""
    if isinstance(shape, Shape):
        t = f"{shape.model.name} {shape.branch}  v = {shape.v:.4g}"
        if shape.c0:
            t += f"  c0 = {shape.c0:.4g}"
        return t
    return ""


def _add_surface(pl, surf: Surface, field: str, scalar_bar: dict | bool = True, **kw):
    """Add ``surf`` to the plotter coloured by ``field``, with a scalar bar titled by
    :data:`FIELD_LABELS` (``scalar_bar``: more of its arguments, or False for none)."""
    poly = surf.to_pyvista()
    poly.set_active_scalars(field)
    if scalar_bar is False:
        return pl.add_mesh(poly, scalars=field, show_scalar_bar=False, **kw)
    more = scalar_bar if isinstance(scalar_bar, dict) else {}
    return pl.add_mesh(poly, scalars=field,
                       scalar_bar_args={"title": FIELD_LABELS.get(field, field), **more}, **kw)


@contextlib.contextmanager
def _off_screen(**kw):
    """An off-screen pyvista Plotter, closed when the block ends (call
    :func:`vesfem.viz.opengl.check_gl` first)."""
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, **kw)
    try:
        yield pl
    finally:
        pl.close()


@contextlib.contextmanager
def _without(module: str):
    """Make ``import module`` fail (ImportError) inside the block, unless it is loaded."""
    hidden = module not in sys.modules
    if hidden:
        sys.modules[module] = None
    try:
        yield
    finally:
        if hidden:
            sys.modules.pop(module, None)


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

    ``field`` is one of the surface fields of :mod:`vesfem.io.surface`
    (mean_curvature H = (C_m+C_p)/2, c_meridional, c_parallel,
    bending_energy_density, s).  The colour range defaults to the area-weighted
    1–99 % range, symmetric about 0 for signed curvatures.  Side view (z up),
    tilted by ``elevation`` degrees.  Extra keywords go to
    :func:`vesfem.io.surface.revolve`.  Returns the path.
    """
    opengl.check_gl()
    surf = _surface(shape, **mesh_kw)
    clim = _colour_range([surf], field, clim)
    with _off_screen(window_size=list(window_size)) as pl:
        pl.set_background(background)
        _add_surface(pl, surf, field, cmap=cmap or _default_cmap(field, clim), clim=clim,
                     show_edges=show_edges, smooth_shading=True,
                     scalar_bar=dict(_BAR_STYLE, position_x=0.84, position_y=0.12, height=0.7,
                                     width=0.08, title_font_size=16, label_font_size=14))
        pl.add_title(default_title(shape) if title is None else title, font_size=12, color="black")
        pl.view_xz()
        pl.camera.Elevation(float(elevation))
        pl.camera.OrthogonalizeViewUp()
        pl.reset_camera()
        pl.screenshot(os.fspath(path))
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
    opengl.check_gl()
    surfs = [_surface(sh, **mesh_kw) for sh in shapes]
    clim = _colour_range(surfs, field, clim)
    cmap = cmap or _default_cmap(field, clim)
    half = max(max(0.5 * np.ptp(sf.points[:, 2]), np.abs(sf.points[:, :2]).max()) for sf in surfs)
    n = len(surfs)
    bar_w = 0.45  # relative width of the scalar-bar column
    with _off_screen(shape=(1, n + 1), border=False, col_weights=[1.0] * n + [bar_w],
                     window_size=[int(panel_size[0] * (n + bar_w)), panel_size[1]]) as pl:
        actor = None
        for k, (sf, lab) in enumerate(zip(surfs, labels, strict=True)):
            pl.subplot(0, k)
            pl.set_background(background)
            actor = _add_surface(pl, sf, field, scalar_bar=False, cmap=cmap, clim=clim,
                                 smooth_shading=True)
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
        pl.add_scalar_bar(title=FIELD_LABELS.get(field, field), mapper=actor.mapper,
                          **_BAR_STYLE, position_x=0.25, position_y=0.15, height=0.7,
                          width=0.35, title_font_size=14, label_font_size=12)
        pl.screenshot(os.fspath(path))
    return os.fspath(path)


def export_html(shape: Shape | Surface, path, field: str = "mean_curvature", **mesh_kw) -> str:
    """Write an interactive, self-contained HTML view (vtk.js) of the revolved surface.

    Uses pyvista's trame component (``plotter.trame``) when it is registered, else
    ``Plotter.export_html``.  Needs ``pip install "vesfem[html]"`` (that is,
    ``pyvista[jupyter]``); without it, ImportError says what to install.
    """
    opengl.check_gl()
    import pyvista as pv

    with _off_screen() as pl:
        _add_surface(pl, _surface(shape, **mesh_kw), field)
        component = getattr(pl, "trame", None)
        # The page is vtk.js (trame-vtk).  The trame server that pyvista launches for the
        # export also loads trame-vtklocal when it imports (it skips it on ImportError),
        # which starts a background download of VTK.wasm (and, offline, prints its failure
        # at exit): keep it unimported here.
        try:
            with _without("trame.widgets.vtklocal"):
                if component is not None:
                    component.export_html(os.fspath(path))
                else:
                    with warnings.catch_warnings():   # pyvista >= 0.49: "use plotter.trame"
                        warnings.filterwarnings(
                            "ignore", message=r"Plotter\.export_html is deprecated",
                            category=getattr(pv, "PyVistaDeprecationWarning", Warning))
                        pl.export_html(os.fspath(path))
        except ImportError as e:
            first = (str(e).splitlines() or [type(e).__name__])[0]
            raise ImportError(
                'export_html needs the HTML export of pyvista: pip install "vesfem[html]" '
                '(or pip install "pyvista[jupyter]", or pip install trame-pyvista nest_asyncio2)'
                f" [{first}]") from None
    return os.fspath(path)


def show(shape: Shape | Surface, field: str = "mean_curvature", **mesh_kw) -> None:
    """Open an interactive pyvista window; RuntimeError when there is no display."""
    if not opengl.has_display():
        raise RuntimeError("no display (DISPLAY/WAYLAND_DISPLAY unset): use render_shape(shape, "
                           "'shape.png') or export_html(shape, 'shape.html') instead")
    opengl.check_gl()
    import pyvista as pv

    pl = pv.Plotter()
    _add_surface(pl, _surface(shape, **mesh_kw), field, smooth_shading=True)
    pl.add_title(default_title(shape), font_size=12)
    pl.view_xz()
    pl.show()
