"""The fit of one outline: the pose (centre, axis angle, R_A) and the family coordinates of
the model section nearest to the measured points, by least squares on the point-to-section
distance (scipy.optimize.least_squares), over interpolated stored sections
(:mod:`vesfem.fitting.family`), started from a coarse search or from a previous fit.

The covariance is the Gauss–Newton one, s² (JᵀJ)⁻¹ with s² the residual variance,
multiplied by the integrated autocorrelation time of the signed residuals along the
outline (a wiggle spans many neighbouring points, so they are not independent).  The
part of a frame's wiggle that the fit absorbs (its longest modes look like a change of
shape) is not in the residuals: of a thermal series, the spread over frames says it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial import cKDTree

from vesfem.core.errors import ConvergenceError
from vesfem.fitting.family import Family
from vesfem.fitting.geometry import (
    Outline,
    distances,
    full_section,
    polygon_area,
    signed_distances,
    to_model_frame,
)

__all__ = ["FrameFit", "fit_frame", "coarse", "refit_pose", "correlation_factor"]

ANGLES = 4             # trial axis angles of the coarse search: the principal axes, both ways
KEEP = 3               # coarse candidates refined by least squares
MAX_POINTS = 600       # measured points used (evenly subsampled beyond)
WARM_KEEP = 1.5        # a warm-started fit within this multiple of its start's rms is kept


@dataclass
class FrameFit:
    """The best section of one family for one outline.  ``x`` = (family coordinates …,
    cx, cy, ln R_A, θ); ``cov`` its covariance; ``rms`` the rms distance (input units)."""

    family: Family
    x: np.ndarray
    cov: np.ndarray | None
    rms: float
    n_points: int
    residuals: np.ndarray = field(repr=False)
    data_centroid: np.ndarray | None = None
    tau: float = 1.0

    def score(self, n: float) -> float:
        """The Bayesian information criterion n ln(rms²) + k ln n for ``n`` independent
        points (the same n for every family fitted to one outline): lower is better; a
        family with more coordinates must lower the rms enough to pay for them."""
        return n * np.log(self.rms**2) + len(self.x) * np.log(n)

    @property
    def branch(self) -> str:
        return self.family.branch

    @property
    def coords(self) -> np.ndarray:
        return self.x[:self.family.dimension]

    @property
    def centre(self) -> np.ndarray:
        d = self.family.dimension
        return self.x[d:d + 2]

    @property
    def radius(self) -> float:
        return float(np.exp(self.x[self.family.dimension + 2]))

    @property
    def angle(self) -> float:
        return float(self.x[self.family.dimension + 3])

    def state(self) -> dict:
        return self.family.state(self.coords)

    def sigmas(self) -> dict:
        """One-sigma of v, Δa, c̄0 (None where the family does not constrain it: the
        c0 = 0 branches) and R_A, by the delta method on the family's interpolation."""
        if self.cov is None:
            return {"v": None, "delta_a": None, "c0_bar": None, "radius": None}
        d = self.family.dimension
        grads = {}
        for key in ("v", "delta_a", "c0_bar"):
            g = np.zeros(d)
            for i in range(d):
                h = 1e-4 if i == 0 else 2e-3
                up, dn = self.coords.copy(), self.coords.copy()
                up[i] += h
                dn[i] -= h
                g[i] = (self.family.state(up)[key] - self.family.state(dn)[key]) / (2 * h)
            grads[key] = g
        c = self.cov[:d, :d]
        out = {k: float(np.sqrt(max(g @ c @ g, 0.0))) for k, g in grads.items()}
        out["v"] = float(np.sqrt(max(self.cov[0, 0], 0.0)))
        if d == 1:
            out["c0_bar"] = None
        out["radius"] = self.radius * float(np.sqrt(max(self.cov[d + 2, d + 2], 0.0)))
        return out


def _residual_fn(family: Family, pts: np.ndarray):
    d = family.dimension

    def fun(x):
        pose = x[-4:]
        poly = full_section(family.section(x[:d]))
        q = to_model_frame(pts, pose[:2], np.exp(pose[2]), pose[3])
        return np.exp(pose[2]) * distances(q, poly, cKDTree(poly))
    return fun


def _subsample(points: np.ndarray) -> np.ndarray:
    if len(points) <= MAX_POINTS:
        return points
    return points[np.linspace(0, len(points) - 1, MAX_POINTS).round().astype(int)]


def _scale(pts: np.ndarray) -> float:
    """The points' rms distance from their mean: the length scale of the pose steps."""
    return float(np.sqrt(np.mean(np.sum((pts - pts.mean(axis=0)) ** 2, axis=1))))


def correlation_factor(signed: np.ndarray) -> float:
    """The integrated autocorrelation time 1 + 2 Σ ρ_k of residuals along the outline,
    summed up to the first negative ρ_k (≥ 1)."""
    r = signed - signed.mean()
    var = float(r @ r)
    if var <= 0:
        return 1.0
    tau = 1.0
    for k in range(1, len(r) // 2):
        rho = float(r[:-k] @ r[k:]) / var
        if rho <= 0:
            break
        tau += 2.0 * rho
    return tau


def _finish(family: Family, pts: np.ndarray, sol, outline: Outline) -> FrameFit:
    res, d = sol.fun, family.dimension
    n, p = len(res), len(sol.x)
    poly = full_section(family.section(sol.x[:d]))
    q = to_model_frame(pts, sol.x[d:d + 2], np.exp(sol.x[-2]), sol.x[-1])
    tau = correlation_factor(signed_distances(q, poly))
    try:
        cov = np.linalg.pinv(sol.jac.T @ sol.jac) * float(res @ res) / max(n - p, 1) * tau
    except np.linalg.LinAlgError:
        cov = None
    return FrameFit(family, sol.x, cov, float(np.sqrt(np.mean(res**2))), n, res,
                    outline.centroid, tau)


def _bounds(family: Family):
    lo, hi = family.bounds()
    inf = np.inf
    return (np.concatenate([lo, [-inf, -inf, -inf, -inf]]),
            np.concatenate([hi, [inf, inf, inf, inf]]))


def _solve(family: Family, pts: np.ndarray, x0: np.ndarray, scale: float):
    lo, hi = _bounds(family)
    d = family.dimension
    x0 = x0.copy()
    x0[:d] = np.clip(x0[:d], lo[:d] + 1e-9, hi[:d] - 1e-9)
    x_scale = np.concatenate([np.full(d, 0.02), [0.02 * scale, 0.02 * scale, 0.02, 0.02]])
    return least_squares(_residual_fn(family, pts), x0, bounds=(lo, hi), x_scale=x_scale,
                         method="trf", xtol=1e-8, ftol=1e-10, max_nfev=400)


def coarse(outline: Outline, family: Family) -> list[tuple[float, np.ndarray]]:
    """Starting points, best first, as (rms, x): every family start × the principal axes
    both ways, pose from the outline's centroid, long axis and area."""
    pts = _subsample(outline.points)
    centre, phi = outline.centroid, outline.principal_angle()
    fun = _residual_fn(family, pts)
    scored = []
    for coords in family.starts():
        poly = full_section(family.section(coords))
        size = np.sqrt(outline.area / abs(polygon_area(poly))) if not outline.partial else \
            np.sqrt(np.mean(np.sum((pts - centre) ** 2, axis=1)) / np.mean(np.sum(poly**2, 1)))
        for k in range(ANGLES):
            x = np.concatenate([coords, centre, [np.log(size), phi + k * np.pi / 2]])
            r = fun(x)
            scored.append((float(np.sqrt(np.mean(r**2))), x))
    scored.sort(key=lambda t: t[0])
    return scored


def fit_frame(outline: Outline, family: Family, start: FrameFit | None = None,
              candidates: list | None = None) -> FrameFit:
    """The least-squares fit of ``family`` to ``outline``: from ``start`` (a previous
    frame's fit of the same family) when given and it stays as good, else from the
    :data:`KEEP` best of the coarse search (``candidates``: :func:`coarse`, when already
    made).  ConvergenceError when no start converges."""
    pts = _subsample(outline.points)
    scale = _scale(pts)
    best = None
    if start is not None and start.family.branch == family.branch:
        x0 = start.x.copy()   # the centre follows the outline's centroid
        x0[family.dimension:family.dimension + 2] += outline.centroid - start.data_centroid
        sol = _solve(family, pts, x0, scale)
        if sol.success:
            best = sol
            if np.sqrt(np.mean(sol.fun**2)) <= WARM_KEEP * start.rms:
                return _finish(family, pts, sol, outline)
    for _, x0 in (coarse(outline, family) if candidates is None else candidates)[:KEEP]:
        sol = _solve(family, pts, x0, scale)
        if sol.success and (best is None or sol.cost < best.cost):
            best = sol
    if best is None:
        raise ConvergenceError(f"no fit of the {family.branch} family converged")
    return _finish(family, pts, best, outline)


def refit_pose(outline: Outline, section: np.ndarray, start: FrameFit) -> tuple:
    """(rms, centre, R_A, θ) of the fixed half ``section`` fitted to ``outline`` by its
    pose alone, from ``start``'s pose (for a solved shape at the fitted state)."""
    pts = _subsample(outline.points)
    poly = full_section(section)
    tree = cKDTree(poly)

    def fun(pose):
        q = to_model_frame(pts, pose[:2], np.exp(pose[2]), pose[3])
        return np.exp(pose[2]) * distances(q, poly, tree)
    scale = _scale(pts)
    sol = least_squares(fun, start.x[-4:], x_scale=[0.02 * scale, 0.02 * scale, 0.02, 0.02],
                        xtol=1e-8, ftol=1e-10, max_nfev=200)
    return (float(np.sqrt(np.mean(sol.fun**2))), sol.x[:2], float(np.exp(sol.x[2])),
            float(sol.x[3]))
