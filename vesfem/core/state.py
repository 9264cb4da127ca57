"""The solver's records: the state-vector layout, a warm start (Guess), what is held
fixed (Ensemble), the companion spheres of a multiplet and the typed SolverState a
collocation Shape carries.

The state vector of one contour segment on t ∈ [0, 1] (s = ℓ t) is
(ψ, J, γ, r, z, A, V, M, G, D): tangent angle, J = C_m + C_p, the conjugate γ, the
radius, the height and the running integrals of area, volume, M = ½∮(C1+C2) dA and
G = ½∮(C1+C2)² dA, and D = C_p − C_m (:mod:`vesfem.solver.equations`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vesfem.core.units import Units

PSI, J, GAMMA, R, Z, AREA, VOLUME, MEANCURV, BENDING, DIFF = range(10)
NSTATE = 10
# length dimension of each state row (how it scales when the unit of length changes)
LENGTH_POWERS = {PSI: 0, J: -1, GAMMA: -1, R: 1, Z: 1, AREA: 2, VOLUME: 3, MEANCURV: 1,
                 BENDING: 0, DIFF: -1}


@dataclass(frozen=True)
class Guess:
    """Initial (or warm-start) data for a solve.

    ``x`` is the shared mesh on t ∈ [0, 1]; ``y`` stacks the segment states
    (NSTATE = 10 rows for a symmetric half contour, 20 for north + reflected
    south, in the order of equations.py);
    ``lengths`` the segment arclengths; multipliers in solver length units.
    """

    x: np.ndarray
    y: np.ndarray
    lengths: tuple[float, ...]
    sigma_hat: float
    p: float
    q: float

    @property
    def symmetric(self) -> bool:
        return self.y.shape[0] == NSTATE

    def scaled(self, factor: float) -> Guess:
        """The same shape with all lengths multiplied by ``factor`` (units change)."""
        y = self.y.copy()
        for k in range(y.shape[0] // NSTATE):
            for row, power in LENGTH_POWERS.items():
                y[k * NSTATE + row] *= factor**power
        return Guess(self.x, y, tuple(factor * length for length in self.lengths),
                     self.sigma_hat / factor**2, self.p / factor**3, self.q / factor)

    def rows_on(self, x: np.ndarray) -> np.ndarray:
        """All rows on the mesh ``x`` by cubic (not-a-knot) interpolation; ``y`` itself
        on its own mesh."""
        if self.x.size == x.size and np.array_equal(self.x, x):
            return self.y
        from scipy.interpolate import make_interp_spline

        return make_interp_spline(self.x, self.y, k=3, axis=1)(x)


def combine(a: Guess, b: Guess, fa: float, fb: float, x: np.ndarray) -> Guess:
    """fa·a + fb·b on the mesh ``x``: the differences, secants, tangents and predictors
    of continuation."""
    def lin(u, v):
        return fa * u + fb * v

    return Guess(x, lin(a.rows_on(x), b.rows_on(x)),
                 tuple(lin(u, v) for u, v in zip(a.lengths, b.lengths, strict=True)),
                 lin(a.sigma_hat, b.sigma_hat), lin(a.p, b.p), lin(a.q, b.q))


@dataclass(frozen=True)
class Ensemble:
    """What is held fixed.

    ``"AV"``: area and volume, σ and p unknown; the targets are ``area`` and
    ``volume`` in solver units, by default 4π and 4πv/3 (R_A = 1 units).
    ``"sigma_p"``: the multipliers ``sigma_hat``, ``p`` (solver length units,
    C0 = 1 units when c0 = 1); A and V follow.
    ``"neck"``: ``p`` and the radius ``neck_radius`` of the junction (a neck
    when the junction is ``"neck"``; the waist of a symmetric half contour);
    σ̂ is unknown.  This parametrises a family of necked shapes by its neck
    radius a, as needed near a kissing boundary where σ(a) is flat.
    ``"neck_V"``: ``neck_radius`` and ``volume``, σ̂ and p unknown: a family
    at fixed volume parametrised by its neck radius (A follows).

    ``companions`` spheres of radius R(σ̂, p), the root ``companion_root``
    (+1 the larger, −1 the smaller) of the sphere line p R² = 2σ̂R + q
    (3.28), share the multipliers and take their part of the area and volume
    targets: the Euler body of a multiplet such as E+s or S+d₂ (section 3.4).
    """

    kind: str = "AV"
    sigma_hat: float | None = None
    p: float | None = None
    neck_radius: float | None = None
    area: float | None = None
    volume: float | None = None
    companions: int = 0
    companion_root: int = 1

    def __post_init__(self):
        needs = {"AV": (), "sigma_p": ("sigma_hat", "p"), "neck": ("p", "neck_radius"),
                 "neck_V": ("neck_radius", "volume")}
        if self.kind not in needs:
            raise ValueError(f"ensemble kind must be one of {', '.join(needs)}, got {self.kind!r}")
        missing = [name for name in needs[self.kind] if getattr(self, name) is None]
        if missing:
            raise ValueError(f"the {self.kind!r} ensemble needs {', '.join(missing)}")
        if self.companions and self.kind not in ("AV", "neck_V"):
            raise ValueError("companion spheres need a volume target (kind 'AV' or 'neck_V')")

    def companion_radius(self, sigma_hat: float, p: float, q: float) -> float:
        """R of the companion spheres: the chosen root of p R² − 2σ̂R − q = 0 (3.28)."""
        disc = sigma_hat * sigma_hat + p * q
        return (sigma_hat + self.companion_root * np.sqrt(max(disc, 0.0))) / p


@dataclass(frozen=True)
class CompanionSpheres:
    """The spheres that share a multiplet body's multipliers (solver units)."""

    count: int
    radius: float | None
    area: float
    volume: float


@dataclass(frozen=True)
class SolverState:
    """How a collocation solve produced its Shape: enough to warm-start the next solve.

    ``warm`` is the converged solution as a Guess in solver units, ``units`` the units
    the solve ran in and ``scale`` the factor that takes solver lengths to R_A = 1
    lengths (1 for a default (A, V) solve).
    """

    warm: Guess
    units: Units
    scale: float
    junction: float | str
    ensemble: Ensemble
    companions: CompanionSpheres
