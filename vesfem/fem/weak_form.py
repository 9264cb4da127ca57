"""The discrete Lagrangian of the axisymmetric vesicle problem (scikit-fem forms).

The independent cross-check of :mod:`vesfem.solver.collocation`: it discretises the
*variational* problem, not the Euler–Lagrange ODEs, and shares no residual code with
the collocation solver.  Units and signs: ``docs/CONVENTIONS.md`` (R_A = 1, κ = 1).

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
Q = α(m̄ − m0) for ADE.  Expanding ½ r J² avoids the 0/0 of sin ψ / r at the poles:
Gauss points never lie on r = 0, and sin²ψ/r is smooth there.

γ ∈ DG-P1 because r ↦ r_t maps {P2, r(0) = r(1) = 0} onto the zero-mean DG-P1
functions: testing with all of DG-P1 imposes r_t = Π(L cos ψ) (element-wise L²
projection) *and* the closure ∫ L cos ψ dt = 0, with no spurious constraint or mode.
ψ and γ carry O(h²) errors (H¹, L²), and the energy is the stationary value of ℓ, so
E_h − E = O(h⁴).  Translation along the axis does not appear (z is reconstructed from
z_t = −L sin ψ, z(0) = 0), so the Hessian has no zero mode from it.
"""
from __future__ import annotations

import numpy as np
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

from vesfem.core.model import Model

TWO_PI = 2.0 * np.pi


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


def sigma_offset(model: Model) -> float:
    """σ reported (that of the collocation equations, whose density holds c0² A/2)
    minus the σ dof of the weak form: −c0²/2 for ADE, whose density leaves c0² A/2 out
    (held at the target area as the constant 2πc0² of (4.14)), so its σ dof carries
    the c0²/2 itself; else 0."""
    return -0.5 * model.c0 ** 2 if model.name == "ade" else 0.0


class _Problem:
    """Discrete Lagrangian ℓ on a MeshLine: values, gradient (KKT residual), Hessian.

    ``model`` gives the constraints and parameters (v, c0; m for ΔA; m0, α for ADE);
    ``fixed`` holds multipliers kept fixed, e.g. {"sigma": 0.3}, whose constraint is
    then dropped.
    """

    def __init__(self, points, model: Model, fixed=None, intorder=8):
        self.model = model
        self.mesh = MeshLine(np.asarray(points, dtype=float))
        self.bp = Basis(self.mesh, ElementLineP2(), intorder=intorder)     # ψ, r, z
        self.bg = Basis(self.mesh, ElementDG(ElementLineP1()), intorder=intorder)  # γ, η
        self.n_el = self.mesh.t.shape[1]
        n2, ng = self.bp.N, self.bg.N
        self.n2, self.ng = n2, ng
        self.globals = ["L", "sigma", "p"]
        if model.name in ("da", "ade"):
            self.globals.append("Q")
        if model.name == "ade":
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
        self.fixed = dict(fixed or {})
        free = np.ones(self.N, dtype=bool)
        for off in (0, n2):
            free[off + self.d0] = free[off + self.d1] = False
        for g in self.fixed:
            free[self.ig[g]] = False
        self.free = free
        # q0 and c_A of the density (ΔA has c0 = 0); ADE holds its c0² A/2 at the
        # target area, as the constant 2π c0² of F
        self.q0 = -2.0 * model.c0
        self.cA = 0.0 if model.name == "ade" else 0.5 * model.c0 ** 2
        # so the σ dof of ADE is the collocation's σ plus c0²/2: the same Lagrangian,
        # the multiplier shifted (sigma_offset)
        self.sigma_offset = sigma_offset(model)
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

    def integrals(self, x):
        """(E, G, M, A, V): the energy as it enters ℓ, the bending energy G,
        M = ½∮(C1 + C2) dA, area and volume.  E is :meth:`Model.energy`: at the discrete
        A for SC (2.29) and ΔA (2.30), at the target A = 4π for ADE, whose (4.14) ℓ
        holds in its R_A = 1 form W = G − 2 c0 M + 2π c0² + (α/2)(M − m0)²."""
        psi, a, r, b, gam = self.fields(x)
        L = self.gval(x, "L")
        s = np.sin(psi)
        dx = self.bp.dx
        G = TWO_PI * np.sum((r * a * a / (2 * L) + a * s + L * s * s / (2 * r)) * dx)
        M = TWO_PI * np.sum(0.5 * (r * a + L * s) * dx)
        A = TWO_PI * np.sum(r * L * dx)
        V = TWO_PI * np.sum(0.5 * L * r * r * s * dx)
        model = self.model
        E = model.energy(G, M, model.area if model.name == "ade" else A)
        return float(E), float(G), float(M), float(A), float(V)

    def _F(self, x):
        """Global (non-integral) part of ℓ and its gradient/Hessian in the globals."""
        model = self.model
        sig, p = self.gval(x, "sigma"), self.gval(x, "p")
        a0, v0 = 2.0, 2.0 * model.v / 3.0          # A0/2π, V0/2π in R_A = 1 units
        F = -sig * a0 + p * v0
        dF = {"sigma": -a0, "p": v0}
        d2F = {}
        if model.name == "da":
            Q = self.gval(x, "Q")
            F += -Q * model.m / TWO_PI
            dF["Q"] = -model.m / TWO_PI
        elif model.name == "ade":     # (4.14) at A = 4π, with m̄ for M and Q its multiplier
            Q, mb, alpha, m0 = self.gval(x, "Q"), self.gval(x, "mb"), model.alpha, model.m0
            F += (0.5 * alpha * (mb - m0) ** 2 - Q * mb) / TWO_PI + model.c0 ** 2
            dF["Q"] = -mb / TWO_PI
            dF["mb"] = (alpha * (mb - m0) - Q) / TWO_PI
            d2F[("mb", "mb")] = alpha / TWO_PI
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
        f_pp = (-a * s + L * np.cos(2 * psi) / r - 0.5 * q * L * s + 0.5 * p * L * r * r * s
                + gam * L * c)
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

    def z_tangent(self, x, yidx):
        """δz at the P2 dofs as a linear map (n2 × len(yidx)) of a perturbation of the
        unknowns ``yidx``: ∫ η (δz_t + L cos ψ δψ + sin ψ δL) = 0 for η ∈ DG-P1, δz(0) = 0."""
        psi = self.fields(x)[0]
        o = self._ones()
        b_psi = asm(_bilinear, self.bp, self.bg, c00=self.gval(x, "L") * np.cos(psi),
                    c10=0 * o, c01=0 * o, c11=0 * o).toarray()
        b_len = asm(_linear, self.bg, c0=np.sin(psi), c1=0 * o)
        pos = {int(k): j for j, k in enumerate(yidx)}
        rhs = np.zeros((self.ng, len(yidx)))
        for i in range(self.n2):
            j = pos.get(i)
            if j is not None:
                rhs[:, j] = b_psi[:, i]
        rhs[:, pos[self.ig["L"]]] = b_len
        lu = self.z_factor()
        tz = np.zeros((self.n2, len(yidx)))
        tz[self._zkeep] = -lu.solve(rhs)
        return tz

    # -- quantities at a solution ---------------------------------------------
    def meridional_curvature(self, x):
        """C_m at the P2 dofs: the L² projection of ψ_t / L onto P2."""
        o = self._ones()
        mass = asm(_bilinear, self.bp, self.bp, c00=o, c10=0 * o, c01=0 * o, c11=0 * o)
        rhs = asm(_linear, self.bp, c0=self.fields(x)[1] / self.gval(x, "L"), c1=0 * o)
        return spla.spsolve(mass.tocsc(), rhs)

    def hamiltonian(self, x):
        """The Hamiltonian (3.13) of the arclength form at the quadrature points; it
        vanishes on solutions (its error is that of γ, O(h²))."""
        psi, a, r, b, gam = self.fields(x)
        L, sig, p, Q, q, sA = self._params(x)
        s = np.sin(psi)
        return (0.5 * r * (a / L) ** 2 - 0.5 * s ** 2 / r - 0.5 * q * s - sA * r
                + 0.5 * p * r * r * s + gam * np.cos(psi))
