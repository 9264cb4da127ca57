"""Φ of a perturbed axisymmetric surface by brute-force 3D quadrature (a test helper).

The independent check of :mod:`vesfem.fem.azimuthal`: the revolved surface
X0(s, φ) = (r cos φ, r sin φ, z) is displaced along its outward normal,
X = X0 + ε u(s) cos(mφ) N, and

    Φ = ½∫(C1 + C2)² dA + σ̂ A − p V + q M,   M = ½∫(C1 + C2) dA,   V = ⅓∫ X·n dA,

(plus 2πα(M − M(0))²/A for ADE, the part of its area-difference energy that the
linear q M leaves out) is integrated over (s, φ) with generic differential
geometry: the metric E, F, G and the second fundamental form L, M, N of X come from
X_s, X_φ, X_ss, X_sφ, X_φφ, and C1 + C2 = −(E N − 2F M + G L)/(EG − F²) with the
unit normal n = X_s × X_φ/|X_s × X_φ| (outward: both curvatures of a sphere are
positive).  Nothing here uses the second-variation formula of azimuthal.py: the base
derivatives are r' = cos ψ, z' = −sin ψ, ψ' = C_m and ψ'' = dC_m/ds of the shape's
splines, the perturbation enters only through u, u', u''.

s: Gauss–Legendre on every interval between the breakpoints (the mode mesh and the
spline knots, where u'' and dC_m/ds have kinks; no point at a pole, where r = 0);
φ: the uniform rule, spectrally exact for the periodic integrand.  λ is recovered
from the second difference of Φ in ε, summed point by point so that the O(1)
densities cancel before they are added up.  R_A = 1 units, κ = 1.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vesfem.fem.azimuthal import MeridianFields


@dataclass(frozen=True)
class Trial:
    """A perturbation u(s) cos(mφ): u, u', u'' at the quadrature arclengths."""

    m: int
    u: np.ndarray
    du: np.ndarray
    ddu: np.ndarray

    def __add__(self, other: Trial) -> Trial:
        assert self.m == other.m
        return Trial(self.m, self.u + other.u, self.du + other.du, self.ddu + other.ddu)

    def __mul__(self, c: float) -> Trial:
        return Trial(self.m, c * self.u, c * self.du, c * self.ddu)

    __rmul__ = __mul__


class SurfaceQuadrature:
    """The (s, φ) quadrature of one shape with multipliers (σ̂, p, q).

    ``breaks``: arclengths between which u'' and the base fields are smooth;
    ``alpha``: the ADE modulus (None otherwise), ``area`` the base area for its term.
    """

    def __init__(self, fields: MeridianFields, breaks, multipliers, *, n_gauss: int = 6,
                 n_phi: int = 8, alpha: float | None = None, area: float = 4 * np.pi):
        b = np.unique(np.concatenate([[0.0, fields.length], np.asarray(breaks, float)]))
        b = b[(b >= 0.0) & (b <= fields.length)]
        x, w = np.polynomial.legendre.leggauss(n_gauss)
        h = np.diff(b)
        self.s = (b[:-1, None] + 0.5 * h[:, None] * (x + 1.0)).ravel()
        self.ws = (0.5 * h[:, None] * w).ravel()
        self.n_phi = n_phi
        self.sigma_hat, self.p, self.q = (float(c) for c in multipliers)
        self.alpha, self.area = alpha, float(area)
        f = fields.at(self.s)
        self.fields = f
        self.dcm = fields.c_meridional(self.s, 1)

    def angles(self, m: int) -> tuple[np.ndarray, float]:
        """φ nodes and weight: the scalar densities of a cos(mφ) perturbation have the
        period 2π/m (none for m = 0), so the uniform rule on one period, times m, is
        the uniform rule on the circle; exact for harmonics e^{i k m φ}, |k| < n_phi."""
        if m == 0:
            return np.zeros(1), 2 * np.pi
        return 2 * np.pi * np.arange(self.n_phi) / (m * self.n_phi), 2 * np.pi / self.n_phi

    # -- the surface and its geometry ------------------------------------------------
    def densities(self, eps: float, trial: Trial | None) -> dict:
        """Per-point contributions (times the quadrature weights) to G, A, V and M."""
        f = self.fields
        psi, cm, r, z = f["psi"][:, None], f["cm"][:, None], f["r"][:, None], f["z"][:, None]
        dcm = self.dcm[:, None]
        m = 0 if trial is None else trial.m
        phi, wphi = self.angles(m)
        c, s = np.cos(phi)[None, :], np.sin(phi)[None, :]
        sp, cp = np.sin(psi), np.cos(psi)
        zero = np.zeros_like(psi * c)

        def vec(x, y, zz):
            return np.stack(np.broadcast_arrays(x, y, zz))

        X0 = vec(r * c, r * s, z + zero)
        N = vec(sp * c, sp * s, cp + zero)
        X0_s = vec(cp * c, cp * s, -sp + zero)          # r' = cos ψ, z' = −sin ψ
        X0_p = vec(-r * s, r * c, zero)
        X0_ss = -cm * N                                   # (r'', z'') = ψ'(−sin ψ, −cos ψ)
        X0_sp = vec(-cp * s, cp * c, zero)
        X0_pp = vec(-r * c, -r * s, zero)
        N_s = cm * X0_s
        N_p = vec(-sp * s, sp * c, zero)
        N_ss = dcm * X0_s + cm * X0_ss
        N_sp = cm * X0_sp
        N_pp = vec(-sp * c, -sp * s, zero)
        if trial is None or eps == 0.0:
            X, Xs, Xp, Xss, Xsp, Xpp = X0, X0_s, X0_p, X0_ss, X0_sp, X0_pp
        else:
            cm_, sm_ = np.cos(m * phi)[None, :], np.sin(m * phi)[None, :]
            u, du, ddu = trial.u[:, None], trial.du[:, None], trial.ddu[:, None]
            d, d_s, d_ss = u * cm_, du * cm_, ddu * cm_
            d_p, d_sp, d_pp = -m * u * sm_, -m * du * sm_, -m * m * u * cm_
            X = X0 + eps * d * N
            Xs = X0_s + eps * (d_s * N + d * N_s)
            Xp = X0_p + eps * (d_p * N + d * N_p)
            Xss = X0_ss + eps * (d_ss * N + 2 * d_s * N_s + d * N_ss)
            Xsp = X0_sp + eps * (d_sp * N + d_s * N_p + d_p * N_s + d * N_sp)
            Xpp = X0_pp + eps * (d_pp * N + 2 * d_p * N_p + d * N_pp)
        E, F, G = (Xs * Xs).sum(0), (Xs * Xp).sum(0), (Xp * Xp).sum(0)
        cross = np.cross(Xs, Xp, axis=0)
        jac = np.sqrt((cross * cross).sum(0))             # |X_s × X_φ| = √(EG − F²)
        n = cross / jac
        L, M, Nn = (Xss * n).sum(0), (Xsp * n).sum(0), (Xpp * n).sum(0)
        k = -(E * Nn - 2 * F * M + G * L) / (E * G - F * F)     # C1 + C2
        dA = jac * self.ws[:, None] * wphi
        return {"G": 0.5 * k * k * dA, "A": dA, "V": (X * n).sum(0) * dA / 3.0,
                "M": 0.5 * k * dA}

    def totals(self, eps: float = 0.0, trial: Trial | None = None) -> dict:
        return {key: float(val.sum()) for key, val in self.densities(eps, trial).items()}

    def _lagrangian(self, d: dict) -> np.ndarray:
        return d["G"] + self.sigma_hat * d["A"] - self.p * d["V"] + self.q * d["M"]

    # -- differences in ε ------------------------------------------------------------
    def second_difference(self, trial: Trial, eps: float) -> float:
        """[Φ(ε) − 2Φ(0) + Φ(−ε)]/(2ε²), summed point by point."""
        d0, dp, dm = (self.densities(e, trial) for e in (0.0, eps, -eps))
        phi = self._lagrangian(dp) - 2 * self._lagrangian(d0) + self._lagrangian(dm)
        out = float(phi.sum())
        if self.alpha is not None:           # ½ f''(M) (ΔM₊² + ΔM₋²), f = 2πα(M − m0)²/A
            dmp, dmm = float((dp["M"] - d0["M"]).sum()), float((dm["M"] - d0["M"]).sum())
            out += 2 * np.pi * self.alpha / self.area * (dmp * dmp + dmm * dmm)
        return out / (2 * eps * eps)

    def first_difference(self, trial: Trial, eps: float) -> dict:
        """dΦ/dε at ε = 0 (``Phi``), the same of its terms G, σ̂A, −pV, qM (their scales)
        and the first variations ``dG``, ``dA``, ``dV``, ``dM`` themselves: central
        differences at ε and 2ε, Richardson-extrapolated (error O(ε⁴))."""
        def central(e):
            dp, dm = self.densities(e, trial), self.densities(-e, trial)
            w = {"G": 1.0, "A": self.sigma_hat, "V": -self.p, "M": self.q}
            out = {key: w[key] * float((dp[key] - dm[key]).sum()) / (2 * e) for key in w}
            out["Phi"] = float((self._lagrangian(dp) - self._lagrangian(dm)).sum()) / (2 * e)
            out.update({"d" + key: float((dp[key] - dm[key]).sum()) / (2 * e) for key in w})
            return out
        one, two = central(eps), central(2 * eps)
        return {key: (4 * one[key] - two[key]) / 3.0 for key in one}

    def hessian(self, trial: Trial, eps: float) -> float:
        """The ε² coefficient of Φ(X + ε δn N), Richardson-extrapolated from ε and 2ε
        (the second difference is even in ε: error O(ε²) → O(ε⁴))."""
        return (4 * self.second_difference(trial, eps)
                - self.second_difference(trial, 2 * eps)) / 3.0

    def norm2(self, a: Trial, b: Trial | None = None) -> float:
        """∫ δn_a δn_b dA on the base surface (dA = r ds dφ)."""
        b = a if b is None else b
        phi, wphi = self.angles(a.m)
        cos2 = float(np.sum(np.cos(a.m * phi) ** 2) * wphi)
        return cos2 * float(np.sum(self.ws * self.fields["r"] * a.u * b.u))


# ---------------------------------------------------------------------------
# perturbations
# ---------------------------------------------------------------------------
def mode_trial(quad: SurfaceQuadrature, modes, index: int) -> Trial:
    """Mode ``index`` of an :class:`~vesfem.fem.azimuthal.AzimuthalModes` at the points."""
    u, du, ddu = (modes.evaluate(quad.s, d)[index] for d in (0, 1, 2))
    return Trial(modes.m, u, du, ddu)


def _pow(x: np.ndarray, k: int) -> np.ndarray:
    return x**k if k >= 0 else np.zeros_like(x)


def polynomial_trial(quad: SurfaceQuadrature, m: int, j: int) -> Trial:
    """u = r^m ζ^j, ζ = (z − z_mid)/h ∈ [−1, 1] (z_mid, h: the middle and half height of
    the shape): δn = Re (x + i y)^m ζ^j, a smooth function on the surface (it satisfies
    the pole conditions u ∝ s^m); u', u'' by the chain rule with r' = cos ψ,
    z' = −sin ψ, r'' = −C_m sin ψ, z'' = −C_m cos ψ."""
    f = quad.fields
    r, z, psi, cm = f["r"], f["z"], f["psi"], f["cm"]
    top, bottom = float(np.max(z)), float(np.min(z))
    mid, h = 0.5 * (top + bottom), 0.5 * (top - bottom)
    z = (z - mid) / h
    r1, z1 = np.cos(psi), -np.sin(psi) / h
    r2, z2 = -cm * np.sin(psi), -cm * np.cos(psi) / h
    a, b = _pow(r, m), _pow(z, j)
    a1 = m * _pow(r, m - 1) * r1
    a2 = m * (m - 1) * _pow(r, m - 2) * r1 * r1 + m * _pow(r, m - 1) * r2
    b1 = j * _pow(z, j - 1) * z1
    b2 = j * (j - 1) * _pow(z, j - 2) * z1 * z1 + j * _pow(z, j - 1) * z2
    return Trial(m, a * b, a1 * b + a * b1, a2 * b + 2 * a1 * b1 + a * b2)


def rigid_trials(quad: SurfaceQuadrature, m: int) -> list[Trial]:
    """The normal components of the rigid motions: m = 0 translation along z
    (u = cos ψ); m = 1 translation along x (u = sin ψ) and rotation about y through
    the origin (u = z sin ψ − r cos ψ)."""
    f = quad.fields
    r, z, psi, cm = f["r"], f["z"], f["psi"], f["cm"]
    sn, cs = np.sin(psi), np.cos(psi)
    if m == 0:
        return [Trial(0, cs, -sn * cm, -quad.dcm * sn - cm * cm * cs)]
    if m == 1:
        # d/ds (z sin ψ − r cos ψ) = −1 + C_m (z cos ψ + r sin ψ)
        g = z * cs + r * sn                              # g' = −C_m (z sin ψ − r cos ψ)
        rot = z * sn - r * cs
        return [Trial(1, sn, cs * cm, quad.dcm * cs - cm * cm * sn),
                Trial(1, rot, -1.0 + cm * g, quad.dcm * g - cm * cm * rot)]
    return []
