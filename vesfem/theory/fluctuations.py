"""Thermal fluctuations of a quasi-spherical vesicle: Milner and Safran, Phys. Rev. A 36,
4371 (1987).

Conventions (lengths in units of the radius R, here R = R_A = 1; κ in units of k_BT):

* R(Ω) = R [1 + u(Ω)], u = Σ_{l,m} u_lm Y_lm with *real* orthonormal harmonics
  Y_l0 = N_l0 P_l(cos θ), Y^c_lm = √2 N_lm P_l^m(cos θ) cos mφ, Y^s_lm = √2 N_lm P_l^m sin mφ
  (m ≥ 1), N_lm² = (2l + 1)/(4π) · (l − m)!/(l + m)!, so the normal displacement
  δn = R u has ∫ δn² dA = R⁴ Σ u_lm².
* To second order, at effective tension σ̄ = ΣR²/κ, F = (κ/2) Σ (l−1)(l+2)[l(l+1) + σ̄] u_lm²
  and equipartition gives (MS1)

      ⟨u_lm²⟩ = k_BT / (κ (l − 1)(l + 2)[l(l + 1) + σ̄]),   l ≥ 2

  (l = 0 is fixed by the volume, l = 1 are translations).  In the normalisation of
  :mod:`vesfem.fem.azimuthal` (∫ δn² dA = 1, R = 1) the sphere mode Y_lm has the
  eigenvalue λ_l = ½(l−1)(l+2)[l(l+1) + σ̄] (3.37), so (MS1) is ⟨a²⟩ = k_BT/(2κλ_l).
* At the equator θ = π/2, h(φ) = δn = Σ_{m∈ℤ} h_m e^{imφ}, h_m = (1/2π)∮ h e^{−imφ} dφ
  (complex Fourier coefficients of a real h, |h_−m| = |h_m|), and (MS2)

      ⟨|h_m|²⟩ / R² = Σ_{l ≥ max(|m|, 2)} N_lm² P_l^m(0)² ⟨u_lm²⟩,

  since a real mode √2 N_lm P_l^m(0) u^c_lm cos mφ adds ⟨(u^c)²⟩ N_lm² P_l^m(0)²/2 to
  ⟨|h_m|²⟩ and its sin partner the same.  The sphere is isotropic, so (MS2) is the
  spectrum of any great circle, the section through the axis included.
* With a spontaneous curvature c0 (R_A = 1) a sphere of tension σ has (3.37) with
  σ̄ = σ + c0²/2 − 2c0 (:func:`effective_tension`).

P_l^m(0) = (−1)^((l−m)/2) (l+m−1)!!/(l−m)!! for l + m even and 0 otherwise, whence
(:func:`equator_weight`) N_lm² P_l^m(0)² = (2l+1)/(4π) · (l−m)!(l+m)! / (4^l
[((l+m)/2)!]² [((l−m)/2)!]²), evaluated through log-gamma.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.special import gammaln

from vesfem.core.errors import ParameterError, finite, integer
from vesfem.theory._arrays import scalar_or_array

__all__ = ["effective_tension", "equator_weight", "mode_amplitude", "equatorial_spectrum",
           "mean_square_displacement", "L_SUM"]

#: Terms of (MS2) beyond l = max(m, 2) + L_SUM are below 1e-11 of the first (they fall as l⁻⁴).
L_SUM = 4000


def effective_tension(sigma, c0=0.0) -> float:
    """σ̄ of (MS1) for a sphere of tension σ and spontaneous curvature c0 (R_A = 1 units):
    σ̄ = σ + c0²/2 − 2c0, which makes (3.37) read ½(l−1)(l+2)[l(l+1) + σ̄]."""
    s, c = finite("sigma", sigma), finite("c0", c0)
    return s + 0.5 * c * c - 2.0 * c


def _check(tension, kappa) -> tuple[float, float]:
    t = finite("tension", tension)
    k = finite("kappa", kappa, minimum=0.0, strict=True)
    if not t > -6.0:
        raise ParameterError(f"tension σ̄ must be > -6 (below, the l = 2 modes of the sphere "
                             f"are unstable and (MS1) has no equilibrium), got {t:g}")
    return t, k


def equator_weight(l, m):
    """N_lm² P_l^m(0)², the weight of the mode (l, m) at the equator in (MS2); 0 for l + m
    odd or l < |m|."""
    m = abs(int(m))
    ell = np.asarray(l, dtype=int)
    out = np.zeros(ell.shape, float)
    ok = (ell >= m) & ((ell + m) % 2 == 0)
    le = ell[ok].astype(float)
    log_w = (gammaln(le - m + 1) + gammaln(le + m + 1) - le * math.log(4.0)
             - 2.0 * gammaln((le + m) / 2 + 1) - 2.0 * gammaln((le - m) / 2 + 1))
    out[ok] = (2 * le + 1) / (4 * math.pi) * np.exp(log_w)
    return scalar_or_array(out)


def mode_amplitude(l, tension, kappa):
    """⟨u_lm²⟩ of (MS1) (the same for every m ≤ l), R = 1; l ≥ 2."""
    t, k = _check(tension, kappa)
    ell = np.asarray(l, dtype=float)
    if np.any(ell < 2) or np.any(ell != np.round(ell)):
        raise ParameterError(f"l must be an integer >= 2, got {l!r}")
    return scalar_or_array(1.0 / (k * (ell - 1) * (ell + 2) * (ell * (ell + 1) + t)))


def equatorial_spectrum(m, tension, kappa, l_max: int | None = None):
    """⟨|h_m|²⟩/R² of (MS2) at the equator (or any great circle) for each m (an integer or
    an array), summed over max(|m|, 2) ≤ l ≤ ``l_max`` (default max(|m|, 2) + L_SUM)."""
    t, k = _check(tension, kappa)
    ms = np.atleast_1d(np.asarray(m, dtype=int))
    out = np.empty(ms.shape, float)
    for i, mm in enumerate(ms):
        lo = max(abs(int(mm)), 2)
        hi = lo + L_SUM if l_max is None else integer("l_max", l_max, 0)
        ell = np.arange(lo, hi + 1)
        out[i] = float(np.sum(equator_weight(ell, mm) * mode_amplitude(ell, t, k))) \
            if len(ell) else 0.0
    return scalar_or_array(out if np.ndim(m) else out[0])


def mean_square_displacement(tension, kappa, l_max: int = L_SUM) -> float:
    """⟨δn²⟩/R² at any point of the sphere: Σ_{l=2}^{l_max} (2l + 1)/(4π) ⟨u_l²⟩ (MS1, with
    Σ_m Y_lm² = (2l + 1)/4π)."""
    t, k = _check(tension, kappa)
    ell = np.arange(2, integer("l_max", l_max, 2) + 1)
    return float(np.sum((2 * ell + 1) / (4 * math.pi) * mode_amplitude(ell, t, k)))
