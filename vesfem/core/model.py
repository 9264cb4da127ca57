"""Curvature models (SC, ΔA, ADE): their parameters, validation and energies.

A Model is one model at one state point, in one unit system (:mod:`vesfem.core.units`).
In R_A = 1 units (the default): v = V/(4π/3), c0 = C0 R_A, m = M/R_A,
m0 = ΔA0/(2 D R_A), α = κ̄/κ.  In C0 = 1 units c0 is 1 by definition, m and m0 are in
units of 1/C0, and v may be left out: the area and volume targets then come from the
solve's ensemble (chapter 3 works at given (V, Δ)).

All three models lead to the same shape equations with a multiplier q coupled to M
(:mod:`vesfem.solver.equations`): SC fixes q = −2 c0; ΔA fixes M = m and leaves q
free; ADE has q = −2 c0 + α (M − m0)/R_A², the derivative of (4.14) with respect to M.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from vesfem.core.errors import ParameterError, finite
from vesfem.core.units import FOUR_PI, Units, convert

MODELS = ("sc", "da", "ade")


@dataclass(frozen=True)
class Model:
    """A model and its reduced parameters at one state point.

    ``m`` is the prescribed area difference M (ΔA model only), ``m0`` and ``alpha``
    the ADE parameters of (4.14); lengths are in ``units``.

    >>> Model("sc", v=0.8, c0=1.5).q_fixed
    -3.0
    >>> Model("ade", v=0.9, c0=2.0, m0=13.0, alpha=1.4).in_c0_units().m0
    26.0
    """

    name: str
    v: float | None
    c0: float = 0.0
    m: float | None = None
    m0: float | None = None
    alpha: float | None = None
    units: Units = Units.R_A

    def __post_init__(self):
        if self.name not in MODELS:
            raise ParameterError(f"model must be one of {', '.join(MODELS)}, got {self.name!r}")
        if not isinstance(self.units, Units):
            raise ParameterError(f"units must be a vesfem Units, got {self.units!r}")
        # numbers given as strings or ints are stored as the floats they were validated as
        for name in ("v", "c0", "m", "m0", "alpha"):
            value = getattr(self, name)
            if value is not None or (name == "v" and self.units is Units.R_A):
                object.__setattr__(self, name, finite(name, value))
        if self.v is not None and not 0.0 < self.v <= 1.0:
            raise ParameterError(f"v (reduced volume) must lie in (0, 1], got {self.v}")
        if self.units is Units.C0 and self.c0 != 1.0:
            raise ParameterError(f"in C0 = 1 units c0 is 1, got c0 = {self.c0}")
        if self.name == "da":
            if self.m is None:
                raise ParameterError("the ΔA model needs m (reduced area difference M/R_A)")
            if self.units is Units.C0:
                raise ParameterError("the ΔA model has no spontaneous curvature: use R_A = 1 units")
            if self.c0 != 0.0:
                raise ParameterError("the ΔA model has no spontaneous curvature: c0 must be 0")
        if self.name == "ade":
            if self.m0 is None or self.alpha is None:
                raise ParameterError("the ADE model needs m0 and alpha")
            if not self.alpha > 0.0:
                raise ParameterError(f"alpha must be > 0, got {self.alpha}")

    # --- unit systems ----------------------------------------------------------
    def in_c0_units(self) -> Model:
        """The same model in C0 = 1 units, where R_A has the length c0 (needs c0 > 0)."""
        if self.units is Units.C0:
            return self
        if not self.c0 > 0.0:
            raise ParameterError(f"c0 must be > 0 to use C0 = 1 units, got {self.c0}")
        return replace(self, c0=1.0, m=convert(self.m, 1, self.c0),
                       m0=convert(self.m0, 1, self.c0), units=Units.C0)

    def in_r_a_units(self, length_of_r_a: float, v: float | None = None) -> Model:
        """The model in R_A = 1 units for a shape whose R_A has the length ``length_of_r_a``
        in this model's units, at reduced volume ``v`` (default: the model's own v).

        This is how a solve that did not fix A = 4π (C0 = 1 units, or multipliers held
        fixed) reports its model: c0 → c0 R_A, m → m/R_A, m0 → m0/R_A.
        """
        if not length_of_r_a > 0.0:
            raise ParameterError(f"length_of_r_a must be > 0, got {length_of_r_a}")
        inverse = 1.0 / length_of_r_a
        return replace(self, v=self.v if v is None else v, c0=self.c0 * length_of_r_a,
                       m=convert(self.m, 1, inverse), m0=convert(self.m0, 1, inverse),
                       units=Units.R_A)

    # --- constraints and multipliers ---------------------------------------------
    @property
    def q_fixed(self) -> float | None:
        """The M-multiplier q when the model fixes it (SC: −2 c0), else None."""
        return -2.0 * self.c0 if self.name == "sc" else None

    @property
    def area(self) -> float:
        """The area target A = 4π (R_A = 1 units only)."""
        self._need_r_a_units("area")
        return FOUR_PI

    @property
    def volume(self) -> float:
        """The volume target V = 4πv/3 (R_A = 1 units only)."""
        self._need_r_a_units("volume")
        return FOUR_PI * self.v / 3.0

    def _need_r_a_units(self, what: str) -> None:
        if self.units is not Units.R_A:
            raise ParameterError(f"a C0 = 1 model has no {what} target of its own: give the "
                                 "ensemble explicit area and volume targets")

    def sigma_from_hat(self, sigma_hat: float) -> float:
        """σ from the shape-equation tension σ̂ = σ + c0²/2."""
        return sigma_hat - 0.5 * self.c0**2

    def sigma_hat(self, sigma: float) -> float:
        return sigma + 0.5 * self.c0**2

    def q_condition(self, q: float, mean_curvature_integral: float, area: float) -> float:
        """Residual of the model's condition on q, in the model's units.

        ΔA: M = m.  ADE: ∂W/∂M = 0 with W of (4.14) written for any length unit,
        W = G − 2 c0 M + ½ c0² A + 2π α (M − m0)²/A, i.e. q = −2 c0 + 4π α (M − m0)/A.
        """
        if self.name == "da":
            return mean_curvature_integral - self.m
        if self.name == "ade":
            excess = mean_curvature_integral - self.m0
            return q + 2.0 * self.c0 - FOUR_PI * self.alpha * excess / area
        raise AssertionError("SC fixes q")

    def energy(self, bending: float, mean_curvature_integral: float, area: float) -> float:
        """The model energy in κ units: E (2.29), G (2.30) or W (4.14).

        In R_A = 1 units (A = 4π) W = G − 2 c0 m + 2π c0² + (α/2)(m − m0)².
        """
        if self.name == "da":
            return bending
        e = bending - 2.0 * self.c0 * mean_curvature_integral + 0.5 * self.c0**2 * area
        if self.name == "ade":
            e += 2.0 * math.pi * self.alpha * (mean_curvature_integral - self.m0) ** 2 / area
        return e


SC_C0_UNITS = Model("sc", v=None, c0=1.0, units=Units.C0)
"""The SC model in C0 = 1 units (chapter 3): its state comes from the solve's ensemble."""
