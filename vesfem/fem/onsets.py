"""Onsets of non-axisymmetric instability: where an axisymmetric branch stops being a
minimum against perturbations δn = u(s) cos(mφ), m ≥ 1.

Every branch of the thesis's diagrams (chapters 3 and 4) is computed, and labelled
stable or not, among axisymmetric shapes (m = 0, :mod:`vesfem.fem.stability`).  For
m ≥ 1 the first variations of A, V and M vanish, so the second variation of a shape
(:mod:`vesfem.fem.azimuthal`) depends only on its contour and its multipliers
(σ̂, p, q): one ΔA shape has the same m ≥ 1 spectrum as the SC shape at c0 = c̄0 (4.3)
and as the ADE shape at any α with m0 of (4.13).  So one scan of a ΔA branch serves
Fig. 4.1, the SC sections and Fig. 4.2.

* :class:`Verdict` — the lowest non-rigid eigenvalue of every m = 1 … m_max of one
  shape (:func:`verdict`, :func:`verdicts`; one :class:`~vesfem.fem.azimuthal.ModeMesh`
  per shape), or of a sphere in closed form (:func:`sphere_verdict`, C_l^(2) of (3.37):
  for a sphere every m ≤ l shares C_l), or of a multiplet (:func:`combined`).
* :func:`scan_branch` — the verdicts along a list of solved shapes of one branch and,
  for every m, each sign change of its lowest eigenvalue bracketed between neighbours
  and refined by Brent's method on solves at intermediate points
  (:class:`Onset`).  The intermediate shapes are solved on the chord between the two
  bracketing shapes by the bordered (pseudo-arclength) corrector of
  :mod:`vesfem.solver.bordered`, so a bracket next to a fold is solved too; a branch
  that is no model parameter (Δ at fixed V) passes its own ``solve_at``.

Eigenvalues λ are normalised by ∫ δn² dA / R_A⁴ (a sphere: C_l^(2) of (3.37)), R_A = 1
units of the shape, κ = 1.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import brentq

from vesfem.core.budget import BudgetExceeded
from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.errors import ConvergenceError
from vesfem.core.shape import Shape
from vesfem.core.state import NSTATE, combine
from vesfem.fem.azimuthal import ModeMesh, azimuthal_modes, default_mode_elements
from vesfem.theory.perturbation import quadratic_coefficient

__all__ = ["M_MAX", "Verdict", "Onset", "BranchScan", "verdict", "verdicts",
           "sphere_verdict", "combined", "verdict_fields", "scan_branch", "chord_solver",
           "natural_solver", "lowest_of_m", "shift_hint", "first_losses"]

#: Azimuthal numbers 1 … M_MAX are checked (as ``vesfem stability`` does by default).
M_MAX = 6
#: Degrees l of a sphere searched for the lowest C_l^(2) of each m.
SPHERE_L_MAX = 60


# ---------------------------------------------------------------------------
# the verdict of one shape
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Verdict:
    """The lowest non-rigid eigenvalue of each azimuthal number m = 1 … m_max.

    ``lowest[i]`` = (m, λ_min(m)); ``stable_all_m`` is True only if every one is
    positive (rigid motions excluded): the shape is then a minimum against every
    non-axisymmetric perturbation up to m_max (its m = 0 verdict is the diagram's own).
    ``note`` says where the numbers came from (``"fem"``, ``"sphere"``, ``"multiplet"``).
    """

    lowest: tuple[tuple[int, float], ...]
    note: str = "fem"

    @property
    def stable_all_m(self) -> bool | None:
        """None when the eigenproblem of some m did not converge (λ = nan) and every
        other m is stable: no verdict then."""
        if any(x <= 0.0 for _, x in self.lowest):
            return False
        return None if any(math.isnan(x) for _, x in self.lowest) else True

    @property
    def m(self) -> int:
        return min(self._known, key=lambda item: item[1])[0]

    @property
    def eigenvalue(self) -> float:
        return min(x for _, x in self._known)

    @property
    def _known(self) -> tuple[tuple[int, float], ...]:
        known = tuple(item for item in self.lowest if not math.isnan(item[1]))
        return known or self.lowest[:1]

    @property
    def m_max(self) -> int:
        return max(m for m, _ in self.lowest)

    def of(self, m: int) -> float:
        return dict(self.lowest)[m]

    def summary(self) -> dict:
        """``{"stable_all_m", "lowest_nonaxisymmetric": {"m", "eigenvalue"}}``."""
        return {"stable_all_m": self.stable_all_m,
                "lowest_nonaxisymmetric": {"m": int(self.m),
                                           "eigenvalue": finite_or_none(self.eigenvalue)}}


def verdict_fields(v: Verdict | None) -> dict:
    """:meth:`Verdict.summary`, or nulls where no shape was at hand (a state loaded from
    the results database, an analytic line)."""
    return v.summary() if v is not None else {"stable_all_m": None,
                                              "lowest_nonaxisymmetric": None}


def lowest_of_m(shape: Shape, m: int, mesh: ModeMesh | None = None,
                n_elements: int | None = None, near: float | None = None) -> float:
    """λ_min of azimuthal number m (rigid motions excluded); nan when the eigenproblem
    does not converge (a neck far narrower than the mesh resolves,
    ``docs/second_variation.md`` §9).  ``near``: λ_min(m) of a neighbouring shape, the
    hint of the eigen-solve's shift (:func:`shift_hint`)."""
    try:
        return float(azimuthal_modes(shape, m, 1, n_elements, mesh=mesh,
                                     hint=shift_hint(m, near)).lowest)
    except ConvergenceError:
        return math.nan


def shift_hint(m: int, near: float | None) -> float | None:
    """The lowest eigenvalue of the m pencil (rigid motions included) expected from
    λ_min(m) ``near`` of a neighbouring shape: for m = 1 the rigid zero modes lie below
    any positive λ_min, so min(near, 0).  Only a hint: the shift is certified by its
    factorisations (:func:`~vesfem.fem.banded_eigen.lowest_eigenpairs`)."""
    if near is None or not math.isfinite(near):
        return 0.0 if m == 1 else None
    return min(near, 0.0) if m == 1 else float(near)


def verdict(shape: Shape, m_max: int = M_MAX, n_elements: int | None = None,
            near: Verdict | None = None) -> Verdict:
    """The :class:`Verdict` of a converged shape: one Hermite mesh for all m ≤ ``m_max``
    (:func:`~vesfem.fem.azimuthal.default_mode_elements` of m_max by default).
    ``near``: the verdict of a neighbouring shape, whose λ_min(m) hint the shifts."""
    n = default_mode_elements(shape, m_max) if n_elements is None else int(n_elements)
    mesh = ModeMesh(shape, n)
    known = dict(near.lowest) if near is not None else {}
    return Verdict(tuple((m, lowest_of_m(shape, m, mesh, near=known.get(m)))
                         for m in range(1, m_max + 1)))


def verdicts(shapes: Sequence[Shape], m_max: int = M_MAX,
             n_elements: int | None = None) -> list[Verdict]:
    """:func:`verdict` of every shape (one mesh per shape), each hinted by the one
    before it (shapes in branch order)."""
    out: list[Verdict] = []
    for s in shapes:
        out.append(verdict(s, m_max, n_elements, out[-1] if out else None))
    return out


def sphere_verdict(sigma: float, p: float, radius: float, m_max: int = M_MAX,
                   c0: float = 1.0) -> Verdict:
    """A sphere of ``radius`` with multipliers (σ, p): for m ≥ 2 λ_min(m) = min over
    l ≥ m of C_l^(2) (3.37); for m = 1 over l ≥ 2 (l = 1 is the rigid translation).
    ``c0`` = 1: C0 = 1 units (chapter 3, (3.37) itself); else R_A = 1 units with that
    reduced spontaneous curvature (:func:`~vesfem.fem.second_variation.sphere_spectrum`).
    The normalisation is the sphere's own radius, as (3.37)."""
    from vesfem.fem.second_variation import sphere_spectrum

    ls = np.arange(2, SPHERE_L_MAX + 1)
    if c0 == 1.0:
        c = np.array([float(quadratic_coefficient(int(l), sigma, p, radius)) for l in ls])
    else:
        c = np.asarray(sphere_spectrum(ls, sigma, p, c0, radius), float)
    return Verdict(tuple((m, float(c[ls >= max(m, 2)].min())) for m in range(1, m_max + 1)),
                   note="sphere")


def combined(parts: Sequence[Verdict]) -> Verdict:
    """The verdict of a multiplet: per m the lowest over its components."""
    ms = parts[0].lowest
    return Verdict(tuple((m, min(p.of(m) for p in parts)) for m, _ in ms), note="multiplet")


# ---------------------------------------------------------------------------
# solving between two neighbouring shapes of a branch
# ---------------------------------------------------------------------------
def natural_solver(model, parameter: str, solve_kwargs: dict | None = None):
    """``solve_at(x, near)``: the branch shape at ``parameter`` = x by natural continuation
    (:func:`~vesfem.solver.continuation.follow`) from the shape ``near``."""
    from vesfem.solver.continuation import follow

    def solve_at(x: float, near: Shape) -> Shape:
        start = replace(model, **{parameter: float(getattr(near, parameter))})
        return list(follow(near, start, parameter, [x], on_failure="raise",
                           solve_kwargs=solve_kwargs))[-1]
    return solve_at


def chord_solver(a: Shape, b: Shape, parameter: str, value_a: float, value_b: float,
                 solve_kwargs: dict | None = None) -> Callable[[float], Shape]:
    """``solve(t)``, t ∈ [0, 1]: the branch shape on the hyperplane ⟨u − u_a, τ_ab⟩_θ =
    t ‖u_b − u_a‖_θ through the chord from ``a`` to ``b`` (two collocation shapes in
    R_A = 1 units on one branch, λ = ``parameter``), by the bordered corrector of
    pseudo-arclength continuation (θ weighs the shape and λ parts of the chord
    equally, as :func:`~vesfem.solver.arclength.arclength_path` does)."""
    from vesfem.solver.bordered import PARAMETERS, ArclengthCondition, Family, Metric, correct

    par = PARAMETERS[parameter]
    if a.state is None or b.state is None or a.state.scale != 1.0 or b.state.scale != 1.0:
        raise ValueError("the chord solve needs two collocation shapes solved in R_A = 1 "
                         "units; pass solve_at")
    ga, gb = a.state.warm, b.state.warm
    model = par.put(a.model, a.state.ensemble, value_a)[0]
    family = Family(model, a.state.ensemble, par, ga.symmetric, a.state.junction)
    prob = family.problem(value_a)
    rows = np.concatenate([k * NSTATE + np.array(prob.rows) for k in range(prob.nseg)])
    d, dl = combine(gb, ga, 1.0, -1.0, ga.x), value_b - value_a
    f = Metric(rows, prob.pack, 1.0).function_part(d, d)
    theta = dl * dl / f if dl != 0.0 and f > 0.0 else 1.0
    metric = Metric(rows, prob.pack, theta)
    tau, tau_l, norm = metric.unit(d, dl)
    cond = ArclengthCondition(ga, value_a, tau, tau_l, theta, rows, prob.pack, prob.scale)
    opts = dict(branch=a.branch, tol=DEFAULT_TOL, max_nodes=max(5000, 4 * a.nodes),
                hamiltonian_tol=None)
    opts.update(solve_kwargs or {})

    def solve(t: float) -> Shape:
        if t <= 0.0:
            return a
        if t >= 1.0:
            return b
        guess = combine(ga, gb, 1.0 - t, t, ga.x)
        shape, _ = correct(family, cond, t * norm, guess, (1.0 - t) * value_a + t * value_b,
                           opts)
        return shape
    return solve


# ---------------------------------------------------------------------------
# the scan of one branch
# ---------------------------------------------------------------------------
@dataclass
class Onset:
    """A zero of λ_min(m) between two neighbouring shapes of a branch.

    ``value`` is the branch parameter there (to ``xtol`` when ``located`` is
    ``"solved"``, linearly interpolated when ``"interpolated"``: a refinement solve
    failed), ``bracket`` the neighbours' parameter values and ``eigenvalues`` λ_min(m)
    at them, in branch order; ``kind`` is ``"loses"`` when λ falls through zero along the
    branch, ``"regains"`` when it rises; ``eigenvalue`` is λ_min(m) of ``shape``, the
    solved shape at the onset (None when interpolated).
    """

    branch: str
    parameter: str
    m: int
    value: float
    bracket: tuple[float, float]
    eigenvalues: tuple[float, float]
    kind: str
    located: str
    evaluations: int = 0
    eigenvalue: float | None = None
    shape: Shape | None = field(default=None, repr=False)
    extra: dict = field(default_factory=dict)

    def summary(self) -> dict:
        out = {"branch": self.branch, "parameter": self.parameter, "m": int(self.m),
               "value": float(self.value), "kind": self.kind, "located": self.located,
               "bracket": [float(x) for x in self.bracket],
               "eigenvalues": [float(x) for x in self.eigenvalues],
               "eigenvalue": finite_or_none(self.eigenvalue)}
        out.update(self.extra)
        return out


@dataclass
class BranchScan:
    """The verdicts along one branch and the onsets found on it (branch order)."""

    branch: str
    parameter: str
    values: np.ndarray
    verdicts: list[Verdict]
    onsets: list[Onset]
    shapes: list = field(repr=False, default_factory=list)

    def lowest(self, m: int) -> np.ndarray:
        """λ_min(m) at every shape of the scan."""
        return np.array([v.of(m) for v in self.verdicts])

    @property
    def first_loss(self) -> Onset | None:
        """The first onset along the branch where some m goes unstable (``"loses"``)."""
        losses = [o for o in self.onsets if o.kind == "loses"]
        if not losses:
            return None
        order = np.argsort([self._position(o) for o in losses], kind="stable")
        return losses[int(order[0])]

    def _position(self, onset: Onset) -> float:
        """Where along the branch (fractional index) the onset lies."""
        i = next((k for k in range(len(self.values) - 1)
                  if (self.values[k], self.values[k + 1]) == tuple(onset.bracket)), 0)
        a, b = onset.bracket
        return i + (0.5 if a == b else (onset.value - a) / (b - a))

    def summary(self) -> dict:
        return {"branch": self.branch, "parameter": self.parameter,
                "values": [float(x) for x in self.values],
                "lowest": {int(m): [float(x) for x in self.lowest(m)]
                           for m, _ in (self.verdicts[0].lowest if self.verdicts else ())},
                "onsets": [o.summary() for o in self.onsets]}


def scan_branch(shapes: Sequence[Shape], parameter: str, *, branch: str | None = None,
                values: Sequence[float] | None = None, m_max: int = M_MAX,
                known: Sequence[Verdict] | None = None, refine: bool = True,
                xtol: float = 1e-6, solve_at: Callable[[float, Shape], Shape] | None = None,
                value_of: Callable[[Shape], float] | None = None,
                solve_kwargs: dict | None = None, n_elements: int | None = None,
                also: Callable[[Shape], dict] | None = None) -> BranchScan:
    """The m ≥ 1 verdict of every shape of a branch and every onset on it.

    ``shapes`` are in branch order (a natural or pseudo-arclength path; ``values`` their
    parameter values, default ``getattr(shape, parameter)``; ``known``: their verdicts,
    if already computed).  For each m = 1 … ``m_max`` every sign change of λ_min(m)
    between neighbours k, k + 1 is refined by Brent's method to ``xtol`` (in the chord
    fraction t ∈ [0, 1], hence to about xtol·|Δ parameter|), each evaluation a solve of
    the branch between them with λ_min(m) on one mesh (``n_elements``, default that of
    shape k for m_max): by ``solve_at(x, near)`` at parameter x from the nearer
    neighbour when given (a branch in a quantity that is no model parameter, e.g. Δ at
    fixed V; then ``value_of(shape)`` gives x of a solved shape), else on the chord
    (:func:`chord_solver`).  A failing refinement gives the linear interpolation
    (``located="interpolated"``).  ``also(shape)`` adds numbers to each solved onset.
    """
    shapes = list(shapes)
    name = branch or (shapes[0].branch if shapes else "")
    if values is None:
        values = [float(getattr(s, parameter)) for s in shapes]
    values = np.asarray(values, float)
    ver = list(known) if known is not None else verdicts(shapes, m_max, n_elements)
    onsets = []
    for m in range(1, m_max + 1):
        lam = np.array([v.of(m) for v in ver])
        for k in np.flatnonzero(np.sign(lam[:-1]) != np.sign(lam[1:])):
            onsets.append(_refine(shapes, values, lam, int(k), m, parameter, name, refine,
                                  xtol, solve_at, value_of, solve_kwargs, n_elements, m_max,
                                  also))
    return BranchScan(name, parameter, values, ver, onsets, shapes)


def _refine(shapes, values, lam, k, m, parameter, name, refine, xtol, solve_at, value_of,
            solve_kwargs, n_elements, m_max, also) -> Onset:
    a, b = float(values[k]), float(values[k + 1])
    fa, fb = float(lam[k]), float(lam[k + 1])
    kind = "loses" if fa > fb else "regains"
    t_lin = fa / (fa - fb)
    interpolated = Onset(name, parameter, m, a + t_lin * (b - a), (a, b), (fa, fb), kind,
                         "interpolated")
    if not refine:
        return interpolated
    sa, sb = shapes[k], shapes[k + 1]
    n = default_mode_elements(sa, m_max) if n_elements is None else int(n_elements)
    cache: dict[float, tuple[float, Shape]] = {0.0: (fa, sa), 1.0: (fb, sb)}
    if solve_at is None:
        chord = chord_solver(sa, sb, parameter, a, b, solve_kwargs)

        def solve(t):
            return chord(t)

        def where(t, shape):
            return float(getattr(shape, parameter))
    else:
        def solve(t):
            return solve_at(a + t * (b - a), sa if t < 0.5 else sb)

        def where(t, shape):
            return float(value_of(shape)) if value_of is not None else a + t * (b - a)

    def f(t: float) -> float:
        if t not in cache:
            shape = solve(t)
            near = cache[min(cache, key=lambda x: abs(x - t))][0]
            cache[t] = (lowest_of_m(shape, m, n_elements=n, near=near), shape)
        return cache[t][0]

    try:
        # the end values on the common mesh of the bracket (the scan's may differ slightly)
        cache[0.0] = (lowest_of_m(sa, m, n_elements=n, near=fa), sa)
        cache[1.0] = (lowest_of_m(sb, m, n_elements=n, near=fb), sb)
        if f(0.0) * f(1.0) > 0.0:     # the sign change was mesh noise at a near-zero λ
            return interpolated
        t = brentq(f, 0.0, 1.0, xtol=xtol, rtol=4 * np.finfo(float).eps)
        f(t)
    except BudgetExceeded:
        raise
    except (ConvergenceError, ValueError, np.linalg.LinAlgError):
        return interpolated
    lam_t, shape = cache[t]
    out = Onset(name, parameter, m, where(t, shape), (a, b), (fa, fb), kind, "solved",
                evaluations=len(cache) - 2, eigenvalue=float(lam_t), shape=shape)
    if also is not None:
        out.extra.update(also(shape))
    return out


def first_losses(scans: Sequence[BranchScan]) -> list[Onset]:
    """The first onset of every scan that has one."""
    return [s.first_loss for s in scans if s.first_loss is not None]


def finite_or_none(x) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)
