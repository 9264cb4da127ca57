"""The spectrum commands: ``stability`` (the second variation for every azimuthal number
m) and ``fluctuations`` (the thermal spectra that follow from it).

Both take every shape option of ``vesfem solve`` (:mod:`vesfem.cli.options`).  R_A = 1
units; eigenvalues λ with Φ(X + ε δn N) − Φ(X) = λ ε² ∫ δn² dA / R_A⁴ (κ = 1), so a
sphere gives C_l of (3.37).  numpy, scipy, matplotlib and the solver load inside the
commands, so ``--help`` is fast.
"""
from __future__ import annotations

import functools
import inspect
import math
from pathlib import Path
from typing import Annotated

import typer

from vesfem.cli.common import Steps, check_output, dumps, emit, epilog, prepare
from vesfem.cli.guard import exit_status, guarded
from vesfem.cli.options import SOLVE_NAMES, SOLVE_OPTIONS, SolveRequest
from vesfem.core.errors import ParameterError

__all__ = ["register", "stability", "fluctuations", "parse_m", "MAX_M", "MAX_K"]

BUDGET = 60.0      # default --max-seconds
MAX_M = 100        # the largest azimuthal number a command accepts
MAX_K = 200        # the most eigenvalues per m
MAX_ELEMENTS = 20000


AREA_OPTION = "--area-difference"   # the ΔA --m of solve; --m is the azimuthal numbers here
_AREA = "area_difference"


def shape_options(func):
    """:func:`vesfem.cli.options.solve_options` with the ΔA option ``--m`` (m = M/R_A)
    renamed ``--area-difference``: here ``--m`` names the azimuthal numbers."""
    sig = inspect.signature(func, eval_str=True)
    own = [p.replace(kind=inspect.Parameter.KEYWORD_ONLY)
           for name, p in sig.parameters.items() if name != "req"]
    shared = [p if p.name != "m" else p.replace(
        name=_AREA, annotation=Annotated[float | None, typer.Option(
            AREA_OPTION, help="ΔA: reduced area difference m = M/R_A (--m of vesfem solve)")])
        for p in SOLVE_OPTIONS]

    @functools.wraps(func)
    def wrapper(**kwargs):
        values = {name: kwargs.pop(_AREA if name == "m" else name) for name in SOLVE_NAMES}
        return func(req=SolveRequest(**values), **kwargs)

    wrapper.__signature__ = sig.replace(parameters=[*shared, *own])
    wrapper.__annotations__ = {}
    del wrapper.__wrapped__
    return wrapper


def _validate(req: SolveRequest):
    """``req.validate()``, its messages naming --area-difference where solve's say --m."""
    try:
        return req.validate()
    except ParameterError as e:
        raise ParameterError(str(e).replace("--m ", f"{AREA_OPTION} ")) from None


def parse_m(text: str, option: str = "--m") -> tuple[int, ...]:
    """``A:B`` (A … B), ``M1,M2,...`` or a single m_max (0 … m_max), each an integer in
    0 … MAX_M; ParameterError naming ``option``."""
    form = f"{option} must be A:B, M1,M2,... or m_max with integers in 0..{MAX_M}"
    raw = str(text).strip()
    try:
        if ":" in raw:
            a, b = (int(x) for x in raw.split(":"))
            if b < a:
                raise ParameterError(f"{form}; A:B needs A <= B, got {text!r}")
            values = list(range(a, b + 1))
        elif "," in raw:
            values = [int(x) for x in raw.split(",")]
        else:
            values = list(range(int(raw) + 1)) if int(raw) >= 0 else [int(raw)]
    except ValueError:
        raise ParameterError(f"{form}, got {text!r}") from None
    bad = [x for x in values if not 0 <= x <= MAX_M]
    if bad:
        raise ParameterError(f"{form}: m = {bad[0]} is outside 0..{MAX_M}")
    return tuple(sorted(set(values)))


def _check_count(value: int, name: str, maximum: int) -> int:
    if not 1 <= value <= maximum:
        raise ParameterError(f"{name} must be an integer in 1..{maximum}, got {value}")
    return value


def _check_elements(elements: int | None) -> None:
    if elements is not None and not 8 <= elements <= MAX_ELEMENTS:
        raise ParameterError(f"--elements must be an integer in 8..{MAX_ELEMENTS}, "
                             f"got {elements}")


def _check_mode_options(k: int, elements: int | None, samples: int) -> None:
    """--k, --elements and --samples, shared by both commands."""
    _check_count(k, "--k", MAX_K)
    _check_elements(elements)
    if not 2 <= samples <= 10001:
        raise ParameterError(f"--samples must be an integer in 2..10001, got {samples}")


def _solved_shape(req: SolveRequest, validated, m_max: int, elements: int | None, st):
    """The collocation step of both commands: the shape, the checks of solve (a failed
    one is exit 1) and whether the mode mesh resolves m_max."""
    st.step("collocation")
    shape = req.solve(validated)
    req.summary(shape)
    _resolved(shape, m_max, elements)
    return shape


def _resolved(shape, m_max: int, elements: int | None) -> None:
    """ParameterError naming --m / --elements when the mode mesh cannot resolve m_max."""
    if elements is None:
        return
    from vesfem.fem.azimuthal import max_resolved_m

    top = max(1, max_resolved_m(shape, elements))
    if m_max > top:
        raise ParameterError(f"--m: m_max = {m_max} is not resolved by --elements {elements} "
                             f"on this shape: m must be <= {top} (or give more elements)")


# --------------------------------------------------------------------------
# stability
# --------------------------------------------------------------------------
STABILITY_EPILOG = """Examples:

vesfem stability --model sc --v 0.8 --c0 0 --branch prolate --m 0:6 --json

vesfem stability --model sc --v 0.55 --branch oblate --m 2,3,4 --k 6

vesfem stability --model ade --v 0.9 --m0 13.5 --alpha 1.4 --branch prolate --picture s.png

vesfem stability --model sc --v 0.8 --branch prolate --m 2 --k 2 --mode-shapes --json

--m is A:B, a list M1,M2,... or one m_max (0 ... m_max).  JSON keys: modes (per m: m,
eigenvalues, the --k lowest, rigid motions excluded; with --mode-shapes vectors, per
eigenvalue s, r, z, psi, delta_n sampled along the contour, ∫ δn² dA = 1 for
δn = delta_n cos mφ), zero_modes (m, eigenvalue of the rigid motions: ideally 0),
stable (every eigenvalue of every m positive), unstable_modes (m, eigenvalue),
sigma, pressure, c0, m (4πΔa), m0, alpha, energy (R_A = 1 units), model, branch, v,
elements, k; --picture adds picture.  An unstable shape is a result: exit 0.  The ΔA
reduced area difference m = M/R_A, --m of vesfem solve, is --area-difference here (or
give --delta-a).

""" + exit_status("stability", "done (stable or not)", "not converged or the time budget "
                  f"(--max-seconds, default {BUDGET:g} s) ran out")


@guarded(max_seconds_default=BUDGET)
@shape_options
def stability(
    req: SolveRequest,
    m: str = typer.Option("0:6", "--m", help="azimuthal numbers: A:B, M1,M2,... or m_max"),
    k: int = typer.Option(4, "--k", help=f"eigenvalues per m, 1..{MAX_K}"),
    elements: int | None = typer.Option(
        None, "--elements", help="Hermite elements of the mode mesh (default: enough for m_max)"),
    mode_shapes: bool = typer.Option(
        False, "--mode-shapes", help="add each mode sampled along the contour (vectors)"),
    samples: int = typer.Option(201, help="points per mode with --mode-shapes, 2..10001"),
    picture: Path | None = typer.Option(
        None, help="draw the eigenvalues of each m, negative ones marked (.png)"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
):
    """The second variation against every azimuthal number m: the lowest eigenvalues of
    each m, the rigid zero modes and the verdict."""
    values = parse_m(m)
    _check_mode_options(k, elements, samples)
    if picture is not None:
        check_output(picture, (".png",), "picture", "--picture")
    validated = _validate(req)
    with Steps("stability", 2 + (picture is not None)) as st:
        shape = _solved_shape(req, validated, max(values), elements, st)
        st.step("second variation")
        from vesfem.fem.spectrum import stability_spectrum

        spec = stability_spectrum(shape, m=values, k=k, n_elements=elements)
        out = spec.summary(mode_shapes=mode_shapes, samples=samples)
        out["k"] = k
        if picture is not None:
            st.step("picture")
            from vesfem.viz.spectra import plot_stability_spectrum

            out["picture"] = plot_stability_spectrum(out, prepare(picture))
    if as_json:
        typer.echo(dumps(out))
    else:
        _stability_table(out)


def _stability_table(out: dict) -> None:
    typer.echo(f"{out['model']} {out['branch']}  v = {out['v']:.6g}  c0 = {out['c0']:.6g}  "
               f"σ = {out['sigma']:.6g}  p = {out['pressure']:.6g}  (R_A = 1, κ = 1; "
               f"{out['elements']} elements)")
    typer.echo("   m  eigenvalues (* negative: unstable)")
    for item in out["modes"]:
        cells = [f"{x:.6g}" + ("*" if x <= 0 else "") for x in item["eigenvalues"]]
        typer.echo(f"{item['m']:>4}  " + "  ".join(cells))
    zero = ", ".join(f"m = {z['m']}: {z['eigenvalue']:.2e}" for z in out["zero_modes"])
    typer.echo(f"rigid motions: {zero or 'none among these m'}")
    if not out["resolved"]:
        typer.echo(f"warning: the rigid motions come out at up to {out['zero_mode_error']:.2g} "
                   "instead of 0: the mesh does not resolve this shape (give more --elements)")
    if out["marginal_modes"]:
        typer.echo("warning: eigenvalues within the discretisation error of 0: "
                   + ", ".join(f"m = {u['m']} (λ = {u['eigenvalue']:.3g})"
                               for u in out["marginal_modes"]))
    if out["stable"]:
        typer.echo("verdict: stable against every m checked")
    else:
        worst = ", ".join(f"m = {u['m']} (λ = {u['eigenvalue']:.6g})"
                          for u in out["unstable_modes"])
        typer.echo(f"verdict: unstable to {worst}")
    if "picture" in out:
        typer.echo(f"picture: {out['picture']}")


# --------------------------------------------------------------------------
# fluctuations
# --------------------------------------------------------------------------
FLUCTUATIONS_EPILOG = """Examples:

vesfem fluctuations --model sc --v 0.99 --c0 0 --branch prolate --kappa 20 --json

vesfem fluctuations --model sc --v 0.8 --branch prolate --kappa 20 --picture spectrum.png

vesfem fluctuations --v 0.95 --branch prolate --kappa 50 --m-max 12 --k 12 --q-max 10

Equipartition over the normal modes of every m = 0 ... --m-max (--k each): ⟨a²⟩ =
k_BT/(2κλ) per mode (κ in k_BT; m >= 1 counts twice, cos and sin), the sums over
every mode below a spectral cut-off with a Weyl estimate of the rest.  JSON keys (R_A = 1
units): modes (per m: m, eigenvalues, mean_square_amplitudes, multiplicity, in_sum),
cutoff, modes_summed, total_mean_square (∫⟨δn²⟩dA), truncation_estimate,
mean_square_normal_average, contour (s, r, z, mean_square_normal), section_spectrum
(q, mean_square: the section through the axis, milner_safran, q_cutoff: the
highest order the truncated sums resolve), quasi_spherical
(v >= 0.95), equatorial_spectrum (s, r, m, mean_square, milner_safran, modes_per_m; null
unless quasi-spherical), effective_tension (σ̄ of Milner–Safran), kappa, model, branch,
v, c0, sigma, pressure, energy, m_max, k, elements; --picture adds picture.  A shape
unstable to some mode has no fluctuation spectrum (exit 2).  The ΔA m = M/R_A is
--area-difference (or --delta-a).

""" + exit_status("fluctuations", "done", "not converged or the time budget "
                  f"(--max-seconds, default {BUDGET:g} s) ran out")


@guarded(max_seconds_default=BUDGET)
@shape_options
def fluctuations(
    req: SolveRequest,
    kappa: float = typer.Option(..., "--kappa", help="bending rigidity κ in units of k_BT, > 0"),
    m_max: int = typer.Option(24, "--m-max", help=f"azimuthal numbers 0..m_max (<= {MAX_M})"),
    k: int = typer.Option(24, "--k", help=f"modes per m, 1..{MAX_K}"),
    elements: int | None = typer.Option(
        None, "--elements", help="Hermite elements of the mode mesh (default: enough for m_max)"),
    samples: int = typer.Option(101, help="contour points of ⟨δn²⟩(s), 2..10001"),
    q_max: int = typer.Option(16, "--q-max", help="largest order of the section spectrum, "
                              "0..200"),
    picture: Path | None = typer.Option(None, help="draw the spectra (.png)"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
):
    """Thermal fluctuation spectra: mean-square mode amplitudes, ⟨δn²⟩ along the contour,
    the axis-section and equatorial spectra, Milner–Safran near the sphere."""
    if not (math.isfinite(kappa) and kappa > 0):
        raise ParameterError(f"--kappa (κ in k_BT) must be a finite number > 0, got {kappa}")
    if not 0 <= m_max <= MAX_M:
        raise ParameterError(f"--m-max must be an integer in 0..{MAX_M}, got {m_max}")
    _check_mode_options(k, elements, samples)
    if not 0 <= q_max <= 200:
        raise ParameterError(f"--q-max must be an integer in 0..200, got {q_max}")
    if picture is not None:
        check_output(picture, (".png",), "picture", "--picture")
    validated = _validate(req)
    with Steps("fluctuations", 2 + (picture is not None)) as st:
        shape = _solved_shape(req, validated, m_max, elements, st)
        st.step("second variation")
        from vesfem.fem.fluctuations import thermal_fluctuations

        out = thermal_fluctuations(shape, kappa, m=m_max, k=k,
                                   n_elements=elements).summary(samples, q_max)
        if picture is not None:
            st.step("picture")
            from vesfem.viz.spectra import plot_fluctuation_spectra

            out["picture"] = plot_fluctuation_spectra(out, prepare(picture))
    if as_json:
        typer.echo(dumps(out))
        return
    _fluctuation_table(out)


def _fluctuation_table(out: dict) -> None:
    keys = ("model", "branch", "v", "c0", "sigma", "effective_tension", "kappa", "cutoff",
            "modes_summed", "total_mean_square", "truncation_estimate",
            "mean_square_normal_average")
    emit({key: out[key] for key in keys}, False)
    typer.echo("   m  ⟨a²⟩ of the lowest modes (R_A²)")
    for item in out["modes"]:
        typer.echo(f"{item['m']:>4}  " + "  ".join(f"{x:.4g}" for x in
                                                   item["mean_square_amplitudes"][:6]))
    sec = out["section_spectrum"]
    theory = sec["milner_safran"] or [None] * len(sec["q"])
    typer.echo("   q  ⟨|h_q|²⟩ axis section" + ("   Milner–Safran" if sec["milner_safran"] else ""))
    for q, x, t in zip(sec["q"], sec["mean_square"], theory, strict=True):
        typer.echo(f"{q:>4}  {x:.6g}" + ("" if t is None else f"   {t:.6g}"))
    eq = out["equatorial_spectrum"]
    if eq is not None:
        typer.echo(f"   m  ⟨|h_m|²⟩ equator (s = {eq['s']:.6g}, r = {eq['r']:.6g})   "
                   "Milner–Safran")
        theory = eq["milner_safran"] or [None] * len(eq["m"])
        for m, x, t in zip(eq["m"], eq["mean_square"], theory, strict=True):
            typer.echo(f"{m:>4}  {x:.6g}" + ("" if t is None else f"   {t:.6g}"))
    if "picture" in out:
        typer.echo(f"picture: {out['picture']}")


def register(app: typer.Typer) -> None:
    """Add stability and fluctuations to ``app``."""
    app.command(epilog=epilog(STABILITY_EPILOG))(stability)
    app.command(epilog=epilog(FLUCTUATIONS_EPILOG))(fluctuations)
