"""Thermal fluctuations of a solved axisymmetric shape, from its spectrum of every m.

The normal modes of :mod:`vesfem.fem.azimuthal` are δn = u_j(s) cos mφ (and, for m ≥ 1,
the partner u_j(s) sin mφ with the same eigenvalue), normalised ∫ δn² dA = 1 in R_A = 1
units, with Φ(X + a δn N) − Φ(X) = κ λ_j a².  Equipartition with κ in units of k_BT:

    (F1)  ⟨a_j²⟩ = k_BT / (2 κ λ_j)                      (each of cos and sin for m ≥ 1),
    (F2)  ⟨δn²⟩(s) = Σ_j ⟨a_j²⟩ u_j(s)²                   (independent of φ),
    (F3)  ∫ ⟨δn²⟩ dA = Σ_j g_j ⟨a_j²⟩,   g_j = 1 (m = 0), 2 (m ≥ 1)   (Parseval),

all lengths in R_A.  The sums run over every mode below a spectral cut-off Λ_c, which
the computed m = 0 … m_max, k modes per m cover (:func:`spectral_cutoff`); the rest is
estimated from Weyl's law on a surface of area A, N(λ) ≈ (A/4π) K² with λ ≈ ½K⁴:

    (F4)  Σ_{λ_j > Λ_c} g_j ⟨a_j²⟩ ≈ A k_BT / (4π κ √(2Λ_c)).

What a microscope sees:

* the *axis section* φ = 0 ∪ φ = π, a closed curve of length 2L parametrised by
  ϑ = πs/L on φ = 0 and ϑ = 2π − πs/L on φ = π (proportional to its arclength; the
  polar angle on a sphere).  Only the cos modes move it, with the factor (−1)^m on the
  φ = π half: h(ϑ) = Σ_j a_j g_j(ϑ), and (F5) ⟨|h_q|²⟩ = Σ_j ⟨a_j²⟩ |ĝ_j(q)|², with the
  complex Fourier coefficient h_q = (1/2π)∮ h e^{−iqϑ} dϑ;
* the *equator* s_eq (the widest point, r' = 0) for quasi-spherical shapes:
  h(φ) = δn(s_eq, φ) = Σ_m h_m e^{imφ} and (F6) ⟨|h_m|²⟩ = w_m Σ_j ⟨a_j²⟩ u_j(s_eq)²
  over the modes of that m, w_0 = 1, w_m = ½ (the cos and sin partners each add ¼).

Near the sphere these are Milner and Safran's (:mod:`vesfem.theory.fluctuations`) at the
effective tension σ̄ = σ̂ + q of the shape's multipliers (σ + c0²/2 − 2c0 for SC).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from vesfem.core.errors import ParameterError, finite
from vesfem.core.shape import Shape
from vesfem.fem.azimuthal import MeridianFields, multipliers
from vesfem.fem.spectrum import Spectrum, stability_spectrum
from vesfem.theory import fluctuations as ms

__all__ = ["DEFAULT_M_MAX", "DEFAULT_K", "QUASI_SPHERICAL_V", "Fluctuations",
           "thermal_fluctuations", "spectral_cutoff", "milner_safran_tension"]

#: Azimuthal numbers and modes per m of ``vesfem fluctuations`` by default: the sums
#: (F2)-(F5) then hold every mode below Λ_c ≈ λ(l = 24) of a sphere, ≈ 0.3 % left out.
DEFAULT_M_MAX = 24
DEFAULT_K = 24
#: Reduced volumes at and above which a shape counts as quasi-spherical (the equatorial
#: spectrum and Milner–Safran's values are reported; their deviation is O(√(1 − v))).
QUASI_SPHERICAL_V = 0.95
#: Λ_c sits this fraction below the eigenvalues that bound it, so that a degenerate level
#: (a sphere's l) is either wholly in the sums or wholly out.
CUTOFF_MARGIN = 1e-3
#: Points per half of the axis section for the Fourier transform (F5).
SECTION_POINTS = 512


def milner_safran_tension(shape: Shape) -> float:
    """σ̄ = σ̂ + q (R_A = 1), any model: the tension of Milner–Safran's (MS1) for a sphere with the
    shape's multipliers ((3.37): σ + c0²/2 − 2c0 for SC)."""
    sigma_hat, _, q = multipliers(shape)
    return float(sigma_hat + q)


def spectral_cutoff(spectrum: Spectrum) -> float:
    """Λ_c: every mode with λ < Λ_c is among the computed ones, assuming the lowest
    eigenvalue beyond m_max lies above that of m_max.  Needs m = 0 … m_max."""
    values = spectrum.m_values
    if values != tuple(range(max(values) + 1)):
        raise ParameterError(f"m: the fluctuation sums need every m = 0 ... m_max, got {values}")
    top = [float(md.eigenvalues[-1]) for md in spectrum.modes]
    return (1.0 - CUTOFF_MARGIN) * min(min(top), float(spectrum.modes[-1].eigenvalues[0]))


@dataclass
class Fluctuations:
    """Equipartition (F1)-(F6) over the modes of ``spectrum`` at κ = ``kappa`` k_BT."""

    spectrum: Spectrum = field(repr=False)
    kappa: float
    cutoff: float
    fields: MeridianFields = field(repr=False)

    @property
    def shape(self) -> Shape:
        return self.spectrum.shape

    def amplitudes(self, m: int) -> np.ndarray:
        """⟨a²⟩ = 1/(2κλ) (F1) of the computed modes of azimuthal number m, R_A² units."""
        return 1.0 / (2.0 * self.kappa * self.spectrum.of(m).eigenvalues)

    def in_sum(self, m: int) -> np.ndarray:
        """Which modes of m lie below the cut-off Λ_c (and so enter (F2)-(F5))."""
        return self.spectrum.of(m).eigenvalues < self.cutoff

    @property
    def modes_summed(self) -> int:
        """Modes in the sums, each sin partner counted (Σ g_j)."""
        return int(sum((1 if md.m == 0 else 2) * np.sum(self.in_sum(md.m))
                       for md in self.spectrum.modes))

    @property
    def total(self) -> float:
        """∫ ⟨δn²⟩ dA = Σ g_j ⟨a_j²⟩ below Λ_c (F3), R_A⁴ units."""
        return float(sum((1 if md.m == 0 else 2) * np.sum(self.amplitudes(md.m)[self.in_sum(md.m)])
                         for md in self.spectrum.modes))

    @property
    def truncation(self) -> float:
        """The Weyl estimate (F4) of what the modes above Λ_c add to :attr:`total`."""
        return self.shape.area / (4.0 * math.pi * self.kappa * math.sqrt(2.0 * self.cutoff))

    def mean_square_normal(self, s) -> np.ndarray:
        """⟨δn²⟩(s) of (F2) at arclengths ``s`` (R_A² units), truncated at Λ_c; the modes
        above add about :attr:`truncation` / A everywhere (local Weyl law)."""
        s = np.asarray(s, float)
        out = np.zeros(s.shape)
        for md in self.spectrum.modes:
            keep = self.in_sum(md.m)
            if np.any(keep):
                u = md.evaluate(s.ravel())[keep]
                out += (self.amplitudes(md.m)[keep] @ (u * u)).reshape(s.shape)
        return out

    @property
    def q_cutoff(self) -> int:
        """The highest section order the truncated sums resolve: the Weyl wavenumber
        (2Λ_c)^(1/4) of the cut-off times L/π (the section's 2L over 2π)."""
        return int((2.0 * self.cutoff) ** 0.25 * self.shape.length / math.pi)

    def section_spectrum(self, q_max: int) -> np.ndarray:
        """⟨|h_q|²⟩ (F5) of the axis section for q = 0 … q_max (R_A² units); orders
        above :attr:`q_cutoff` lose the modes beyond Λ_c."""
        n = SECTION_POINTS
        length = self.shape.length
        s = length * np.arange(n + 1) / n            # φ = 0 from the north pole
        out = np.zeros(q_max + 1)
        for md in self.spectrum.modes:
            keep = self.in_sum(md.m)
            if not np.any(keep):
                continue
            u = md.evaluate(s)[keep]
            back = (-1.0) ** md.m * u[:, n:0:-1]      # φ = π, south pole to s_1
            g = np.concatenate([u[:, :n], back], axis=1)
            ghat = np.fft.rfft(g, axis=1)[:, : q_max + 1] / (2 * n)
            out += self.amplitudes(md.m)[keep] @ np.abs(ghat) ** 2
        return out

    @property
    def s_equator(self) -> float:
        """Arclength of the widest point (r' = cos ψ = 0 at the largest r)."""
        s = np.asarray(self.shape.s, float)
        i = int(np.argmax(self.shape.r))
        lo, hi = s[max(i - 1, 0)], s[min(i + 1, len(s) - 1)]
        res = minimize_scalar(lambda x: -float(self.fields.r(x)), bounds=(lo, hi),
                              method="bounded", options={"xatol": 1e-12})
        return float(res.x)

    def equatorial_spectrum(self) -> np.ndarray:
        """⟨|h_m|²⟩ (F6) at the equator for every computed m, from all k modes of that m
        (R_A² units)."""
        s_eq = np.array([self.s_equator])
        out = []
        for md in self.spectrum.modes:
            u = md.evaluate(s_eq)[:, 0]
            out.append((1.0 if md.m == 0 else 0.5) * float(self.amplitudes(md.m) @ (u * u)))
        return np.array(out)

    @property
    def quasi_spherical(self) -> bool:
        return float(self.shape.v) >= QUASI_SPHERICAL_V

    def milner_safran(self, orders) -> np.ndarray | None:
        """(MS2) at the shape's effective tension for the Fourier orders ``orders`` (R_A²
        units), or None where σ̄ ≤ −6 (no quasi-spherical equilibrium)."""
        tension = milner_safran_tension(self.shape)
        if not tension > -6.0:
            return None
        return np.atleast_1d(ms.equatorial_spectrum(np.asarray(orders), tension, self.kappa))

    def summary(self, samples: int = 101, q_max: int = 16) -> dict:
        """Plain numbers for ``vesfem fluctuations --json`` (R_A = 1 units, κ in k_BT)."""
        shape = self.shape
        modes = [{"m": md.m, "eigenvalues": md.eigenvalues.tolist(),
                  "mean_square_amplitudes": self.amplitudes(md.m).tolist(),
                  "multiplicity": 1 if md.m == 0 else 2,
                  "in_sum": self.in_sum(md.m).tolist()} for md in self.spectrum.modes]
        s = np.linspace(0.0, shape.length, samples)
        f = self.fields.at(s)
        q = np.arange(q_max + 1)
        section = self.section_spectrum(q_max)
        ms_q = self.milner_safran(q) if self.quasi_spherical else None
        equator = None
        if self.quasi_spherical:
            m = np.array(self.spectrum.m_values)
            s_eq = self.s_equator
            ms_m = self.milner_safran(m)
            equator = {"s": s_eq, "r": float(self.fields.r(s_eq)), "m": m.tolist(),
                       "mean_square": self.equatorial_spectrum().tolist(),
                       "milner_safran": None if ms_m is None else ms_m.tolist(),
                       "modes_per_m": int(self.spectrum.modes[0].eigenvalues.size)}
        return {
            "model": shape.model.name, "branch": shape.branch, "v": float(shape.v),
            "c0": float(shape.c0), "sigma": float(shape.sigma),
            "pressure": float(shape.pressure), "energy": float(shape.energy),
            "kappa": self.kappa, "effective_tension": milner_safran_tension(shape),
            "m_max": max(self.spectrum.m_values),
            "k": int(self.spectrum.modes[0].eigenvalues.size),
            "elements": int(self.spectrum.n_elements),
            "modes": modes, "cutoff": self.cutoff, "modes_summed": self.modes_summed,
            "total_mean_square": self.total, "truncation_estimate": self.truncation,
            "mean_square_normal_average": self.total / shape.area,
            "contour": {"s": s.tolist(), "r": f["r"].tolist(), "z": f["z"].tolist(),
                        "mean_square_normal": self.mean_square_normal(s).tolist()},
            "section_spectrum": {"q": q.tolist(), "mean_square": section.tolist(),
                                 "q_cutoff": self.q_cutoff,
                                 "milner_safran": None if ms_q is None else ms_q.tolist()},
            "quasi_spherical": self.quasi_spherical,
            "equatorial_spectrum": equator,
        }


def thermal_fluctuations(shape: Shape, kappa: float, m: int = DEFAULT_M_MAX,
                         k: int = DEFAULT_K, n_elements: int | None = None, *,
                         spectrum: Spectrum | None = None) -> Fluctuations:
    """The fluctuation spectra (F1)-(F6) of a converged, stable ``shape`` at bending
    rigidity ``kappa`` (in k_BT, > 0), from m = 0 … ``m`` with ``k`` modes each (or a
    ready ``spectrum`` of every m = 0 … m_max).

    ParameterError for κ ≤ 0, a shape that did not converge, or one with a negative
    eigenvalue (no thermal equilibrium about it: the message names the mode).

    >>> import vesfem
    >>> from vesfem.fem.fluctuations import thermal_fluctuations
    >>> shape = vesfem.solve_shape(vesfem.Model("sc", v=0.95, c0=0.0), "prolate")
    >>> fl = thermal_fluctuations(shape, kappa=20.0, m=8, k=8)
    >>> fl.total > 0 and fl.truncation < fl.total
    True
    """
    kappa = finite("kappa", kappa, minimum=0.0, strict=True)
    if spectrum is None:
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 0:
            raise ParameterError(f"m (m_max) must be an integer >= 0, got {m!r}")
        spectrum = stability_spectrum(shape, m=int(m), k=k, n_elements=n_elements)
    if not spectrum.stable:
        mm, lam = spectrum.unstable_modes[0]
        raise ParameterError(f"shape: unstable to m = {mm} (λ = {lam:.6g}): thermal amplitudes "
                             "k_BT/(2κλ) need every λ > 0")
    return Fluctuations(spectrum=spectrum, kappa=kappa, cutoff=spectral_cutoff(spectrum),
                        fields=MeridianFields.of(spectrum.shape))
