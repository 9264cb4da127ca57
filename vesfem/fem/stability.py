"""Local stability of computed branches and the loss of stability of symmetric branches.

Every point of a branch (a list of :class:`~vesfem.core.shape.Shape`) is classified
from the constrained second variation of the independent FEM discretisation
(:func:`vesfem.fem.second_variation.second_variation`, axisymmetric perturbations at
fixed A, V and, for ΔA, M): **stable** when every eigenvalue is positive, a **saddle**
otherwise (its index is the number of negative eigenvalues).  The thesis did not
analyse stability in general (section 3.2.2, footnote 7); C^pear (ch. 4) is the
line where the up/down-symmetric shapes become unstable to a mode that breaks
the mirror symmetry.

Two independent ways to locate that loss of stability (issue 5):

* :func:`locate_instability`: the zero of the lowest antisymmetric (parity −1)
  eigenvalue along the symmetric branch, bracketed on the branch and refined by
  Brent's method with collocation solves at intermediate parameter values;
* :func:`locate_bifurcation_by_continuation`: the asymmetric (pear) branch is
  followed toward the symmetric one and the point where its asymmetry
  (:func:`centroid_offset`, odd under the mirror, linear in the antisymmetric mode
  amplitude) vanishes is extrapolated with the pitchfork scaling: along the
  bifurcating branch the parameter is an even function of the mode amplitude,
  c(a) = c* + k a² + O(a⁴), so c is fitted as a polynomial in a² and the fit is
  evaluated at a² = 0.

Units: R_A = 1 (``docs/CONVENTIONS.md``); eigenvalues are normalised by ∫δn² dA / R_A⁴,
so a sphere gives C_l^(2) of (3.37).
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.integrate import simpson
from scipy.optimize import brentq

from vesfem.core.budget import BudgetExceeded
from vesfem.core.contour import contour_from_curve, reduced_volume, unit_area
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.state import Guess
from vesfem.fem.mesh import shape_points
from vesfem.fem.newton import fem_solve_shape
from vesfem.fem.second_variation import (
    fem_asymmetry,
    mode_parities,
    second_variation,
    shape_second_variation,
)
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow
from vesfem.solver.guesses import guess_from_contour

#: Largest max|ψ(t) + ψ(1 − t) − π| of an FEM solution still treated as symmetric.
SYMMETRY_TOL = 1e-5

__all__ = [
    "PointStability", "Instability", "Bifurcation", "analyse_point",
    "classify_branch", "lowest_eigenvalue", "locate_instability", "centroid_offset",
    "locate_bifurcation_by_continuation", "symmetric_branch", "pear_instability",
    "stomatocyte_instability", "pear_seed",
]


# ---------------------------------------------------------------------------
# one point
# ---------------------------------------------------------------------------
@dataclass
class PointStability:
    """Stability of one stationary shape (``value``: the branch parameter).

    ``elements`` is the number of P2 elements of the FEM solve and ``constraints``
    those the second variation kept (:class:`~vesfem.fem.second_variation.SecondVariation`).
    """

    value: float
    eigenvalues: np.ndarray
    parities: list
    stable: bool
    index: int
    lowest_antisymmetric: float | None
    lowest_symmetric: float | None
    shape: Shape = field(repr=False)
    elements: int = 0
    constraints: tuple = ()

    @property
    def label(self) -> str:
        """``"stable"`` or ``"saddle"``."""
        return "stable" if self.stable else "saddle"


def _value(shape: Shape, parameter: str) -> float:
    return float(getattr(shape, parameter))      # c0, v, m (= M, R_A = 1), m0, alpha


def analyse_point(shape: Shape, parameter: str = "c0", n_modes: int = 4,
                  n_elements: int | None = None, points=None,
                  tol: float = 0.0) -> PointStability:
    """Lowest ``n_modes`` constrained eigenvalues of ``shape`` and its label.

    ``stable`` when the lowest eigenvalue exceeds ``tol``; ``index`` counts the
    negative eigenvalues among those computed.  Parities (±1) are given for
    up/down-symmetric shapes only (``None`` otherwise).
    """
    res, sv = shape_second_variation(shape, n_modes=n_modes, n_elements=n_elements,
                                     points=points)
    lam = np.asarray(sv.eigenvalues, float)
    par = mode_parities(sv)
    anti = [l for l, p in zip(lam, par, strict=True) if p == -1]
    sym = [l for l, p in zip(lam, par, strict=True) if p == 1]
    return PointStability(value=_value(shape, parameter), eigenvalues=lam, parities=par,
                          stable=bool(lam[0] > tol), index=int(np.sum(lam < 0.0)),
                          lowest_antisymmetric=float(anti[0]) if anti else None,
                          lowest_symmetric=float(sym[0]) if sym else None, shape=shape,
                          elements=int(res.n_elements), constraints=tuple(sv.constraints))


def classify_branch(shapes: Sequence[Shape], parameter: str = "c0", n_modes: int = 4,
                    n_elements: int | None = None,
                    tol: float = 0.0) -> list[PointStability]:
    """Classify every point of a computed branch as stable or saddle."""
    return [analyse_point(s, parameter, n_modes=n_modes, n_elements=n_elements, tol=tol)
            for s in shapes]


def lowest_eigenvalue(shape: Shape, parity: int | None = -1,
                      n_elements: int | None = None, points=None,
                      max_modes: int = 16) -> float:
    """Lowest constrained eigenvalue of the given parity (None: of any parity).

    Parities need an up/down-symmetric ``shape`` (a symmetric collocation solve).
    The number of computed modes is doubled until one of that parity appears.
    """
    if parity is not None and not shape.symmetric:
        raise ValueError("mode parities need an up/down-symmetric shape")
    res = fem_solve_shape(shape, n_elements, points=points)     # one solve for every k
    k = 4
    while True:
        sv = second_variation(res, n_modes=k)
        if parity is None:
            return float(sv.eigenvalues[0])
        # right at the crossing the antisymmetric direction is nearly singular and
        # round-off makes the FEM solution slightly asymmetric: accept that
        if not sv.base_symmetric and fem_asymmetry(res) > SYMMETRY_TOL:
            raise ValueError("the FEM solution of the shape is not up/down symmetric "
                             f"(asymmetry {fem_asymmetry(res):.1e})")
        par = mode_parities(sv, tol=1e-3, assume_symmetric=True)
        hits = [l for l, p in zip(sv.eigenvalues, par, strict=True) if p == parity]
        if hits:
            return float(hits[0])
        if k >= max_modes:
            raise ValueError(f"no mode of parity {parity} among the lowest {k}")
        k = min(2 * k, max_modes)


# ---------------------------------------------------------------------------
# zero crossing of an eigenvalue along a symmetric branch
# ---------------------------------------------------------------------------
@dataclass
class Instability:
    """Where the symmetric branch loses stability (eigenvalue of ``parity`` = 0)."""

    parameter: str
    value: float
    bracket: tuple[float, float]
    eigenvalue_bracket: tuple[float, float]
    slope: float                     # dλ/d(parameter) at the crossing (secant of the bracket)
    evaluations: int
    branch: list[PointStability]
    shape: Shape = field(repr=False)


def _solve_at(shape: Shape, model: Model, parameter: str, value: float,
              solve_kwargs: dict | None) -> Shape:
    start_model = replace(model, **{parameter: _value(shape, parameter)})
    return list(follow(shape, start_model, parameter, [value], on_failure="raise",
                       solve_kwargs=solve_kwargs))[-1]


def _parity_eigenvalue(parity: int, n_elements: int | None):
    """The lowest eigenvalue of ``parity`` of a classified point."""
    def lowest(st: PointStability) -> float:
        l = st.lowest_antisymmetric if parity == -1 else st.lowest_symmetric
        return lowest_eigenvalue(st.shape, parity, n_elements=n_elements) if l is None else l
    return lowest


def _classified(shapes, parameter: str, n_elements, lowest, first_change: bool):
    """:func:`analyse_point` (6 modes) of the ``shapes`` in order and ``lowest`` of each:
    all of them, or with ``first_change`` up to the first where ``lowest`` changes sign."""
    out, lam = [], []
    for shape in shapes:
        out.append(analyse_point(shape, parameter, n_modes=6, n_elements=n_elements))
        lam.append(lowest(out[-1]))
        if first_change and len(lam) > 1 and np.sign(lam[-1]) != np.sign(lam[-2]):
            break
    return out, lam


def locate_instability(shapes: Sequence[Shape], parameter: str = "c0", *,
                       model: Model | None = None, parity: int = -1,
                       xtol: float = 1e-7, n_elements: int | None = None,
                       classified: Sequence[PointStability] | None = None,
                       solve_kwargs: dict | None = None,
                       first_change: bool = False) -> Instability:
    """Zero crossing of the lowest eigenvalue of ``parity`` along a symmetric branch.

    The eigenvalue is evaluated on the points of ``shapes`` (ordered along
    ``parameter``), the first sign change brackets the crossing, and Brent's
    method refines it to ``xtol``: each evaluation solves the branch shape at
    the intermediate parameter value by continuation (:func:`follow`) from the
    nearest bracketing shape and computes the eigenvalue on one fixed mesh
    (graded on the first bracketing shape), so λ(parameter) is a smooth function.
    Every point is classified (``branch`` of the result), or with ``first_change``
    only those up to the first sign change (the same bracket and root, for less work).
    Raises ValueError when the eigenvalue does not change sign on the branch.
    """
    shapes = list(shapes)
    if len(shapes) < 2:
        raise ValueError("need at least two branch points")
    if model is None:
        model = shapes[0].model
    lowest = _parity_eigenvalue(parity, n_elements)
    if classified is None:
        classified, lam = _classified(shapes, parameter, n_elements, lowest, first_change)
    else:
        lam = [lowest(st) for st in classified]
    vals = [st.value for st in classified]
    k = next((i for i in range(len(lam) - 1) if np.sign(lam[i]) != np.sign(lam[i + 1])), None)
    if k is None:
        raise ValueError(f"the parity {parity:+d} eigenvalue does not change sign on the "
                         f"branch ({parameter} from {vals[0]:g} to {vals[-1]:g})")
    a, b = vals[k], vals[k + 1]
    points = shape_points(shapes[k], n_elements)
    cache: dict[float, tuple[float, Shape]] = {}
    ends = {a: shapes[k], b: shapes[k + 1]}

    def f(x: float) -> float:
        if x in cache:
            return cache[x][0]
        if x in ends:
            sh = ends[x]
        else:
            # nearest already-solved shape as the continuation start
            known = [(abs(x - y), s) for y, (_, s) in cache.items()] + \
                    [(abs(x - y), s) for y, s in ends.items()]
            sh = _solve_at(min(known, key=lambda t: t[0])[1], model, parameter, x, solve_kwargs)
        val = lowest_eigenvalue(sh, parity, points=points)
        cache[x] = (val, sh)
        return val

    fa, fb = f(a), f(b)
    root = brentq(f, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps)
    sh = cache[root][1] if root in cache else _solve_at(shapes[k], model, parameter, root,
                                                        solve_kwargs)
    return Instability(parameter=parameter, value=float(root), bracket=(a, b),
                       eigenvalue_bracket=(fa, fb), slope=float((fb - fa) / (b - a)),
                       evaluations=len(cache), branch=list(classified), shape=sh)


# ---------------------------------------------------------------------------
# the bifurcating branch
# ---------------------------------------------------------------------------
def centroid_offset(shape: Shape) -> float:
    """Axial offset z_A − z_V of the area centroid from the volume centroid (R_A units).

    Zero on up/down-symmetric shapes (both centroids lie in the mirror plane),
    odd under the mirror z → −z, and linear in the amplitude of an
    antisymmetric perturbation of a symmetric shape, so along a pitchfork
    branch it vanishes as the square root of the distance to the bifurcation.
    Integrals by Simpson's rule on the shape's own nodes.
    """
    s, r, z, psi = shape.s, shape.r, shape.z, shape.psi
    da = r
    dv = r * r * np.sin(psi)
    za = simpson(z * da, x=s) / simpson(da, x=s)
    zv = simpson(z * dv, x=s) / simpson(dv, x=s)
    return float(za - zv)


@dataclass
class Bifurcation:
    """Pitchfork point extrapolated from the asymmetric branch."""

    parameter: str
    value: float
    values: np.ndarray             # parameter values of the computed asymmetric shapes
    asymmetries: np.ndarray        # centroid_offset() of each
    fit: np.ndarray                # c(a²) polynomial coefficients, highest power first
    fit_points: int
    spread: float                  # |c* − c*'|, c*' from a fit one degree higher (or lower)
    shapes: list = field(repr=False)


def _extrapolate(values, asym, n_fit, degree):
    x = np.asarray(asym[-n_fit:]) ** 2
    y = np.asarray(values[-n_fit:])
    coef = np.polyfit(x, y, degree)
    return coef, float(np.polyval(coef, 0.0))


def _coarse_warm(shape: Shape, n: int) -> Shape:
    """The shape with its warm-start mesh thinned to about ``n`` nodes.

    solve_bvp only ever adds nodes; near a pitchfork the bifurcating branch is
    nearly singular and each continuation step refines the mesh further, so the
    warm start is thinned (every k-th node, keeping the relative node density)."""
    g = shape.state.warm
    if len(g.x) <= n:
        return shape
    idx = np.unique(np.round(np.linspace(0, len(g.x) - 1, n)).astype(int))
    thin = Guess(g.x[idx], g.y[:, idx], g.lengths, g.sigma_hat, g.p, g.q)
    return replace(shape, state=replace(shape.state, warm=thin))


def locate_bifurcation_by_continuation(start: Shape, parameter: str = "c0", *,
                                       model: Model | None = None,
                                       direction: float = 1.0, step: float = 0.05,
                                       approach: float = 0.5, min_step: float = 1e-5,
                                       target_ratio: float = 0.25, max_points: int = 40,
                                       n_fit: int = 6, degree: int = 3, warm_nodes: int = 400,
                                       solve_kwargs: dict | None = None) -> Bifurcation:
    """Follow an asymmetric branch from ``start`` toward the symmetric one.

    Natural-parameter continuation in ``parameter`` (in ``direction``): first
    with fixed ``step`` until the squared asymmetry a² starts to fall, then
    by steps toward the point where the secant of a²(parameter) through the
    last two shapes vanishes (pitchfork: a² ∝ |c − c*|), covering a fraction
    ``approach`` of the remaining distance each time.  A step that fails or
    lands on the symmetric branch (|a| drops by more than the square-root
    scaling allows) is halved.  The march stops when a has fallen to
    ``target_ratio`` of its largest value, or the step is below ``min_step``.
    The bifurcation is the intercept at a² = 0 of a degree-``degree``
    polynomial c(a²) fitted to the last ``n_fit`` shapes.
    """
    if model is None:
        model = start.model
    if start.symmetric:
        raise ValueError("start from an asymmetric shape (a full-contour solve)")
    shapes = [start]
    vals = [_value(start, parameter)]
    asym = [centroid_offset(start)]
    if abs(asym[0]) < 1e-8:
        raise ValueError("the start shape is up/down symmetric (asymmetry ≈ 0)")
    sgn = float(np.sign(direction))
    h = abs(step)
    peak = abs(asym[0])

    def attempt(target):
        cur_model = replace(model, **{parameter: vals[-1]})
        try:
            got = list(follow(_coarse_warm(shapes[-1], warm_nodes), cur_model, parameter,
                              [target], on_failure="raise",
                              min_step=min_step, solve_kwargs=solve_kwargs))
        except BudgetExceeded:
            raise
        except ConvergenceError:
            return None
        return got[-1] if got else None

    while len(shapes) < max_points:
        a2 = np.square(asym)
        falling = len(shapes) >= 2 and a2[-1] < a2[-2]
        if falling:
            slope = (a2[-1] - a2[-2]) / (vals[-1] - vals[-2])
            c_star = vals[-1] - a2[-1] / slope
            dist = c_star - vals[-1]
            if dist * sgn <= 0:
                break
            dx = min(abs(dist) * approach, h)
        else:
            dx = h
        if dx < min_step:
            break
        target = vals[-1] + sgn * dx
        new = attempt(target)
        ok = new is not None
        if ok:
            an = centroid_offset(new)
            # square-root scaling: over a fraction f of the remaining distance
            # |a| falls by √(1 − f); a far larger drop means the solve fell onto
            # the symmetric branch (or another one)
            if falling and abs(an) < 0.3 * abs(asym[-1]) * np.sqrt(max(1.0 - approach, 0.0)):
                ok = False
            if np.sign(an) != np.sign(asym[-1]):
                ok = False
        if not ok:
            h = dx / 2.0
            if h < min_step:
                break
            continue
        shapes.append(new)
        vals.append(_value(new, parameter))
        asym.append(an)
        peak = max(peak, abs(an))
        if falling:
            h = max(h, dx)
        if abs(an) < target_ratio * peak:
            break
    n = min(n_fit, len(shapes))
    if n < degree + 2:
        raise ConvergenceError(
            f"only {len(shapes)} asymmetric shapes toward the bifurcation; cannot extrapolate")
    coef, c_star = _extrapolate(vals, asym, n, degree)
    # error estimate: the same fit one degree higher (or lower, with few points)
    other = degree + 1 if n >= degree + 3 else degree - 1
    _, c_other = _extrapolate(vals, asym, n, other)
    return Bifurcation(parameter=parameter, value=c_star, values=np.asarray(vals),
                       asymmetries=np.asarray(asym), fit=coef, fit_points=n,
                       spread=abs(c_star - c_other), shapes=shapes)


# ---------------------------------------------------------------------------
# the SC prolate → pear (C^pear) and oblate → stomatocyte (C^sto) instabilities at fixed v
# ---------------------------------------------------------------------------
def symmetric_branch(v: float, c0_values: Iterable[float], branch: str = "prolate",
                     solve_kwargs: dict | None = None, on_failure: str = "raise"
                     ) -> list[Shape]:
    """The up/down-symmetric SC ``branch`` (prolate or oblate) at reduced volume ``v``
    on the given c0 grid (with ``on_failure="stop"``: up to where it could be followed)."""
    c0_values = [float(c) for c in c0_values]
    model = Model("sc", v=v, c0=c0_values[0])
    first = solve_shape(model, branch, **(solve_kwargs or {}))
    return [first] + list(follow(first, model, "c0", c0_values[1:], on_failure=on_failure,
                                 solve_kwargs=solve_kwargs))


def _antisymmetric_onset(v: float, c0_values, branch: str, on_failure: str,
                         n_elements: int | None, xtol: float,
                         first_change: bool) -> Instability:
    shapes = symmetric_branch(v, c0_values, branch, on_failure=on_failure)
    return locate_instability(shapes, "c0", model=Model("sc", v=v, c0=shapes[0].c0),
                              parity=-1, xtol=xtol, n_elements=n_elements,
                              first_change=first_change)


def pear_instability(v: float, c0_values: Iterable[float], *,
                     n_elements: int | None = None, xtol: float = 1e-7
                     ) -> Instability:
    """C^pear of the SC model at fixed ``v``: the c0 where the prolate branch
    (computed on ``c0_values``) loses stability to an up/down-antisymmetric mode (its
    points classified up to that sign change only: ``branch`` of the result)."""
    return _antisymmetric_onset(v, c0_values, "prolate", "raise", n_elements, xtol, True)


def stomatocyte_instability(v: float, c0_values: Iterable[float] = np.arange(0.0, -20.01, -0.5),
                            *, n_elements: int | None = None, xtol: float = 1e-7,
                            whole_branch: bool = True) -> Instability:
    """C^sto at fixed ``v``: the c0 < 0 where the oblate branch (followed on the
    decreasing ``c0_values`` as far as it goes) loses stability to an
    up/down-antisymmetric mode, the stomatocyte (Fig. 4.1); its m/4π is Δa on C^sto of
    the ΔA model (an SC shape at c0 is the ΔA shape at its own m with c̄0 = c0).
    ``branch`` of the result: every point of the oblates classified, or without
    ``whole_branch`` those up to the sign change (the same C^sto, for less work)."""
    return _antisymmetric_onset(v, c0_values, "oblate", "stop", n_elements, xtol,
                                not whole_branch)


def pear_seed(v: float, c0: float, l3_ratio: float = 0.6, **solve_kwargs) -> Shape:
    """An up/down-asymmetric SC shape at (v, c0) solved from a weakly deformed sphere.

    The guess is R(θ) ∝ 1 + a P_2(cos θ) + ``l3_ratio`` · a P_3(cos θ) (the l = 2
    and l = 3 harmonics of (3.35)) with a set by the reduced volume, solved on the
    full contour (two segments, junction at half the arclength).  Just below
    C^pear of the prolate branch (where the pear branch of saddles exists) this
    converges to a pear; elsewhere it may return the symmetric shape, which
    :func:`centroid_offset` detects.  (This is the pear guess :mod:`vesfem.solver.branches`
    used before it moved to budded guesses; it is kept here so the search for
    C^pear does not depend on which pear a branch route reaches.)
    """
    th = np.linspace(0.0, np.pi, 802)
    x = np.cos(th)
    p2, p3 = 0.5 * (3 * x**2 - 1), 0.5 * (5 * x**3 - 3 * x)

    def contour(a):
        rad = 1 + a * p2 + l3_ratio * a * p3
        return contour_from_curve(rad * np.sin(th), rad * np.cos(th), 401)

    a = brentq(lambda a: reduced_volume(contour(a)) - v, 1e-4, 0.9)
    guess = guess_from_contour(unit_area(contour(a)), symmetric=False, q=-2.0 * c0, n=60)
    return solve(Model("sc", v=v, c0=c0), guess, branch="pear", **solve_kwargs)
