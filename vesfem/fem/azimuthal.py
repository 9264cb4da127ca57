"""The second variation of Φ for normal perturbations δn = u(s) cos(mφ), every m ≥ 0.

A solved axisymmetric shape X(s, φ) is displaced along its outward normal N,
X + ε u(s) cos(mφ) N, and Φ = G + σ̂A − pV + qM (the Lagrangian of
:mod:`vesfem.solver.equations`; σ̂ = σ + c0²/2) is expanded to second order in ε.
The derivation is in ``docs/second_variation.md``; per ∫cos²(mφ) dφ the ε² term is

    Q[u] = ∫ r ds { ½ δK² + a_u u² + a_d u'² + a_w w² + u (c_e u'' + c_P P) },

    w = m u / r,   P = cos ψ u'/r − m² u / r²      (u'' + P is the Laplacian of u cos mφ),
    δK = −(u'' + P + T₂ u)                            (the first variation of C1 + C2),

with coefficients (:func:`coefficients`) of the principal curvatures and the
multipliers.  Every term is a product of quantities that stay finite at the poles for
a smooth mode (u ∝ s^m), so Gauss quadrature needs no special pole treatment.  The eigenproblem

    Q[u] = λ ∫ r u² ds,   i.e.  Φ(X + ε δn N) − Φ(X) = λ ε² ∫ δn² dA / R_A⁴ + O(ε³),

is discretised with C¹ cubic Hermite elements (scikit-fem's ``ElementLineHermite``,
its basis evaluated per element: :class:`ScaledHermite`)
on a graded arclength mesh; a sphere gives C_l^(2) of (3.37) for every m ≤ l.
For m ≥ 1 the first variations of A, V and M vanish; for m = 0 the perturbations
are restricted to δA = δV = 0 (and δM = 0 for ΔA), and the ADE model adds the
rank-one term 2πα (δM)²/A of its area-difference energy.  R_A = 1 units, κ = 1.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.interpolate import CubicHermiteSpline, CubicSpline
from skfem import Basis, BilinearForm, ElementLineHermite, Functional, LinearForm, MeshLine

from vesfem.core.errors import ParameterError
from vesfem.core.shape import Shape
from vesfem.fem.banded_eigen import lowest_eigenpairs
from vesfem.fem.mesh import default_elements, shape_points

__all__ = [
    "AzimuthalModes", "MeridianFields", "ModeMesh", "azimuthal_modes", "default_mode_elements",
    "max_resolved_m", "rigid_modes",
]

#: Gauss order of the Hermite forms (the integrands are smooth, r ≈ s at the poles).
INTORDER = 10
#: Elements of the mode mesh per default FEM element (Hermite cubics, h⁴ eigenvalues),
#: and at least MIN_MODE_ELEMENTS.  More elements in a narrow neck do not help once the
#: cancellation of its large terms takes over (``docs/second_variation.md``, §9).
ELEMENTS_PER_FEM_ELEMENT = 4
MIN_MODE_ELEMENTS = 1024
#: A mode of azimuthal number m needs about this many elements per meridional
#: wavelength 2π r_max / m of its equatorial ripples.
ELEMENTS_PER_WAVELENGTH = 8


# ---------------------------------------------------------------------------
# the base shape at arbitrary arclength
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class MeridianFields:
    """r, z, ψ, C_m, C_p of a shape as smooth functions of arclength (R_A = 1 units).

    r and ψ are cubic Hermite interpolants with their exact derivatives cos ψ and
    C_m; C_m and C_p are cubic splines; z follows from z' = −sin ψ.
    """

    length: float
    r: CubicHermiteSpline
    z: CubicHermiteSpline
    psi: CubicHermiteSpline
    c_meridional: CubicSpline
    c_parallel: CubicSpline

    @classmethod
    def of(cls, shape: Shape) -> MeridianFields:
        s = np.asarray(shape.s, float)
        keep = np.concatenate([[True], np.diff(s) > 0])
        s = s[keep]
        psi, cm = np.asarray(shape.psi, float)[keep], np.asarray(shape.c_meridional, float)[keep]
        r, z = np.asarray(shape.r, float)[keep], np.asarray(shape.z, float)[keep]
        cp = np.asarray(shape.c_parallel, float)[keep]
        return cls(length=float(s[-1]), r=CubicHermiteSpline(s, r, np.cos(psi)),
                   z=CubicHermiteSpline(s, z, -np.sin(psi)), psi=CubicHermiteSpline(s, psi, cm),
                   c_meridional=CubicSpline(s, cm), c_parallel=CubicSpline(s, cp))

    def at(self, s) -> dict:
        """The fields at arclengths ``s`` (any array shape)."""
        return {"r": self.r(s), "z": self.z(s), "psi": self.psi(s),
                "cm": self.c_meridional(s), "cp": self.c_parallel(s)}


def multipliers(shape: Shape) -> tuple[float, float, float]:
    """(σ̂, p, q) of the shape equations, R_A = 1 units: σ̂ = σ + c0²/2."""
    return shape.model.sigma_hat(shape.sigma), float(shape.pressure), float(shape.q)


def coefficients(f: dict, sigma_hat: float, p: float, q: float) -> dict:
    """The coefficients of Q[u] at the points of ``f`` (``docs/second_variation.md``, (SV.3)).

    With K = C_m + C_p, K_G = C_m C_p, T₂ = C_m² + C_p², Λ = K + q/2 (the coefficient
    of δK) and Ω = ½K² + σ̂ + ½qK (the Lagrangian density)::

        a_u = K_G (Ω − ΛK) − ½pK,
        a_d = ½(Ω − Λ²) + ½Λ(C_m − C_p),    a_w = ½(Ω − Λ²) − ½Λ(C_m − C_p),
        c_e = −½Λ² + Λ(C_m − C_p),          c_P = −½Λ² − Λ(C_m − C_p).

    The O(1/a⁴) terms of a neck of radius a are all in ½δK² (small for the Jacobi
    fields of a catenoid-like neck), so they are squared, not cancelled.
    """
    cm, cp = f["cm"], f["cp"]
    k, kg, t2 = cm + cp, cm * cp, cm * cm + cp * cp
    lam = k + 0.5 * q
    omega = 0.5 * k * k + sigma_hat + 0.5 * q * k
    split = lam * (cm - cp)
    grad = 0.5 * (omega - lam * lam)
    return {"t2": t2, "a_u": kg * (omega - lam * k) - 0.5 * p * k,
            "a_d": grad + 0.5 * split,
            "a_w": grad - 0.5 * split,
            "c_e": -0.5 * lam * lam + split,
            "c_P": -0.5 * lam * lam - split}


# ---------------------------------------------------------------------------
# the modes of one m
# ---------------------------------------------------------------------------
@dataclass
class AzimuthalModes:
    """Lowest eigenpairs of the second variation for one azimuthal number m.

    ``eigenvalues`` (ascending) exclude the rigid motions, whose computed
    eigenvalues are ``zero_modes`` (m = 0: the translation along the axis; m = 1:
    the translation perpendicular to it and the rotation about a perpendicular
    axis; none for m ≥ 2) with ``zero_overlaps`` the metric overlap (1 = exact) of
    each with the exact rigid motions.  ``delta_n`` holds the modes u(s) at the mesh
    vertices ``s`` (rows, normalised to ∫ δn² dA = 1 over the surface for
    δn = u(s) cos mφ, R_A = 1 units), and ``coefficients`` their Hermite degrees of
    freedom for :meth:`evaluate`.
    """

    m: int
    eigenvalues: np.ndarray
    zero_modes: np.ndarray
    zero_overlaps: np.ndarray
    s: np.ndarray
    delta_n: np.ndarray
    coefficients: np.ndarray
    constraints: tuple
    mesh: MeshLine

    def evaluate(self, s, derivative: int = 0) -> np.ndarray:
        """The modes (rows) or their ``derivative``-th s-derivative at arclengths ``s``."""
        return _hermite_values(self.mesh, self.coefficients, np.asarray(s, float), derivative)

    @property
    def lowest(self) -> float:
        return float(self.eigenvalues[0]) if len(self.eigenvalues) else np.inf


def _hermite_values(mesh: MeshLine, coeffs: np.ndarray, s: np.ndarray, derivative: int):
    """Values (or derivatives) of cubic Hermite fields with dofs ``coeffs`` (k, 2 n_nodes)
    in skfem's order (value, slope per vertex)."""
    x = mesh.p[0]
    i = np.clip(np.searchsorted(x, s, side="right") - 1, 0, len(x) - 2)
    h = x[i + 1] - x[i]
    t = (s - x[i]) / h
    if derivative == 0:
        b = [2 * t**3 - 3 * t**2 + 1, h * (t**3 - 2 * t**2 + t), -2 * t**3 + 3 * t**2,
             h * (t**3 - t**2)]
    elif derivative == 1:
        b = [(6 * t**2 - 6 * t) / h, 3 * t**2 - 4 * t + 1, (-6 * t**2 + 6 * t) / h,
             3 * t**2 - 2 * t]
    elif derivative == 2:
        b = [(12 * t - 6) / h**2, (6 * t - 4) / h, (-12 * t + 6) / h**2, (6 * t - 2) / h]
    else:
        raise ValueError(f"derivative must be 0, 1 or 2, got {derivative}")
    c = np.atleast_2d(coeffs)
    return (c[:, 2 * i] * b[0] + c[:, 2 * i + 1] * b[1] + c[:, 2 * i + 2] * b[2]
            + c[:, 2 * i + 3] * b[3])


def default_mode_elements(shape: Shape, m_max: int = 0) -> int:
    """Hermite elements of the mode mesh: 4 × :func:`~vesfem.fem.mesh.default_elements`
    (graded at narrow necks) and at least MIN_MODE_ELEMENTS, and at least
    ELEMENTS_PER_WAVELENGTH per wavelength 2π r_max/m of the highest m over the
    contour length."""
    r_max = float(np.max(shape.r))
    by_m = ELEMENTS_PER_WAVELENGTH * m_max * shape.length / (2 * np.pi * r_max)
    return int(max(ELEMENTS_PER_FEM_ELEMENT * default_elements(shape), MIN_MODE_ELEMENTS,
                   np.ceil(by_m)))


def max_resolved_m(shape: Shape, n_elements: int) -> int:
    """The largest m that ``n_elements`` Hermite elements resolve (the inverse of
    :func:`default_mode_elements`'s wavelength rule)."""
    r_max = float(np.max(shape.r))
    return int(n_elements * 2 * np.pi * r_max / (ELEMENTS_PER_WAVELENGTH * shape.length))


class ScaledHermite(ElementLineHermite):
    """scikit-fem's C¹ cubic Hermite element with its basis written on each element.

    ``ElementLineHermite`` (an ``ElementGlobal``) inverts a Vandermonde matrix of
    monomials in the global coordinate, whose condition number grows like (s/h)³:
    at the elements of a narrow neck (h ≈ 1e-5 at s ≈ 2) it is singular.  Here the
    same basis (dofs u and du/ds at both vertices) is evaluated from the reference
    Hermite cubics on t = (s − s₀)/h, which are exact for any h."""

    def gbasis(self, mapping, X, i, tind=None):
        from skfem.element.discrete_field import DiscreteField

        mesh = mapping.mesh
        if tind is None:
            tind = np.arange(mesh.t.shape[1])
        x0 = mesh.p[0, mesh.t[0, tind]][:, None]
        h = (mesh.p[0, mesh.t[1, tind]] - mesh.p[0, mesh.t[0, tind]])[:, None]
        t = (mapping.F(X, tind=tind)[0] - x0) / h
        if i == 0:
            v, d, dd = 2 * t**3 - 3 * t**2 + 1, (6 * t**2 - 6 * t) / h, (12 * t - 6) / h**2
        elif i == 1:
            v, d, dd = h * (t**3 - 2 * t**2 + t), 3 * t**2 - 4 * t + 1, (6 * t - 4) / h
        elif i == 2:
            v, d, dd = -2 * t**3 + 3 * t**2, (-6 * t**2 + 6 * t) / h, (-12 * t + 6) / h**2
        elif i == 3:
            v, d, dd = h * (t**3 - t**2), 3 * t**2 - 2 * t, (6 * t - 2) / h
        else:
            self._index_error()
        return (DiscreteField(value=v, grad=d[None], hess=dd[None, None]),)


class ModeMesh:
    """The Hermite discretisation of Q and of the metric ∫ r u² ds on one graded mesh
    of ``n_elements`` elements (:func:`default_mode_elements` when None)."""

    def __init__(self, shape: Shape, n_elements: int | None = None):
        self.shape = shape
        self.fields = MeridianFields.of(shape)
        n = default_mode_elements(shape) if n_elements is None else int(n_elements)
        self.s_nodes = self.fields.length * shape_points(shape, n)
        self.mesh = MeshLine(self.s_nodes)
        self.basis = Basis(self.mesh, ScaledHermite(), intorder=INTORDER)
        sq = self.basis.global_coordinates().value[0]
        self.f = self.fields.at(sq)
        self.coef = coefficients(self.f, *multipliers(shape))
        self.metric = _metric.assemble(self.basis, r=self.f["r"])

    def stiffness(self, m: int):
        """The matrix of the bilinear form B of Q (B(u, u) = Q[u], (SV.3)) for m,
        assembled element by element from the four Hermite basis functions at the
        quadrature points (shared by every m; B is symmetric: ten local pairs)."""
        w = dict(self.coef, m=float(m), r=self.f["r"], cos=np.cos(self.f["psi"]))
        blocks = [_blocks(phi, w) for (phi,) in self.basis.basis]
        local = np.empty((4, 4, self.basis.nelems))
        for i in range(4):
            for j in range(i, 4):
                local[i, j] = local[j, i] = np.sum(_pair(blocks[i], blocks[j], w)
                                                   * self.basis.dx, axis=1)
        dofs = self.basis.element_dofs
        rows, cols = np.broadcast_to(dofs[:, None], local.shape), np.broadcast_to(dofs, local.shape)
        return sp.coo_matrix((local.ravel(), (rows.ravel(), cols.ravel())),
                             shape=(self.basis.N,) * 2).tocsr()

    def rayleigh(self, coeffs: np.ndarray, m: int) -> np.ndarray:
        """Q[u] / ∫ r u² ds of each row of Hermite dofs, by quadrature of (SV.3).

        Evaluating the integrand from u, u', u'' at the quadrature points loses
        only O(ε/h²) to round-off, where the matrix form uᵀHu of this fourth-order
        operator loses O(ε/h⁴) (8e-6 at 2048 elements on a prolate)."""
        f, c = self.f, self.coef
        out = []
        for x in np.atleast_2d(coeffs):
            u = self.basis.interpolate(x)
            q = _energy.assemble(self.basis, u=u, m=float(m), r=f["r"], cos=np.cos(f["psi"]),
                                 **c)
            out.append(q / _norm.assemble(self.basis, u=u, r=f["r"]))
        return np.array(out)

    def functional(self, density: np.ndarray) -> np.ndarray:
        """∫ r g φ_i ds for each basis function (g at the quadrature points)."""
        return _load.assemble(self.basis, r=self.f["r"], g=density)

    def fixed_dofs(self, m: int) -> np.ndarray:
        """Pole conditions of a smooth mode u ∝ s^m: u' = 0 (m = 0), u = 0 (m = 1),
        u = u' = 0 (m ≥ 2) at both poles."""
        ends = [0, 2 * (self.mesh.p.shape[1] - 1)]
        dofs = []
        for e in ends:
            if m >= 1:
                dofs.append(e)
            if m != 1:
                dofs.append(e + 1)
        return np.array(dofs, int)

    def hermite_dofs(self, values, slopes) -> np.ndarray:
        """Interleaved (value, slope) dofs of a field given at the vertices."""
        out = np.empty(2 * len(values))
        out[0::2], out[1::2] = values, slopes
        return out


def _blocks(u, w):
    """(u, u', w = m u/r, u'', P = cos ψ u'/r − m² u/r², −δK = u'' + P + T₂u) at the
    quadrature points."""
    m, r = w["m"], w["r"]
    value, d, e = np.asarray(u), u.grad[0], u.hess[0, 0]
    p = w["cos"] * d / r - m * m * value / r**2
    return value, d, m * value / r, e, p, e + p + w["t2"] * value


def _pair(bu, bv, w):
    """The integrand of the symmetric bilinear form B of Q (B(u, u) = Q[u], (SV.3)) for
    the blocks (:func:`_blocks`) of two fields."""
    return w["r"] * (0.5 * bu[5] * bv[5] + w["a_u"] * bu[0] * bv[0] + w["a_d"] * bu[1] * bv[1]
                     + w["a_w"] * bu[2] * bv[2]
                     + 0.5 * w["c_e"] * (bu[0] * bv[3] + bv[0] * bu[3])
                     + 0.5 * w["c_P"] * (bu[0] * bv[4] + bv[0] * bu[4]))


@Functional
def _energy(w):
    """The integrand of Q[u] (SV.3) for the field ``w["u"]``."""
    b = _blocks(w["u"], w)
    return w["r"] * (0.5 * b[5] ** 2 + w["a_u"] * b[0] ** 2 + w["a_d"] * b[1] ** 2
                     + w["a_w"] * b[2] ** 2 + b[0] * (w["c_e"] * b[3] + w["c_P"] * b[4]))


@Functional
def _norm(w):
    return w["r"] * np.asarray(w["u"]) ** 2


@BilinearForm
def _metric(u, v, w):
    return w["r"] * np.asarray(u) * np.asarray(v)


@LinearForm
def _load(v, w):
    return w["r"] * w["g"] * np.asarray(v)


# ---------------------------------------------------------------------------
# rigid motions and constraints
# ---------------------------------------------------------------------------
def rigid_modes(fields: MeridianFields, s: np.ndarray, m: int) -> list[tuple[str, np.ndarray,
                                                                              np.ndarray]]:
    """Normal components u(s) (values, slopes) of the rigid motions with azimuthal number m.

    m = 0: translation along the axis, u = N·e_z = cos ψ.  m = 1: translation along
    x, u = sin ψ, and rotation about the y axis through the height z_c of the area
    centroid, u = (e_y × (X − z_c e_z))·N / cos φ = (z − z_c) sin ψ − r cos ψ (zero for
    a sphere, whose rotations move no point along its normal).
    """
    f = fields.at(s)
    psi, cm, r, z = f["psi"], f["cm"], f["r"], f["z"]
    sin, cos = np.sin(psi), np.cos(psi)
    if m == 0:
        return [("translation z", cos, -sin * cm)]
    if m == 1:
        sq = np.linspace(0.0, fields.length, 4001)
        rq = fields.r(sq)
        zc = np.trapezoid(rq * fields.z(sq), sq) / np.trapezoid(rq, sq)
        zr = z - zc
        return [("translation x", sin, cos * cm),
                ("rotation y", zr * sin - r * cos, -1.0 + cm * (zr * cos + r * sin))]
    return []


def _constraint_rows(prob: ModeMesh, m: int) -> tuple[tuple, list]:
    """m = 0: δA = ∫ K u dA, δV = ∫ u dA and, for ΔA, δM = ∫ K_G u dA."""
    if m != 0:
        return (), []
    f = prob.f
    k, kg = f["cm"] + f["cp"], f["cm"] * f["cp"]
    names, rows = ["A", "V"], [prob.functional(k), prob.functional(np.ones_like(k))]
    if prob.shape.model.name == "da":
        names.append("M")
        rows.append(prob.functional(kg))
    return tuple(names), rows


def _independent(rows: list, free: np.ndarray, rtol: float = 1e-8) -> np.ndarray:
    """An orthonormal basis of the span of the constraint rows on the free dofs (rank-
    revealing: the A and V rows of a sphere are parallel)."""
    if not rows:
        return np.zeros((0, free.size))
    C = np.array([row[free] for row in rows])
    C = C / np.linalg.norm(C, axis=1, keepdims=True)
    _, sv, vt = np.linalg.svd(C, full_matrices=False)
    return vt[: int(np.sum(sv > rtol * sv[0]))]


# ---------------------------------------------------------------------------
# the eigenproblem
# ---------------------------------------------------------------------------
def _split_rigid(prob: ModeMesh, free, Mf, U, rig) -> tuple[np.ndarray, np.ndarray]:
    """Which computed eigenvectors (columns of U, M-orthonormal) are the rigid motions.

    The rigid motions span a subspace R (a sphere's rotations, which move no point
    along the normal, drop out); the dim R eigenvectors with the largest share in R
    are the zero modes.  Returns the mask of the other (physical) modes and the
    principal cosines between the chosen eigenvectors and R (1 = exact)."""
    keep = np.ones(U.shape[1], bool)
    if not rig:
        return keep, np.zeros(0)
    X = np.array([prob.hermite_dofs(values, slopes)[free] for _, values, slopes in rig]).T
    size = prob.hermite_dofs(np.hypot(prob.fields.r(prob.s_nodes), 1.0),
                             np.zeros_like(prob.s_nodes))[free]
    gram = X.T @ (Mf @ X)
    w, V = np.linalg.eigh(gram)
    good = w > 1e-12 * float(size @ (Mf @ size))
    R = X @ (V[:, good] / np.sqrt(w[good]))          # M-orthonormal basis of R
    O = U.T @ (Mf @ R)
    chosen = np.argsort(-np.sum(O * O, axis=1))[: R.shape[1]]
    keep[chosen] = False
    cosines = np.linalg.svd(O[np.sort(chosen)], compute_uv=False)
    return keep, cosines


def azimuthal_modes(shape: Shape, m: int, k: int = 4, n_elements: int | None = None, *,
                    mesh: ModeMesh | None = None, hint: float | None = None
                    ) -> AzimuthalModes:
    """The ``k`` lowest non-rigid eigenvalues λ of the second variation for azimuthal
    number ``m`` of a converged ``shape`` (SC, ΔA or ADE), with its rigid zero modes.

    ``n_elements`` Hermite elements on the shape's graded mesh
    (:func:`default_mode_elements`), or a prepared ``mesh`` shared by several m.
    ``hint``: an estimate of the lowest eigenvalue, rigid motions included, for the
    shift of the eigen-solve (``docs/second_variation.md`` §7; the result does not
    depend on it beyond the solver's tolerance).
    Raises :class:`~vesfem.core.errors.ParameterError`
    for m < 0, m beyond what the mesh resolves (:func:`max_resolved_m`) or a shape that
    did not converge.
    """
    if not isinstance(m, (int, np.integer)) or m < 0:
        raise ParameterError(f"m (azimuthal number) must be an integer >= 0, got {m!r}")
    if not isinstance(k, (int, np.integer)) or k < 1:
        raise ParameterError(f"k (eigenvalues per m) must be an integer >= 1, got {k!r}")
    if not shape.converged:
        raise ParameterError("shape: the solve did not converge, so it has no second variation")
    prob = ModeMesh(shape, n_elements) if mesh is None else mesh
    n_el = prob.mesh.p.shape[1] - 1
    if m > max(1, max_resolved_m(shape, n_el)):
        raise ParameterError(f"m = {m} is not resolved by {n_el} elements: m must be <= "
                             f"{max_resolved_m(shape, n_el)} (give more elements)")
    H = prob.stiffness(m)
    M = prob.metric
    nd = H.shape[0]
    free = np.ones(nd, bool)
    free[prob.fixed_dofs(m)] = False
    free = np.flatnonzero(free)
    Hf, Mf = H[free][:, free], M[free][:, free]
    names, rows = _constraint_rows(prob, m)
    C = _independent(rows, free)
    ranks = None
    model = shape.model
    if m == 0 and model.name == "ade":       # 2πα (δM)²/A, δM = 2π ∫ K_G u r ds
        g = prob.functional(prob.f["cm"] * prob.f["cp"])[free]
        ranks = (4 * np.pi**2 * model.alpha / shape.area, g)
    rig = rigid_modes(prob.fields, prob.s_nodes, m)
    U = lowest_eigenpairs(Hf, Mf, C, ranks, k + len(rig), hint)
    coeffs = np.zeros((U.shape[1], nd))
    coeffs[:, free] = U.T
    lam = prob.rayleigh(coeffs, m)
    if ranks is not None:
        lam = lam + ranks[0] * (U.T @ ranks[1]) ** 2
    order = np.argsort(lam)
    lam, U, coeffs = lam[order], U[:, order], coeffs[order]
    keep, overlaps = _split_rigid(prob, free, Mf, U, rig)
    # ∫ δn² dA = 1 for δn = u cos mφ (∫cos² mφ dφ = 2π for m = 0, π for m ≥ 1)
    coeffs_phys = coeffs[keep][:k] / np.sqrt(2 * np.pi if m == 0 else np.pi)
    # sign: largest |u| positive, so modes are reproducible
    vals = coeffs_phys[:, 0::2]
    sign = np.sign(vals[np.arange(len(vals)), np.argmax(np.abs(vals), axis=1)])
    coeffs_phys = coeffs_phys * sign[:, None]
    return AzimuthalModes(m=int(m), eigenvalues=lam[keep][:k], zero_modes=lam[~keep],
                          zero_overlaps=overlaps, s=prob.s_nodes,
                          delta_n=coeffs_phys[:, 0::2], coefficients=coeffs_phys,
                          constraints=names, mesh=prob.mesh)
