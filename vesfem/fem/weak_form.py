"""Independent finite-element discretisation of the axisymmetric vesicle problem.

This module is the cross-check of :mod:`vesfem.solver.collocation`: it discretises the
*variational* problem (not the Euler–Lagrange ODEs) with scikit-fem and shares
no residual or equation code with the collocation solver.

Formulation (R_A = 1 units, κ = 1, conventions of ``shared/docs/CONVENTIONS.md``)
------------------------------------------------------------------------------
The contour runs from the north pole (s = 0) to the south pole (s = L); on a
``MeshLine`` over t ∈ [0, 1] (s = L t, L a global unknown)::

    ψ ∈ P2,  ψ(0) = 0, ψ(1) = π      tangent angle, C_m = ψ_s, C_p = sin ψ / r
    r ∈ P2,  r(0) = r(1) = 0          distance from the axis
    γ ∈ DG-P1 (discontinuous)         multiplier of the kinematic constraint r_s = cos ψ

and the discrete Lagrangian (per 2π; thesis (3.1), (2.29)–(2.30), (4.1), (4.14))::

    ℓ = ∫₀¹ [ r ψ_t²/(2L) + ψ_t sin ψ + L sin²ψ/(2r)            (G/2π,  ½ r J² ds)
             + (q/2)(r ψ_t + L sin ψ)                           (q · M/2π)
             + (σ + c_A) r L − (p/2) L r² sin ψ                 (σA/2π − pV/2π)
             + γ (r_t − L cos ψ) ] dt  +  F(σ, p, Q, m̄)

with q = −2 c0, c_A = c0²/2 for SC; q = Q (multiplier of M) for ΔA; q = −2 c0 + Q,
Q = α(m̄ − m0) for ADE.  Writing ½ r J² expanded avoids the 0/0 of sin ψ / r at
the poles: Gauss points never lie on r = 0, and sin²ψ/r is smooth there
(both r and sin ψ vanish linearly).

Why DG-P1 for γ: the map r ↦ r_t is a bijection from {P2, r(0) = r(1) = 0} onto
the DG-P1 functions of zero mean, so testing the constraint with all of DG-P1
imposes r_t = Π(L cos ψ) (element-wise L² projection) *and* the closure
∫ L cos ψ dt = 0 (the constant test function), with no spurious constraint
(continuous P2 for γ would add one) and no spurious mode.  Between nodes r_h is
the exact integral of Π(L cos ψ_h); at mesh vertices it is the exact integral
of L cos ψ_h.  Stationary points of ℓ are solved by Newton's method on the
KKT system (exact Hessian assembled with scikit-fem forms).

Expected convergence: ψ and γ carry O(h²) errors in H¹ and L² respectively;
the energy is the stationary value of the discrete Lagrangian, whose error is
quadratic in those, so E_h − E = O(h⁴).

Translation along the axis does not appear in these variables (z is
reconstructed from z_t = −L sin ψ, with z(0) = 0), so the Hessian has no zero
mode from it; it only enters the normalisation metric of the second variation,
where it is projected out.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import (
    Basis,
    BilinearForm,
    ElementDG,
    ElementLineP1,
    ElementLineP2,
    Functional,
    LinearForm,
    MeshLine,
    asm,
)

from vesfem.core.contour import Contour
from vesfem.core.model import Model
from vesfem.core.shape import Shape

__all__ = [
    "FEMConvergenceError", "FEMResult", "SecondVariation", "fem_solve",
    "second_variation", "is_stable", "sphere_spectrum", "sphere_shape",
    "spheroid_shape", "make_points", "shape_points", "fem_report", "stability_report",
    "shape_second_variation", "mode_parities", "fem_asymmetry", "default_elements", "DEFAULT_REPORT_ELEMENTS",
]

TWO_PI = 2.0 * np.pi


class FEMConvergenceError(RuntimeError):
    """Newton's method did not converge; no shape is returned."""


# ---------------------------------------------------------------------------
# scikit-fem forms (coefficients are arrays at the quadrature points)
# ---------------------------------------------------------------------------
@BilinearForm
def _bilinear(u, v, w):
    # rows: test field X (v), columns: trial field Y (u)
    return (w["c00"] * u * v + w["c10"] * v.grad[0] * u
            + w["c01"] * v * u.grad[0] + w["c11"] * u.grad[0] * v.grad[0])


@LinearForm
def _linear(v, w):
    return w["c0"] * v + w["c1"] * v.grad[0]


@Functional
def _functional(w):
    return w["c"]


# ---------------------------------------------------------------------------
# mesh
# ---------------------------------------------------------------------------
def make_points(n_elements: int, pole_grading: float = 0.0) -> np.ndarray:
    """Mesh vertices on [0, 1]: t = (1 − g) ξ + g (1 − cos πξ)/2, ξ uniform.

    ``pole_grading`` g ∈ [0, 1) refines toward both poles (g → 1 gives
    Chebyshev spacing); the mapping is smooth, so convergence orders are kept.
    The mesh is symmetric about t = ½.
    """
    if not 0.0 <= pole_grading < 1.0:
        raise ValueError("pole_grading must lie in [0, 1)")
    xi = np.linspace(0.0, 1.0, int(n_elements) + 1)
    t = (1.0 - pole_grading) * xi + pole_grading * 0.5 * (1.0 - np.cos(np.pi * xi))
    t[0], t[-1] = 0.0, 1.0
    return t


# ---------------------------------------------------------------------------
# the discrete problem
# ---------------------------------------------------------------------------
def _model_name(model: str) -> str:
    m = model.lower().replace("δ", "d").replace("Δ", "d")
    aliases = {"sc": "sc", "da": "da", "delta_a": "da", "deltaa": "da", "bc": "da",
               "bilayer_couple": "da", "ade": "ade"}
    if m not in aliases:
        raise ValueError(f"unknown model {model!r}; use 'sc', 'da' (ΔA) or 'ade'")
    return aliases[m]


class _Problem:
    """Discrete Lagrangian ℓ on a MeshLine: values, gradient (KKT residual), Hessian."""

    def __init__(self, points, model, v, c0, m=None, m0=None, alpha=None,
                 fixed=None, intorder=8):
        self.model = model
        self.v, self.c0 = float(v), float(c0)
        self.m, self.m0, self.alpha = m, m0, alpha
        self.mesh = MeshLine(np.asarray(points, dtype=float))
        self.bp = Basis(self.mesh, ElementLineP2(), intorder=intorder)     # ψ, r, z
        self.bg = Basis(self.mesh, ElementDG(ElementLineP1()), intorder=intorder)  # γ, η
        self.n_el = self.mesh.t.shape[1]
        n2, ng = self.bp.N, self.bg.N
        self.n2, self.ng = n2, ng
        self.globals = ["L", "sigma", "p"]
        if model in ("da", "ade"):
            self.globals.append("Q")
        if model == "ade":
            self.globals.append("mb")
        self.ig = {g: 2 * n2 + ng + k for k, g in enumerate(self.globals)}
        self.N = 2 * n2 + ng + len(self.globals)
        self.sl_psi = slice(0, n2)
        self.sl_r = slice(n2, 2 * n2)
        self.sl_gam = slice(2 * n2, 2 * n2 + ng)
        # Dirichlet dofs: the vertex dofs at t = 0 and t = 1
        nd = self.bp.nodal_dofs[0]
        tv = self.bp.doflocs[0][nd]
        self.d0, self.d1 = int(nd[np.argmin(tv)]), int(nd[np.argmax(tv)])
        fixed = dict(fixed or {})
        self.fixed = fixed                      # fixed multipliers, e.g. {"sigma": 0.3}
        free = np.ones(self.N, dtype=bool)
        for off in (0, n2):
            free[off + self.d0] = free[off + self.d1] = False
        for g in fixed:
            free[self.ig[g]] = False
        self.free = free
        # q0 and c_A of the density
        if model == "sc":
            self.q0, self.cA = -2.0 * self.c0, 0.5 * self.c0 ** 2
        elif model == "da":
            self.q0, self.cA = 0.0, 0.0
        else:
            self.q0, self.cA = -2.0 * self.c0, 0.0
        # shape variables (for the second variation) and multipliers
        self.is_mult = np.zeros(self.N, dtype=bool)
        self.is_mult[self.sl_gam] = True
        for g in ("sigma", "p", "Q"):
            if g in self.ig:
                self.is_mult[self.ig[g]] = True
        # node ordering (P2 dofs are nodal): sorted by t
        self.t_dofs = self.bp.doflocs[0]
        self.order = np.argsort(self.t_dofs, kind="stable")
        self._zsys = None

    # -- state helpers ------------------------------------------------------
    def gval(self, x, name):
        if name in self.fixed:
            return float(self.fixed[name])
        if name not in self.ig:
            return 0.0
        return float(x[self.ig[name]])

    def apply_bc(self, x):
        x = x.copy()
        x[self.d0] = 0.0
        x[self.d1] = np.pi
        x[self.n2 + self.d0] = 0.0
        x[self.n2 + self.d1] = 0.0
        for g, val in self.fixed.items():
            x[self.ig[g]] = val
        return x

    def fields(self, x):
        fp = self.bp.interpolate(x[self.sl_psi])
        fr = self.bp.interpolate(x[self.sl_r])
        fg = self.bg.interpolate(x[self.sl_gam])
        return np.asarray(fp), fp.grad[0], np.asarray(fr), fr.grad[0], np.asarray(fg)

    # -- pointwise density and its derivatives -----------------------------
    def _params(self, x):
        L = self.gval(x, "L")
        sig = self.gval(x, "sigma")
        p = self.gval(x, "p")
        Q = self.gval(x, "Q")
        return L, sig, p, Q, self.q0 + Q, sig + self.cA

    def density_integrals(self, x):
        """Per-2π integrals g = G/2π, mm = M/2π, a = A/2π, vol = V/2π."""
        psi, a, r, b, gam = self.fields(x)
        L = self.gval(x, "L")
        s = np.sin(psi)
        dx = self.bp.dx
        g = np.sum((r * a * a / (2 * L) + a * s + L * s * s / (2 * r)) * dx)
        mm = np.sum(0.5 * (r * a + L * s) * dx)
        area = np.sum(r * L * dx)
        vol = np.sum(0.5 * L * r * r * s * dx)
        return g, mm, area, vol

    def _F(self, x):
        """Global (non-integral) part of ℓ and its gradient/Hessian in the globals."""
        sig, p = self.gval(x, "sigma"), self.gval(x, "p")
        a0, v0 = 2.0, 2.0 * self.v / 3.0          # A0/2π, V0/2π in R_A = 1 units
        F = -sig * a0 + p * v0
        dF = {"sigma": -a0, "p": v0}
        d2F = {}
        if self.model == "da":
            Q = self.gval(x, "Q")
            F += -Q * self.m / TWO_PI
            dF["Q"] = -self.m / TWO_PI
        elif self.model == "ade":
            Q, mb = self.gval(x, "Q"), self.gval(x, "mb")
            F += (0.5 * self.alpha * (mb - self.m0) ** 2 - Q * mb) / TWO_PI + self.c0 ** 2
            dF["Q"] = -mb / TWO_PI
            dF["mb"] = (self.alpha * (mb - self.m0) - Q) / TWO_PI
            d2F[("mb", "mb")] = self.alpha / TWO_PI
            d2F[("Q", "mb")] = -1.0 / TWO_PI
        return F, dF, d2F

    def lagrangian(self, x):
        psi, a, r, b, gam = self.fields(x)
        L, sig, p, Q, q, sA = self._params(x)
        s, c = np.sin(psi), np.cos(psi)
        f = (r * a * a / (2 * L) + a * s + L * s * s / (2 * r) + 0.5 * q * (r * a + L * s)
             + sA * r * L - 0.5 * p * L * r * r * s + gam * (b - L * c))
        return float(asm(_functional, self.bp, c=f)) + self._F(x)[0]

    def valid(self, x):
        psi, a, r, b, gam = self.fields(x)
        return bool(np.all(r > 0.0) and self.gval(x, "L") > 0.0 and np.all(np.isfinite(x)))

    def residual(self, x):
        """Full gradient ∇ℓ (length N; Dirichlet/fixed entries included)."""
        psi, a, r, b, gam = self.fields(x)
        L, sig, p, Q, q, sA = self._params(x)
        s, c = np.sin(psi), np.cos(psi)
        R = np.zeros(self.N)
        f_psi = a * c + L * s * c / r + 0.5 * q * L * c - 0.5 * p * L * r * r * c + gam * L * s
        f_a = r * a / L + s + 0.5 * q * r
        f_r = a * a / (2 * L) - L * s * s / (2 * r * r) + 0.5 * q * a + sA * L - p * L * r * s
        f_b = gam
        f_gam = b - L * c
        R[self.sl_psi] = asm(_linear, self.bp, c0=f_psi, c1=f_a)
        R[self.sl_r] = asm(_linear, self.bp, c0=f_r, c1=f_b)
        R[self.sl_gam] = asm(_linear, self.bg, c0=f_gam, c1=0 * f_gam)
        dens = {
            "L": -r * a * a / (2 * L * L) + s * s / (2 * r) + 0.5 * q * s + sA * r
                 - 0.5 * p * r * r * s - gam * c,
            "sigma": r * L,
            "p": -0.5 * L * r * r * s,
            "Q": 0.5 * (r * a + L * s),
            "mb": 0.0 * r,
        }
        _, dF, _ = self._F(x)
        for g in self.globals:
            R[self.ig[g]] = float(asm(_functional, self.bp, c=dens[g])) + dF.get(g, 0.0)
        return R

    def hessian(self, x):
        """Full (symmetric) Hessian of ℓ, N × N sparse."""
        psi, a, r, b, gam = self.fields(x)
        L, sig, p, Q, q, sA = self._params(x)
        s, c = np.sin(psi), np.cos(psi)
        z = np.zeros_like(psi)
        bp, bg = self.bp, self.bg
        f_pp = -a * s + L * np.cos(2 * psi) / r - 0.5 * q * L * s + 0.5 * p * L * r * r * s + gam * L * c
        f_pa = c
        f_aa = r / L
        f_pr = -L * s * c / (r * r) - p * L * r * c
        f_ar = a / L + 0.5 * q
        f_rr = L * s * s / r ** 3 - p * L * s
        H_pp = asm(_bilinear, bp, bp, c00=f_pp, c10=f_pa, c01=f_pa, c11=f_aa)
        H_rp = asm(_bilinear, bp, bp, c00=f_pr, c10=z, c01=f_ar, c11=z)      # rows r, cols ψ
        H_rr = asm(_bilinear, bp, bp, c00=f_rr, c10=z, c01=z, c11=z)
        H_gp = asm(_bilinear, bp, bg, c00=L * s, c10=z, c01=z, c11=z)        # rows γ, cols ψ
        one = np.ones_like(psi)
        H_gr = asm(_bilinear, bp, bg, c00=z, c10=z, c01=one, c11=z)          # rows γ, cols r
        Hf = sp.bmat([[H_pp, H_rp.T, H_gp.T],
                      [H_rp, H_rr, H_gr.T],
                      [H_gp, H_gr, None]], format="csr")
        # field–global couplings: (c0 for value, c1 for derivative) per field
        fg = {
            "L": ((s * c / r + 0.5 * q * c - 0.5 * p * r * r * c + gam * s, -r * a / (L * L)),
                  (-a * a / (2 * L * L) - s * s / (2 * r * r) + sA - p * r * s, z),
                  (-c,)),
            "sigma": ((z, z), (L * one, z), (z,)),
            "p": ((-0.5 * L * r * r * c, z), (-L * r * s, z), (z,)),
            "Q": ((0.5 * L * c, 0.5 * r), (0.5 * a, z), (z,)),
            "mb": ((z, z), (z, z), (z,)),
        }
        gg_dens = {("L", "L"): r * a * a / L ** 3, ("L", "sigma"): r,
                   ("L", "p"): -0.5 * r * r * s, ("L", "Q"): 0.5 * s}
        ng = len(self.globals)
        nf = 2 * self.n2 + self.ng
        C = np.zeros((nf, ng))
        G = np.zeros((ng, ng))
        for k, g in enumerate(self.globals):
            cp, cr, cg = fg[g]
            C[self.sl_psi, k] = asm(_linear, bp, c0=cp[0], c1=cp[1])
            C[self.sl_r, k] = asm(_linear, bp, c0=cr[0], c1=cr[1])
            C[self.sl_gam, k] = asm(_linear, bg, c0=cg[0], c1=z)
        _, _, d2F = self._F(x)
        for i, gi in enumerate(self.globals):
            for j, gj in enumerate(self.globals):
                key = (gi, gj) if (gi, gj) in gg_dens else (gj, gi)
                val = float(asm(_functional, bp, c=gg_dens[key])) if key in gg_dens else 0.0
                k2 = (gi, gj) if (gi, gj) in d2F else (gj, gi)
                G[i, j] = val + d2F.get(k2, 0.0)
        Cs = sp.csr_matrix(C)
        return sp.bmat([[Hf, Cs], [Cs.T, sp.csr_matrix(G)]], format="csc")

    # -- z reconstruction:  ∫ η (z_t + L sin ψ) dt = 0 for all η ∈ DG-P1, z(0) = 0
    def _ones(self):
        return np.ones((self.n_el, self.bp.X.shape[1]))

    def z_factor(self):
        """LU of the (square) map z ↦ ∫ η z_t on {z ∈ P2, z(0) = 0}."""
        if self._zsys is None:
            o = self._ones()
            K = asm(_bilinear, self.bp, self.bg, c00=0 * o, c10=0 * o, c01=o, c11=0 * o).tocsc()
            keep = np.ones(self.n2, dtype=bool)
            keep[self.d0] = False
            self._zkeep = keep
            self._zsys = spla.splu(K[:, keep].tocsc())
        return self._zsys

    def z_dofs(self, x):
        psi = self.fields(x)[0]
        L = self.gval(x, "L")
        lu = self.z_factor()
        rhs = -asm(_linear, self.bg, c0=L * np.sin(psi), c1=0 * psi)
        z = np.zeros(self.n2)
        z[self._zkeep] = lu.solve(rhs)
        return z


# ---------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------
@dataclass
class FEMResult:
    """Converged FEM stationary shape (R_A = 1 units, energies in κ units).

    ``sigma``, ``pressure`` are Σ R_A²/κ and P R_A³/κ of Φ = E + ΣA − PV (3.1)
    (Σ', P' of (4.1) for ΔA); ``q`` couples to M in the density
    (−2 c0 for SC, Q for ΔA, −2 c0 + α(m − m0) for ADE), as in :class:`Shape`.
    Contour arrays sample the P2 nodes, north pole to south pole.
    """

    model: str
    v: float
    c0: float
    energy: float
    bending_energy: float
    sigma: float
    pressure: float
    q: float
    area: float
    volume: float
    mean_curvature_integral: float
    length: float
    s: np.ndarray
    r: np.ndarray
    z: np.ndarray
    psi: np.ndarray
    c_meridional: np.ndarray
    c_parallel: np.ndarray
    n_elements: int
    iterations: int
    residual: float
    hamiltonian_max: float
    ensemble: str
    m0: float | None = None
    alpha: float | None = None
    _problem: _Problem | None = field(default=None, repr=False, compare=False)
    _x: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def energy_over_8pi(self) -> float:
        return self.energy / (8.0 * np.pi)

    def to_shape(self, branch: str = "") -> Shape:
        """The result as a :class:`vesfem.core.shape.Shape` (``nodes`` = number of P2 nodes)."""
        sym = bool(np.allclose(self.psi + self.psi[::-1], np.pi, atol=1e-8))
        m = self.mean_curvature_integral if self.model == "da" else None
        model = Model(self.model, v=min(self.v, 1.0), c0=self.c0, m=m, m0=self.m0,
                      alpha=self.alpha)
        return Shape(model=model, branch=branch,
                     contour=Contour(self.s, self.r, self.z, self.psi, self.c_meridional,
                                     self.c_parallel),
                     sigma=self.sigma, pressure=self.pressure,
                     q=self.q, energy=self.energy, bending_energy=self.bending_energy,
                     area=self.area, volume=self.volume,
                     mean_curvature_integral=self.mean_curvature_integral,
                     nodes=len(self.s), residual=self.residual,
                     hamiltonian_max=self.hamiltonian_max, symmetric=sym)


# ---------------------------------------------------------------------------
# initial guess and Newton
# ---------------------------------------------------------------------------
def _interpolate_contour(guess: Shape, tg, psi, r, L, td):
    """ψ and r of the guess at the dofs t = ``td``: cubic Hermite interpolation with
    the slopes dψ/dt = L C_m and dr/dt = L cos ψ where the guess carries C_m (a
    collocation shape samples a narrow neck with only a few nodes per neck radius,
    where linear interpolation of ψ would be far off), else linear."""
    from scipy.interpolate import CubicHermiteSpline

    cm = np.asarray(getattr(guess, "c_meridional", np.full_like(psi, np.nan)), float)
    keep = np.concatenate([[True], np.diff(tg) > 0])
    if cm.shape == psi.shape and np.all(np.isfinite(cm)) and keep.sum() >= 4:
        t, ps, rr, c = tg[keep], psi[keep], r[keep], cm[keep]
        return (CubicHermiteSpline(t, ps, L * c)(td),
                CubicHermiteSpline(t, rr, L * np.cos(ps))(td))
    return np.interp(td, tg, psi), np.interp(td, tg, r)


def _initial_state(prob: _Problem, guess: Shape, mult: dict):
    s = np.asarray(guess.s, float)
    r = np.asarray(guess.r, float)
    psi = np.asarray(guess.psi, float)
    L = float(s[-1] - s[0])
    tg = (s - s[0]) / L
    # rescale the guess to area 4π (R_A = 1)
    area = TWO_PI * np.trapezoid(r, s)
    lam = np.sqrt(4.0 * np.pi / area) if area > 0 else 1.0
    x = np.zeros(prob.N)
    td = prob.t_dofs
    x[prob.sl_psi], rr = _interpolate_contour(guess, tg, psi, r, L, td)
    x[prob.sl_r] = lam * rr
    x[prob.ig["L"]] = lam * L
    for g, val in mult.items():
        if g in prob.ig:
            x[prob.ig[g]] = val
    x = prob.apply_bc(x)
    # keep r > 0 in the interior
    rr = x[prob.sl_r]
    inner = (td > 0) & (td < 1)
    rr[inner] = np.maximum(rr[inner], 1e-3 * lam * L * np.minimum(td[inner], 1 - td[inner]))
    x[prob.sl_r] = rr
    if not prob.valid(x):
        raise ValueError("initial guess gives r ≤ 0 at a quadrature point")
    return x


def _fit_multipliers(prob: _Problem, x, keep=()):
    """Least-squares multipliers (γ, σ, p, Q) for the given shape: the stationarity
    rows in ψ, r, L (and m̄) are linear in them.  Names in ``keep`` stay fixed."""
    x = x.copy()
    R = prob.residual(x)
    J = prob.hessian(x).tocsr()
    rows = prob.free & ~prob.is_mult
    cols = prob.free & prob.is_mult
    for g in keep:
        if g in prob.ig:
            cols[prob.ig[g]] = False
    A = J[rows][:, cols].tocsc()
    try:      # sparse normal equations (A has full column rank)
        with np.errstate(all="ignore"):
            sol = spla.splu((A.T @ A).tocsc()).solve(-(A.T @ R[rows]))
        if not np.all(np.isfinite(sol)):
            raise RuntimeError
    except RuntimeError:
        sol, *_ = np.linalg.lstsq(A.toarray(), -R[rows], rcond=None)
    x[cols] += sol
    return x


def _polish(prob: _Problem, x, R, res, iters, history):
    """One more Newton step once converged (down to round-off), kept only if it helps."""
    free = prob.free
    with np.errstate(all="ignore"):
        dx = spla.spsolve(prob.hessian(x)[free][:, free].tocsc(), -R[free])
    if np.all(np.isfinite(dx)):
        xt = x.copy()
        xt[free] += dx
        if prob.valid(xt):
            rt = float(np.linalg.norm(prob.residual(xt)[free]))
            if rt < res:
                history.append(rt)
                return xt, iters + 1, rt, history
    return x, iters, res, history


def _newton(prob: _Problem, x, tol, maxiter):
    free = prob.free
    R = prob.residual(x)
    res = float(np.linalg.norm(R[free]))
    history = [res]
    for it in range(1, maxiter + 1):
        if res < tol:
            return _polish(prob, x, R, res, it - 1, history)
        J = prob.hessian(x)
        Jf = J[free][:, free].tocsc()
        try:
            with np.errstate(all="ignore"):
                dx = spla.spsolve(Jf, -R[free])
        except Exception as exc:      # pragma: no cover - singular factorisation
            raise FEMConvergenceError(f"singular Newton matrix at iteration {it}: {exc}")
        if not np.all(np.isfinite(dx)):
            raise FEMConvergenceError(
                f"singular Newton matrix at iteration {it} (residual {res:.3e}); "
                "at v = 1 pass sigma= (the sphere leaves σ free, eq. 3.28)")
        alpha = 1.0
        while True:
            xt = x.copy()
            xt[free] += alpha * dx
            if prob.valid(xt):
                Rt = prob.residual(xt)
                rt = float(np.linalg.norm(Rt[free]))
                if np.isfinite(rt) and (rt < (1 - 1e-4 * alpha) * res or rt < tol):
                    break
            alpha *= 0.5
            if alpha < 1e-6:
                raise FEMConvergenceError(
                    f"Newton line search failed at iteration {it} (residual {res:.3e})")
        x, R, res = xt, Rt, rt
        history.append(res)
    if res < tol:
        return _polish(prob, x, R, res, maxiter, history)
    raise FEMConvergenceError(
        f"Newton did not converge in {maxiter} iterations (residual {res:.3e} > tol {tol:.1e})")


def fem_solve(shape_guess: Shape, n_elements: int = 64, model: str | None = None, *,
              v: float | None = None, c0: float | None = None, m: float | None = None,
              m0: float | None = None, alpha: float | None = None,
              sigma: float | None = None, pressure: float | None = None,
              points=None, pole_grading: float = 0.0, tol: float = 1e-10,
              maxiter: int = 60, intorder: int = 8, fit_multipliers: bool = True
              ) -> FEMResult:
    """Solve the stationarity (KKT) conditions of Φ = E + σA − pV (3.1) by Newton.

    Parameters
    ----------
    shape_guess : Shape
        Initial guess (its s, r, psi and sigma, pressure, q, v, c0); rescaled to A = 4π.
    n_elements : number of P2 elements (ignored when ``points`` is given).
    model : "sc" (default: the guess's), "da" (ΔA, M fixed to ``m``) or "ade".
    v, c0, m, m0, alpha : constraints/parameters (default: from the guess).
    sigma, pressure : if given, that multiplier is *fixed* and its constraint
        (A = 4π resp. V = 4πv/3) dropped, i.e. the (σ, V), (A, p) or (σ, p)
        ensemble.  At v = 1 the A and V gradients are parallel and (3.28) leaves
        σ free, so ``sigma`` defaults to the guess's σ there.
    points : mesh vertices on [0, 1] (graded meshes allowed); else
        :func:`make_points` (n_elements, pole_grading).
    tol : Newton tolerance on the Euclidean norm of the KKT residual.

    Raises :class:`FEMConvergenceError` when Newton fails (no shape is returned).
    """
    model = _model_name(model or shape_guess.model.name)
    v = float(shape_guess.v if v is None else v)
    c0 = float(shape_guess.c0 if c0 is None else c0)
    if model == "da" and m is None:
        m = float(shape_guess.mean_curvature_integral)
    if model == "ade":
        m0 = shape_guess.m0 if m0 is None else m0
        alpha = shape_guess.alpha if alpha is None else alpha
        if m0 is None or alpha is None:
            raise ValueError("the ADE model needs m0 and alpha (not on the guess)")
        m0, alpha = float(m0), float(alpha)
    if sigma is None and v >= 1.0 - 1e-12:
        sigma = float(shape_guess.sigma)
    fixed = {}
    if sigma is not None:
        fixed["sigma"] = float(sigma)
    if pressure is not None:
        fixed["p"] = float(pressure)
    if points is None:
        points = make_points(n_elements, pole_grading)
    points = np.asarray(points, dtype=float)
    if points[0] != 0.0 or points[-1] != 1.0 or np.any(np.diff(points) <= 0):
        raise ValueError("points must increase strictly from 0 to 1")
    prob = _Problem(points, model, v, c0, m=m, m0=m0, alpha=alpha, fixed=fixed,
                    intorder=intorder)
    q0 = prob.q0
    mult = {"sigma": float(shape_guess.sigma), "p": float(shape_guess.pressure)}
    if model in ("da", "ade"):
        mult["Q"] = float(shape_guess.q) - q0 if np.isfinite(shape_guess.q) else 0.0
    if model == "ade":
        mult["mb"] = float(shape_guess.mean_curvature_integral)
    mult.update(fixed)
    x = _initial_state(prob, shape_guess, mult)
    if fit_multipliers:
        x = _fit_multipliers(prob, x, keep=tuple(fixed) + ("mb",))
    x, iters, res, hist = _newton(prob, x, tol, maxiter)
    return _make_result(prob, x, iters, res)


def _make_result(prob: _Problem, x, iters, res) -> FEMResult:
    g, mm, area, vol = prob.density_integrals(x)
    G, M, A, V = TWO_PI * g, TWO_PI * mm, TWO_PI * area, TWO_PI * vol
    c0 = prob.c0
    if prob.model == "sc":
        E = G - 2 * c0 * M + 0.5 * c0 ** 2 * A
    elif prob.model == "da":
        E = G
    else:
        E = G - 2 * c0 * M + TWO_PI * c0 ** 2 + 0.5 * prob.alpha * (M - prob.m0) ** 2
    L = prob.gval(x, "L")
    o = prob.order
    t = prob.t_dofs[o]
    psi = x[prob.sl_psi][o]
    r = x[prob.sl_r][o]
    z = prob.z_dofs(x)[o]
    # C_m at nodes: L²-projection of ψ_t / L onto P2
    fp = prob.bp.interpolate(x[prob.sl_psi])
    Mm = asm(_bilinear, prob.bp, prob.bp, c00=prob._ones(), c10=0 * prob._ones(),
             c01=0 * prob._ones(), c11=0 * prob._ones())
    cm = spla.spsolve(Mm.tocsc(), asm(_linear, prob.bp, c0=fp.grad[0] / L, c1=0 * prob._ones()))[o]
    with np.errstate(divide="ignore", invalid="ignore"):
        cp = np.where(r > 1e-12, np.sin(psi) / np.where(r > 1e-12, r, 1.0), cm)
    cp[0], cp[-1] = cm[0], cm[-1]
    # Hamiltonian (3.13) of the arclength form at the quadrature points
    ps, a, rq, b, gam = prob.fields(x)
    Lq, sig, p, Q, q, sA = prob._params(x)
    ham = (0.5 * rq * (a / Lq) ** 2 - 0.5 * np.sin(ps) ** 2 / rq + (-0.5 * q) * np.sin(ps)
           - sA * rq + 0.5 * p * rq * rq * np.sin(ps) + gam * np.cos(ps))
    qval = prob.q0 + prob.gval(x, "Q")
    ens = ("σ" if "sigma" in prob.fixed else "A") + ("p" if "p" in prob.fixed else "V")
    return FEMResult(model=prob.model, v=prob.v, c0=c0, energy=float(E), bending_energy=float(G),
                     sigma=prob.gval(x, "sigma"), pressure=prob.gval(x, "p"), q=float(qval),
                     area=float(A), volume=float(V), mean_curvature_integral=float(M),
                     length=float(L), s=L * t, r=r, z=z, psi=psi, c_meridional=cm,
                     c_parallel=cp, n_elements=prob.n_el, iterations=int(iters),
                     residual=float(res), hamiltonian_max=float(np.max(np.abs(ham))),
                     ensemble=ens, m0=prob.m0, alpha=prob.alpha, _problem=prob, _x=x)


# ---------------------------------------------------------------------------
# analytic shapes used as guesses and checks
# ---------------------------------------------------------------------------
def _shape_from_ellipse(a: float, b: float, v: float, c0: float, sigma: float,
                        pressure: float, model: str, branch: str, n: int) -> Shape:
    """Shape of the ellipsoid of revolution r = a sin θ, z = b cos θ (R_A = 1)."""
    th = np.linspace(0.0, np.pi, n)
    ds = np.sqrt((a * np.cos(th)) ** 2 + (b * np.sin(th)) ** 2)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (ds[1:] + ds[:-1]) * np.diff(th))])
    r, z = a * np.sin(th), b * np.cos(th)
    psi = np.arctan2(b * np.sin(th), a * np.cos(th))
    cm = a * b / ds ** 3
    with np.errstate(divide="ignore", invalid="ignore"):
        cp = np.where(r > 0, np.sin(psi) / np.where(r > 0, r, 1.0), cm)
    cp[0], cp[-1] = cm[0], cm[-1]
    area = TWO_PI * np.trapezoid(r, s)
    vol = np.pi * np.trapezoid(r * r * np.sin(psi), s)
    mm = np.pi * np.trapezoid(r * (cm + cp), s)
    G = np.pi * np.trapezoid(r * (cm + cp) ** 2, s)
    E = G - 2 * c0 * mm + 0.5 * c0 ** 2 * area
    return Shape(model=Model(model, v=float(v), c0=float(c0)), branch=branch,
                 contour=Contour(s, r, z, psi, cm, cp), sigma=float(sigma),
                 pressure=float(pressure), q=-2.0 * c0, energy=float(E), bending_energy=float(G),
                 area=float(area), volume=float(vol), mean_curvature_integral=float(mm), nodes=n,
                 residual=np.nan, hamiltonian_max=np.nan, symmetric=True)


def sphere_shape(sigma: float = 0.0, c0: float = 0.0, pressure: float | None = None,
                 model: str = "sc", n: int = 401) -> Shape:
    """Unit sphere (R = R_A = 1) with multipliers on its sphere line
    P = 2Σ + c0² − 2c0, i.e. p = (1 + 2σ)/R − 2/R² (3.28) written in R_A = 1 units."""
    if pressure is None:
        pressure = 2.0 * sigma + c0 ** 2 - 2.0 * c0
    return _shape_from_ellipse(1.0, 1.0, 1.0, c0, sigma, pressure, model, "S", n)


def _ellipsoid_v(k: float) -> float:
    """Reduced volume of the spheroid with polar/equatorial axis ratio k."""
    th = np.linspace(0.0, np.pi, 4001)
    ds = np.sqrt(np.cos(th) ** 2 + (k * np.sin(th)) ** 2)
    area = TWO_PI * np.trapezoid(np.sin(th) * ds, th)
    vol = 4.0 * np.pi * k / 3.0
    ra = np.sqrt(area / (4 * np.pi))
    return vol / (4.0 * np.pi * ra ** 3 / 3.0)


def spheroid_shape(v: float, kind: str = "prolate", c0: float = 0.0,
                   sigma: float = 0.0, pressure: float | None = None,
                   model: str = "sc", n: int = 401) -> Shape:
    """Spheroid of reduced volume v and area 4π as a rough initial guess.

    ``kind`` is "prolate" (polar axis longer) or "oblate".  Multipliers are
    rough: by default on the unit-sphere line P = 2Σ + c0² − 2c0.
    """
    if not 0.0 < v <= 1.0:
        raise ValueError("0 < v ≤ 1 required")
    lo, hi = (1.0, 20.0) if kind == "prolate" else (0.01, 1.0)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        vm = _ellipsoid_v(mid)
        if (vm > v) == (kind == "prolate"):
            lo = mid
        else:
            hi = mid
    k = 0.5 * (lo + hi)
    th = np.linspace(0.0, np.pi, 4001)
    area1 = TWO_PI * np.trapezoid(np.sin(th) * np.sqrt(np.cos(th) ** 2 + (k * np.sin(th)) ** 2), th)
    a = np.sqrt(4.0 * np.pi / area1)
    if pressure is None:
        pressure = 2.0 * sigma + c0 ** 2 - 2.0 * c0
    return _shape_from_ellipse(a, k * a, v, c0, sigma, pressure, model, kind, n)


def sphere_spectrum(l, sigma: float, pressure: float, c0: float = 0.0, R: float = 1.0):
    """C_l^(2)(σ, p; R) of (3.37), written in R_A = 1 units.

    With lengths in 1/C0 (thesis chapter 3) R → c0 R, σ → Σ/c0², p → P/c0³, and
    (3.37) becomes ½(l−1)l(l+1)(l+2) − c0R l(l+1) + (c0²R²/2 + ΣR²)(1 + l(l+1)/2) − PR³,
    which is also valid at c0 = 0.  Φ = Φ0 + Σ_l C_l a_l² for R(θ) = R{1 + Σ a_l Y_l0} (3.36).
    """
    l = np.asarray(l, dtype=float)
    ll = l * (l + 1)
    return (0.5 * (l - 1) * ll * (l + 2) - c0 * R * ll
            + (0.5 * c0 ** 2 + sigma) * R ** 2 * (1 + 0.5 * ll) - pressure * R ** 3)


# ---------------------------------------------------------------------------
# second variation
# ---------------------------------------------------------------------------
@dataclass
class SecondVariation:
    """Lowest eigenpairs of the constrained second variation (axisymmetric modes).

    Normalisation: for a perturbation with normal displacement δn (translation
    along the axis projected out), ``eigenvalues`` λ solve
    δ²Φ = λ ∫ δn² dA / R_A⁴, with δ²Φ the second-order term of Φ = E + σA − pV
    on perturbations that keep the constraints.  For a sphere of radius R,
    ∫ δn² dA / R⁴ = Σ a_l² for R(θ) = R{1 + Σ a_l Y_l0(θ)} (3.35), so λ = C_l^(2)
    of (3.37) (see :func:`sphere_spectrum`).

    ``parity`` is +1 for up/down-symmetric perturbations (δψ(t) = −δψ(1 − t))
    and −1 for antisymmetric ones; meaningful when ``base_symmetric``.
    ``dominant_l`` is the Legendre order l with the largest share of δn in
    P_l(cos θ), θ the polar angle about the area centroid (near-spherical shapes).
    Mode arrays sample the P2 nodes ``t`` (s = L t).
    """

    eigenvalues: np.ndarray
    t: np.ndarray
    delta_psi: np.ndarray
    delta_n: np.ndarray
    delta_length: np.ndarray
    parity: np.ndarray
    dominant_l: np.ndarray
    legendre_weights: np.ndarray
    constraints: tuple
    base_symmetric: bool

    @property
    def symmetric(self) -> np.ndarray:
        """Boolean mask: mode keeps the up/down symmetry."""
        return self.parity > 0.5

    @property
    def antisymmetric(self) -> np.ndarray:
        return self.parity < -0.5

    def is_stable(self, tol: float = 0.0) -> bool:
        """True when every constrained eigenvalue exceeds ``tol``."""
        return bool(self.eigenvalues[0] > tol)


# ---------------------------------------------------------------------------
# dense linear algebra on one BLAS thread
# ---------------------------------------------------------------------------
_BLAS_NAMES = (("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_"),
               ("scipy_openblas_set_num_threads", "scipy_openblas_get_num_threads"),
               ("openblas_set_num_threads64_", "openblas_get_num_threads64_"),
               ("openblas_set_num_threads", "openblas_get_num_threads"))
_blas_handles = None


def _openblas_handles():
    """(set, get) thread-count functions of the OpenBLAS copies loaded (Linux)."""
    global _blas_handles
    if _blas_handles is None:
        import ctypes

        found = []
        try:
            with open("/proc/self/maps") as maps:
                paths = {ln.split()[-1] for ln in maps if "openblas" in ln.lower()}
            for path in sorted(paths):
                lib = ctypes.CDLL(path)
                for set_name, get_name in _BLAS_NAMES:
                    if hasattr(lib, set_name) and hasattr(lib, get_name):
                        found.append((getattr(lib, set_name), getattr(lib, get_name)))
                        break
        except (OSError, ValueError):
            found = []
        _blas_handles = found
    return _blas_handles


class _single_blas_thread:
    """Run the dense eigen-solves of the second variation on one BLAS thread.

    The matrices are small (a few thousand rows at most), where threading gains
    little, and a multi-threaded OpenBLAS that has to share the cores with other
    processes spins and runs an order of magnitude slower.  A no-op where no
    OpenBLAS can be found."""

    def __enter__(self):
        self._saved = []
        for set_fn, get_fn in _openblas_handles():
            try:
                self._saved.append((set_fn, int(get_fn())))
                set_fn(1)
            except Exception:  # pragma: no cover - foreign BLAS build
                pass
        return self

    def __exit__(self, *exc):
        for set_fn, n in self._saved:
            try:
                set_fn(n)
            except Exception:  # pragma: no cover
                pass
        return False


def _second_variation_matrices(res: FEMResult, constraints=None, constraint_rtol=1e-8):
    prob, x = res._problem, res._x
    if prob is None:
        raise ValueError("result carries no FEM state")
    H = prob.hessian(x).tocsr()
    yidx = np.flatnonzero(prob.free & ~prob.is_mult)
    kin = np.arange(prob.sl_gam.start, prob.sl_gam.stop)
    if constraints is None:      # those of the solve's ensemble
        constraints = tuple(n for n, g in (("A", "sigma"), ("V", "p")) if g not in prob.fixed)
    constraints = tuple(constraints)
    rows = {"A": "sigma", "V": "p"}
    grow = [prob.ig[rows[c]] for c in constraints]
    if "Q" in prob.ig:          # M = m (ΔA) or M = m̄ (ADE) is always imposed
        grow.append(prob.ig["Q"])
        constraints = constraints + (("M",) if prob.model == "da" else ("M=m̄",))
    Hyy = H[yidx][:, yidx].toarray()
    Ck = H[kin][:, yidx].toarray()
    Z1 = sla.null_space(Ck)
    Cg = H[grow][:, yidx].toarray() @ Z1 if grow else np.zeros((0, Z1.shape[1]))
    if Cg.shape[0]:
        U, sv, Vt = np.linalg.svd(Cg)
        rank = int(np.sum(sv > constraint_rtol * sv[0]))
        Z = Z1 @ Vt[rank:].T
    else:
        Z = Z1
    # --- metric ∫ δn² dA with δn = sin ψ δr + cos ψ (δz + δz0), δz0 minimising
    bp, bg = prob.bp, prob.bg
    Xq = np.asarray(bp.global_coordinates())[0].ravel()
    Pq = bp.probes(Xq[None, :]).tocsr()                       # dofs → quadrature values
    psi, a, r, b, gam = (f.ravel() for f in prob.fields(x))
    L = prob.gval(x, "L")
    s, c = np.sin(psi), np.cos(psi)
    ny = len(yidx)
    pos = {int(k): j for j, k in enumerate(yidx)}
    # δr at quadrature points
    Sr = np.zeros((prob.n2, ny))
    for i in range(prob.n2):
        j = pos.get(prob.n2 + i)
        if j is not None:
            Sr[i, j] = 1.0
    # δz = Tz y from ∫ η (δz_t + L cos ψ δψ + sin ψ δL) = 0
    lu = prob.z_factor()
    o = prob._ones()
    Bpsi = asm(_bilinear, bp, bg, c00=L * np.cos(prob.fields(x)[0]), c10=0 * o, c01=0 * o,
               c11=0 * o).toarray()
    BL = asm(_linear, bg, c0=np.sin(prob.fields(x)[0]), c1=0 * o)
    Byy = np.zeros((prob.ng, ny))
    for i in range(prob.n2):
        j = pos.get(i)
        if j is not None:
            Byy[:, j] = Bpsi[:, i]
    Byy[:, pos[prob.ig["L"]]] = BL
    Tz = np.zeros((prob.n2, ny))
    Tz[prob._zkeep] = -lu.solve(Byy)
    D = s[:, None] * (Pq @ Sr) + c[:, None] * (Pq @ Tz)
    W = TWO_PI * r * L * bp.dx.ravel() / (res.area / (4 * np.pi)) ** 2   # dA / R_A⁴
    cw = c * W
    DWc = D.T @ cw
    cWc = float(c @ cw)
    Mmet = D.T @ (W[:, None] * D) - np.outer(DWc, DWc) / cWc
    return dict(prob=prob, x=x, yidx=yidx, Hyy=Hyy, Z=Z, Mmet=Mmet, D=D, W=W, c=c,
                cWc=cWc, Sr=Sr, Tz=Tz, Pq=Pq, Xq=Xq, constraints=constraints)


def _lowest_pencil(H, M, k):
    """Lowest k eigenpairs of H u = λ M u, M positive semi-definite and ill-conditioned
    (perturbations with almost no normal displacement).  Solved as the reciprocal
    pencil M u = μ (H − τM) u with τ below the spectrum, so the matrix that is
    Cholesky-factored is well conditioned; λ = τ + 1/μ."""
    n = H.shape[0]
    scale = max(1.0, float(np.max(np.abs(np.diag(H))) / max(np.max(np.abs(np.diag(M))), 1e-300)))
    tau = -1.0
    for _ in range(200):
        try:
            sla.cholesky(H - tau * M, lower=True)
            break
        except np.linalg.LinAlgError:
            tau *= 4.0
            if -tau > 1e6 * scale:
                raise
    mu, U = sla.eigh(M, H - tau * M, subset_by_index=[n - k, n - 1])
    mu, U = mu[::-1], U[:, ::-1]
    lam = tau + 1.0 / mu
    U = U / np.sqrt(np.einsum("ij,ij->j", U, M @ U))[None, :]
    return lam, U


def second_variation(result: FEMResult, n_modes: int = 6, constraints=None,
                     constraint_rtol: float = 1e-8, lmax: int = 12) -> SecondVariation:
    """Constrained second variation of Φ at a FEM stationary point.

    The Hessian of the discrete Lagrangian (the bordered-Hessian / reduced-Hessian
    form of the second variation of Φ = E + σA − pV, (3.1)) is projected onto the
    null space of the linearised constraints: the kinematic constraint r_s = cos ψ
    and, by default, those of the solve's ensemble (A and V for the (A, V)
    ensemble; V only in the (σ, V) ensemble used for spheres, where the A and V
    gradients are parallel and the two tangent spaces coincide).  Pass
    ``constraints=("A", "V")`` to force both.  Constraints whose projected
    gradients are dependent to ``constraint_rtol`` are dropped.

    Returns the ``n_modes`` lowest eigenpairs, normalised as in
    :class:`SecondVariation` (sphere: λ_l = C_l^(2) of (3.37)).
    """
    with _single_blas_thread():
        mats = _second_variation_matrices(result, constraints, constraint_rtol)
        prob, x, Z = mats["prob"], mats["x"], mats["Z"]
        Hr = np.pi * (Z.T @ mats["Hyy"] @ Z)           # δ²Φ = 2π · ½ yᵀ H_ℓ y
        Mr = Z.T @ mats["Mmet"] @ Z
        Hr, Mr = 0.5 * (Hr + Hr.T), 0.5 * (Mr + Mr.T)
        k = min(n_modes, Hr.shape[0])
        lam, U = _lowest_pencil(Hr, Mr, k)
    Y = Z @ U                                      # columns: y-perturbations (metric-normalised)
    yidx = mats["yidx"]
    # δψ (full) and δr, δz at the dofs
    dpsi = np.zeros((prob.n2, k))
    dr = np.zeros((prob.n2, k))
    for j, gi in enumerate(yidx):
        if gi < prob.n2:
            dpsi[gi] = Y[j]
        elif gi < 2 * prob.n2:
            dr[gi - prob.n2] = Y[j]
    dz = mats["Tz"] @ Y
    dn_q = mats["D"] @ Y
    dz0 = -(mats["c"] * mats["W"]) @ dn_q / mats["cWc"]
    dn_q = dn_q + mats["c"][:, None] * dz0[None, :]
    o = prob.order
    psin = x[prob.sl_psi]
    dn_nodes = (np.sin(psin)[:, None] * dr + np.cos(psin)[:, None] * (dz + dz0[None, :]))[o].T
    dL = Y[list(yidx).index(prob.ig["L"])]
    # parity of δψ under t → 1 − t
    Xq = mats["Xq"]
    Pm = prob.bp.probes((1.0 - Xq)[None, :]).tocsr()
    wq = prob.bp.dx.ravel()
    a1 = mats["Pq"] @ dpsi
    a2 = Pm @ dpsi
    parity = -np.sum(wq[:, None] * a1 * a2, axis=0) / np.sum(wq[:, None] * a1 * a1, axis=0)
    # Legendre content of δn about the area centroid
    zq = (mats["Pq"] @ prob.z_dofs(x))
    rq = prob.fields(x)[2].ravel()
    W = mats["W"]
    zc = np.sum(W * zq) / np.sum(W)                     # area centroid
    ct = (zq - zc) / np.hypot(rq, zq - zc)
    leg = np.polynomial.legendre.legvander(ct, lmax)           # (nq, lmax+1)
    coef = (leg * W[:, None]).T @ dn_q / np.sqrt(np.sum(leg ** 2 * W[:, None], axis=0))[:, None]
    share = coef ** 2 / np.sum(coef ** 2, axis=0, keepdims=True)
    psi_nodes = psin[o]
    base_sym = bool(np.max(np.abs(psi_nodes + psi_nodes[::-1] - np.pi)) < 1e-6
                    and np.allclose(prob.t_dofs[o] + prob.t_dofs[o][::-1], 1.0))
    return SecondVariation(eigenvalues=lam, t=prob.t_dofs[o], delta_psi=dpsi[o].T,
                           delta_n=dn_nodes, delta_length=dL, parity=parity,
                           dominant_l=np.argmax(share, axis=0), legendre_weights=share.T,
                           constraints=mats["constraints"], base_symmetric=base_sym)


def is_stable(result: FEMResult, tol: float = 0.0, **kwargs) -> bool:
    """Local stability at fixed constraints: lowest constrained eigenvalue > tol."""
    return second_variation(result, n_modes=1, **kwargs).is_stable(tol)


# ---------------------------------------------------------------------------
# meshes adapted to a solved shape, and the reports the CLI prints
# ---------------------------------------------------------------------------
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
    within 1e-4 of converged collocation shapes (tests/fem/test_weak_form.py: prolates,
    oblates, a pear, the stomatocyte with a ≈ 0.08, a bud with a ≈ 5e-3).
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
        raise ValueError("curvature_fraction must lie in [0, 1)")
    n = default_elements(shape) if n_elements is None else int(n_elements)
    if n < 2:
        raise ValueError("n_elements must be at least 2")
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


def _mirror_symmetrised(shape: Shape) -> Shape:
    """The shape with ψ(s) + ψ(L − s) = π and r(s) = r(L − s) imposed exactly.

    Near a symmetry-breaking bifurcation the Hessian is nearly singular in the
    antisymmetric direction, so a guess that is symmetric only to the collocation
    tolerance would give a visibly asymmetric Newton solution; a symmetric guess
    on a symmetric mesh keeps the FEM solution symmetric to round-off."""
    from dataclasses import replace

    s = np.asarray(shape.s, float)
    L = s[-1]
    mirror = lambda f: np.interp(L - s, s, np.asarray(f, float))  # noqa: E731
    psi = 0.5 * (np.asarray(shape.psi, float) + np.pi - mirror(shape.psi))
    r = 0.5 * (np.asarray(shape.r, float) + mirror(shape.r))
    return replace(shape, contour=replace(shape.contour, psi=psi, r=r))


def _mirror_maps(prob: _Problem):
    """Dof permutations of the mirror t → 1 − t on a symmetric mesh (P2 and DG-P1),
    or None when the mesh is not symmetric."""
    tp = prob.t_dofs
    op = np.argsort(tp, kind="stable")
    if not np.allclose(tp[op] + tp[op][::-1], 1.0, rtol=0, atol=1e-13):
        return None
    mp = np.empty_like(op)
    mp[op] = op[::-1]
    # DG-P1: the dof of element e at vertex x ↔ the dof of the mirrored element at 1 − x
    ed = prob.bg.element_dofs                      # (2, n_el)
    xv = prob.mesh.p[0][prob.mesh.t]               # vertex coordinates (2, n_el)
    mid = xv.mean(axis=0)
    oe = np.argsort(mid, kind="stable")
    if not np.allclose(mid[oe] + mid[oe][::-1], 1.0, rtol=0, atol=1e-13):
        return None
    me = np.empty_like(oe)
    me[oe] = oe[::-1]
    mg = np.empty(prob.ng, dtype=int)
    for e in range(prob.n_el):
        f = me[e]
        for loc in range(2):
            other = int(np.argmin(np.abs(xv[:, f] - (1.0 - xv[loc, e]))))
            mg[ed[loc, e]] = ed[other, f]
    return mp, mg


def _symmetrise_state(prob: _Problem, x):
    """½(x + Mx) with the mirror M: ψ(t) → π − ψ(1 − t), r(t) → r(1 − t),
    γ(t) → −γ(1 − t) (the kinematic multiplier is odd), globals unchanged."""
    maps = _mirror_maps(prob)
    if maps is None:
        return x
    mp, mg = maps
    y = x.copy()
    psi, r, gam = x[prob.sl_psi], x[prob.sl_r], x[prob.sl_gam]
    y[prob.sl_psi] = 0.5 * (psi + np.pi - psi[mp])
    y[prob.sl_r] = 0.5 * (r + r[mp])
    y[prob.sl_gam] = 0.5 * (gam - gam[mg])
    return prob.apply_bc(y)


def _symmetric_solution(res: FEMResult) -> FEMResult:
    """Project a solution of a symmetric problem onto the mirror-symmetric states.

    On the symmetric branch next to a symmetry-breaking bifurcation the Hessian
    is nearly singular in the antisymmetric direction, so Newton's round-off
    leaves an asymmetric component of size ε/λ; projecting removes it (the
    residual changes by O(λ · ε/λ) = O(ε)) and is followed by one Newton polish."""
    prob, x = res._problem, res._x
    y = _symmetrise_state(prob, x)
    if y is x:
        return res
    R = prob.residual(y)
    r = float(np.linalg.norm(R[prob.free]))
    y, iters, r, _ = _polish(prob, y, R, r, res.iterations, [r])
    y = _symmetrise_state(prob, y)
    r = float(np.linalg.norm(prob.residual(y)[prob.free]))
    return _make_result(prob, y, iters, r)


def _solve_like(shape: Shape, n_elements: int | None, points=None, **kw) -> FEMResult:
    """FEM solve of the collocation shape's own problem (model, v, c0, m / m0, α)."""
    if points is None:
        points = shape_points(shape, n_elements)
    model = shape.model.name
    pts = np.asarray(points, float)
    if shape.symmetric and np.allclose(pts + pts[::-1], 1.0, rtol=0, atol=1e-14):
        res = fem_solve(_mirror_symmetrised(shape), model=model, points=points, **kw)
        return _symmetric_solution(res)
    return fem_solve(shape, model=model, points=points, **kw)


def _relative(a: float, b: float) -> float:
    """(a − b)/max(|b|, 1): relative for energies of order one and above, absolute
    near E = 0 (e.g. the Helfrich sphere, E = 0 at c0 = 2, (3.32))."""
    return float((a - b) / max(abs(b), 1.0))


def fem_report(shape: Shape, n_elements: int | None = None, *,
               curvature_fraction: float = DEFAULT_CURVATURE_FRACTION,
               points=None, tol: float = 1e-10, maxiter: int = 60) -> dict:
    """Cross-check a collocation shape with the independent FEM discretisation.

    The FEM problem is the shape's own (model, v, c0, and m for ΔA / m0, α for
    ADE), solved by Newton from the shape on the curvature-graded mesh of
    :func:`shape_points` (or on ``points``).  Returns plain numbers:

    * ``fem_energy``, ``fem_sigma``, ``fem_pressure`` (κ units; Σ R_A²/κ, P R_A³/κ),
      ``fem_bending_energy``, ``fem_mean_curvature_integral``;
    * ``fem_energy_difference`` = (E_fem − E)/max(|E|, 1) (relative),
      ``fem_sigma_difference``, ``fem_pressure_difference`` (absolute, fem − collocation),
      ``fem_mean_curvature_difference`` (relative);
    * ``fem_elements``, ``fem_iterations``, ``fem_residual`` (KKT norm),
      ``fem_hamiltonian_max`` (3.13), ``fem_ensemble``, ``fem_mesh``.

    Raises :class:`FEMConvergenceError` when Newton does not converge.
    """
    points_given = points is not None
    if points is None:
        points = shape_points(shape, n_elements, curvature_fraction)
    res = _solve_like(shape, n_elements, points=points, tol=tol, maxiter=maxiter)
    return {
        "fem_energy": float(res.energy),
        "fem_sigma": float(res.sigma),
        "fem_pressure": float(res.pressure),
        "fem_bending_energy": float(res.bending_energy),
        "fem_mean_curvature_integral": float(res.mean_curvature_integral),
        "fem_energy_difference": _relative(res.energy, shape.energy),
        "fem_sigma_difference": float(res.sigma - shape.sigma),
        "fem_pressure_difference": float(res.pressure - shape.pressure),
        "fem_mean_curvature_difference": float(
            (res.mean_curvature_integral - shape.mean_curvature_integral)
            / max(abs(shape.mean_curvature_integral), 1.0)),
        "fem_elements": int(res.n_elements),
        "fem_iterations": int(res.iterations),
        "fem_residual": float(res.residual),
        "fem_hamiltonian_max": float(res.hamiltonian_max),
        "fem_ensemble": res.ensemble,
        "fem_mesh": ("P2, given vertices" if points_given else "P2, uniform in arclength" if curvature_fraction == 0
                     else f"P2, graded by |C_m''|^(1/3) (fraction {curvature_fraction:g})"),
    }


def mode_parities(sv: SecondVariation, tol: float = 1e-6, assume_symmetric: bool = False) -> list:
    """Parities ±1 of the modes (up/down symmetric / antisymmetric perturbation)
    when the base shape is up/down symmetric, else ``None`` for each mode.

    ``assume_symmetric`` accepts a base whose FEM solution is symmetric only to
    round-off amplified by a nearly singular Hessian (right at a symmetry-breaking
    bifurcation); a mode then gets a parity when |parity| is within ``tol`` of 1."""
    if not (sv.base_symmetric or assume_symmetric):
        return [None] * len(sv.eigenvalues)
    return [int(np.sign(p)) if abs(abs(p) - 1.0) < tol else None for p in sv.parity]


def fem_asymmetry(res: FEMResult) -> float:
    """max |ψ(t) + ψ(1 − t) − π| over the nodes (zero for an up/down-symmetric
    solution on a symmetric mesh)."""
    return float(np.max(np.abs(res.psi + res.psi[::-1] - np.pi)))


def shape_second_variation(shape: Shape, n_modes: int = 4,
                           n_elements: int | None = None, *, points=None,
                           tol: float = 1e-10) -> tuple[FEMResult, SecondVariation]:
    """FEM solve of ``shape`` (graded mesh) and its constrained second variation."""
    if points is None:
        points = shape_points(shape, n_elements)
    res = _solve_like(shape, n_elements, points=points, tol=tol)
    return res, second_variation(res, n_modes=n_modes)


def stability_report(shape: Shape, n_modes: int = 4,
                     n_elements: int | None = None, *, points=None) -> dict:
    """Local stability of a collocation shape at fixed constraints (A, V; and M for ΔA).

    Eigenvalues λ of the constrained second variation of Φ = E + σA − pV for
    axisymmetric perturbations, normalised by ∫ δn² dA / R_A⁴ (so a sphere
    gives C_l^(2) of (3.37)); see :func:`second_variation`.  Returns:

    * ``stability_eigenvalues``: the ``n_modes`` lowest λ, ascending;
    * ``stability_parities``: +1 (up/down symmetric mode) / −1 (antisymmetric,
      e.g. the pear mode) per eigenvalue for up/down-symmetric shapes, ``None``
      entries for asymmetric ones;
    * ``stable``: lowest λ > 0; ``stability_index``: number of negative λ among
      those computed (0 stable, ≥ 1 a saddle);
    * ``stability_lowest_antisymmetric``: lowest λ of parity −1 (``None`` when
      no such mode is among the computed ones or the shape is asymmetric);
    * ``stability_elements``, ``stability_constraints``.

    Raises :class:`FEMConvergenceError` when the FEM solve of the shape fails.
    """
    res, sv = shape_second_variation(shape, n_modes=n_modes, n_elements=n_elements,
                                     points=points)
    lam = [float(x) for x in sv.eigenvalues]
    par = mode_parities(sv)
    anti = [l for l, p in zip(lam, par) if p == -1]
    return {
        "stability_eigenvalues": lam,
        "stability_parities": par,
        "stable": bool(lam[0] > 0.0),
        "stability_index": int(sum(l < 0.0 for l in lam)),
        "stability_lowest_antisymmetric": anti[0] if anti else None,
        "stability_elements": int(res.n_elements),
        "stability_constraints": list(sv.constraints),
    }
