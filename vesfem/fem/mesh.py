"""Mesh vertices on t = s/L ∈ [0, 1] for the P2 discretisation of :mod:`vesfem.fem.weak_form`.

:func:`make_points` grades toward the poles by a smooth map; :func:`shape_points`
equidistributes the P2 interpolation-error monitor of a solved shape (narrow necks get
small elements), with :func:`default_elements` elements.  R_A = 1 units
(``docs/CONVENTIONS.md``).
"""
from __future__ import annotations

import numpy as np

from vesfem.core.errors import ParameterError
from vesfem.core.shape import Shape

__all__ = [
    "DEFAULT_CURVATURE_FRACTION", "DEFAULT_REPORT_ELEMENTS", "default_elements",
    "make_points", "shape_points",
]


def make_points(n_elements: int, pole_grading: float = 0.0) -> np.ndarray:
    """Vertices t = (1 − g) ξ + g (1 − cos πξ)/2 for uniform ξ, symmetric about ½.

    ``pole_grading`` g ∈ [0, 1) refines toward both poles (g → 1: Chebyshev
    spacing); the map is smooth, so convergence orders are kept.
    """
    if not 0.0 <= pole_grading < 1.0:
        raise ParameterError(f"pole_grading must lie in [0, 1), got {pole_grading}")
    xi = np.linspace(0.0, 1.0, int(n_elements) + 1)
    t = (1.0 - pole_grading) * xi + pole_grading * 0.5 * (1.0 - np.cos(np.pi * xi))
    t[0], t[-1] = 0.0, 1.0
    return t


#: Elements of :func:`fem_report` / :func:`stability_report` for shapes without a
#: narrow neck; see :func:`default_elements`.
DEFAULT_REPORT_ELEMENTS = 128
#: Extra elements per halving of the neck radius below ``NECK_REFERENCE``.
ELEMENTS_PER_NECK_HALVING = 64
NECK_REFERENCE = 0.1
#: Samples of the intermediate grid on which :func:`shape_points` differentiates C_m.
MONITOR_SAMPLES = 4001
#: Fraction of the mesh vertices :func:`shape_points` places by the monitor.
DEFAULT_CURVATURE_FRACTION = 0.7


def default_elements(shape: Shape) -> int:
    """Number of P2 elements for a cross-check of ``shape`` (R_A = 1 units).

    128 without a neck narrower than 0.1 R_A, plus 64 for every halving of the
    neck radius a below that: n = 128 + 64 log2(0.1/a).  On the graded mesh of
    :func:`shape_points` this keeps energies within 1e-6 (relative) and σ, p
    within 1e-4 of converged collocation shapes (tests/fem/test_cross_check.py: prolates,
    oblates, a pear, the stomatocyte with a ≈ 0.08, a necked shape with a ≈ 1.7e-3).
    """
    a = shape.neck_radius
    n = DEFAULT_REPORT_ELEMENTS
    if a is not None and 0.0 < a < NECK_REFERENCE:
        n += int(np.ceil(ELEMENTS_PER_NECK_HALVING * np.log2(NECK_REFERENCE / a)))
    return int(n)


def _smooth(f: np.ndarray, width: int = 2) -> np.ndarray:
    if width <= 0 or f.size < 2 * width + 1:
        return f
    k = np.ones(2 * width + 1) / (2 * width + 1)
    return np.convolve(np.pad(f, width, mode="edge"), k, mode="valid")


def shape_points(shape: Shape, n_elements: int | None = None,
                 curvature_fraction: float = DEFAULT_CURVATURE_FRACTION,
                 symmetric: bool | None = None) -> np.ndarray:
    """Mesh vertices on t = s/L in [0, 1] graded where the contour is strongly curved.

    The vertices equidistribute the monitor
    ω(s) = (1 − θ)/L + θ μ(s)/∫μ ds,   μ = |d²C_m/ds²|^(1/3),
    θ = ``curvature_fraction``: a fraction 1 − θ of the elements is spread
    uniformly in arclength, a fraction θ by μ.  μ is the local indicator of the
    P2 interpolation error of ψ (error ∝ h³ |d³ψ/ds³|, dψ/ds = C_m), so elements
    shrink in a neck of radius a (h ∝ a there) and, unlike a plain curvature
    monitor, also along its catenoid-like flanks where C_m ~ a/r² decays.
    A sphere, or any shape with slowly varying curvature, gets a near-uniform mesh.
    For up/down-symmetric shapes (``symmetric``, default ``shape.symmetric``)
    the mesh is made exactly symmetric about t = ½, so mode parities are exact.
    ``n_elements`` defaults to :func:`default_elements`.
    """
    if not 0.0 <= curvature_fraction < 1.0:
        raise ParameterError(f"curvature_fraction must lie in [0, 1), got {curvature_fraction}")
    n = default_elements(shape) if n_elements is None else int(n_elements)
    if n < 2:
        raise ParameterError(f"n_elements must be at least 2, got {n}")
    s = np.asarray(shape.s, float)
    L = float(s[-1] - s[0])
    t0 = (s - s[0]) / L
    keep = np.concatenate([[True], np.diff(t0) > 0])
    t0 = t0[keep]
    cm0 = np.asarray(shape.c_meridional, float)[keep]
    kap0 = np.abs(cm0) + np.abs(np.asarray(shape.c_parallel, float)[keep])
    kap0 = np.where(np.isfinite(kap0), kap0, 0.0)
    if symmetric is None:
        symmetric = bool(shape.symmetric)
    # differentiate C_m on an intermediate grid graded by the curvature: the
    # solver's own nodes can be far denser in a neck than the derivative needs,
    # and second differences there would amplify round-off
    w0 = 0.3 + 0.7 * kap0 / max(np.trapezoid(kap0, t0), 1e-300)
    c0_ = np.concatenate([[0.0], np.cumsum(0.5 * (w0[1:] + w0[:-1]) * np.diff(t0))])
    t = np.interp(np.linspace(0.0, c0_[-1], MONITOR_SAMPLES), c0_, t0)
    t = np.unique(t)
    cm = np.interp(t, t0, cm0)
    d2 = np.gradient(np.gradient(cm, t * L), t * L)
    mu = _smooth(np.abs(np.where(np.isfinite(d2), d2, 0.0)) ** (1.0 / 3.0))
    if symmetric:       # symmetrise the monitor on the mirrored samples
        mu = 0.5 * (mu + np.interp(1.0 - t, t, mu))
    M = np.trapezoid(mu, t)
    omega = (1.0 - curvature_fraction) + (curvature_fraction * mu / M if M > 0 else 0.0)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (omega[1:] + omega[:-1]) * np.diff(t))])
    cum /= cum[-1]
    pts = np.interp(np.linspace(0.0, 1.0, n + 1), cum, t)
    if symmetric:
        pts = 0.5 * (pts + (1.0 - pts[::-1]))
    pts[0], pts[-1] = 0.0, 1.0
    if np.any(np.diff(pts) <= 0):
        raise ValueError("degenerate graded mesh (repeated vertices)")
    return pts
