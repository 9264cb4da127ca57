"""The shape options shared by ``solve``, ``render`` and ``export``, and their validation.

``--v``/``--c0`` are in R_A = 1 units, ``--volume``/``--excess-area`` in C0 = 1 units
(chapter 3); see docs/CONVENTIONS.md.
"""
from __future__ import annotations

import functools
import inspect
import math
from dataclasses import dataclass, field, fields
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, get_type_hints

import typer

from vesfem.cli.common import ModelName
from vesfem.core.defaults import BRANCHES, DEFAULT_TOL
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import Model
from vesfem.core.units import from_chapter3, to_chapter3

__all__ = ["SOLVE_OPTIONS", "SOLVE_NAMES", "SOLVE_BRANCHES", "SolveRequest", "solve_options",
           "BranchName", "ShapeBranchName", "check_c0"]

# "necked" is solved at fixed volume in C0 = 1 units
# (vesfem.phases.fixed_volume.necked.necked_shape)
SOLVE_BRANCHES = BRANCHES + ("necked",)
BranchName = Enum("BranchName", {b: b for b in SOLVE_BRANCHES}, type=str)
ShapeBranchName = Enum("ShapeBranchName", {b: b for b in BRANCHES}, type=str)
# the necked solves of vesfem.phases.fixed_volume.candidates run at this collocation tolerance
NECKED_TOL = 1e-6
# |c0| outside these bounds (but not 0) makes c0² or c0³ under- or overflow
C0_MIN, C0_MAX = 1e-100, 1e100

_KW = inspect.Parameter.KEYWORD_ONLY


def _option(default, help_: str, choices: type[Enum] | None = None):
    """A :class:`SolveRequest` field and its ``--option`` (``choices``: the Enum typer offers)."""
    return field(default=default, metadata={"help": help_, "choices": choices})


def check_c0(c0: float, name: str = "c0") -> float:
    """``c0`` unless it is nonzero and so small or large that c0² or c0³ under- or
    overflows (the C0 = 1 values σ/c0², p/c0³ could not be formed): ParameterError."""
    if math.isfinite(c0) and c0 != 0.0 and not C0_MIN <= abs(c0) <= C0_MAX:
        raise ParameterError(f"{name} must be 0 or have {C0_MIN:g} <= |c0| <= {C0_MAX:g} "
                             f"(the C0 = 1 values divide by c0³), got {c0:g}")
    return c0


@dataclass(frozen=True)
class SolveRequest:
    """The shared shape options of a command, before validation: each field is one
    option (:data:`SOLVE_OPTIONS`), in this order."""

    model: Any = _option("sc", "sc (spontaneous curvature), da (ΔA, bilayer couple), ade",
                         ModelName)
    branch: Any = _option("prolate", "shape branch; necked: the budded N shape of section 3.4 "
                          "at --volume/--excess-area (SC), the pear with the narrowest neck "
                          "(ΔA, ADE)", BranchName)
    v: float | None = _option(None, "reduced volume v, 0 < v <= 1 (R_A = 1 units)")
    c0: float | None = _option(None, "reduced spontaneous curvature c0 = C0 R_A (default 0)")
    volume: float | None = _option(None, "volume V > 0 in C0 = 1 units (chapter 3); with "
                                   "--excess-area")
    excess_area: float | None = _option(None, "excess area Δ >= 0, A = 4πR_V²(1 + Δ) "
                                        "(chapter 3); with --volume")
    m: float | None = _option(None, "ΔA: reduced area difference m = M/R_A")
    delta_a: float | None = _option(None, "ΔA: Δa = m/4π (1 for a sphere)")
    m0: float | None = _option(None, "ADE: relaxed area difference m0")
    alpha: float | None = _option(None, "ADE: α = κ̄/κ > 0")
    tol: float = _option(DEFAULT_TOL, "collocation tolerance (solve_bvp tol), in (0, 1e-2)")
    neck_guess: float | None = _option(None, "necked branch: a neck radius (C0 = 1 units) that "
                                       "picks the shape where two exist (wide pear-like neck "
                                       "or narrow bud); default the lower energy")
    seed: Path | None = _option(None, "a contour file (vesfem export --contour) that seeds the "
                                "solve; v and c0 default to the file's")

    @property
    def model_name(self) -> str:
        return getattr(self.model, "value", self.model)

    @property
    def branch_name(self) -> str:
        return getattr(self.branch, "value", self.branch)

    def seed_contour(self):
        """The (contour, scalars) of ``--seed``, or None; ParameterError when unreadable."""
        if self.seed is None:
            return None
        from vesfem.io.files import read_contour

        try:   # what meshio prints on a failure is in the message (vesfem.io.files)
            return read_contour(self.seed)
        except (OSError, ValueError) as e:
            raise ParameterError(f"seed: {e}") from None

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
        if self.branch_name == "necked" and name != "sc" and self.volume is not None:
            raise ParameterError("the ΔA and ADE necked shapes are given by --v (R_A = 1 "
                                 "units); --volume/--excess-area belong to --model sc")
        if self.neck_guess is not None and name != "sc":
            raise ParameterError("--neck-guess belongs to the SC necked branch (--model sc)")
        if (self.volume is None) != (self.excess_area is None):
            raise ParameterError("--volume and --excess-area go together "
                                 "(C0 = 1 units of chapter 3)")
        if self.volume is not None:
            if v is not None or c0 is not None:
                raise ParameterError("give either --v/--c0 (R_A = 1 units) or "
                                     "--volume/--excess-area, not both")
            v, c0 = from_chapter3(self.volume, self.excess_area)
        if seed is not None and self.volume is None:
            _, scalars = seed
            if v is None and "v" in scalars:
                v = min(float(scalars["v"]), 1.0)
            if c0 is None and "c0" in scalars and name != "da":
                c0 = float(scalars["c0"])
        if v is None:
            raise ParameterError("--v (reduced volume, 0 < v <= 1) or --volume/--excess-area "
                                 "is required")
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
        if name == "da" and m is not None and v == 1.0 and math.isfinite(m) and \
                abs(m - 4 * math.pi) > 1e-9 * 4 * math.pi:
            raise ParameterError("at v = 1 the ΔA shape is the sphere, whose Δa is 1 "
                                 f"(m = 4π): got Δa = {m / (4 * math.pi):.6g}")
        if not (math.isfinite(self.tol) and 0 < self.tol < 1e-2):
            raise ParameterError(f"tol must lie in (0, 1e-2), got {self.tol}")
        c0 = check_c0(0.0 if c0 is None else c0,
                      "c0 from --volume/--excess-area" if self.volume is not None else "c0")
        return Model(name, v=v, c0=c0, m=m, m0=self.m0, alpha=self.alpha)

    def validate(self) -> tuple[Model, tuple | None]:
        """The Model and the ``--seed`` (contour, scalars) or None; ParameterError names
        the culprit.  Commands call it to reject bad input before slow work."""
        seed = self.seed_contour()
        return self.build_model(seed), seed

    def solve(self, validated: tuple[Model, tuple | None] | None = None):
        """Validate (unless given what :meth:`validate` returned), solve and check;
        returns a Shape that passed :func:`vesfem.cli.checks.shape_problems` at the
        requested state (the lowest-energy one of :meth:`solve_all`).

        ParameterError for bad input, ConvergenceError (BudgetExceeded included) when no
        checked shape is found; any other exception is a bug and is not translated.
        """
        return self.solve_all(validated)[0]

    def solve_all(self, validated: tuple[Model, tuple | None] | None = None) -> list:
        """Every checked shape of the branch at the state, lowest energy first: for
        ``pear`` (without --seed) every pear on the ΔA pear branch of the vesiculation
        limit (:func:`vesfem.solver.area_difference.pears`; for SC, where that branch
        has none, the pear that continuation reaches), else the one shape."""
        from vesfem.solver.branches import solve_shape
        from vesfem.solver.checks import checked

        model, seed = self.validate() if validated is None else validated
        if seed is not None:
            shapes = [_solve_from_seed(model, self.branch_name, seed, self.tol)]
        elif self.branch_name == "necked":
            shapes = [self._necked(model) if model.name == "sc" else
                      _narrowest_neck(model, self.tol)]
        elif self.branch_name == "pear":
            shapes = _pears(model, self.tol)
        else:
            shapes = [solve_shape(model, self.branch_name, tol=self.tol)]
        return [checked(shape, self.check_tol, model) for shape in shapes]

    @property
    def check_tol(self) -> float:
        """The tolerance the solve ran at (the necked solve has its own)."""
        necked = self.branch_name == "necked" and self.model_name == "sc"
        return max(self.tol, NECKED_TOL) if necked else self.tol

    def summary(self, shape) -> dict:
        """``shape.summary()`` with ``converged`` set by the checks (a shape that fails
        them raises ConvergenceError instead)."""
        from vesfem.solver.checks import checked_summary

        return checked_summary(shape, self.check_tol)

    def _necked(self, model: Model):
        """The N shape at the user's (V, Δ), C0 = 1 units (from --v/--c0 when given so)."""
        from vesfem.phases.fixed_volume.necked import necked_shape

        if self.volume is not None:
            volume, delta = self.volume, self.excess_area
        else:
            if model.v >= 1.0:
                raise ParameterError("the necked branch needs excess area Δ > 0 (v < 1)")
            volume, delta = to_chapter3(model.v, model.c0)
        if not delta > 0.0:
            raise ParameterError("the necked branch needs excess area Δ > 0 (v < 1)")
        return necked_shape(volume, delta, neck_guess=self.neck_guess)


def _pears(model: Model, tol: float) -> list:
    from vesfem.solver.area_difference import pears
    from vesfem.solver.branches import solve_shape

    try:
        return pears(model, tol=tol)
    except ConvergenceError as e:
        if model.name != "sc":
            raise
        try:
            return [solve_shape(model, "pear", tol=tol)]
        except ConvergenceError as again:
            raise ConvergenceError(f"{e}; by continuation: {again}") from None


def _narrowest_neck(model: Model, tol: float):
    """ΔA and ADE necked shape: of the pears at the state on the ΔA pear branch of the
    vesiculation limit, the one with the narrowest neck (the budded one where there
    are several, as in the wing of D^pear)."""
    from vesfem.solver.area_difference import pears

    found = pears(model, tol=tol)
    necked = [p for p in found if p.neck_radius is not None]
    if not necked:
        raise ConvergenceError(f"no necked shape at this state: the {len(found)} pear(s) "
                               "on the branch of the vesiculation limit have no neck")
    return min(necked, key=lambda p: p.neck_radius)


def _seed_is_symmetric(c) -> bool:
    import numpy as np

    s, psi = np.asarray(c.s, float), np.asarray(c.psi, float)
    mirrored = np.interp(s, s[-1] - s[::-1], np.pi - psi[::-1])
    return bool(np.max(np.abs(psi - mirrored)) < 1e-6)


def _solve_from_seed(model: Model, branch: str, seed, tol: float):
    """Solve from a (contour, scalars) pair read by :func:`vesfem.io.files.read_contour`.

    The contour is rescaled to A = 4π and becomes a :class:`vesfem.core.state.Guess`
    (half a contour for up/down-symmetric branches whose seed is symmetric).
    """
    import numpy as np

    from vesfem.core.contour import unit_area
    from vesfem.solver.collocation import solve
    from vesfem.solver.guesses import guess_from_contour
    from vesfem.solver.sc_shapes import SYMMETRIC

    if branch == "sphere":
        raise ParameterError("seed: the sphere branch needs no seed (it is solved exactly)")
    contour, _ = seed
    try:   # a contour that makes no guess is the seed file's fault: bad input
        r = np.array(contour.r, float)
        r[0] = r[-1] = 0.0   # poles exactly on the axis (C_p = sin ψ / r is used off the poles)
        c = unit_area(contour.with_radius(r))
        symmetric = SYMMETRIC.get(branch, False) and _seed_is_symmetric(c)
        n = int(np.clip(len(c.s) // (2 if symmetric else 1), 60, 400))
        guess = guess_from_contour(c, symmetric=symmetric, q=model.q_fixed, n=n)
    except ValueError as e:
        raise ParameterError(f"seed: no initial guess from its contour: {e}") from None
    return solve(model, guess, branch=branch, tol=tol)


def _parameters() -> list[inspect.Parameter]:
    """The typer parameters of the SolveRequest fields, keyword-only, in field order."""
    types = get_type_hints(SolveRequest)
    params = []
    for f in fields(SolveRequest):
        choices = f.metadata["choices"]
        params.append(inspect.Parameter(
            f.name, _KW, default=choices(f.default) if choices else f.default,
            annotation=Annotated[choices or types[f.name],
                                 typer.Option(help=f.metadata["help"])]))
    return params


SOLVE_OPTIONS = _parameters()
SOLVE_NAMES = tuple(p.name for p in SOLVE_OPTIONS)


def solve_options(func):
    """Decorator: prepend the shared shape options and hand the command a ``req``."""
    sig = inspect.signature(func, eval_str=True)
    own = [p.replace(kind=_KW) for name, p in sig.parameters.items() if name != "req"]

    @functools.wraps(func)
    def wrapper(**kwargs):
        shared = {name: kwargs.pop(name) for name in SOLVE_NAMES}
        return func(req=SolveRequest(**shared), **kwargs)

    wrapper.__signature__ = sig.replace(parameters=[*SOLVE_OPTIONS, *own])
    wrapper.__annotations__ = {}
    del wrapper.__wrapped__
    return wrapper
