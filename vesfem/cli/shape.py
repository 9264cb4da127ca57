"""The commands on one shape: ``solve``, ``render``, ``export`` and ``gallery``.

Lengths in R_A = 1 units unless said otherwise (docs/CONVENTIONS.md).  numpy, scipy,
pyvista, meshio, matplotlib and the solver are imported inside the commands, so
``--help`` is fast.
"""
from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import typer

from vesfem.cli.common import (
    IMAGE_FORMATS,
    FieldName,
    Steps,
    check_output,
    dumps,
    emit,
    epilog,
    plain,
    prepare,
    ticking,
)
from vesfem.cli.guard import Failure, budget, exit_status, guarded, numerical, stage
from vesfem.cli.options import SolveRequest, solve_options
from vesfem.core.budget import time_budget
from vesfem.core.defaults import BRANCHES, DEFAULT_MAX_ANGLE, DEFAULT_TOL
from vesfem.core.errors import ConvergenceError, ParameterError

__all__ = ["register", "solve", "render", "export", "gallery"]

HTML_FORMATS = (".html",)
MAX_ANGLE_HELP = "largest turn of the surface normal across an edge, radians (smaller is finer)"
HTML_INSTALL = 'pip install "vesfem[html]" (pyvista[jupyter])'
BUDGET = 60.0   # default --max-seconds of every command here (gallery: of each shape)
OTHER_KEYS = ("energy", "energy_over_8pi", "m", "c0_bar", "neck_radius", "sigma", "pressure")


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def _gl_or_fail():
    from vesfem.viz.opengl import check_gl

    try:
        check_gl()
    except RuntimeError as e:
        raise Failure(1, f"cannot render: {str(e).splitlines()[0]}") from None


def _html_or_fail(option: str):
    """Exit 2 up front when pyvista's HTML export (trame) cannot be imported."""
    try:
        found = importlib.util.find_spec("trame") is not None
    except (ImportError, ValueError):
        found = False
    if not found:
        raise ParameterError(f"{option}: an HTML page needs pyvista's trame export: {HTML_INSTALL}")


def _write_html(surf, path: Path, field: str, option: str):
    from vesfem.viz.scene import export_html

    try:
        export_html(surf, prepare(path), field)
    except ImportError as e:
        said = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise ParameterError(f"{option}: {said}") from None


def _fem_function(name: str, flag: str):
    """``vesfem.fem.cross_check.<name>`` (fem_report, stability_report); exit 1 when missing."""
    try:
        from vesfem.fem import cross_check as fem
    except ImportError as e:
        raise Failure(1, f"{flag} needs vesfem.fem.cross_check, which does not import: "
                         f"{e}") from None
    fn = getattr(fem, name, None)
    if fn is None:
        raise Failure(1, f"{flag} needs vesfem.fem.cross_check.{name}, which this vesfem lacks")
    return fn


def _run_report(fn, shape, what: str) -> dict:
    """Call a fem report on the shape and return plain JSON fields (fem_energy, …).

    A FEM solve that does not converge (FEMConvergenceError, a ConvergenceError) or a
    named numerical failure is exit 1; anything else is a bug (exit 3)."""
    try:
        rep = fn(shape)
    except (ConvergenceError, *numerical()) as e:
        raise Failure(1, f"{what} failed: {type(e).__name__}: {e}") from None
    rep = plain(rep)
    if not isinstance(rep, dict):
        raise Failure(1, f"{what} returned {type(rep).__name__}, not a mapping of JSON fields")
    return rep


def _picture(shape, path: Path) -> str:
    """PNG of the revolved surface when OpenGL works, else the matplotlib r–z contour
    (matplotlib is imported only then)."""
    from vesfem.viz.opengl import check_gl
    from vesfem.viz.scene import render_shape

    try:
        check_gl()
    except RuntimeError as e:
        first = str(e).splitlines()[0]
        typer.echo(f"vesfem: no OpenGL rendering ({first}); drawing the contour with matplotlib",
                   err=True)
        from vesfem.viz.plots import plot_contour

        plot_contour([shape], path)
        return "contour"
    try:
        render_shape(shape, path)
    except ValueError as e:   # a contour that cannot be revolved into one closed surface
        typer.echo(f"vesfem: cannot revolve the contour ({e}); drawing it with matplotlib",
                   err=True)
        from vesfem.viz.plots import plot_contour

        plot_contour([shape], path)
        return "contour"
    return "surface"


MAX_REFINE = 16


def _mesh_options(refine: int, max_angle: float):
    if not 1 <= refine <= MAX_REFINE:
        raise ParameterError(f"refine must be an integer in 1..{MAX_REFINE}, got {refine}")
    if not (math.isfinite(max_angle) and 1e-3 <= max_angle <= 0.5):
        raise ParameterError(f"max-angle must lie in [0.001, 0.5] radians, got {max_angle}")


def _revolve(shape, refine: int, max_angle: float):
    from vesfem.io.surface import revolve

    try:
        return revolve(shape, refine=refine, max_angle=max_angle)
    except ValueError as e:
        raise Failure(1, f"cannot revolve the contour: {e}") from None


# --------------------------------------------------------------------------
# solve
# --------------------------------------------------------------------------
SOLVE_EPILOG = """Examples:

vesfem solve --model sc --v 0.8 --c0 0 --branch prolate --json

vesfem solve --model sc --volume 272 --excess-area 0.05 --branch prolate --json   (C0 = 1 units)

vesfem solve --model da --v 0.85 --delta-a 1.0848 --branch prolate --json

vesfem solve --model ade --v 0.9 --c0 0 --m0 13.5 --alpha 1.4 --branch prolate --json

vesfem solve --model sc --v 0.8 --c0 0 --branch prolate --check-fem --stability --json

vesfem solve --model sc --v 0.8 --c0 0 --branch prolate --picture prolate.png

vesfem solve --seed mesh.vtu --branch prolate --json   (mesh.vtu from 'vesfem export --contour')

JSON keys: model, branch, v, c0, energy (κ), energy_over_8pi, reduced_area_difference,
m (4πΔa), c0_bar (−q/2: G'(m) = 2 c0_bar for ΔA, (4.4)), sigma, pressure (R_A = 1),
sigma_c0, pressure_c0 (C0 = 1, null for c0 = 0), area, volume,
neck_radius, nodes, residual, hamiltonian_max, converged; --check-fem adds fem_energy,
fem_sigma, fem_pressure and their differences; --stability adds stability_eigenvalues,
stable (axisymmetric perturbations, m = 0) and stability_all_m (modes, zero_modes, stable,
unstable_modes, elements, m_max: every azimuthal number m <= 6, 'vesfem stability');
--picture adds picture, picture_kind; --branch pear adds other_pears (energy,
energy_over_8pi, m, c0_bar, neck_radius, sigma, pressure of the other pears at the state,
when there are several: the one printed has the lowest energy).  converged is true only
for a shape that passed its checks (residual <= tol, Hamiltonian, A = 4π, V = 4πv/3, the requested
state); otherwise nothing is printed and the exit status is 1.

""" + exit_status("solve", "converged", "not converged, a check failed or the time budget "
                  f"(--max-seconds, default {BUDGET:g} s) ran out")


@guarded(max_seconds_default=BUDGET)
@solve_options
def solve(
    req: SolveRequest,
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
    picture: Path | None = typer.Option(
        None, help="write a PNG: the revolved surface (pyvista) when OpenGL works, "
                   "else the r–z contour"),
    check_fem: bool = typer.Option(
        False, "--check-fem", help="cross-check with the scikit-fem weak form (fem.fem_report)"),
    stability: bool = typer.Option(
        False, "--stability",
        help="lowest constrained second-variation eigenvalues (fem.stability_report, m = 0) "
             "and the verdict against every m <= 6 (fem.stability_all_m)"),
):
    """Solve one shape and print its energy, multipliers and diagnostics."""
    if picture is not None:
        check_output(picture, (".png",), "picture", "--picture")
        from vesfem.viz.opengl import start_gl_probe

        start_gl_probe()   # the OpenGL probe render runs while the shape is solved
    fem_check = _fem_function("fem_report", "--check-fem") if check_fem else None
    fem_stab = _fem_function("stability_report", "--stability") if stability else None
    all_m = _fem_function("stability_all_m", "--stability") if stability else None
    with Steps("solve", 1 + check_fem + 2 * stability + (picture is not None)) as st:
        st.step("collocation")
        shape, *others = req.solve_all()
        summary = req.summary(shape)
        if others:
            summary["other_pears"] = [{k: s.summary()[k] for k in OTHER_KEYS} for s in others]
        if fem_check is not None:
            st.step("fem cross-check")
            summary.update(_run_report(fem_check, shape, "FEM cross-check"))
        if fem_stab is not None:
            st.step("stability")
            summary.update(_run_report(fem_stab, shape, "stability analysis"))
            st.step("stability, every m")
            summary.update(_run_report(all_m, shape, "stability analysis (every m)"))
        if picture is not None:
            st.step("picture")
            summary["picture_kind"] = _picture(shape, prepare(picture))
            summary["picture"] = str(picture)
    emit(summary, as_json)


# --------------------------------------------------------------------------
# render
# --------------------------------------------------------------------------
RENDER_EPILOG = """Examples:

vesfem render --model sc --v 0.8 --c0 0 --branch prolate --output shape.png

vesfem render --model sc --v 0.5 --branch stomatocyte --field c_parallel --output stomatocyte.png

vesfem render --model sc --v 0.8 --branch oblate --field bending_energy_density
--output oblate.png --json

vesfem render --model sc --v 0.8 --branch prolate --output shape.html   (interactive page)

vesfem render --model sc --v 0.8 --branch prolate --output shape.png --html shape.html

Renders off screen (pyvista/vtk through EGL or OSMesa).  Without an OpenGL stack this
exits with status 1 and says what to install (apt-get install libgl1 libegl1).  An .html
output is a self-contained vtk.js page; it needs pip install "vesfem[html]" (exit 2
without it).

""" + exit_status("render", "written", "not converged, cannot render, or the time budget "
                  f"(--max-seconds, default {BUDGET:g} s) ran out")


@guarded(max_seconds_default=BUDGET)
@solve_options
def render(
    req: SolveRequest,
    output: Path = typer.Option(
        ..., "--output", "-o",
        help="image file (.png, .jpg, .tif, .bmp), or an interactive .html page"),
    field: FieldName = typer.Option(
        FieldName.mean_curvature,
        help="surface colouring (H = (C_m + C_p)/2, principal curvatures, ½(C_m + C_p − c0)²)"),
    size: int = typer.Option(900, help="image width and height in pixels (64–4096)"),
    refine: int = typer.Option(1, help="surface resolution factor (meridional nodes × refine)"),
    max_angle: float = typer.Option(DEFAULT_MAX_ANGLE, help=MAX_ANGLE_HELP),
    html: Path | None = typer.Option(
        None, help="also write an interactive self-contained HTML view (needs vesfem[html])"),
    show: bool = typer.Option(
        False, "--show", help="also open an interactive window (needs a display)"),
    as_json: bool = typer.Option(
        False, "--json", help="print the shape summary and the output as JSON"),
):
    """Render the revolved surface of a shape to an image, coloured by a curvature field."""
    check_output(output, IMAGE_FORMATS + HTML_FORMATS, "image")
    page = output.suffix.lower() in HTML_FORMATS
    if html is not None:
        check_output(html, HTML_FORMATS, "HTML file", "--html")
    if not 64 <= size <= 4096:
        raise ParameterError(f"size must lie in [64, 4096] pixels, got {size}")
    _mesh_options(refine, max_angle)
    if page:
        _html_or_fail("--output")
    if html is not None:
        _html_or_fail("--html")
    validated = req.validate()   # bad input fails before the OpenGL probe
    from vesfem.viz import scene as rd

    with Steps("render", 3 + (html is not None)) as st:
        st.step("OpenGL check")
        _gl_or_fail()
        st.step("collocation")
        shape = req.solve(validated)
        st.step("render")
        surf = _revolve(shape, refine, max_angle)
        if page:
            _write_html(surf, output, field.value, "--output")
        else:
            rd.render_shape(surf, prepare(output), field.value, title=rd.default_title(shape),
                            window_size=(size, size))
        summary = req.summary(shape)
        summary.update(output=str(output), field=field.value, surface_points=surf.n_points,
                       surface_triangles=surf.n_triangles)
        if html is not None:
            st.step("html")
            _write_html(surf, html, field.value, "--html")
            summary["html"] = str(html)
    if show:
        try:
            rd.show(surf, field.value)
        except RuntimeError as e:
            raise Failure(1, f"--show: {e}") from None
    if as_json:
        emit(summary, True)
    else:
        typer.echo(f"wrote {output} ({field.value}; E/8π = {summary['energy_over_8pi']:.8f})")


# --------------------------------------------------------------------------
# export
# --------------------------------------------------------------------------
EXPORT_EPILOG = """Examples:

vesfem export --model sc --v 0.8 --c0 0 --branch prolate --output shape.vtu

vesfem export --model sc --v 0.8 --c0 0 --branch prolate --output shape.ply   (.xdmf .stl .obj too)

vesfem export --model sc --v 0.8 --c0 0 --branch prolate --output mesh.vtu --contour

vesfem solve --seed mesh.vtu --json   (the contour seeds a new solve)

Surfaces are closed, outward-oriented triangle meshes in R_A = 1 units with point data
mean_curvature, c_meridional, c_parallel, bending_energy_density, s (.vtu .xdmf .ply; .stl
and .obj carry geometry only).  --contour writes the 1D arclength mesh (.vtu .xdmf .vtk)
with point data s, r, z, psi, C_m, C_p and the shape's scalars.

""" + exit_status("export", "written", "not converged or the time budget (--max-seconds, "
                  f"default {BUDGET:g} s) ran out")


@guarded(max_seconds_default=BUDGET)
@solve_options
def export(
    req: SolveRequest,
    output: Path = typer.Option(..., "--output", "-o",
                                help="mesh file; the extension picks the format"),
    contour: bool = typer.Option(
        False, "--contour", help="write the 1D arclength mesh instead of the surface"),
    refine: int = typer.Option(1, help="surface resolution factor (meridional nodes × refine)"),
    max_angle: float = typer.Option(DEFAULT_MAX_ANGLE, help=MAX_ANGLE_HELP),
    as_json: bool = typer.Option(
        False, "--json", help="print the shape summary and mesh facts as JSON"),
):
    """Write the revolved surface (or, with --contour, the 1D contour mesh) with meshio."""
    from vesfem.io.files import CONTOUR_FORMATS, SURFACE_FORMATS, write_contour, write_surface

    check_output(output, CONTOUR_FORMATS if contour else SURFACE_FORMATS,
                 "contour mesh" if contour else "surface mesh")
    _mesh_options(refine, max_angle)
    with Steps("export", 2) as st:
        st.step("collocation")
        shape = req.solve()
        st.step("write")
        summary = req.summary(shape)
        summary.update(output=str(output), format=output.suffix.lower().lstrip("."),
                       kind="contour" if contour else "surface")
        prepare(output)
        if contour:
            write_contour(shape, output)
            summary["points"] = len(shape.s)
            summary["cells"] = len(shape.s) - 1
        else:
            surf = _revolve(shape, refine, max_angle)
            write_surface(surf, output)
            area, volume = surf.area(), surf.volume()
            summary.update(points=surf.n_points, cells=surf.n_triangles,
                           surface_area=area, surface_volume=volume,
                           surface_area_error=area / shape.area - 1.0,
                           surface_volume_error=volume / shape.volume - 1.0)
    if as_json:
        emit(summary, True)
    else:
        typer.echo(f"wrote {output} ({summary['kind']}, {summary['points']} points, "
                   f"{summary['cells']} cells)")


# --------------------------------------------------------------------------
# gallery
# --------------------------------------------------------------------------
GALLERY_EPILOG = """Examples:

vesfem gallery --output gallery.png   (prolate, oblate and stomatocyte, c0 = 0)

vesfem gallery --shape prolate:0.95 --shape prolate:0.8 --shape prolate:0.6 --output prolates.png

vesfem gallery --shape sphere:1:4.0194 --shape prolate:0.92943:4.11865 --output fig38.png
(V = 272: S at Δ = 0, E at Δ = 0.05)

Each --shape is BRANCH:V or BRANCH:V:C0 (SC model, R_A = 1 units).  Panels share one scale and
one colour range (like the shape sequence of the thesis's Fig. 3.8).

""" + exit_status("gallery", "written", "a shape did not converge, cannot render, or the time "
                  f"budget (--max-seconds, default {BUDGET:g} s for each shape) ran out")

_DEFAULT_GALLERY = ("prolate:0.8", "oblate:0.8", "stomatocyte:0.5")
MAX_PANELS = 24


def _parse_shape_spec(spec: str):
    parts = spec.split(":")
    if len(parts) not in (2, 3) or parts[0] not in BRANCHES:
        raise ParameterError("--shape must be BRANCH:V[:C0] with BRANCH one of "
                             f"{', '.join(BRANCHES)}, got {spec!r}")
    try:
        nums = [float(x) for x in parts[1:]]
    except ValueError:
        raise ParameterError(f"--shape {spec!r}: V and C0 must be numbers") from None
    return parts[0], nums[0], (nums[1] if len(nums) == 2 else 0.0)


@guarded(max_seconds_default=BUDGET, per="shape")
def gallery(
    shape: list[str] | None = typer.Option(None, "--shape", help="BRANCH:V[:C0], repeatable "
                                              f"(default: {' '.join(_DEFAULT_GALLERY)})"),
    output: Path = typer.Option(..., "--output", "-o", help="image file (.png, .jpg, .tif, .bmp)"),
    field: FieldName = typer.Option(FieldName.mean_curvature, help="surface colouring"),
    height: int = typer.Option(480, help="panel height in pixels (panels are 2:3)"),
    tol: float = typer.Option(DEFAULT_TOL, help="collocation tolerance"),
    as_json: bool = typer.Option(False, "--json", help="print the summaries as a JSON list"),
    *,
    max_seconds: float,
):
    """Several shapes side by side at one scale: a phase sequence or a branch at several v."""
    from vesfem.viz.scene import render_gallery

    check_output(output, IMAGE_FORMATS, "image")
    if not 96 <= height <= 4096:
        raise ParameterError(f"height must lie in [96, 4096] pixels, got {height}")
    specs = [_parse_shape_spec(s) for s in (shape or _DEFAULT_GALLERY)]
    if len(specs) > MAX_PANELS:
        raise ParameterError(f"--shape: at most {MAX_PANELS} panels, got {len(specs)}")
    requests = [SolveRequest(branch=b, v=v, c0=c0, tol=tol) for b, v, c0 in specs]
    validated = [r.validate() for r in requests]
    # each shape has its own budget; the whole command (rendering too) their sum
    with budget(max_seconds * len(requests)):
        stage("OpenGL check")
        _gl_or_fail()
        shapes = []
        with ticking(total=len(requests), desc="gallery", leave=False) as bar:
            for r, checked_input in zip(requests, validated, strict=True):
                stage(f"solve {r.branch_name} v = {r.v:g}")
                bar.set_postfix_str(f"{r.branch_name} v={r.v:g}")
                with time_budget(max_seconds):
                    shapes.append(r.solve(checked_input))
                bar.update()
        rows = [r.summary(s) for r, s in zip(requests, shapes, strict=True)]
        labels = [f"{s.branch} v={s.v:.3g}" + (f" c0={s.c0:.3g}" if s.c0 else "") for s in shapes]
        stage("render")
        try:
            render_gallery(shapes, labels, prepare(output), field.value,
                           panel_size=(int(round(height * 2 / 3)), height))
        except ValueError as e:   # a contour that cannot be revolved into a closed surface
            raise Failure(1, f"cannot revolve a contour: {e}") from None
    if as_json:
        typer.echo(dumps({"output": str(output), "field": field.value, "shapes": rows}))
    else:
        typer.echo(f"wrote {output}: " + ", ".join(labels))


def register(app: typer.Typer) -> None:
    """Add solve, render, export and gallery to ``app``."""
    app.command(epilog=epilog(SOLVE_EPILOG))(solve)
    app.command(epilog=epilog(RENDER_EPILOG))(render)
    app.command(epilog=epilog(EXPORT_EPILOG))(export)
    app.command(epilog=epilog(GALLERY_EPILOG))(gallery)
