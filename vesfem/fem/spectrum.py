"""Stability of an axisymmetric shape against every perturbation: all azimuthal numbers.

:func:`stability_spectrum` solves the eigenproblem of
:mod:`vesfem.fem.azimuthal` for m = 0, 1, …, m_max on one mesh and returns a
:class:`Spectrum`: the lowest eigenvalues of each m with the rigid motions set apart,
and the verdict (stable only if every eigenvalue of every m is positive).  R_A = 1
units, κ = 1; eigenvalues λ with Φ(X + ε δn N) − Φ(X) = λ ε² ∫ δn² dA / R_A⁴, so a
sphere gives C_l^(2) of (3.37).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vesfem.core.errors import ParameterError
from vesfem.core.shape import Shape
from vesfem.fem.azimuthal import (
    AzimuthalModes,
    MeridianFields,
    ModeMesh,
    azimuthal_modes,
    default_mode_elements,
    max_resolved_m,
)

__all__ = ["DEFAULT_M_MAX", "ZERO_MODE_TOL", "Spectrum", "stability_spectrum"]

#: Azimuthal numbers checked by default (``vesfem stability``, ``solve --stability``).
DEFAULT_M_MAX = 6
#: Largest |computed eigenvalue| of a rigid motion for which the discretisation is
#: called resolved.  The rigid motions are exact zero modes, so their computed
#: eigenvalues measure the eigenvalue error (1e-9 … 1e-7 on smooth shapes; about
#: 3e-3 at a neck of radius 2e-3 R_A, O(1) at 2e-5: ``docs/second_variation.md`` §9).
ZERO_MODE_TOL = 1e-2


@dataclass
class Spectrum:
    """The second variation of one shape for the azimuthal numbers ``m_values``.

    ``modes[i]`` holds the ``k`` lowest non-rigid eigenvalues of ``m_values[i]``
    (:class:`~vesfem.fem.azimuthal.AzimuthalModes`); ``n_elements`` the Hermite
    elements of the mesh.
    """

    shape: Shape = field(repr=False)
    m_values: tuple
    modes: list
    n_elements: int

    @property
    def stable(self) -> bool:
        """True only if every eigenvalue of every m is positive (rigid motions excluded)."""
        return all(np.all(md.eigenvalues > 0.0) for md in self.modes)

    @property
    def unstable_modes(self) -> list[tuple[int, float]]:
        """(m, λ) of every negative eigenvalue, lowest first."""
        out = [(md.m, float(x)) for md in self.modes for x in md.eigenvalues if x <= 0.0]
        return sorted(out, key=lambda item: item[1])

    @property
    def zero_modes(self) -> list[tuple[int, float]]:
        """(m, computed λ) of the rigid motions: ideally zero, off by the discretisation."""
        return [(md.m, float(x)) for md in self.modes for x in md.zero_modes]

    @property
    def zero_mode_error(self) -> float:
        """max |λ| of the rigid motions: the size of the eigenvalue error (0 if none)."""
        return max((abs(x) for _, x in self.zero_modes), default=0.0)

    @property
    def resolved(self) -> bool:
        """Whether the rigid motions come out as zero modes to ZERO_MODE_TOL, so that the
        verdict can be trusted for eigenvalues farther than that from zero."""
        return self.zero_mode_error <= ZERO_MODE_TOL

    @property
    def marginal_modes(self) -> list[tuple[int, float]]:
        """(m, λ) of eigenvalues within 10 zero-mode errors of zero: their sign, and so
        the verdict, is not certain at this resolution."""
        margin = 10.0 * self.zero_mode_error
        return [(md.m, float(x)) for md in self.modes for x in md.eigenvalues
                if abs(x) <= margin]

    @property
    def lowest(self) -> tuple[int, float]:
        """(m, λ) of the lowest non-rigid eigenvalue over all m."""
        return min(((md.m, md.lowest) for md in self.modes), key=lambda item: item[1])

    def of(self, m: int) -> AzimuthalModes:
        """The modes of azimuthal number ``m``."""
        return self.modes[self.m_values.index(m)]

    def summary(self, mode_shapes: bool = False, samples: int = 201) -> dict:
        """Plain numbers for ``--json``: ``modes``, ``zero_modes``, ``stable``,
        ``unstable_modes``, ``zero_mode_error``, ``resolved``, ``marginal_modes`` and the
        shape's multipliers (R_A = 1 units).  With
        ``mode_shapes`` every item of ``modes`` carries ``vectors``: for each
        eigenvalue the contour and the mode sampled at ``samples`` points,
        ``{"s", "r", "z", "psi", "delta_n"}`` (s from the north pole, ∫ δn² dA = 1)."""
        shape = self.shape
        modes = []
        fields = MeridianFields.of(shape) if mode_shapes else None
        s = np.linspace(0.0, shape.length, samples)
        for md in self.modes:
            item = {"m": md.m, "eigenvalues": [float(x) for x in md.eigenvalues]}
            if mode_shapes:
                f = fields.at(s)
                contour = {"s": s.tolist(), "r": f["r"].tolist(), "z": f["z"].tolist(),
                           "psi": f["psi"].tolist()}
                item["vectors"] = [dict(contour, delta_n=row.tolist())
                                   for row in md.evaluate(s)]
            modes.append(item)

        def f(x):
            return None if x is None else float(x)

        return {
            "model": shape.model.name, "branch": shape.branch, "v": f(shape.v),
            "modes": modes,
            "zero_modes": [{"m": m, "eigenvalue": x} for m, x in self.zero_modes],
            "stable": self.stable,
            "unstable_modes": [{"m": m, "eigenvalue": x} for m, x in self.unstable_modes],
            "zero_mode_error": self.zero_mode_error, "resolved": self.resolved,
            "marginal_modes": [{"m": m, "eigenvalue": x} for m, x in self.marginal_modes],
            "sigma": f(shape.sigma), "pressure": f(shape.pressure), "c0": f(shape.c0),
            "m": f(shape.m), "m0": f(shape.m0), "alpha": f(shape.alpha),
            "energy": f(shape.energy), "elements": int(self.n_elements),
        }


def _m_values(m) -> tuple[int, ...]:
    values = tuple(range(m + 1)) if isinstance(m, (int, np.integer)) else tuple(m)
    if not values:
        raise ParameterError("m: give at least one azimuthal number")
    for x in values:
        if not isinstance(x, (int, np.integer)) or x < 0:
            raise ParameterError(f"m (azimuthal number) must be an integer >= 0, got {x!r}")
    return tuple(sorted(set(int(x) for x in values)))


def stability_spectrum(shape: Shape, m=DEFAULT_M_MAX, k: int = 4,
                       n_elements: int | None = None) -> Spectrum:
    """The lowest ``k`` eigenvalues of every azimuthal number of ``shape``.

    ``m`` is m_max (all of 0 … m_max) or an iterable of azimuthal numbers.  One
    Hermite mesh serves every m: ``n_elements`` defaults to
    :func:`~vesfem.fem.azimuthal.default_mode_elements` for the largest m.

    >>> import vesfem
    >>> from vesfem.fem.spectrum import stability_spectrum
    >>> shape = vesfem.solve_shape(vesfem.Model("sc", v=0.8, c0=0.0), "prolate")
    >>> spec = stability_spectrum(shape, m=3)
    >>> spec.stable, max(abs(x) for _, x in spec.zero_modes) < 1e-5
    (True, True)
    """
    values = _m_values(m)
    if not shape.converged:
        raise ParameterError("shape: the solve did not converge, so it has no second variation")
    n = default_mode_elements(shape, max(values)) if n_elements is None else int(n_elements)
    if max(values) > max(1, max_resolved_m(shape, n)):
        raise ParameterError(f"m = {max(values)} is not resolved by {n} elements: m must be "
                             f"<= {max_resolved_m(shape, n)} (give more elements)")
    mesh = ModeMesh(shape, n)
    modes = [azimuthal_modes(shape, mm, k, mesh=mesh) for mm in values]
    return Spectrum(shape=shape, m_values=values, modes=modes, n_elements=n)
