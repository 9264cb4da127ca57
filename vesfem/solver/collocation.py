"""Collocation solves of the shape equations with ``scipy.integrate.solve_bvp``.

The contour is split at a junction into two segments, each integrated from its
own pole on t ∈ [0, 1] (the thesis's two-sided shooting of Appendix B, here as
one boundary-value problem).  The south segment is written in the frame
reflected through the equatorial plane, where it obeys the same equations:
ψ̃ = π − ψ, ũ = u, γ̃ = −γ, r̃ = r.  At the junction r, ψ, u and γ match.
Up/down-symmetric shapes use one segment from the pole to the equator
(ψ = π/2, γ = 0 there).  Starting each segment at its own pole avoids the
round-off that spoils a single pole-to-pole segment near the far pole.

Boundary conditions per segment at its pole: ψ = r = z = A = V = M = G = 0 and,
on the north segment, γ = 0 (H = 0, (3.15)); γ̃ = 0 at the south pole then
follows from the conservation of H and is reported as a diagnostic.

Ensembles: (A, V) fixes A = 4π, V = 4πv/3 with σ, p unknown; (σ, p) fixes the
multipliers and leaves A, V free (the sheets Φ_n(σ, p), (3.16)).

solve_bvp gets the analytic Jacobians ``fun_jac`` and ``bc_jac``
(:mod:`vesfem.solver.jacobians`) instead of its own forward differences.

The collocated running integrals (A, V, M) are divided by those of a sphere of the
problem's length scale (:func:`length_scale_of`).  solve_bvp measures a collocation
residual relative to 1 + |f|, and its round-off is ε|y|/h: on the fine mesh of a
narrow neck (h ~ 1e-7) of a vesicle of V = 272 (C0 = 1 units) that ε|y|/h alone is
~1e-7 and grows with every node solve_bvp adds, so an unscaled solve at a neck
of 3e-4 never met tol = 1e-6.  Scaled, the integrals are O(1) and that floor is gone.
"""
from __future__ import annotations

import numpy as np

from vesfem.core.budget import check_budget
from vesfem.core.contour import Contour, self_intersects
from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.state import (
    AREA,
    BENDING,
    DIFF,
    GAMMA,
    MEANCURV,
    NSTATE,
    PSI,
    VOLUME,
    CompanionSpheres,
    Ensemble,
    Guess,
    J,
    R,
    SolverState,
    Z,
)
from vesfem.core.units import FOUR_PI, Units
from vesfem.solver import equations as eq
from vesfem.solver import jacobians as jac
from vesfem.solver.mesh_adaptation import collocate, run_solve_bvp

DEFAULT_MAX_NODES = 20000
#: The junctions placed at a waist, by the tangent angle ψ there (north frame): a
#: ``"neck"`` between two bodies side by side (a pear, a dumbbell, a multiplet) and an
#: ``"inner neck"``, where a stomatocyte's contour turns into its invagination.
NECK_JUNCTIONS = {"neck": np.pi / 2, "inner neck": -np.pi / 2}


class _BoundaryValueProblem:
    """Packs unknown parameters and boundary conditions for one solve.

    Only the states that enter boundary conditions are collocated: ψ, J, γ, r, D,
    plus A and V in the (A, V) ensemble, V in the neck_V ensemble, M when q is free
    and A for the ADE condition on q.  z, G (and A, V, M otherwise) are integrated
    afterwards from the collocation interpolant.  Everything is in the model's units.
    """

    def __init__(self, model: Model, ensemble: Ensemble, symmetric: bool,
                 junction: float | str, length_scale: float | None = None):
        self.model, self.ensemble, self.symmetric = model, ensemble, symmetric
        self.junction = junction
        self.av = ensemble.kind == "AV"
        self.neck = ensemble.kind == "neck"
        self.neck_v = ensemble.kind == "neck_V"
        if self.av:
            self.area_target = ensemble.area if ensemble.area is not None else model.area
        if self.av or self.neck_v:
            self.volume_target = ensemble.volume if ensemble.volume is not None else model.volume
        self.q_free = model.q_fixed is None
        self.q_fixed = model.q_fixed
        self.nseg = 1 if symmetric else 2
        needs_area = self.av or model.name == "ade"
        self.rows = [PSI, J, GAMMA, R, DIFF] + ([AREA] if needs_area else []) + (
            [VOLUME] if self.av or self.neck_v else []) + ([MEANCURV] if self.q_free else [])
        self.nrow = len(self.rows)
        self._at = {row: i for i, row in enumerate(self.rows)}
        #: the running integrals that :meth:`full_state` integrates after the solve
        self._integrated = tuple(row for row in eq.INTEGRALS if row not in self._at)
        self.length_scale = (length_scale_of(model, ensemble) if length_scale is None
                             else float(length_scale))
        sphere = {AREA: FOUR_PI * self.length_scale**2,
                  VOLUME: FOUR_PI * self.length_scale**3 / 3.0,
                  MEANCURV: FOUR_PI * self.length_scale}
        #: each collocated row is the state row times this factor (1 but for A, V, M)
        self.row_scale = np.array([1.0 / sphere.get(row, 1.0) for row in self.rows])
        self.scale = np.tile(self.row_scale, self.nseg)
        # where σ̂, p and q sit among the unknown parameters (absent: held fixed)
        free = ["sigma_hat", "p"] if self.av or self.neck_v else ["sigma_hat"] if self.neck else []
        free += ["q"] if self.q_free else []
        self._param_at = {name: self.nseg + i for i, name in enumerate(free)}

    def active(self, y_full: np.ndarray) -> np.ndarray:
        """The collocated (scaled) rows of a full (NSTATE per segment) state array."""
        rows = np.vstack([y_full[k * NSTATE + np.array(self.rows)] for k in range(self.nseg)])
        return rows * self.scale[:, None]

    def pack(self, g: Guess) -> np.ndarray:
        p = list(g.lengths)
        if self.av or self.neck_v:
            p += [g.sigma_hat, g.p]
        elif self.neck:
            p += [g.sigma_hat]
        if self.q_free:
            p += [g.q]
        return np.array(p, float)

    def unpack(self, params):
        lengths = params[: self.nseg]
        i = self.nseg
        if self.av or self.neck_v:
            sigma_hat, p = params[i], params[i + 1]
            i += 2
        elif self.neck:
            sigma_hat, p = params[i], self.ensemble.p
            i += 1
        else:
            sigma_hat, p = self.ensemble.sigma_hat, self.ensemble.p
        q = params[i] if self.q_free else self.q_fixed
        return lengths, sigma_hat, p, q

    def rates(self, x, y, sigma_hat, p, q) -> np.ndarray:
        """d/ds of the collocated rows (per unit arclength), shape (nseg, nrow, m): the
        shape equations of :func:`~vesfem.solver.equations.core_rates` and the
        running integrals, all segments at once."""
        ys = y.reshape(self.nseg, self.nrow, -1)
        psi, j, gamma, r, d = ys[:, 0], ys[:, 1], ys[:, 2], ys[:, 3], ys[:, 4]
        sin, cos = np.sin(psi), np.cos(psi)
        out = np.empty_like(ys)
        for i, rate in enumerate(eq.core_rates(x, psi, j, gamma, r, d, sigma_hat, p, q,
                                               sin=sin, cos=cos)):
            out[:, i] = rate
        for i, row in enumerate(self.rows[5:], 5):
            out[:, i] = eq.integral_rate(row, psi, j, r, d, sin)
            out[:, i] *= self.row_scale[i]
        return out

    def fun(self, x, y, params):
        """d/dt of the collocated rows: ℓ_k times :meth:`rates` on segment k."""
        check_budget()
        lengths, sigma_hat, p, q = self.unpack(params)
        out = self.rates(x, y, sigma_hat, p, q)
        out *= lengths[:, None, None]
        return out.reshape(y.shape)

    def fun_jac(self, x, y, params, multipliers: bool = False):
        """∂fun/∂y, shape (n, n, m), and ∂fun/∂params, shape (n, k, m)
        (:mod:`vesfem.solver.jacobians`).  With ``multipliers`` also ∂fun/∂(σ̂, p, q),
        shape (n, 3, m), whether or not they are unknowns."""
        check_budget()
        lengths, sigma_hat, p, q = self.unpack(params)
        nseg, nr, m = self.nseg, self.nrow, x.size
        ys = y.reshape(nseg, nr, m)
        # written in place, segment by segment: large temporaries cost page faults
        df_dy = np.zeros((nseg, nr, nseg, nr, m))
        df_dp = np.zeros((nseg, nr, params.size, m))
        df_dc = np.zeros((nseg, nr, 3, m))
        rates = self.rates(x, y, sigma_hat, p, q)
        for k in range(nseg):
            psi, j, gamma, r, d = ys[k, :5]
            block = df_dy[k, :, k]
            jac.core_jacobian(x, psi, j, gamma, r, d, p, q, out=block[:5, :5],
                              columns=df_dc[k, :5])
            for i, row in enumerate(self.rows[5:], 5):
                jac.integral_jacobian(row, psi, j, r, d, out=block[i, :5])
                block[i, :5] *= self.row_scale[i]
            block *= lengths[k]
            df_dc[k] *= lengths[k]
            df_dp[k, :, k] = rates[k]
        for i, name in enumerate(("sigma_hat", "p", "q")):
            if name in self._param_at:
                df_dp[:, :, self._param_at[name]] = df_dc[:, :, i]
        out = (df_dy.reshape(nseg * nr, nseg * nr, m), df_dp.reshape(nseg * nr, -1, m))
        return out + (df_dc.reshape(nseg * nr, 3, m),) if multipliers else out

    def bc(self, ya, yb, params):
        lengths, sigma_hat, p, q = self.unpack(params)
        at, nr = self._at, self.nrow
        n, nb = ya[:nr], yb[:nr]
        integrals = [at[row] for row in (AREA, VOLUME, MEANCURV) if row in at]
        res = [n[at[PSI]], n[at[R]], n[at[GAMMA]], n[at[DIFF]]] + [n[i] for i in integrals]
        if self.symmetric:
            res += [nb[at[PSI]] - np.pi / 2, nb[at[GAMMA]]]
            total = 2.0 * nb
        else:
            s, sb = ya[nr:], yb[nr:]
            res += [s[at[PSI]], s[at[R]], s[at[DIFF]]] + [s[i] for i in integrals]
            res += [nb[at[R]] - sb[at[R]], nb[at[PSI]] + sb[at[PSI]] - np.pi,
                    nb[at[J]] - sb[at[J]], nb[at[GAMMA]] + sb[at[GAMMA]]]
            if self.junction in NECK_JUNCTIONS:
                res += [nb[at[PSI]] - NECK_JUNCTIONS[self.junction]]
            else:
                res += [lengths[0] - self.junction * (lengths[0] + lengths[1])]
            total = nb + sb
        spheres = self.companion_spheres(sigma_hat, p, q)
        scale = self.scale_of
        if self.av:   # the A and V conditions in the scaled rows' units
            res += [total[at[AREA]] + (spheres.area - self.area_target) * scale(AREA),
                    total[at[VOLUME]] + (spheres.volume - self.volume_target) * scale(VOLUME)]
        elif self.neck_v:
            res += [total[at[VOLUME]] + (spheres.volume - self.volume_target) * scale(VOLUME)]
        if self.neck or self.neck_v:
            res += [nb[at[R]] - self.ensemble.neck_radius]
        if self.q_free:
            area = total[at[AREA]] / scale(AREA) + spheres.area if AREA in at else None
            res += [self.model.q_condition(q, total[at[MEANCURV]] / scale(MEANCURV), area)]
        return np.array(res)

    def scale_of(self, row: int) -> float:
        """The factor of a collocated state row (:attr:`row_scale`)."""
        return float(self.row_scale[self._at[row]])

    def bc_jac(self, ya, yb, params):
        """∂bc/∂ya, ∂bc/∂yb, shape (n + k, n), and ∂bc/∂params, shape (n + k, k), row
        by row as :meth:`bc` builds them (ADE: q-condition through M, A and the
        companion spheres' area; companions: R(σ̂, p, q) of (3.28))."""
        lengths, sigma_hat, p, q = self.unpack(params)
        at, nr, n, k = self._at, self.nrow, ya.size, params.size
        dya, dyb, dp = np.zeros((n + k, n)), np.zeros((n + k, n)), np.zeros((n + k, k))
        integrals = [at[row] for row in (AREA, VOLUME, MEANCURV) if row in at]
        pole = [at[PSI], at[R], at[GAMMA], at[DIFF]] + integrals
        if not self.symmetric:
            pole += [nr + i for i in [at[PSI], at[R], at[DIFF]] + integrals]
        dya[range(len(pole)), pole] = 1.0
        i = len(pole)
        if self.symmetric:
            dyb[i, at[PSI]] = dyb[i + 1, at[GAMMA]] = 1.0
            i += 2
            total, weights = 2.0 * yb, ((0, 2.0),)
        else:
            for row, sign in ((R, -1.0), (PSI, 1.0), (J, -1.0), (GAMMA, 1.0)):
                dyb[i, at[row]], dyb[i, nr + at[row]] = 1.0, sign
                i += 1
            if self.junction in NECK_JUNCTIONS:
                dyb[i, at[PSI]] = 1.0
            else:
                dp[i, :2] = 1.0 - self.junction, -self.junction
            i += 1
            total, weights = yb[:nr] + yb[nr:], ((0, 1.0), (nr, 1.0))

        def add_total(i, row, factor=1.0):
            for offset, weight in weights:
                dyb[i, offset + at[row]] += factor * weight

        spheres = self.companion_spheres(sigma_hat, p, q)
        d_area, d_volume = np.zeros(k), np.zeros(k)
        if spheres.count:
            grad = jac.companion_radius_gradient(sigma_hat, p, q, self.ensemble.companion_root)
            radius, count = spheres.radius, spheres.count
            for name, g in zip(("sigma_hat", "p", "q"), grad, strict=True):
                if name in self._param_at:
                    d_area[self._param_at[name]] = count * 8.0 * np.pi * radius * g
                    d_volume[self._param_at[name]] = count * 4.0 * np.pi * radius**2 * g
        scale = self.scale_of
        if self.av:
            add_total(i, AREA)
            add_total(i + 1, VOLUME)
            dp[i], dp[i + 1] = d_area * scale(AREA), d_volume * scale(VOLUME)
            i += 2
        elif self.neck_v:
            add_total(i, VOLUME)
            dp[i] = d_volume * scale(VOLUME)
            i += 1
        if self.neck or self.neck_v:
            dyb[i, at[R]] = 1.0
            i += 1
        if self.q_free:
            area = total[at[AREA]] / scale(AREA) + spheres.area if AREA in at else None
            g_q, g_m, g_a = jac.q_condition_gradient(self.model, q,
                                                     total[at[MEANCURV]] / scale(MEANCURV), area)
            dp[i, self._param_at["q"]] = g_q
            add_total(i, MEANCURV, g_m / scale(MEANCURV))
            if area is not None:
                add_total(i, AREA, g_a / scale(AREA))
                dp[i] += g_a * d_area
            i += 1
        assert i == n + k, (i, n, k)
        return dya, dyb, dp

    def companion_spheres(self, sigma_hat, p, q) -> CompanionSpheres:
        """Radius, total area and volume of the companion spheres (solver units)."""
        n = self.ensemble.companions
        if n == 0:
            return CompanionSpheres(0, None, 0.0, 0.0)
        radius = self.ensemble.companion_radius(sigma_hat, p, q)
        return CompanionSpheres(n, radius, n * 4.0 * np.pi * radius**2,
                                n * 4.0 * np.pi * radius**3 / 3.0)

    def full_state(self, sol) -> np.ndarray:
        """All rows per segment on ``sol.x``.

        The running integrals that were not collocated are integrated with the
        collocation's own Simpson rule, y_{i+1} − y_i = h/6 (f_i + 4 f_mid + f_{i+1})
        at the collocation midpoint state, so they are exactly what collocating
        them would have given.  f at the nodes is solve_bvp's own (``sol.yp``) where
        the solution carries it.
        """
        x, y, h = sol.x, sol.y, np.diff(sol.x)
        f = sol.yp if hasattr(sol, "yp") else self.fun(x, y, sol.p)
        ym = 0.5 * (y[:, 1:] + y[:, :-1]) - 0.125 * h * (f[:, 1:] - f[:, :-1])
        lengths, _, _, _ = self.unpack(sol.p)
        out = np.zeros((NSTATE * self.nseg, x.size))
        for k in range(self.nseg):
            seg, segm = y[k * self.nrow:(k + 1) * self.nrow], ym[k * self.nrow:(k + 1) * self.nrow]
            full = out[k * NSTATE:(k + 1) * NSTATE]
            for row in (PSI, J, GAMMA, R, DIFF):
                full[row] = seg[self._at[row]]
            for row in self.rows[5:]:
                full[row] = seg[self._at[row]] / self.scale_of(row)
            core = (PSI, J, R, DIFF)
            ends = eq.integral_rates(*(seg[self._at[row]] for row in core), rows=self._integrated)
            mids = eq.integral_rates(*(segm[self._at[row]] for row in core), rows=self._integrated)
            for row, fe, fm in zip(self._integrated, ends, mids, strict=True):
                step = lengths[k] * h / 6.0 * (fe[:-1] + 4.0 * fm + fe[1:])
                full[row] = np.concatenate([[0.0], np.cumsum(step)])
        return out


AREA_AND_VOLUME = Ensemble()


def length_scale_of(model: Model, ensemble: Ensemble) -> float:
    """The radius of the sphere of the ensemble's volume (else its area) target, in the
    model's units; 1 when neither is given (R_A = 1 units, or C0 = 1 at fixed p)."""
    if ensemble.kind in ("AV", "neck_V") and (ensemble.volume is not None
                                              or model.units is Units.R_A):
        volume = ensemble.volume if ensemble.volume is not None else model.volume
        return float((3.0 * volume / FOUR_PI) ** (1.0 / 3.0))
    if ensemble.area is not None:
        return float(np.sqrt(ensemble.area / FOUR_PI))
    return 1.0


def solve(model: Model, guess: Guess, *, branch: str = "", ensemble: Ensemble = AREA_AND_VOLUME,
          junction: float | str = 0.5, tol: float = DEFAULT_TOL,
          max_nodes: int = DEFAULT_MAX_NODES,
          hamiltonian_tol: float | None = None, remesh: bool = False) -> Shape:
    """Solve the shape equations from ``guess``; raise ConvergenceError on failure.

    The solve runs in the model's units (``model.units``): the guess, the ensemble's
    targets and multipliers are in those units, and the returned Shape is in R_A = 1
    units with ``shape.state`` recording the solve.  ``junction`` is where the two
    segments meet on a full contour: a fraction of the total arclength, or a key of
    :data:`NECK_JUNCTIONS` for the point where ψ = ±π/2 that the guess places there (an
    equator, a neck or a stomatocyte's inner neck).
    By default solve_bvp starts on the guess's mesh and inserts nodes where its residual
    exceeds tol.  With ``remesh`` the meshes are residual-equidistributed
    (:func:`~vesfem.solver.mesh_adaptation.collocate`): fewer nodes and one Newton
    round for a warm start that is already nearly a solution, which is what natural
    continuation steps use.  From a rougher start (a neck family, a closed body at
    fixed (σ, p)) its coarse trial rounds can land on another solution of the
    equations, so it is not the default.
    """
    prob = _BoundaryValueProblem(model, ensemble, guess.symmetric, junction)
    start = (prob, guess.x, prob.active(guess.y), prob.pack(guess), tol, max_nodes)
    sol = collocate(*start) if remesh else run_solve_bvp(*start)
    if sol.status != 0:
        raise ConvergenceError(f"solve_bvp did not converge ({branch or 'shape'}): {sol.message}")
    return shape_from_solution(model, prob, sol, branch=branch, tol=tol,
                               hamiltonian_tol=hamiltonian_tol)


def shape_from_solution(model: Model, prob: _BoundaryValueProblem, sol, *, branch: str = "",
                        tol: float = DEFAULT_TOL,
                        hamiltonian_tol: float | None = None) -> Shape:
    """The checked Shape of a converged solve of ``prob`` (``sol``: x, y, p and
    rms_residuals of ``solve_bvp``, with exactly ``prob``'s rows and parameters).

    Raises ConvergenceError for a non-physical contour (r < 0, a neck the mesh does not
    resolve, a self-intersection), companion spheres that do not exist, or a failed
    Hamiltonian check.  Bordered solves (:mod:`vesfem.solver.arclength`) strip their
    extra row and parameter and come through here too.
    """
    ensemble = prob.ensemble
    lengths, sigma_hat, p, q = prob.unpack(sol.p)
    y = prob.full_state(sol)
    if np.any(lengths <= 0) or np.any(y[R] < -1e-12) or (
            not prob.symmetric and np.any(y[NSTATE + R] < -1e-12)):
        raise ConvergenceError("solve_bvp converged to a non-physical contour (r < 0)")
    if ensemble.companions:
        disc = sigma_hat**2 + p * q
        radius = ensemble.companion_radius(sigma_hat, p, q)
        if disc < 0 or not radius > 0:
            raise ConvergenceError("the multipliers left the region where companion spheres "
                                   "exist (3.30)")
    warm = Guess(sol.x, y, tuple(lengths), sigma_hat, p, q)
    shape = _to_shape(model, prob, sol, warm, branch)
    _check_neck(shape)
    htol = 10.0 * tol if hamiltonian_tol is None else hamiltonian_tol
    if shape.hamiltonian_max > htol * max(1.0, abs(shape.sigma), abs(shape.pressure)):
        raise ConvergenceError(
            f"Hamiltonian check failed: max|H| = {shape.hamiltonian_max:.2e} > {htol:.1e}")
    return shape


def _check_neck(shape: Shape) -> None:
    """Refuse shapes whose neck the mesh does not resolve or whose contour crosses itself."""
    i = shape.neck_index
    if i is None:
        return
    r, neck = shape.r, shape.r[i]
    spacing = max(shape.s[i + 1] - shape.s[i], shape.s[i] - shape.s[i - 1])
    if spacing > neck:
        raise ConvergenceError(f"neck radius {neck:.2e} is below what the mesh resolves "
                               f"(node spacing {spacing:.2e} there)")
    # Only a narrow neck can bring the two bodies into contact (beyond a kissing line).
    if neck < 0.2 * r.max() and self_intersects(shape.r, shape.z):
        raise ConvergenceError("the contour intersects itself (an unphysical neck beyond "
                               "the kissing boundary)")


def _to_shape(model: Model, prob: _BoundaryValueProblem, sol, warm: Guess, branch: str) -> Shape:
    x, y = warm.x, warm.y
    lengths, sigma_hat, p, q = warm.lengths, warm.sigma_hat, warm.p, warm.q
    north = y[:NSTATE]
    south = north if prob.symmetric else y[NSTATE:]
    ham = max(np.max(np.abs(eq.hamiltonian(north, sigma_hat, p, q))),
              np.max(np.abs(eq.hamiltonian(south, sigma_hat, p, q))))
    ln, ls = lengths[0], lengths[-1]
    total = north[:, -1] + south[:, -1]
    area, volume = total[AREA], total[VOLUME]
    mint, bending = total[MEANCURV], total[BENDING]
    # Rescale to R_A = 1: R_A measures 1/scale in solver units (scale = 1 to solver
    # precision for an (A, V) solve in R_A = 1 units).
    scale = np.sqrt(FOUR_PI / area)
    zc = north[Z, -1] + south[Z, -1]
    s = np.concatenate([ln * x, ln + ls - ls * x[::-1][1:]])
    r = np.concatenate([north[R], south[R, ::-1][1:]])
    r[0] = r[-1] = 0.0   # the poles (the collocated values are round-off away from 0)
    z = np.concatenate([north[Z], (zc - south[Z])[::-1][1:]])
    psi = np.concatenate([north[PSI], (np.pi - south[PSI])[::-1][1:]])
    cm = np.concatenate([eq.meridional_curvature(north), eq.meridional_curvature(south)[::-1][1:]])
    cp = np.concatenate([eq.parallel_curvature(north), eq.parallel_curvature(south)[::-1][1:]])
    v = volume * scale**3 / (FOUR_PI / 3)
    exact_targets = (model.units is Units.R_A and prob.ensemble.kind == "AV"
                     and prob.ensemble.area is None and prob.ensemble.volume is None)
    reduced = model if exact_targets else model.in_r_a_units(1.0 / scale, min(float(v), 1.0))
    mint_r = mint * scale
    energy = reduced.energy(bending, mint_r, FOUR_PI)
    sigma = reduced.sigma_from_hat(sigma_hat / scale**2)
    return Shape(
        model=reduced, branch=branch, contour=Contour(s, r, z, psi, cm, cp).scaled(scale),
        sigma=float(sigma), pressure=float(p / scale**3), q=float(q / scale),
        energy=float(energy), bending_energy=float(bending),
        area=float(area * scale**2), volume=float(volume * scale**3),
        mean_curvature_integral=float(mint_r),
        nodes=int(x.size * prob.nseg), residual=float(np.max(sol.rms_residuals)),
        hamiltonian_max=float(ham / scale), symmetric=prob.symmetric,
        state=SolverState(warm=warm, units=model.units, scale=float(scale),
                          junction=prob.junction, ensemble=prob.ensemble,
                          companions=prob.companion_spheres(sigma_hat, p, q)),
    )
