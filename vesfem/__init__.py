"""vesfem: equilibrium shapes and shape transitions of fluid lipid-bilayer vesicles.

The public API, in the order data flows through the package::

    >>> import vesfem
    >>> model = vesfem.Model("sc", v=0.8, c0=0.0)          # R_A = 1 units
    >>> shape = vesfem.solve_shape(model, "prolate")
    >>> shape.energy > 8 * 3.141592653589793                # above the sphere's 8π
    True

Names are imported on first use, so ``import vesfem`` (and the command line's
``--help``) stays fast.  Units, signs and reduced variables: ``docs/CONVENTIONS.md``.
"""
from __future__ import annotations

import importlib

__version__ = "0.2.0"

_API = {
    # core: the model, its units, the records and the errors
    "Model": "vesfem.core.model",
    "SC_C0_UNITS": "vesfem.core.model",
    "Units": "vesfem.core.units",
    "from_chapter3": "vesfem.core.units",
    "to_chapter3": "vesfem.core.units",
    "Contour": "vesfem.core.contour",
    "Shape": "vesfem.core.shape",
    "SolverState": "vesfem.core.state",
    "Ensemble": "vesfem.core.state",
    "Guess": "vesfem.core.state",
    "ParameterError": "vesfem.core.errors",
    "ConvergenceError": "vesfem.core.errors",
    # solver: one shape, and a branch followed in a parameter
    "solve": "vesfem.solver.collocation",
    "solve_shape": "vesfem.solver.branches",
    "BRANCHES": "vesfem.core.defaults",
    "follow": "vesfem.solver.continuation",
    "arclength_path": "vesfem.solver.arclength",
    "trace_branch": "vesfem.solver.arclength",
    # fem: the scikit-fem cross-check and the stability of a shape (every m)
    "fem_report": "vesfem.fem.cross_check",
    "stability_report": "vesfem.fem.cross_check",
    "stability_spectrum": "vesfem.fem.spectrum",
    "Spectrum": "vesfem.fem.spectrum",
    "azimuthal_modes": "vesfem.fem.azimuthal",
    "thermal_fluctuations": "vesfem.fem.fluctuations",
    # phases: the fixed-volume sequence of chapter 3 and the SC phase diagram
    "necked_shape": "vesfem.phases.fixed_volume.necked",
    "necked_near_kissing": "vesfem.phases.fixed_volume.necked",
    "fixed_volume_sequence": "vesfem.phases.fixed_volume.sequence",
    "load_phase_points": "vesfem.phases.fixed_volume.store",
    "phase_diagram": "vesfem.phases.fixed_volume.diagram",
    # sweeps: many points into a results database
    "sweep": "vesfem.sweeps.runner",
    "load_results": "vesfem.sweeps.results",
    # io and viz: meshes and pictures
    "write_contour": "vesfem.io.files",
    "read_contour": "vesfem.io.files",
    "write_surface": "vesfem.io.files",
    "revolve": "vesfem.io.surface",
    "render_shape": "vesfem.viz.scene",
    "export_html": "vesfem.viz.scene",
    "plot_contour": "vesfem.viz.plots",
    "explore": "vesfem.explorer",
    # fitting: measured outlines (microscope) to a model state
    "fit_outlines": "vesfem.fitting.ensemble",
    "read_outlines": "vesfem.io.outlines",
    "read_frames": "vesfem.io.images",
    "find_outline": "vesfem.io.images",
}

__all__ = ["__version__", *_API]


def __getattr__(name: str):
    if name in _API:
        value = getattr(importlib.import_module(_API[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'vesfem' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
