"""Newton's method on the KKT system of the discrete Lagrangian, and its result.

:func:`fem_solve` finds a stationary point of Φ = E + σA − pV (3.1) (plus QM for ΔA,
(4.1); the ADE energy (4.14)) as discretised in :mod:`vesfem.fem.weak_form`, from any
:class:`~vesfem.core.shape.Shape` as the guess; :func:`fem_solve_shape` solves a
solved shape's own problem on its graded mesh.  The result, :class:`FEMResult`, is the
solved Shape plus the FEM information.  R_A = 1 and κ = 1 (``docs/CONVENTIONS.md``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse.linalg as spla
from scipy.interpolate import CubicHermiteSpline

from vesfem.core.contour import Contour, integrals
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import MODELS, Model
from vesfem.core.shape import Shape
from vesfem.fem.mesh import make_points, shape_points
from vesfem.fem.mirror import mirror_maps, mirror_symmetrised, symmetrise_state
from vesfem.fem.weak_form import _Problem, sigma_offset

__all__ = ["FEMConvergenceError", "FEMResult", "fem_solve", "fem_solve_shape"]


class FEMConvergenceError(ConvergenceError):
    """Newton's method did not converge; no shape is returned."""


def _of_shape(name: str) -> property:
    return property(lambda self: getattr(self.shape, name), doc=f"``shape.{name}``")


@dataclass(frozen=True)
class FEMResult:
    """A converged FEM stationary shape: a :class:`Shape` plus the FEM information.

    ``shape`` samples the P2 nodes, north pole to south pole (``nodes`` is their number);
    its ``residual`` is the Euclidean norm of the KKT residual and ``hamiltonian_max``
    the largest |H| of (3.13) at the quadrature points.  ``sigma``, ``pressure`` are
    Σ R_A²/κ, P R_A³/κ of (3.1) (Σ', P' of (4.1) for ΔA) and ``q`` couples to M, as in
    :class:`Shape`.  ``ensemble`` names the constraints kept: "AV", "σV", "Ap" or "σp".
    """

    shape: Shape
    n_elements: int
    iterations: int
    ensemble: str
    _problem: _Problem = field(repr=False, compare=False)
    _x: np.ndarray = field(repr=False, compare=False)

    energy = _of_shape("energy")
    bending_energy = _of_shape("bending_energy")
    sigma = _of_shape("sigma")
    pressure = _of_shape("pressure")
    q = _of_shape("q")
    area = _of_shape("area")
    volume = _of_shape("volume")
    mean_curvature_integral = _of_shape("mean_curvature_integral")
    residual = _of_shape("residual")
    hamiltonian_max = _of_shape("hamiltonian_max")


# ---------------------------------------------------------------------------
# initial state
# ---------------------------------------------------------------------------
def _interpolate_contour(guess: Shape, tg, psi, r, L, td):
    """ψ and r of the guess at the dofs t = ``td``: cubic Hermite interpolation with
    the slopes dψ/dt = L C_m and dr/dt = L cos ψ where the guess carries C_m (a
    collocation shape samples a narrow neck with only a few nodes per neck radius,
    where linear interpolation of ψ would be far off), else linear."""
    cm = np.asarray(guess.c_meridional, float)
    keep = np.concatenate([[True], np.diff(tg) > 0])
    if cm.shape == psi.shape and np.all(np.isfinite(cm)) and keep.sum() >= 4:
        t, ps, rr, c = tg[keep], psi[keep], r[keep], cm[keep]
        return (CubicHermiteSpline(t, ps, L * c)(td),
                CubicHermiteSpline(t, rr, L * np.cos(ps))(td))
    return np.interp(td, tg, psi), np.interp(td, tg, r)


def _initial_state(prob: _Problem, guess: Shape, mult: dict):
    """The guess (rescaled to A = 4π) at the dofs, with multipliers ``mult``."""
    s = np.asarray(guess.s, float)
    r = np.asarray(guess.r, float)
    psi = np.asarray(guess.psi, float)
    L = float(s[-1] - s[0])
    tg = (s - s[0]) / L
    area = integrals(guess.contour)["area"]
    lam = np.sqrt(4.0 * np.pi / area) if area > 0 else 1.0
    x = np.zeros(prob.N)
    td = prob.t_dofs
    x[prob.sl_psi], rr = _interpolate_contour(guess, tg, psi, r, L, td)
    x[prob.sl_r] = lam * rr
    x[prob.ig["L"]] = lam * L
    for g, val in mult.items():
        if g in prob.ig:
            x[prob.ig[g]] = val
    x = prob.apply_bc(x)
    # keep r > 0 in the interior
    rr = x[prob.sl_r]
    inner = (td > 0) & (td < 1)
    rr[inner] = np.maximum(rr[inner], 1e-3 * lam * L * np.minimum(td[inner], 1 - td[inner]))
    x[prob.sl_r] = rr
    if not prob.valid(x):
        raise ParameterError("shape_guess gives r ≤ 0 at a quadrature point")
    return x


# ---------------------------------------------------------------------------
# Newton
# ---------------------------------------------------------------------------
def _fit_multipliers(prob: _Problem, x, keep=()):
    """Least-squares multipliers (γ, σ, p, Q) for the given shape: the stationarity
    rows in ψ, r, L (and m̄) are linear in them.  Names in ``keep`` stay fixed."""
    x = x.copy()
    R = prob.residual(x)
    J = prob.hessian(x).tocsr()
    rows = prob.free & ~prob.is_mult
    cols = prob.free & prob.is_mult
    for g in keep:
        if g in prob.ig:
            cols[prob.ig[g]] = False
    A = J[rows][:, cols].tocsc()
    try:      # sparse normal equations (A has full column rank)
        with np.errstate(all="ignore"):
            sol = spla.splu((A.T @ A).tocsc()).solve(-(A.T @ R[rows]))
        if not np.all(np.isfinite(sol)):
            raise RuntimeError
    except RuntimeError:
        sol, *_ = np.linalg.lstsq(A.toarray(), -R[rows], rcond=None)
    x[cols] += sol
    return x


def _polish(prob: _Problem, x, R, res, iters, history):
    """One more Newton step once converged (down to round-off), kept only if it helps."""
    free = prob.free
    with np.errstate(all="ignore"):
        dx = spla.spsolve(prob.hessian(x)[free][:, free].tocsc(), -R[free])
    if np.all(np.isfinite(dx)):
        xt = x.copy()
        xt[free] += dx
        if prob.valid(xt):
            rt = float(np.linalg.norm(prob.residual(xt)[free]))
            if rt < res:
                history.append(rt)
                return xt, iters + 1, rt, history
    return x, iters, res, history


def _newton(prob: _Problem, x, tol, maxiter, project=None):
    """Newton on ∇ℓ = 0 over the free dofs, backtracking on ‖∇ℓ‖; returns
    (x, iterations, residual norm, residual history).  ``project`` (the mirror
    symmetrisation, for a symmetric solve) is applied to every trial state: next to a
    symmetry-breaking instability the Newton matrix is nearly singular in the
    antisymmetric direction, and round-off would otherwise send the iterate along it."""
    free = prob.free
    R = prob.residual(x)
    res = float(np.linalg.norm(R[free]))
    history = [res]
    for it in range(1, maxiter + 1):
        if res < tol:
            return _polish(prob, x, R, res, it - 1, history)
        J = prob.hessian(x)
        Jf = J[free][:, free].tocsc()
        try:
            with np.errstate(all="ignore"):
                dx = spla.spsolve(Jf, -R[free])
        except RuntimeError as exc:   # pragma: no cover - SuperLU: factor exactly singular
            raise FEMConvergenceError(
                f"singular Newton matrix at iteration {it}: {exc}") from exc
        if not np.all(np.isfinite(dx)):
            raise FEMConvergenceError(
                f"singular Newton matrix at iteration {it} (residual {res:.3e}); "
                "at v = 1 pass sigma= (the sphere leaves σ free, eq. 3.28)")
        alpha = 1.0
        while True:
            xt = x.copy()
            xt[free] += alpha * dx
            if project is not None:
                xt = project(xt)
            if prob.valid(xt):
                Rt = prob.residual(xt)
                rt = float(np.linalg.norm(Rt[free]))
                if np.isfinite(rt) and (rt < (1 - 1e-4 * alpha) * res or rt < tol):
                    break
            alpha *= 0.5
            if alpha < 1e-6:
                raise FEMConvergenceError(
                    f"Newton line search failed at iteration {it} (residual {res:.3e})")
        x, R, res = xt, Rt, rt
        history.append(res)
    if res < tol:
        return _polish(prob, x, R, res, maxiter, history)
    raise FEMConvergenceError(
        f"Newton did not converge in {maxiter} iterations (residual {res:.3e} > tol {tol:.1e})")


def _symmetric_polish(prob: _Problem, x, maps, iterations):
    """Project a solution onto the mirror-symmetric states and polish it once.

    On the symmetric branch next to a symmetry-breaking bifurcation Newton's round-off
    leaves an antisymmetric component of size ε/λ; projecting it out changes the
    residual by O(λ · ε/λ) = O(ε)."""
    y = symmetrise_state(prob, x, maps)
    R = prob.residual(y)
    r = float(np.linalg.norm(R[prob.free]))
    y, iterations, r, _ = _polish(prob, y, R, r, iterations, [r])
    y = symmetrise_state(prob, y, maps)
    return y, iterations, float(np.linalg.norm(prob.residual(y)[prob.free]))


# ---------------------------------------------------------------------------
# the solve
# ---------------------------------------------------------------------------
def _model(guess: Shape, name, v, c0, m, m0, alpha) -> Model:
    """The model of the solve: ``name`` (default the guess's) with the parameters
    given, the others taken from the guess (ΔA: M of the guess, c0 = 0)."""
    name = guess.model.name if name is None else name
    if name not in MODELS:
        raise ParameterError(f"model must be one of {', '.join(MODELS)} "
                             f"(or None for the guess's model), got {name!r}")
    v = guess.v if v is None else v
    if name == "da":
        m = guess.mean_curvature_integral if m is None else m
        return Model("da", v=v, c0=0.0 if c0 is None else c0, m=m)
    c0 = guess.c0 if c0 is None else c0
    if name == "ade":
        return Model("ade", v=v, c0=c0, m0=guess.m0 if m0 is None else m0,
                     alpha=guess.alpha if alpha is None else alpha)
    return Model("sc", v=v, c0=c0)


def fem_solve(shape_guess: Shape, n_elements: int = 64, model: str | None = None, *,
              v: float | None = None, c0: float | None = None, m: float | None = None,
              m0: float | None = None, alpha: float | None = None,
              sigma: float | None = None, pressure: float | None = None,
              points=None, pole_grading: float = 0.0, tol: float = 1e-10,
              maxiter: int = 60, intorder: int = 8, fit_multipliers: bool = True,
              mirror_symmetric: bool = False) -> FEMResult:
    """Solve the stationarity (KKT) conditions of Φ = E + σA − pV (3.1) by Newton.

    Parameters
    ----------
    shape_guess : Shape
        Initial guess (its s, r, psi and sigma, pressure, q, v, c0); rescaled to A = 4π.
    n_elements : number of P2 elements (ignored when ``points`` is given).
    model : "sc", "da" (ΔA, M fixed to ``m``) or "ade"; None: the guess's model.
    v, c0, m, m0, alpha : constraints/parameters (default: from the guess; c0 = 0 for ΔA).
    sigma, pressure : if given, that multiplier is *fixed* and its constraint
        (A = 4π resp. V = 4πv/3) dropped, i.e. the (σ, V), (A, p) or (σ, p)
        ensemble.  At v = 1 the A and V gradients are parallel and (3.28) leaves
        σ free, so ``sigma`` defaults to the guess's σ there.
    points : mesh vertices on [0, 1] (graded meshes allowed); else
        :func:`~vesfem.fem.mesh.make_points` (n_elements, pole_grading).
    tol : Newton tolerance on the Euclidean norm of the KKT residual.
    mirror_symmetric : impose the up/down symmetry (:mod:`vesfem.fem.mirror`); needs
        a mesh symmetric about t = ½.

    Raises :class:`ParameterError` for bad parameters and :class:`FEMConvergenceError`
    when Newton fails (no shape is returned).
    """
    model = _model(shape_guess, model, v, c0, m, m0, alpha)
    if sigma is None and model.v >= 1.0 - 1e-12:
        sigma = float(shape_guess.sigma)
    fixed = {}
    if sigma is not None:
        fixed["sigma"] = float(sigma) - sigma_offset(model)
    if pressure is not None:
        fixed["p"] = float(pressure)
    if points is None:
        points = make_points(n_elements, pole_grading)
    points = np.asarray(points, dtype=float)
    if points[0] != 0.0 or points[-1] != 1.0 or np.any(np.diff(points) <= 0):
        raise ParameterError("points must increase strictly from 0 to 1")
    prob = _Problem(points, model, fixed=fixed, intorder=intorder)
    maps = None
    if mirror_symmetric:
        maps = mirror_maps(prob)
        if maps is None:
            raise ParameterError("mirror_symmetric needs points symmetric about t = 1/2")
        shape_guess = mirror_symmetrised(shape_guess)
    mult = {"sigma": float(shape_guess.sigma) - prob.sigma_offset,
            "p": float(shape_guess.pressure)}
    if model.name in ("da", "ade"):
        mult["Q"] = float(shape_guess.q) - prob.q0 if np.isfinite(shape_guess.q) else 0.0
    if model.name == "ade":
        mult["mb"] = float(shape_guess.mean_curvature_integral)
    mult.update(fixed)
    x = _initial_state(prob, shape_guess, mult)
    if fit_multipliers:
        x = _fit_multipliers(prob, x, keep=tuple(fixed) + ("mb",))
    project = None if maps is None else (lambda y: symmetrise_state(prob, y, maps))
    x, iters, res, _ = _newton(prob, x, tol, maxiter, project)
    if maps is not None:
        x, iters, res = _symmetric_polish(prob, x, maps, iters)
    return _make_result(prob, x, iters, res, shape_guess.branch)


def fem_solve_shape(shape: Shape, n_elements: int | None = None, *, points=None,
                    **kwargs) -> FEMResult:
    """FEM solve of a solved shape's own problem (model, v, c0, m / m0, α) from the
    shape, on its curvature-graded mesh (:func:`~vesfem.fem.mesh.shape_points`, or
    ``points``); the mirror symmetry is imposed when the shape and the mesh have it.
    ``kwargs`` go to :func:`fem_solve`."""
    if points is None:
        points = shape_points(shape, n_elements)
    pts = np.asarray(points, float)
    symmetric = bool(shape.symmetric
                     and np.allclose(pts + pts[::-1], 1.0, rtol=0, atol=1e-14))
    return fem_solve(shape, model=shape.model.name, points=points,
                     mirror_symmetric=symmetric, **kwargs)


def _make_result(prob: _Problem, x, iterations, residual, branch: str) -> FEMResult:
    E, G, M, A, V = prob.integrals(x)
    L = prob.gval(x, "L")
    o = prob.order
    t = prob.t_dofs[o]
    psi = x[prob.sl_psi][o]
    contour = Contour(L * t, x[prob.sl_r][o], prob.z_dofs(x)[o], psi,
                      prob.meridional_curvature(x)[o])
    symmetric = bool(np.allclose(t + t[::-1], 1.0, rtol=0, atol=1e-13)
                     and np.allclose(psi + psi[::-1], np.pi, atol=1e-8))
    shape = Shape(model=prob.model, branch=branch, contour=contour,
                  sigma=prob.gval(x, "sigma") + prob.sigma_offset, pressure=prob.gval(x, "p"),
                  q=float(prob.q0 + prob.gval(x, "Q")), energy=E, bending_energy=G,
                  area=A, volume=V, mean_curvature_integral=M, nodes=len(t),
                  residual=float(residual),
                  hamiltonian_max=float(np.max(np.abs(prob.hamiltonian(x)))),
                  symmetric=symmetric)
    ensemble = ("σ" if "sigma" in prob.fixed else "A") + ("p" if "p" in prob.fixed else "V")
    return FEMResult(shape=shape, n_elements=prob.n_el, iterations=int(iterations),
                     ensemble=ensemble, _problem=prob, _x=x)
