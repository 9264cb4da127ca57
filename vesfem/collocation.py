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
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.integrate import solve_bvp

from . import equations as eq
from .equations import NSTATE, PSI, J, GAMMA, R, Z, AREA, VOLUME, MEANCURV, BENDING, DIFF
from . import geometry
from .geometry import Contour
from .models import Model
from .shape import Shape

DEFAULT_TOL = 1e-7
DEFAULT_MAX_NODES = 20000


class ConvergenceError(RuntimeError):
    """The collocation solve did not converge; no shape is returned."""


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

    def scaled(self, factor: float) -> "Guess":
        """The same shape with all lengths multiplied by ``factor`` (units change)."""
        powers = {PSI: 0, J: -1, GAMMA: -1, R: 1, Z: 1, AREA: 2, VOLUME: 3, MEANCURV: 1,
                  BENDING: 0, DIFF: -1}
        y = self.y.copy()
        for k in range(y.shape[0] // NSTATE):
            for row, power in powers.items():
                y[k * NSTATE + row] *= factor**power
        return Guess(self.x, y, tuple(factor * length for length in self.lengths),
                     self.sigma_hat / factor**2, self.p / factor**3, self.q / factor)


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


class _Problem:
    """Packs unknown parameters and boundary conditions for one solve.

    Only the states that enter boundary conditions are collocated: ψ, J, γ, r, D,
    plus A and V in the (A, V) ensemble, V in the neck_V ensemble and M when q
    is free.  z, G (and A, V,
    M otherwise) are integrated afterwards from the collocation interpolant.
    """

    def __init__(self, model: Model, ensemble: Ensemble, symmetric: bool,
                 junction: float | str, c0_solver: float):
        self.model, self.ensemble, self.symmetric = model, ensemble, symmetric
        self.junction = junction
        self.av = ensemble.kind == "AV"
        self.neck = ensemble.kind == "neck"
        self.neck_v = ensemble.kind == "neck_V"
        self.area_target = ensemble.area if ensemble.area is not None else model.area
        self.volume_target = ensemble.volume if ensemble.volume is not None else model.volume
        self.q_free = model.q_fixed is None
        self.q_fixed = None if self.q_free else -2.0 * c0_solver
        self.nseg = 1 if symmetric else 2
        self.rows = [PSI, J, GAMMA, R, DIFF] + ([AREA, VOLUME] if self.av else []) + (
            [VOLUME] if self.neck_v else []) + ([MEANCURV] if self.q_free else [])
        self.nrow = len(self.rows)
        self._at = {row: i for i, row in enumerate(self.rows)}

    def active(self, y_full: np.ndarray) -> np.ndarray:
        """The collocated rows of a full (NSTATE per segment) state array."""
        return np.vstack([y_full[k * NSTATE + np.array(self.rows)] for k in range(self.nseg)])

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

    def fun(self, x, y, params):
        lengths, sigma_hat, p, q = self.unpack(params)
        out = np.empty_like(y)
        nr = self.nrow
        for k in range(self.nseg):
            psi, j, gamma, r, d = y[k * nr:k * nr + 5]
            rates = eq.core_rates(x, psi, j, gamma, r, d, sigma_hat, p, q)
            if nr > 5:
                z, area, volume, mint, bending = eq.integral_rates(psi, j, r, d)
                rates += (area, volume) if self.av else (volume,) if self.neck_v else ()
                rates += (mint,) if self.q_free else ()
            out[k * nr:(k + 1) * nr] = rates
            out[k * nr:(k + 1) * nr] *= lengths[k]
        return out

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
            if self.junction == "neck":
                res += [nb[at[PSI]] - np.pi / 2]
            else:
                res += [lengths[0] - self.junction * (lengths[0] + lengths[1])]
            total = nb + sb
        spheres = self.companion_spheres(sigma_hat, p, q)
        if self.av:
            res += [total[at[AREA]] + spheres["area"] - self.area_target,
                    total[at[VOLUME]] + spheres["volume"] - self.volume_target]
        elif self.neck_v:
            res += [total[at[VOLUME]] + spheres["volume"] - self.volume_target]
        if self.neck or self.neck_v:
            res += [nb[at[R]] - self.ensemble.neck_radius]
        if self.q_free:
            res += [self.model.q_condition(q, total[at[MEANCURV]])]
        return np.array(res)

    def companion_spheres(self, sigma_hat, p, q) -> dict:
        """Radius, total area and volume of the companion spheres (solver units)."""
        n = self.ensemble.companions
        if n == 0:
            return {"count": 0, "radius": None, "area": 0.0, "volume": 0.0}
        radius = self.ensemble.companion_radius(sigma_hat, p, q)
        return {"count": n, "radius": radius, "area": n * 4.0 * np.pi * radius**2,
                "volume": n * 4.0 * np.pi * radius**3 / 3.0}

    def full_state(self, sol) -> np.ndarray:
        """All rows per segment on ``sol.x``.

        The running integrals that were not collocated are integrated with the
        collocation's own Simpson rule, y_{i+1} − y_i = h/6 (f_i + 4 f_mid + f_{i+1})
        at the collocation midpoint state, so they are exactly what collocating
        them would have given.
        """
        x, y, h = sol.x, sol.y, np.diff(sol.x)
        f = self.fun(x, y, sol.p)
        ym = 0.5 * (y[:, 1:] + y[:, :-1]) - 0.125 * h * (f[:, 1:] - f[:, :-1])
        lengths, _, _, _ = self.unpack(sol.p)
        out = np.zeros((NSTATE * self.nseg, x.size))
        for k in range(self.nseg):
            seg, segm = y[k * self.nrow:(k + 1) * self.nrow], ym[k * self.nrow:(k + 1) * self.nrow]
            full = out[k * NSTATE:(k + 1) * NSTATE]
            for row in (PSI, J, GAMMA, R, DIFF):
                full[row] = seg[self._at[row]]
            core = (PSI, J, R, DIFF)
            ends = eq.integral_rates(*(seg[self._at[row]] for row in core))
            mids = eq.integral_rates(*(segm[self._at[row]] for row in core))
            for row, fe, fm in zip((Z, AREA, VOLUME, MEANCURV, BENDING), ends, mids):
                if row in self._at:
                    full[row] = seg[self._at[row]]
                    continue
                step = lengths[k] * h / 6.0 * (fe[:-1] + 4.0 * fm + fe[1:])
                full[row] = np.concatenate([[0.0], np.cumsum(step)])
        return out


def solve(model: Model, guess: Guess, *, branch: str = "", ensemble: Ensemble = Ensemble(),
          junction: float | str = 0.5, tol: float = DEFAULT_TOL,
          max_nodes: int = DEFAULT_MAX_NODES, c0_solver: float | None = None,
          hamiltonian_tol: float | None = None) -> Shape:
    """Solve the shape equations from ``guess``; raise ConvergenceError on failure.

    ``junction`` is where the two segments meet on a full contour: a fraction of
    the total arclength, or ``"neck"`` for the point where ψ = π/2 that the
    guess places there (an equator or a neck).  In the (A, V) ensemble the
    solver works in R_A = 1 units (``c0_solver = model.c0``).
    """
    if c0_solver is None:
        c0_solver = model.c0
    prob = _Problem(model, ensemble, guess.symmetric, junction, c0_solver)
    sol = solve_bvp(prob.fun, prob.bc, guess.x, prob.active(guess.y), p=prob.pack(guess),
                    tol=tol, max_nodes=max_nodes)
    if sol.status != 0:
        raise ConvergenceError(f"solve_bvp did not converge ({branch or 'shape'}): {sol.message}")
    lengths, sigma_hat, p, q = prob.unpack(sol.p)
    y = prob.full_state(sol)
    if np.any(lengths <= 0) or np.any(y[R] < -1e-12) or (
            not guess.symmetric and np.any(y[NSTATE + R] < -1e-12)):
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
    if neck < 0.2 * r.max() and geometry.self_intersects(shape.r, shape.z):
        raise ConvergenceError("the contour intersects itself (an unphysical neck beyond "
                               "the kissing boundary)")


def _to_shape(model: Model, prob: _Problem, sol, warm: Guess, branch: str) -> Shape:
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
    # Rescale to R_A = 1 (a no-op in the (A, V) ensemble).
    scale = np.sqrt(4 * np.pi / area)
    zc = north[Z, -1] + south[Z, -1]
    s = np.concatenate([ln * x, ln + ls - ls * x[::-1][1:]]) * scale
    r = np.concatenate([north[R], south[R, ::-1][1:]]) * scale
    r[0] = r[-1] = 0.0   # the poles (the collocated values are round-off away from 0)
    z = np.concatenate([north[Z], (zc - south[Z])[::-1][1:]]) * scale
    psi = np.concatenate([north[PSI], (np.pi - south[PSI])[::-1][1:]])
    cm = np.concatenate([eq.meridional_curvature(north),
                         eq.meridional_curvature(south)[::-1][1:]]) / scale
    cp = np.concatenate([eq.parallel_curvature(north),
                         eq.parallel_curvature(south)[::-1][1:]]) / scale
    c0 = prob.q_fixed / -2.0 / scale if prob.q_fixed is not None else model.c0
    v = volume * scale**3 / (4 * np.pi / 3)
    in_ra_units = prob.ensemble.kind == "AV" and prob.ensemble.area is None
    reduced = model if in_ra_units else replace(model, v=min(float(v), 1.0), c0=float(c0))
    mint_r = mint * scale
    energy = reduced.energy(bending, mint_r, 4 * np.pi)
    sigma = reduced.sigma_from_hat(sigma_hat / scale**2)
    return Shape(
        model=model.name, branch=branch, v=float(v), c0=float(c0),
        s=s, r=r, z=z, psi=psi, c_meridional=cm, c_parallel=cp,
        sigma=float(sigma), pressure=float(p / scale**3), q=float(q / scale),
        energy=float(energy), bending_energy=float(bending),
        area=float(area * scale**2), volume=float(volume * scale**3),
        mean_curvature_integral=float(mint_r),
        nodes=int(x.size * prob.nseg), residual=float(np.max(sol.rms_residuals)),
        hamiltonian_max=float(ham / scale), m0=model.m0, alpha=model.alpha,
        symmetric=prob.symmetric,
        extras={"warm": warm, "scale": float(scale), "junction": prob.junction,
                "ensemble": prob.ensemble,
                "companions": prob.companion_spheres(sigma_hat, p, q)},
    )


# --- building guesses from contours ------------------------------------------

def fit_multipliers(c: Contour, q: float | None):
    """Least-squares (σ̂, p[, q]) making a trial contour nearly satisfy the u' equation.

    γ(s) = ∫₀ˢ γ' ds is linear in the multipliers, so the residual of the u'
    equation is too; returns (σ̂, p, q, γ(s)).
    """
    from scipy.integrate import cumulative_trapezoid as ctrap

    s, psi, u, r = c.s, c.psi, c.u, c.r
    cp = c.c_parallel
    sin, cos = np.sin(psi), np.cos(psi)
    du = np.gradient(u, s)
    g0 = ctrap(0.5 * u**2 - 0.5 * cp**2, s, initial=0.0)
    gu = ctrap(0.5 * u, s, initial=0.0)
    grs = ctrap(r * sin, s, initial=0.0)
    inner = (r > 1e-3 * r.max())
    w = r[inner]
    rr = r[inner]
    base = du[inner] - (cos[inner] * (cp[inner] - u[inner]) + g0[inner] * sin[inner]) / rr
    cols = [s[inner] * sin[inner] / rr, -grs[inner] * sin[inner] / rr - 0.5 * rr * cos[inner]]
    if q is None:
        cols.append(gu[inner] * sin[inner] / rr)
    else:
        base = base - q * gu[inner] * sin[inner] / rr
    a = np.stack(cols, axis=1) * w[:, None]
    coef = np.linalg.lstsq(a, base * w, rcond=None)[0]
    sigma_hat, p = coef[0], coef[1]
    q = coef[2] if q is None else q
    return float(sigma_hat), float(p), float(q), fit_multipliers_gamma(c, q, sigma_hat, p)


def guess_from_contour(c: Contour, *, symmetric: bool, q: float | None,
                       junction_s: float | None = None, n: int = 60,
                       sigma_hat: float | None = None, p: float | None = None) -> Guess:
    """Cut a full trial contour into solver segments and estimate the multipliers."""
    if sigma_hat is not None and q is not None:
        sh, pp, qq = sigma_hat, p, q
        gamma = fit_multipliers_gamma(c, q, sigma_hat, p)
    else:
        sh, pp, qq, gamma = fit_multipliers(c, q)
        if sigma_hat is not None:
            sh, pp = sigma_hat, p
            gamma = fit_multipliers_gamma(c, qq, sh, pp)
    length = c.s[-1]
    if junction_s is None:
        junction_s = 0.5 * length
    t = np.linspace(0.0, 1.0, n)
    north = _segment_state(c, gamma, t * junction_s, +1)
    if symmetric:
        return Guess(t, north, (junction_s,), sh, pp, qq)
    south = _segment_state(c, gamma, length - t * (length - junction_s), -1)
    return Guess(t, np.vstack([north, south]), (junction_s, length - junction_s), sh, pp, qq)


def fit_multipliers_gamma(c: Contour, q, sigma_hat, p):
    from scipy.integrate import cumulative_trapezoid as ctrap

    cp = c.c_parallel
    dg = 0.5 * c.u**2 - 0.5 * cp**2 + 0.5 * q * c.u + sigma_hat - p * c.r * np.sin(c.psi)
    return ctrap(dg, c.s, initial=0.0)


def _segment_state(c: Contour, gamma, s_nodes, direction):
    """State rows of a segment sampled at contour arclengths ``s_nodes``."""
    y = np.zeros((NSTATE, s_nodes.size))
    interp = lambda f: np.interp(s_nodes, c.s, f)  # noqa: E731
    psi, u, r = interp(c.psi), interp(c.u), interp(c.r)
    if direction > 0:
        y[PSI], y[GAMMA], y[Z] = psi, interp(gamma), interp(c.z)
    else:
        y[PSI], y[GAMMA], y[Z] = np.pi - psi, -interp(gamma), -(interp(c.z) - c.z[-1])
    y[R] = r
    ds = np.abs(np.diff(s_nodes))
    sin = np.sin(y[PSI])
    cp = np.where(r > 0, np.sin(psi) / np.where(r > 0, r, 1), u)
    y[J], y[DIFF] = u + cp, cp - u
    for row, f in ((AREA, 2 * np.pi * r), (VOLUME, np.pi * r**2 * sin),
                   (MEANCURV, np.pi * (r * u + sin)), (BENDING, np.pi * r * (u + cp) ** 2)):
        y[row] = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * ds)])
    return y
