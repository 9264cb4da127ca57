"""The ``vesfem`` command line (typer).

Commands (``vesfem COMMAND --help`` shows each one's flags and examples)::

    vesfem solve   --model sc --v 0.8 --c0 0 --branch prolate --json
    vesfem solve   --model sc --volume 272 --excess-area 0.05 --branch prolate --json
    vesfem solve   --model sc --v 0.8 --c0 0 --branch prolate --check-fem --stability --json
    vesfem solve   --model sc --v 0.8 --c0 0 --branch prolate --picture prolate.png
    vesfem render  --model sc --v 0.8 --c0 0 --branch prolate --output shape.png --field mean_curvature
    vesfem export  --model sc --v 0.8 --c0 0 --branch prolate --output shape.vtu   # .xdmf .ply .stl .obj
    vesfem export  --model sc --v 0.8 --c0 0 --branch prolate --output mesh.vtu --contour
    vesfem solve   --seed mesh.vtu --json           # a contour file seeds the solve
    vesfem gallery --shape prolate:0.8 --shape oblate:0.8 --shape stomatocyte:0.5 --output gallery.png
    vesfem branch  --model sc --branch oblate --v-from 0.95 --v-to 0.55 --step 0.01 --output oblate.jsonl
    vesfem phases  --model sc --volume 272 --excess-area 0:0.35 --json
    vesfem phase-diagram --volume 272 --json

``solve``, ``render`` and ``export`` share one set of shape options (model,
branch, state point, tolerance, seed), defined once in :data:`SOLVE_OPTIONS`.
Units follow ``../shared/docs/CONVENTIONS.md``: energies in κ, lengths R_A = 1
(``--v``, ``--c0``), or C0 = 1 for ``--volume``/``--excess-area`` (chapter 3).

Exit status: 0 for a converged shape that passed its residual and Hamiltonian
checks (and whatever the command asked of it), 1 when the solve did not
converge, a requested check (FEM, stability) failed or is not available, or
the machine cannot render (no OpenGL) -- nothing is printed on stdout then --
and 2 for bad input (a one-line message on stderr naming the parameter and
its range).  Progress bars go to stderr, and only when both stdout and stderr
are terminals: piped output carries no bars and no colour.
"""
from __future__ import annotations

import contextlib
import functools
import inspect
import io
import json
import math
import sys
import warnings
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, List, Optional

import numpy as np
import typer
from typer.core import TyperGroup

try:  # typer >= 0.2x vendors click; its exceptions are the ones raised
    from typer._click import exceptions as _cx
except ImportError:  # pragma: no cover - older typer on top of click
    from click import exceptions as _cx

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.units import from_chapter3
from vesfem.io.surface import DEFAULT_MAX_ANGLE
from vesfem.solver.branches import BRANCHES, SYMMETRIC, solve_shape
from vesfem.solver.collocation import DEFAULT_TOL

__all__ = ["app", "main", "SolveRequest", "SOLVE_OPTIONS"]

_MAX_ANGLE = DEFAULT_MAX_ANGLE
SURFACE_FIELDS = ("mean_curvature", "c_meridional", "c_parallel", "bending_energy_density")
IMAGE_FORMATS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")

ModelName = Enum("ModelName", {m: m for m in ("sc", "da", "ade")}, type=str)
# "necked" is solved at fixed volume in C0 = 1 units (vesfem.phases.candidates.necked_shape)
SOLVE_BRANCHES = BRANCHES + ("necked",)
BranchName = Enum("BranchName", {b: b for b in SOLVE_BRANCHES}, type=str)
ShapeBranchName = Enum("ShapeBranchName", {b: b for b in BRANCHES}, type=str)
FieldName = Enum("FieldName", {f: f for f in SURFACE_FIELDS}, type=str)


# --------------------------------------------------------------------------
# errors, one line each; usage errors of click become one line too
# --------------------------------------------------------------------------
_NoArgs = getattr(_cx, "NoArgsIsHelpError", ())


class _Group(TyperGroup):
    """Typer's group with click's usage errors printed as a single line (exit 2)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except _NoArgs as e:  # the help text (rich prints it while building the error)
            text = e.format_message()
            if text.strip():
                typer.echo(text)
            sys.exit(0)
        except _cx.UsageError as e:
            where = e.ctx.command_path if getattr(e, "ctx", None) is not None else "vesfem"
            msg = " ".join(e.format_message().split())
            typer.echo(f"vesfem: {msg} (see '{where} --help')", err=True)
            sys.exit(2)
        except _cx.ClickException as e:
            typer.echo(f"vesfem: {' '.join(e.format_message().split())}", err=True)
            sys.exit(e.exit_code)
        except typer.Abort:
            typer.echo("vesfem: aborted", err=True)
            sys.exit(1)
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    cls=_Group, add_completion=False, no_args_is_help=True, pretty_exceptions_show_locals=False,
    help="Equilibrium shapes of fluid lipid-bilayer vesicles (SC, ΔA, ADE): solve, render, "
         "export, gallery, branch, phases, phase-diagram.  Energies in κ, lengths in R_A (CONVENTIONS.md).",
    epilog="Exit status: 0 converged, 1 not converged / check failed / cannot render, "
           "2 bad input.  See 'vesfem COMMAND --help' for examples.")


class _Failure(Exception):
    """Raised inside a command; turned into one stderr line and an exit code."""

    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.code = code


def _fail(code: int, message: str):
    typer.echo(f"vesfem: {' '.join(str(message).split())}", err=True)
    raise typer.Exit(code)


def _guarded(func):
    """Map the library's exceptions to the documented exit codes."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except _Failure as e:
            _fail(e.code, str(e))
        except ParameterError as e:
            _fail(2, str(e))
        except ConvergenceError as e:
            _fail(1, f"not converged, no shape returned: {e}")
    return wrapper


# --------------------------------------------------------------------------
# progress (tqdm on stderr, only when attached to a terminal)
# --------------------------------------------------------------------------
def interactive() -> bool:
    """Progress bars only when both stdout and stderr are terminals."""
    try:
        return sys.stdout.isatty() and sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class _Steps:
    """A stage bar: ``with _Steps("render", 3) as st: st.step("solve"); ...``."""

    def __init__(self, desc: str, total: int):
        from tqdm import tqdm

        self.bar = tqdm(total=total, desc=desc, disable=not interactive(), leave=False,
                        file=sys.stderr,
                        bar_format="{desc}: {n_fmt}/{total_fmt}{postfix} [{elapsed}]")
        self._open = False

    def step(self, label: str):
        if self._open:
            self.bar.update()
        self.bar.set_postfix_str(label)
        self._open = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._open:
            self.bar.update()
        self.bar.close()
        return False


# --------------------------------------------------------------------------
# the shared shape options
# --------------------------------------------------------------------------
_PANEL = "Shape (shared by solve, render, export)"


def _opt(help_: str, *decls):
    return typer.Option(*decls, help=help_, rich_help_panel=_PANEL)


_KW = inspect.Parameter.KEYWORD_ONLY
SOLVE_OPTIONS = [
    inspect.Parameter("model", _KW, default=ModelName.sc, annotation=Annotated[
        ModelName, _opt("sc (spontaneous curvature), da (ΔA, bilayer couple), ade")]),
    inspect.Parameter("branch", _KW, default=BranchName.prolate, annotation=Annotated[
        BranchName, _opt("shape branch; necked: the budded N shape of section 3.4 at "
                         "--volume/--excess-area (SC)")]),
    inspect.Parameter("v", _KW, default=None, annotation=Annotated[
        Optional[float], _opt("reduced volume v, 0 < v <= 1 (R_A = 1 units)")]),
    inspect.Parameter("c0", _KW, default=None, annotation=Annotated[
        Optional[float], _opt("reduced spontaneous curvature c0 = C0 R_A (default 0)")]),
    inspect.Parameter("volume", _KW, default=None, annotation=Annotated[
        Optional[float], _opt("volume V > 0 in C0 = 1 units (chapter 3); with --excess-area")]),
    inspect.Parameter("excess_area", _KW, default=None, annotation=Annotated[
        Optional[float], _opt("excess area Δ >= 0, A = 4πR_V²(1 + Δ) (chapter 3); with --volume")]),
    inspect.Parameter("m", _KW, default=None, annotation=Annotated[
        Optional[float], _opt("ΔA: reduced area difference m = M/R_A")]),
    inspect.Parameter("delta_a", _KW, default=None, annotation=Annotated[
        Optional[float], _opt("ΔA: Δa = m/4π (1 for a sphere)")]),
    inspect.Parameter("m0", _KW, default=None, annotation=Annotated[
        Optional[float], _opt("ADE: relaxed area difference m0")]),
    inspect.Parameter("alpha", _KW, default=None, annotation=Annotated[
        Optional[float], _opt("ADE: α = κ̄/κ > 0")]),
    inspect.Parameter("tol", _KW, default=DEFAULT_TOL, annotation=Annotated[
        float, _opt("collocation tolerance (solve_bvp tol), in (0, 1e-2)")]),
    inspect.Parameter("neck_guess", _KW, default=None, annotation=Annotated[
        Optional[float], _opt("necked branch: a neck radius (C0 = 1 units) that picks the "
                              "shape where two exist (wide pear-like neck or narrow bud); "
                              "default the lower energy")]),
    inspect.Parameter("seed", _KW, default=None, annotation=Annotated[
        Optional[Path], _opt("a contour file (vesfem export --contour) that seeds the solve; "
                             "v and c0 default to the file's")]),
]
_SOLVE_NAMES = tuple(p.name for p in SOLVE_OPTIONS)


@dataclass(frozen=True)
class SolveRequest:
    """The shared shape options of a command, before validation."""

    model: Any = "sc"
    branch: Any = "prolate"
    v: float | None = None
    c0: float | None = None
    volume: float | None = None
    excess_area: float | None = None
    m: float | None = None
    delta_a: float | None = None
    m0: float | None = None
    alpha: float | None = None
    tol: float = DEFAULT_TOL
    neck_guess: float | None = None
    seed: Path | None = None

    @property
    def model_name(self) -> str:
        return getattr(self.model, "value", self.model)

    @property
    def branch_name(self) -> str:
        return getattr(self.branch, "value", self.branch)

    def seed_contour(self):
        if self.seed is None:
            return None
        from vesfem.io.files import read_contour

        chatter = io.StringIO()   # meshio prints to stdout/stderr when it fails
        try:
            with contextlib.redirect_stdout(chatter), contextlib.redirect_stderr(chatter):
                return read_contour(self.seed)
        except (OSError, ValueError) as e:
            said = " ".join(chatter.getvalue().split())
            raise ParameterError(f"seed: {e}" + (f" ({said})" if said else "")) from None

    def build_model(self, seed=None) -> Model:
        """Validate the options into a :class:`Model`; ParameterError names the culprit."""
        name = self.model_name
        v, c0, m = self.v, self.c0, self.m
        if self.branch_name not in SOLVE_BRANCHES:
            raise ParameterError(f"branch must be one of {', '.join(SOLVE_BRANCHES)}, "
                                 f"got {self.branch_name!r}")
        if self.neck_guess is not None and self.branch_name != "necked":
            raise ParameterError("--neck-guess belongs to --branch necked")
        if self.neck_guess is not None and not (math.isfinite(self.neck_guess)
                                                and self.neck_guess > 0):
            raise ParameterError(f"neck-guess must be a neck radius > 0, got {self.neck_guess}")
        if self.branch_name == "necked" and name != "sc":
            raise ParameterError("the necked branch is an SC shape (--model sc)")
        if (self.volume is None) != (self.excess_area is None):
            raise ParameterError("--volume and --excess-area go together (C0 = 1 units of chapter 3)")
        if self.volume is not None:
            if v is not None or c0 is not None:
                raise ParameterError("give either --v/--c0 (R_A = 1 units) or --volume/--excess-area, not both")
            v, c0 = from_chapter3(self.volume, self.excess_area)
        if seed is not None and self.volume is None:
            _, scalars = seed
            if v is None and "v" in scalars:
                v = min(float(scalars["v"]), 1.0)
            if c0 is None and "c0" in scalars and name != "da":
                c0 = float(scalars["c0"])
        if v is None:
            raise ParameterError("--v (reduced volume, 0 < v <= 1) or --volume/--excess-area is required")
        if name != "da" and (m is not None or self.delta_a is not None):
            raise ParameterError("--m / --delta-a belong to the ΔA model (--model da)")
        if name != "ade" and (self.m0 is not None or self.alpha is not None):
            raise ParameterError("--m0 / --alpha belong to the ADE model (--model ade)")
        if self.delta_a is not None:
            if m is not None:
                raise ParameterError("give either --m or --delta-a, not both")
            if not math.isfinite(self.delta_a):
                raise ParameterError(f"delta-a must be finite, got {self.delta_a}")
            m = 4 * math.pi * self.delta_a
        if not (math.isfinite(self.tol) and 0 < self.tol < 1e-2):
            raise ParameterError(f"tol must lie in (0, 1e-2), got {self.tol}")
        return Model(name, v=v, c0=0.0 if c0 is None else c0, m=m, m0=self.m0, alpha=self.alpha)

    def solve(self):
        """Validate and solve; returns the Shape (ParameterError / ConvergenceError on failure).

        Floating-point warnings of failed intermediate attempts (continuation
        retries) are silenced: the outcome is the converged shape or an error.
        """
        seed = self.seed_contour()
        model = self.build_model(seed)
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            if seed is not None:
                return _solve_from_seed(model, self.branch_name, seed, self.tol)
            try:
                if self.branch_name == "necked":
                    return _necked(model, self.neck_guess)
                return solve_shape(model, self.branch_name, tol=self.tol)
            except (ValueError, FloatingPointError, ArithmeticError) as e:
                if isinstance(e, ParameterError):
                    raise
                raise ConvergenceError(f"{type(e).__name__}: {e}") from None


def _necked(model: Model, neck_guess: float | None):
    """The N shape at the state of ``model``, converted to (V, Δ) in C0 = 1 units."""
    from vesfem.core.units import to_chapter3
    from vesfem.phases.candidates import necked_shape

    if model.v >= 1.0:
        raise ParameterError("the necked branch needs excess area Δ > 0 (v < 1)")
    volume, delta = to_chapter3(model.v, model.c0)
    return necked_shape(volume, delta, neck_guess=neck_guess)


def _seed_is_symmetric(c) -> bool:
    s, psi = np.asarray(c.s, float), np.asarray(c.psi, float)
    mirrored = np.interp(s, s[-1] - s[::-1], np.pi - psi[::-1])
    return bool(np.max(np.abs(psi - mirrored)) < 1e-6)


def _solve_from_seed(model: Model, branch: str, seed, tol: float):
    """Solve from a (contour, scalars) pair read by :func:`vesfem.io.meshes.read_contour`.

    The contour is rescaled to A = 4π and becomes a :class:`vesfem.core.state.Guess` (``guess_from_contour``; half a
    contour for up/down-symmetric branches whose seed is symmetric).
    """
    from vesfem.core.contour import unit_area
    from vesfem.solver.collocation import solve
    from vesfem.solver.guesses import guess_from_contour

    if branch == "sphere":
        raise ParameterError("seed: the sphere branch needs no seed (it is solved exactly)")
    contour, _ = seed
    r = np.array(contour.r, float)
    r[0] = r[-1] = 0.0   # poles exactly on the axis (C_p = sin ψ / r is used off the poles)
    c = unit_area(contour.with_radius(r))
    symmetric = SYMMETRIC.get(branch, False) and _seed_is_symmetric(c)
    n = int(np.clip(len(c.s) // (2 if symmetric else 1), 60, 400))
    try:
        guess = guess_from_contour(c, symmetric=symmetric, q=model.q_fixed, n=n)
        return solve(model, guess, branch=branch, tol=tol)
    except (ValueError, FloatingPointError, np.linalg.LinAlgError) as e:
        raise ConvergenceError(f"seeded solve failed: {type(e).__name__}: {e}") from None


def solve_options(func):
    """Decorator: prepend the shared shape options and hand the command a ``req``."""
    sig = inspect.signature(func, eval_str=True)
    own = [p.replace(kind=_KW) for name, p in sig.parameters.items() if name != "req"]

    @functools.wraps(func)
    def wrapper(**kwargs):
        shared = {name: kwargs.pop(name) for name in _SOLVE_NAMES}
        return func(req=SolveRequest(**shared), **kwargs)

    wrapper.__signature__ = sig.replace(parameters=[*SOLVE_OPTIONS, *own])
    wrapper.__annotations__ = {}
    del wrapper.__wrapped__
    return wrapper


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def _plain(x):
    """JSON-safe plain values (numpy scalars/arrays, dataclasses, nan → None)."""
    from dataclasses import asdict, is_dataclass

    if is_dataclass(x) and not isinstance(x, type):
        x = asdict(x)
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items() if not str(k).startswith("_")}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return [_plain(v) for v in x.tolist()]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if x is None or isinstance(x, str):
        return x
    return str(x)


def _emit(summary: dict, as_json: bool):
    if as_json:
        typer.echo(json.dumps(_plain(summary)))
    else:
        for key, value in summary.items():
            if isinstance(value, float):
                value = f"{value:.10g}"
            typer.echo(f"{key:>26}: {value}")


def _check_output(path: Path, allowed, what: str, option: str = "--output") -> Path:
    ext = path.suffix.lower()
    if ext not in allowed:
        raise ParameterError(f"{option} {what} must end in one of {', '.join(allowed)}, got {str(path)!r}")
    if path.exists() and path.is_dir():
        raise ParameterError(f"{option} {str(path)!r} is a directory")
    return path


def _prepare(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def _gl_or_fail():
    from vesfem.viz.opengl import check_gl

    try:
        check_gl()
    except RuntimeError as e:
        raise _Failure(1, f"cannot render: {str(e).splitlines()[0]}") from None


def _fem_function(name: str, flag: str):
    """``vesfem.fem.cross_check.<name>`` (fem_report / stability_report), or exit 1 saying it is missing."""
    try:
        from vesfem.fem import cross_check as fem
    except ImportError as e:
        raise _Failure(1, f"{flag} needs vesfem.fem.cross_check, which does not import: {e}") from None
    fn = getattr(fem, name, None)
    if fn is None:
        raise _Failure(1, f"{flag} needs vesfem.fem.cross_check.{name}, which this vesfem lacks")
    return fn


def _run_report(fn, shape, what: str) -> dict:
    """Call a fem report on the shape and return plain JSON fields (fem_energy, …)."""
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            rep = fn(shape)
    except Exception as e:  # noqa: BLE001 - any failure of the check is reported, exit 1
        raise _Failure(1, f"{what} failed: {type(e).__name__}: {e}") from None
    rep = _plain(rep)
    if not isinstance(rep, dict):
        raise _Failure(1, f"{what} returned {type(rep).__name__}, not a mapping of JSON fields")
    return rep


def _picture(shape, path: Path) -> str:
    """PNG of the revolved surface when OpenGL works, else the matplotlib r–z contour."""
    from vesfem.viz.opengl import check_gl
    from vesfem.viz.plots import plot_contour
    from vesfem.viz.scene import render_shape

    try:
        check_gl()
    except RuntimeError as e:
        first = str(e).splitlines()[0]
        typer.echo(f"vesfem: no OpenGL rendering ({first}); drawing the contour with matplotlib",
                   err=True)
        plot_contour([shape], path)
        return "contour"
    try:
        render_shape(shape, path)
    except ValueError as e:   # a contour that cannot be revolved into one closed surface
        typer.echo(f"vesfem: cannot revolve the contour ({e}); drawing it with matplotlib", err=True)
        plot_contour([shape], path)
        return "contour"
    return "surface"


# --------------------------------------------------------------------------
# commands
# --------------------------------------------------------------------------
def _epilog(text: str) -> str:
    """Help epilog: paragraphs split by blank lines, each rewrapped by the help formatter."""
    paras = [" ".join(p.split()) for p in text.strip().split("\n\n")]
    return "\n\n".join(p for p in paras if p)


_SOLVE_EPILOG = """Examples:

vesfem solve --model sc --v 0.8 --c0 0 --branch prolate --json

vesfem solve --model sc --volume 272 --excess-area 0.05 --branch prolate --json   (C0 = 1 units)

vesfem solve --model da --v 0.85 --delta-a 1.0848 --branch prolate --json

vesfem solve --model ade --v 0.9 --c0 0 --m0 13.5 --alpha 1.4 --branch prolate --json

vesfem solve --model sc --v 0.8 --c0 0 --branch prolate --check-fem --stability --json

vesfem solve --model sc --v 0.8 --c0 0 --branch prolate --picture prolate.png

vesfem solve --seed mesh.vtu --branch prolate --json   (mesh.vtu from 'vesfem export --contour')

JSON keys: model, branch, v, c0, energy (κ), energy_over_8pi, reduced_area_difference,
sigma, pressure (R_A = 1), sigma_c0, pressure_c0 (C0 = 1, null for c0 = 0), area, volume,
neck_radius, nodes, residual, hamiltonian_max, converged; --check-fem adds fem_energy,
fem_sigma, fem_pressure and their differences; --stability adds stability_eigenvalues,
stable; --picture adds picture, picture_kind.  Exit 0 converged, 1 not converged or a
check failed, 2 bad input."""


@app.command(epilog=_epilog(_SOLVE_EPILOG))
@_guarded
@solve_options
def solve(
    req: SolveRequest,
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
    picture: Optional[Path] = typer.Option(
        None, help="write a PNG: the revolved surface (pyvista) when OpenGL works, else the r–z contour"),
    check_fem: bool = typer.Option(
        False, "--check-fem", help="cross-check with the scikit-fem weak form (fem.fem_report)"),
    stability: bool = typer.Option(
        False, "--stability", help="lowest constrained second-variation eigenvalues (fem.stability_report)"),
):
    """Solve one shape and print its energy, multipliers and diagnostics."""
    if picture is not None:
        _check_output(picture, (".png",), "picture", "--picture")
    fem_check = _fem_function("fem_report", "--check-fem") if check_fem else None
    fem_stab = _fem_function("stability_report", "--stability") if stability else None
    with _Steps("solve", 1 + check_fem + stability + (picture is not None)) as st:
        st.step("collocation")
        shape = req.solve()
        summary = shape.summary()
        if fem_check is not None:
            st.step("fem cross-check")
            summary.update(_run_report(fem_check, shape, "FEM cross-check"))
        if fem_stab is not None:
            st.step("stability")
            summary.update(_run_report(fem_stab, shape, "stability analysis"))
        if picture is not None:
            st.step("picture")
            summary["picture_kind"] = _picture(shape, _prepare(picture))
            summary["picture"] = str(picture)
    _emit(summary, as_json)


_RENDER_EPILOG = """Examples:

vesfem render --model sc --v 0.8 --c0 0 --branch prolate --output shape.png

vesfem render --model sc --v 0.5 --branch stomatocyte --field c_parallel --output stomatocyte.png

vesfem render --model sc --v 0.8 --branch oblate --field bending_energy_density --output oblate.png --json

vesfem render --model sc --v 0.8 --branch prolate --output shape.png --html shape.html   (needs trame-pyvista)

Renders off screen (pyvista/vtk through EGL or OSMesa).  Without an OpenGL stack this
exits with status 1 and says what to install (apt-get install libgl1 libegl1)."""


@app.command(epilog=_epilog(_RENDER_EPILOG))
@_guarded
@solve_options
def render(
    req: SolveRequest,
    output: Path = typer.Option(..., "--output", "-o", help="image file (.png, .jpg, .tif, .bmp)"),
    field: FieldName = typer.Option(FieldName.mean_curvature,
                                    help="surface colouring (H = (C_m + C_p)/2, principal curvatures, "
                                         "½(C_m + C_p − c0)²)"),
    size: int = typer.Option(900, help="image width and height in pixels (64–4096)"),
    refine: int = typer.Option(1, help="surface resolution factor (meridional nodes × refine)"),
    max_angle: float = typer.Option(_MAX_ANGLE, help="largest turn of the surface normal across an "
                                                     "edge, radians (smaller is finer)"),
    html: Optional[Path] = typer.Option(None, help="also write an interactive self-contained HTML view "
                                                   "(needs trame-pyvista)"),
    show: bool = typer.Option(False, "--show", help="also open an interactive window (needs a display)"),
    as_json: bool = typer.Option(False, "--json", help="print the shape summary and the output as JSON"),
):
    """Render the revolved surface of a shape to an image, coloured by a curvature field."""
    _check_output(output, IMAGE_FORMATS, "image")
    if html is not None:
        _check_output(html, (".html",), "HTML file", "--html")
    if not 64 <= size <= 4096:
        raise ParameterError(f"size must lie in [64, 4096] pixels, got {size}")
    _mesh_options(refine, max_angle)
    from vesfem.viz import scene as rd

    req.build_model(req.seed_contour())   # bad input fails before the OpenGL probe
    with _Steps("render", 3 + (html is not None)) as st:
        st.step("OpenGL check")
        _gl_or_fail()
        st.step("collocation")
        shape = req.solve()
        st.step("render")
        surf = _revolve(shape, refine, max_angle)
        rd.render_shape(surf, _prepare(output), field.value, title=rd._default_title(shape),
                        window_size=(size, size))
        summary = shape.summary()
        summary.update(output=str(output), field=field.value, surface_points=surf.n_points,
                       surface_triangles=surf.n_triangles)
        if html is not None:
            st.step("html")
            try:
                rd.export_html(surf, _prepare(html), field.value)
            except ImportError as e:
                raise _Failure(1, f"--html: {e}") from None
            summary["html"] = str(html)
    if show:
        try:
            rd.show(surf, field.value)
        except RuntimeError as e:
            raise _Failure(1, f"--show: {e}") from None
    if as_json:
        _emit(summary, True)
    else:
        typer.echo(f"wrote {output} ({field.value}; E/8π = {shape.energy / (8 * np.pi):.8f})")


def _mesh_options(refine: int, max_angle: float):
    if refine < 1:
        raise ParameterError(f"refine must be a positive integer, got {refine}")
    if not (math.isfinite(max_angle) and 1e-3 <= max_angle <= 0.5):
        raise ParameterError(f"max-angle must lie in [0.001, 0.5] radians, got {max_angle}")


def _revolve(shape, refine: int, max_angle: float):
    from vesfem.io.surface import revolve

    try:
        return revolve(shape, refine=refine, max_angle=max_angle)
    except ValueError as e:
        raise _Failure(1, f"cannot revolve the contour: {e}") from None


_EXPORT_EPILOG = """Examples:

vesfem export --model sc --v 0.8 --c0 0 --branch prolate --output shape.vtu

vesfem export --model sc --v 0.8 --c0 0 --branch prolate --output shape.ply   (.xdmf .stl .obj too)

vesfem export --model sc --v 0.8 --c0 0 --branch prolate --output mesh.vtu --contour

vesfem solve --seed mesh.vtu --json   (the contour seeds a new solve)

Surfaces are closed, outward-oriented triangle meshes in R_A = 1 units with point data
mean_curvature, c_meridional, c_parallel, bending_energy_density, s (.vtu .xdmf .ply; .stl
and .obj carry geometry only).  --contour writes the 1D arclength mesh (.vtu .xdmf .vtk)
with point data s, r, z, psi, C_m, C_p and the shape's scalars."""


@app.command(epilog=_epilog(_EXPORT_EPILOG))
@_guarded
@solve_options
def export(
    req: SolveRequest,
    output: Path = typer.Option(..., "--output", "-o",
                                help="mesh file; the extension picks the format"),
    contour: bool = typer.Option(False, "--contour", help="write the 1D arclength mesh instead of the surface"),
    refine: int = typer.Option(1, help="surface resolution factor (meridional nodes × refine)"),
    max_angle: float = typer.Option(_MAX_ANGLE, help="largest turn of the surface normal across an "
                                                     "edge, radians (smaller is finer)"),
    as_json: bool = typer.Option(False, "--json", help="print the shape summary and mesh facts as JSON"),
):
    """Write the revolved surface (or, with --contour, the 1D contour mesh) with meshio."""
    from vesfem.io.files import CONTOUR_FORMATS, SURFACE_FORMATS, write_contour, write_surface

    _check_output(output, CONTOUR_FORMATS if contour else SURFACE_FORMATS,
                  "contour mesh" if contour else "surface mesh")
    _mesh_options(refine, max_angle)
    with _Steps("export", 2) as st:
        st.step("collocation")
        shape = req.solve()
        st.step("write")
        summary = shape.summary()
        summary.update(output=str(output), format=output.suffix.lower().lstrip("."),
                       kind="contour" if contour else "surface")
        _prepare(output)
        if contour:
            write_contour(shape, output)
            summary["points"] = len(shape.s)
            summary["cells"] = len(shape.s) - 1
        else:
            surf = _revolve(shape, refine, max_angle)
            write_surface(surf, output)
            summary.update(points=surf.n_points, cells=surf.n_triangles,
                           surface_area=surf.area(), surface_volume=surf.volume(),
                           surface_area_error=surf.area() / shape.area - 1.0,
                           surface_volume_error=surf.volume() / shape.volume - 1.0)
    if as_json:
        _emit(summary, True)
    else:
        typer.echo(f"wrote {output} ({summary['kind']}, {summary['points']} points, "
                   f"{summary['cells']} cells)")


_GALLERY_EPILOG = """Examples:

vesfem gallery --output gallery.png   (prolate, oblate and stomatocyte, c0 = 0)

vesfem gallery --shape prolate:0.95 --shape prolate:0.8 --shape prolate:0.6 --output prolates.png

vesfem gallery --shape sphere:1:4.0194 --shape prolate:0.92943:4.11865 --output fig38.png   (V = 272: S at Δ = 0, E at Δ = 0.05)

Each --shape is BRANCH:V or BRANCH:V:C0 (SC model, R_A = 1 units).  Panels share one scale and
one colour range (like the shape sequence of the thesis's Fig. 3.8)."""

_DEFAULT_GALLERY = ("prolate:0.8", "oblate:0.8", "stomatocyte:0.5")


def _parse_shape_spec(spec: str):
    parts = spec.split(":")
    if len(parts) not in (2, 3) or parts[0] not in BRANCHES:
        raise ParameterError(f"--shape must be BRANCH:V[:C0] with BRANCH one of {', '.join(BRANCHES)}, "
                             f"got {spec!r}")
    try:
        nums = [float(x) for x in parts[1:]]
    except ValueError:
        raise ParameterError(f"--shape {spec!r}: V and C0 must be numbers") from None
    return parts[0], nums[0], (nums[1] if len(nums) == 2 else 0.0)


@app.command(epilog=_epilog(_GALLERY_EPILOG))
@_guarded
def gallery(
    shape: Optional[List[str]] = typer.Option(None, "--shape", help="BRANCH:V[:C0], repeatable "
                                              f"(default: {' '.join(_DEFAULT_GALLERY)})"),
    output: Path = typer.Option(..., "--output", "-o", help="image file (.png, .jpg, .tif, .bmp)"),
    field: FieldName = typer.Option(FieldName.mean_curvature, help="surface colouring"),
    height: int = typer.Option(480, help="panel height in pixels (panels are 2:3)"),
    tol: float = typer.Option(DEFAULT_TOL, help="collocation tolerance"),
    as_json: bool = typer.Option(False, "--json", help="print the summaries as a JSON list"),
):
    """Several shapes side by side at one scale: a phase sequence or a branch at several v."""
    from tqdm import tqdm

    from vesfem.viz.scene import render_gallery

    _check_output(output, IMAGE_FORMATS, "image")
    if not 96 <= height <= 4096:
        raise ParameterError(f"height must lie in [96, 4096] pixels, got {height}")
    specs = [_parse_shape_spec(s) for s in (shape or _DEFAULT_GALLERY)]
    models = [(b, SolveRequest(branch=b, v=v, c0=c0, tol=tol)) for b, v, c0 in specs]
    for _, r in models:
        r.build_model()
    _gl_or_fail()
    shapes = []
    for b, r in tqdm(models, desc="gallery", disable=not interactive(), leave=False, file=sys.stderr):
        shapes.append(r.solve())
    labels = [f"{s.branch} v={s.v:.3g}" + (f" c0={s.c0:.3g}" if s.c0 else "") for s in shapes]
    try:
        render_gallery(shapes, labels, _prepare(output), field.value,
                       panel_size=(int(round(height * 2 / 3)), height))
    except ValueError as e:
        raise _Failure(1, f"cannot revolve a contour: {e}") from None
    rows = [s.summary() for s in shapes]
    if as_json:
        typer.echo(json.dumps(_plain({"output": str(output), "field": field.value, "shapes": rows})))
    else:
        typer.echo(f"wrote {output}: " + ", ".join(labels))


_BRANCH_EPILOG = """Examples:

vesfem branch --branch prolate --v-from 0.99 --v-to 0.6 --step 0.01

vesfem branch --branch oblate --v-from 0.99 --v-to 0.55 --step 0.01 --output oblate.jsonl

vesfem branch --branch prolate --c0 1.0 --v-from 0.95 --v-to 0.7 --step 0.05 --json

Each shape is appended to --output as one JSON line as soon as it is solved (resumable);
the exit status is 1 when the continuation stops before --v-to."""


@app.command(epilog=_epilog(_BRANCH_EPILOG))
def branch(
    branch: ShapeBranchName = typer.Option(ShapeBranchName.prolate, help="shape branch"),
    c0: float = typer.Option(0.0, help="reduced spontaneous curvature (SC model)"),
    v_from: float = typer.Option(0.99, help="first reduced volume"),
    v_to: float = typer.Option(0.6, help="last reduced volume"),
    step: float = typer.Option(0.01, help="spacing of the reported points (> 0)"),
    output: Optional[Path] = typer.Option(None, help="append one JSON line per shape (resumable)"),
    as_json: bool = typer.Option(False, "--json", help="print a JSON list at the end"),
):
    """Follow an SC branch in v; each shape is written as soon as it is solved."""
    from tqdm import tqdm

    from vesfem.solver.continuation import follow

    try:
        if not (math.isfinite(step) and step > 0):
            raise ParameterError(f"step must be > 0, got {step}")
        model = Model("sc", v=v_from, c0=c0)
        Model("sc", v=v_to, c0=c0)
        start = solve_shape(model, branch.value)
    except ParameterError as e:
        _fail(2, str(e))
    except ConvergenceError as e:
        _fail(1, f"not converged at v = {v_from}: {e}")
    n = int(round(abs(v_to - v_from) / step))
    values = list(np.linspace(v_from, v_to, n + 1)[1:])
    rows = [start.summary()]
    sink = output.open("a") if output is not None else None
    bar = tqdm(total=n, disable=not interactive(), desc=f"{branch.value} branch", file=sys.stderr)
    try:
        if sink:
            sink.write(json.dumps(rows[0]) + "\n")
        for shape in follow(start, model, "v", values):
            rows.append(shape.summary())
            if sink:
                sink.write(json.dumps(rows[-1]) + "\n")
                sink.flush()
            bar.update()
    finally:
        bar.close()
        if sink:
            sink.close()
    if as_json:
        typer.echo(json.dumps(rows))
    else:
        for r in rows:
            typer.echo(f"v={r['v']:.4f}  E/8π={r['energy_over_8pi']:.8f}  σ={r['sigma']:.6f}  "
                       f"p={r['pressure']:.6f}  Δa={r['reduced_area_difference']:.6f}")
    if len(rows) < n + 1:
        _fail(1, f"branch stopped at v = {rows[-1]['v']:.6g}: continuation did not converge further")


_PHASES_EPILOG = """Examples:

vesfem phases --model sc --volume 272 --excess-area 0:0.35 --json

vesfem phases --volume 272 --excess-area 0:0.35 --checkpoint v272.json --picture v272.png

vesfem phases --volume 2723 --excess-area 0:0.3 --step 0.005

The SC model at fixed volume V in C0 = 1 units (chapter 3): the candidate phases S, E, N,
S+ns, E+ns and S+d2 are computed, the lowest energy is taken at each Δ (3.23) and the
transitions between phases are located (first order: σ jumps; second order: it does not).
JSON keys: model, volume, radius_v, excess_area, transitions (a list of delta, from, to,
order, energy, sigma_from, sigma_to, neck_radius_from, neck_radius_to), points (the
lowest-energy curve: phase, delta, energy, sigma, p, radii, neck_radius; C0 = 1 units).
With --checkpoint every finished candidate is saved at once and a rerun resumes from the
file.  Exit 0 done; 1 a candidate did not converge: the sequence of the others is still
printed, with complete = false and the messages under failed; 2 bad input."""


def _delta_range(text: str) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise ParameterError(f"excess-area must be a range LO:HI such as 0:0.35, got {text!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi <= 1.0):
        raise ParameterError(f"excess-area range must satisfy 0 <= LO < HI <= 1, got {text!r}")
    return lo, hi


@app.command(epilog=_epilog(_PHASES_EPILOG))
@_guarded
def phases(
    model: ModelName = typer.Option(ModelName.sc, help="only sc: the chapter-3 sequence"),
    volume: float = typer.Option(..., help="volume V > 0 in C0 = 1 units (V = 272 is R_V = 4.02)"),
    excess_area: str = typer.Option("0:0.35", help="range LO:HI of the excess area Δ"),
    step: float = typer.Option(0.005, help="Δ spacing of the Euler-branch and multiplet samples"),
    necks: int = typer.Option(15, help="neck radii sampled on each necked family, "
                              "geometric from 0.3 to 1e-3 (C0 = 1 units), 4..100"),
    checkpoint: Optional[Path] = typer.Option(None, help="JSON file: save candidates as they "
                                              "finish, resume from it"),
    picture: Optional[Path] = typer.Option(None, help="PNG of E(Δ) with the transitions"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
):
    """The lowest-energy phase sequence at fixed volume as the area grows (Figs. 3.7-3.9)."""
    from tqdm import tqdm

    from vesfem.phases.sequence import fixed_volume_sequence

    if model.value != "sc":
        raise ParameterError(f"model must be sc for the fixed-volume phase sequence, got {model.value!r}")
    if not (math.isfinite(volume) and volume > 0):
        raise ParameterError(f"volume must be > 0 (C0 = 1 units), got {volume}")
    if not (math.isfinite(step) and 0 < step <= 0.05):
        raise ParameterError(f"step must lie in (0, 0.05], got {step}")
    if not 4 <= necks <= 100:
        raise ParameterError(f"necks must lie in 4..100, got {necks}")
    lo, hi = _delta_range(excess_area)
    if picture is not None:
        _check_output(picture, (".png",), "picture", "--picture")
    bar = tqdm(desc="phases", disable=not interactive(), file=sys.stderr, leave=False,
               bar_format="{desc}: {n_fmt} candidates{postfix} [{elapsed}]")
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            result = fixed_volume_sequence(
                volume, hi, step=step, necks=np.geomspace(0.3, 1e-3, necks), checkpoint=checkpoint,
                progress=lambda label, points: (bar.set_postfix_str(label), bar.update()))
    finally:
        bar.close()
    transitions = [t.summary() for t in result["transitions"] if lo <= t.delta <= hi]
    points = [q.summary() for q in result["points"] if lo <= q.excess_area <= hi]
    out = {"model": "sc", "volume": result["volume"], "radius_v": result["radius_v"],
           "excess_area": [lo, hi], "transitions": transitions, "points": points,
           "complete": not result["failed"], "failed": result["failed"]}
    if picture is not None:
        from vesfem.viz.plots import plot_phase_sequence

        plot_phase_sequence(result, _prepare(picture), excess_area=(lo, hi))
        out["picture"] = str(picture)
    if as_json:
        typer.echo(json.dumps(_plain(out)))
    else:
        typer.echo(f"V = {out['volume']:g} (R_V = {out['radius_v']:.4f}), Δ in [{lo:g}, {hi:g}]")
        for t in transitions:
            kind = "first" if t["order"] == 1 else "second"
            neck = t["neck_radius_to"] if t["neck_radius_to"] is not None else t["neck_radius_from"]
            extra = f"  neck {neck:.4f}" if neck else ""
            typer.echo(f"  Δ = {t['delta']:.5f}  {t['from']:>5} -> {t['to']:<5} {kind:>6} order"
                       f"  E = {t['energy']:.5f}{extra}")
    if result["failed"]:
        said = "; ".join(f"{label}: {msg}" for label, msg in result["failed"].items())
        raise _Failure(1, f"incomplete: candidates that did not converge were left out ({said})")


_DIAGRAM_EPILOG = """Examples:

vesfem phase-diagram --json

vesfem phase-diagram --radius-v 2.52:10 --delta-max 0.7 --n-max 4

vesfem phase-diagram --volume 272 --volume 113.1 --checkpoints sweeps/ --json

The SC phase diagram at large volume (Fig. 3.11, C0 = 1 units): the quasi-analytic
boundaries of section 3.5 as curves Δ(R_V) with their order, the special points of
Table 3.1 (H_n exact; E_n, D_n, N_n computed, each beside the thesis's value) and, for
every --volume, the transitions of a numerical sweep (vesfem phases; about a minute
each, resumable with --checkpoints).  JSON keys: units, radius_v_range, delta_max,
n_max, boundaries, special_points, grey_region, numeric.  Exit 0 done, 1 a numerical
sweep was incomplete or failed (the rest is still printed), 2 bad input."""


@app.command("phase-diagram", epilog=_epilog(_DIAGRAM_EPILOG))
@_guarded
def phase_diagram_command(
    radius_v: str = typer.Option("2.5198:10", help="range LO:HI of R_V (V = 4πR_V³/3, C0 = 1 units)"),
    delta_max: float = typer.Option(0.7, help="largest excess area Δ, in (0, 1]"),
    n_max: int = typer.Option(4, help="boundaries through the n_max-th vesiculation, 1..6"),
    volume: Optional[List[float]] = typer.Option(None, help="a volume V for a numerical sweep "
                                                 "(repeatable)"),
    checkpoints: Optional[Path] = typer.Option(None, help="folder for the sweeps' checkpoints"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
):
    """The large-volume phase diagram of the SC model (Fig. 3.11, Table 3.1)."""
    from vesfem.phases.diagram import phase_diagram

    try:
        lo, hi = (float(x) for x in radius_v.split(":"))
    except ValueError:
        raise ParameterError(f"radius-v must be a range LO:HI such as 2.52:10, got {radius_v!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ParameterError(f"radius-v range must satisfy 0 < LO < HI, got {radius_v!r}")
    if not (math.isfinite(delta_max) and 0 < delta_max <= 1):
        raise ParameterError(f"delta-max must lie in (0, 1], got {delta_max}")
    if not 1 <= n_max <= 6:
        raise ParameterError(f"n-max must lie in 1..6, got {n_max}")
    for v in volume or []:
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"volume must be > 0 (C0 = 1 units), got {v}")
    with _Steps("phase diagram", 1 + len(volume or [])) as steps, \
            warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        steps.step("boundaries")
        diagram = phase_diagram(np.linspace(lo, hi, 200), delta_max, n_max=n_max,
                                volumes_numeric=list(volume or []),
                                checkpoint_dir=checkpoints,
                                progress=lambda line: steps.bar.set_postfix_str(line[-60:]))
    out = diagram.summary()
    if as_json:
        typer.echo(json.dumps(_plain(out)))
    else:
        typer.echo(f"R_V in [{lo:g}, {hi:g}], Δ <= {delta_max:g} (C0 = 1 units)")
        for p in out["special_points"]:
            typer.echo(f"  {p['name']:<8} Δ = {p['delta']:.4f}  R_V = {p['radius_v']:.3f}")
        for nv in diagram.numeric:
            for t in nv.transitions:
                typer.echo(f"  V = {nv.volume:g}: Δ = {t.delta:.5f}  {t.before} -> {t.after}"
                           f"  (order {t.order})")
    bad = [nv for nv in diagram.numeric if nv.status != "ok"]
    if bad:
        raise _Failure(1, "incomplete numerical sweeps: " + "; ".join(
            f"V = {nv.volume:g} {nv.status}" for nv in bad))


def main():  # pragma: no cover - entry point
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
