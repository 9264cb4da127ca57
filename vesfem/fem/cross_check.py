"""The reports the command line prints: ``--check-fem`` and ``--stability``.

:func:`fem_report` solves a collocation shape's own problem with the independent FEM
discretisation (:func:`vesfem.fem.newton.fem_solve_shape`) and compares the numbers;
:func:`stability_report` is :func:`vesfem.fem.stability.analyse_point` (m = 0) as plain
numbers and :func:`stability_all_m` the verdict against every azimuthal number m ≤ 6
(:func:`vesfem.fem.spectrum.stability_spectrum`).  Units: R_A = 1, κ = 1 (``docs/CONVENTIONS.md``).
"""
from __future__ import annotations

from vesfem.core.shape import Shape
from vesfem.fem.mesh import DEFAULT_CURVATURE_FRACTION, shape_points
from vesfem.fem.newton import fem_solve_shape
from vesfem.fem.spectrum import DEFAULT_M_MAX, stability_spectrum
from vesfem.fem.stability import analyse_point

__all__ = ["fem_report", "stability_report", "stability_all_m"]

#: The keys of :meth:`vesfem.fem.spectrum.Spectrum.summary` that ``solve --stability``
#: prints under ``stability_all_m``.
ALL_M_KEYS = ("modes", "zero_modes", "stable", "unstable_modes", "elements")


def _relative(a: float, b: float) -> float:
    """(a − b)/max(|b|, 1): relative for energies of order one and above, absolute
    near E = 0 (e.g. the Helfrich sphere, E = 0 at c0 = 2, (3.32))."""
    return float((a - b) / max(abs(b), 1.0))


def _mesh_label(points_given: bool, curvature_fraction: float) -> str:
    if points_given:
        return "P2, given vertices"
    if curvature_fraction == 0:
        return "P2, uniform in arclength"
    return f"P2, graded by |C_m''|^(1/3) (fraction {curvature_fraction:g})"


def fem_report(shape: Shape, n_elements: int | None = None, *,
               curvature_fraction: float = DEFAULT_CURVATURE_FRACTION,
               points=None, tol: float = 1e-10, maxiter: int = 60) -> dict:
    """Cross-check a collocation shape with the independent FEM discretisation.

    The FEM problem is the shape's own (model, v, c0, and m for ΔA / m0, α for
    ADE), solved by Newton from the shape on the curvature-graded mesh of
    :func:`~vesfem.fem.mesh.shape_points` (or on ``points``).  Returns plain numbers:

    * ``fem_energy``, ``fem_sigma``, ``fem_pressure`` (κ units; Σ R_A²/κ, P R_A³/κ),
      ``fem_bending_energy``, ``fem_mean_curvature_integral``;
    * ``fem_energy_difference`` = (E_fem − E)/max(|E|, 1) (relative),
      ``fem_sigma_difference``, ``fem_pressure_difference`` (absolute, fem − collocation),
      ``fem_mean_curvature_difference`` (relative);
    * ``fem_elements``, ``fem_iterations``, ``fem_residual`` (KKT norm),
      ``fem_hamiltonian_max`` (3.13), ``fem_ensemble``, ``fem_mesh``.

    Raises :class:`~vesfem.fem.newton.FEMConvergenceError` when Newton does not converge.
    """
    points_given = points is not None
    if points is None:
        points = shape_points(shape, n_elements, curvature_fraction)
    res = fem_solve_shape(shape, points=points, tol=tol, maxiter=maxiter)
    fem = res.shape
    return {
        "fem_energy": float(fem.energy),
        "fem_sigma": float(fem.sigma),
        "fem_pressure": float(fem.pressure),
        "fem_bending_energy": float(fem.bending_energy),
        "fem_mean_curvature_integral": float(fem.mean_curvature_integral),
        "fem_energy_difference": _relative(fem.energy, shape.energy),
        "fem_sigma_difference": float(fem.sigma - shape.sigma),
        "fem_pressure_difference": float(fem.pressure - shape.pressure),
        "fem_mean_curvature_difference": _relative(fem.mean_curvature_integral,
                                                   shape.mean_curvature_integral),
        "fem_elements": int(res.n_elements),
        "fem_iterations": int(res.iterations),
        "fem_residual": float(fem.residual),
        "fem_hamiltonian_max": float(fem.hamiltonian_max),
        "fem_ensemble": res.ensemble,
        "fem_mesh": _mesh_label(points_given, curvature_fraction),
    }


def stability_report(shape: Shape, n_modes: int = 4,
                     n_elements: int | None = None, *, points=None) -> dict:
    """Local stability of a collocation shape at fixed constraints (A, V; and M for ΔA).

    The :func:`~vesfem.fem.stability.analyse_point` of the shape: eigenvalues λ of the
    constrained second variation of Φ = E + σA − pV for axisymmetric perturbations,
    normalised by ∫ δn² dA / R_A⁴ (a sphere gives C_l^(2) of (3.37)).  Returns:

    * ``stability_eigenvalues``: the ``n_modes`` lowest λ, ascending;
    * ``stability_parities``: +1 (up/down symmetric mode) / −1 (antisymmetric,
      e.g. the pear mode) per eigenvalue for up/down-symmetric shapes, ``None``
      entries for asymmetric ones;
    * ``stable``: lowest λ > 0; ``stability_index``: number of negative λ among
      those computed (0 stable, ≥ 1 a saddle);
    * ``stability_lowest_antisymmetric``: lowest λ of parity −1 (``None`` when
      no such mode is among the computed ones or the shape is asymmetric);
    * ``stability_elements``, ``stability_constraints``.

    Raises :class:`~vesfem.fem.newton.FEMConvergenceError` when the FEM solve fails.
    """
    point = analyse_point(shape, n_modes=n_modes, n_elements=n_elements, points=points)
    return {
        "stability_eigenvalues": [float(x) for x in point.eigenvalues],
        "stability_parities": list(point.parities),
        "stable": bool(point.stable),
        "stability_index": int(point.index),
        "stability_lowest_antisymmetric": point.lowest_antisymmetric,
        "stability_elements": int(point.elements),
        "stability_constraints": list(point.constraints),
    }


def stability_all_m(shape: Shape, m_max: int = DEFAULT_M_MAX, k: int = 4,
                    n_elements: int | None = None) -> dict:
    """The second variation against every azimuthal number m = 0 … ``m_max``
    (:func:`~vesfem.fem.spectrum.stability_spectrum`): ``{"stability_all_m": {...}}``
    with ``modes`` (per m its ``k`` lowest eigenvalues, rigid motions excluded),
    ``zero_modes``, ``stable`` (every eigenvalue of every m positive),
    ``unstable_modes``, ``elements`` and ``m_max``.  Same normalisation as
    :func:`stability_report` (a sphere gives C_l^(2) of (3.37) for every m ≤ l).
    ParameterError for a shape that did not converge."""
    out = stability_spectrum(shape, m=m_max, k=k, n_elements=n_elements).summary()
    return {"stability_all_m": {**{key: out[key] for key in ALL_M_KEYS}, "m_max": int(m_max)}}
