"""The thesis's own method (Appendix B): Runge–Kutta shooting from the poles.

The axisymmetric shape equations of :mod:`vesfem.solver.equations` (the same
Lagrangian, the same state variables ψ, J = C_m + C_p, γ, r, D = C_p − C_m and the
running integrals A, V, M, G) are integrated in arclength with an adaptive
Runge–Kutta method (``scipy.integrate.solve_ivp``, RK45 or DOP853).  The pole is a
singular point, so, as in footnote 2 of Appendix B, the integration starts at a
small arclength s* with the regular series expansion about the pole as initial
data (:func:`pole_state`, derived to the orders below from the equations).  The
unknown initial data are found by ``scipy.optimize.root`` (MINPACK ``hybr``,
finite-difference Jacobian then Broyden updates):

* :func:`shoot_symmetric`: an up/down-symmetric shape (footnote 3 of Appendix B):
  pole → equator, unknowns (α0, s0/2, σ̂, p), conditions ψ = π/2 and γ = 0 at the
  equator plus the area and volume targets (half of each on the half contour).
* :func:`shoot_neck`: the two-sided scheme of Appendix B for a necked shape: one
  integration from each pole, (α0, ℓ1) from the north pole and (α1, ℓ2) from the
  south pole (in the frame reflected through the equatorial plane, where the
  equations are the same: ψ̃ = π − ψ, γ̃ = −γ), matched at the neck: ψ = π/2 at the
  end of both, r = a on both, γ1 + γ̃2 = 0; p and the neck radius a are held
  (vesfem's "neck" ensemble) and σ̂ is the fifth unknown.  C_m matches as a
  consequence of H = 0 and is reported as a check.

Units: the caller's (R_A = 1 for the prolate, C0 = 1 for the necks); q = −2 c0.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import root

PI = math.pi
# state rows of one integration
PSI, J, GAMMA, R, D, A, V, M, G = range(9)


class ShootingError(RuntimeError):
    """The root finder did not converge, or an integration broke down."""


def rhs(s, y, sigma_hat, p, q):
    """d/ds of (ψ, J, γ, r, D, A, V, M, G): the equations of vesfem.solver.equations."""
    psi, j, gamma, r, d = y[0], y[1], y[2], y[3], y[4]
    sn, cs = math.sin(psi), math.cos(psi)
    u = 0.5 * (j - d)
    force = gamma * sn / r - 0.5 * p * r * cs
    return (u, force, -0.5 * d * j + 0.5 * q * u + sigma_hat - p * r * sn, cs,
            -2.0 * cs * d / r - force,
            2.0 * PI * r, PI * r * r * sn, PI * (r * u + sn), PI * r * j * j)


def pole_state(alpha, sigma_hat, p, q, s):
    """Regular series of the state at arclength s from a pole with curvature α.

    ψ and r to O(s⁵) (error O(s⁷)), γ, J, D to O(s⁴)/O(s³) (error O(s⁵)),
    A, V, M, G to their first two orders (error O(s⁶)).
    """
    a, sh = alpha, sigma_hat
    c = a * a * q + 2.0 * a * sh - p                      # 16 a3 = c
    a3 = c / 16.0
    a5 = (6.0 * a * a + 5.0 * a * q + 5.0 * sh) * c / 1920.0
    r3 = -a * a / 6.0
    r5 = a * (2.0 * a**3 - 3.0 * a * a * q - 6.0 * a * sh + 3.0 * p) / 240.0
    g1 = sh + 0.5 * a * q
    g3 = (a**3 * q / 24.0 + a * a * q * q / 32.0 + a * a * sh / 12.0 - 3.0 * a * p / 8.0
          + a * q * sh / 16.0 - p * q / 32.0)
    j2 = c / 4.0
    j4 = (a**4 * q / 96 + a**3 * q * q / 64 + a**3 * sh / 48 - a * a * p / 96
          + 3 * a * a * q * sh / 64 - a * p * q / 64 + a * sh * sh / 32 - p * sh / 64)
    d2 = -c / 8.0
    d4 = (-a**4 * q / 48 - a**3 * q * q / 96 - a**3 * sh / 24 + a * a * p / 48
          - a * a * q * sh / 32 + a * p * q / 96 - a * sh * sh / 48 + p * sh / 96)
    s2, s3 = s * s, s**3
    return np.array([
        a * s + a3 * s3 + a5 * s3 * s2,
        2.0 * a + j2 * s2 + j4 * s2 * s2,
        g1 * s + g3 * s3,
        s + r3 * s3 + r5 * s3 * s2,
        d2 * s2 + d4 * s2 * s2,
        PI * s2 - PI * a * a * s2 * s2 / 12.0,
        PI * a * s2 * s2 / 4.0,
        PI * a * s2 + PI * s2 * s2 * (-a**3 / 12 + a * a * q / 16 + a * sh / 8 - p / 16),
        2.0 * PI * a * a * s2 + PI * s2 * s2 * (-a**4 / 6 + a**3 * q / 4 + a * a * sh / 2
                                                 - a * p / 4),
    ])


@dataclass
class Integrator:
    """solve_ivp settings: method, rtol, atol (absolute, for all rows), pole start s*."""

    method: str = "DOP853"
    rtol: float = 1e-10
    atol: float = 1e-12
    s_start: float = 1e-3
    calls: int = 0           # integrations done (a cost counter)
    rhs_evals: int = 0

    def run(self, alpha, length, sigma_hat, p, q, dense=False):
        """Integrate from the pole (curvature α) to arclength ``length``; final state."""
        s0 = self.s_start
        if not length > s0:
            raise ShootingError(f"segment length {length} below the pole start {s0}")
        y0 = pole_state(alpha, sigma_hat, p, q, s0)
        with np.errstate(all="ignore"):
            sol = solve_ivp(rhs, (s0, length), y0, method=self.method, rtol=self.rtol,
                            atol=self.atol, args=(sigma_hat, p, q), dense_output=dense)
        self.calls += 1
        self.rhs_evals += sol.nfev
        if sol.status != 0 or not np.all(np.isfinite(sol.y[:, -1])):
            raise ShootingError(f"integration failed: {sol.message}")
        return sol if dense else sol.y[:, -1]


@dataclass
class Result:
    x: np.ndarray            # converged unknowns
    energy: float
    sigma_hat: float
    p: float
    residual: float          # max |residual| at the solution
    check: float             # a condition not imposed (H = 0 consequence), |mismatch|
    nfev: int                # residual evaluations of the root finder
    integrations: int
    rhs_evals: int
    seconds: float


def _solve(fun, x0, xtol, integ, epsfcn):
    t0 = time.perf_counter()
    calls0, evals0 = integ.calls, integ.rhs_evals
    sol = root(fun, x0, method="hybr", tol=xtol, options={"eps": epsfcn, "maxfev": 400})
    seconds = time.perf_counter() - t0
    if not sol.success:
        raise ShootingError(f"root finder: {sol.message}")
    return sol, seconds, integ.calls - calls0, integ.rhs_evals - evals0


def shoot_symmetric(v, c0, x0, *, integ: Integrator, xtol=1e-10, epsfcn=None) -> Result:
    """Up/down-symmetric shape at reduced volume v, spontaneous curvature c0 (R_A = 1).

    ``x0`` = (α0, half length, σ̂, p).  Energy E = G − 2 c0 M + ½ c0² A, twice the half.
    """
    q = -2.0 * c0
    area, volume = 2.0 * PI, 2.0 * PI * v / 3.0    # half-contour targets

    def residual(x):
        alpha, length, sh, p = x
        try:
            y = integ.run(alpha, length, sh, p, q)
        except ShootingError:
            return np.full(4, 1e3)
        return np.array([y[PSI] - PI / 2, y[GAMMA], y[A] / area - 1.0, y[V] / volume - 1.0])

    sol, seconds, calls, evals = _solve(residual, np.asarray(x0, float), xtol, integ,
                                        epsfcn if epsfcn is not None else max(integ.rtol, 1e-15))
    alpha, length, sh, p = sol.x
    y = integ.run(alpha, length, sh, p, q)
    energy = 2.0 * (y[G] - 2.0 * c0 * y[M] + 0.5 * c0 * c0 * y[A])
    res = float(np.max(np.abs(sol.fun)))
    if res > 1e-3:
        raise ShootingError(f"root finder stopped at residual {res:.1e}")
    # H = 0 holds by construction at the pole; at the equator (ψ = π/2, γ = 0) it reads
    # −(r/2) D J − q/2 − σ̂ r + (p/2) r² = 0: report it as the check.
    r = y[R]
    ham = -0.5 * r * y[D] * y[J] - 0.5 * q * math.sin(y[PSI]) - sh * r \
        + 0.5 * p * r * r * math.sin(y[PSI]) + y[GAMMA] * math.cos(y[PSI])
    return Result(sol.x, float(energy), float(sh), float(p), res, abs(float(ham)), sol.nfev,
                  calls, evals, seconds)


def shoot_neck(p, neck, x0, *, integ: Integrator, xtol=1e-10, epsfcn=None) -> Result:
    """Necked shape in C0 = 1 units (q = −2) at pressure p with neck radius ``neck``.

    ``x0`` = (α0, α1, ℓ1, ℓ2, σ̂): pole curvatures and lengths of the north and
    (reflected) south integrations, and the tension.  Energy E = G − 2M + ½A.
    """
    q = -2.0

    def ends(x):
        a0, a1, l1, l2, sh = x
        return integ.run(a0, l1, sh, p, q), integ.run(a1, l2, sh, p, q)

    def residual(x):
        try:
            n, s = ends(x)
        except ShootingError:
            return np.full(5, 1e3)
        return np.array([n[PSI] - PI / 2, s[PSI] - PI / 2, (n[R] - neck) / neck,
                         (s[R] - neck) / neck, (n[GAMMA] + s[GAMMA]) * neck])

    sol, seconds, calls, evals = _solve(residual, np.asarray(x0, float), xtol, integ,
                                        epsfcn if epsfcn is not None else max(integ.rtol, 1e-15))
    n, s = ends(sol.x)
    total = n + s
    energy = total[G] - 2.0 * total[M] + 0.5 * total[A]
    res = float(np.max(np.abs(sol.fun)))
    if res > 1e-5:
        raise ShootingError(f"root finder stopped at residual {res:.1e}")
    # C_m = (J − D)/2 at the neck: equal on both sides for a smooth contour
    cm_n, cm_s = 0.5 * (n[J] - n[D]), 0.5 * (s[J] - s[D])
    return Result(sol.x, float(energy), float(sol.x[4]), float(p), res,
                  abs(cm_n - cm_s) * neck, sol.nfev, calls, evals, seconds)


# --- warm starts and continuation -----------------------------------------------------

def symmetric_unknowns(guess) -> np.ndarray:
    """(α0, half length, σ̂, p) of a symmetric vesfem Guess (pole curvature J/2)."""
    from vesfem.core.state import J as J_ROW

    return np.array([guess.y[J_ROW, 0] / 2, guess.lengths[0], guess.sigma_hat, guess.p])


def neck_unknowns(guess) -> np.ndarray:
    """(α0, α1, ℓ1, ℓ2, σ̂) of a two-segment vesfem Guess."""
    from vesfem.core.state import NSTATE
    from vesfem.core.state import J as J_ROW

    return np.array([guess.y[J_ROW, 0] / 2, guess.y[NSTATE + J_ROW, 0] / 2, guess.lengths[0],
                     guess.lengths[1], guess.sigma_hat])


def follow_symmetric(values, x0, c0, *, integ: Integrator, xtol) -> list[Result]:
    """Symmetric shapes along a list of reduced volumes, each started from the secant
    extrapolation of the two before (the first from ``x0``)."""
    out: list[Result] = []
    for i, v in enumerate(values):
        if i >= 2:
            (va, xa), (vb, xb) = (values[i - 2], out[-2].x), (values[i - 1], out[-1].x)
            guess = xb + (xb - xa) * (v - vb) / (vb - va)
        else:
            guess = x0 if i == 0 else out[-1].x
        out.append(shoot_symmetric(v, c0, guess, integ=integ, xtol=xtol))
    return out


def log_search(start, x_start, solve_at, *, up: bool, limit: float, factor: float = 1.3,
               min_factor: float = 1.02, max_factor: float = 3.0):
    """Follow a family in ln(parameter) from ``start`` toward ``limit``.

    ``solve_at(value, guess)`` returns (x, info) or raises; the guess is the secant
    extrapolation in ln(value) of the last two accepted solutions.  A failed step is
    halved (in ln), an accepted one grown by 1.3 (at most ln ``max_factor``); the search
    ends when the step would drop below ln ``min_factor``.  Returns the accepted
    (value, x, info) and the failed (value, reason).
    """
    sign = 1.0 if up else -1.0
    accepted = [(start, np.asarray(x_start, float), None)]
    failed = []
    step = math.log(factor)
    while step >= math.log(min_factor):
        log_now = math.log(accepted[-1][0])
        target = log_now + sign * step
        if (up and target > math.log(limit)) or (not up and target < math.log(limit)):
            target = math.log(limit)
        value = math.exp(target)
        if len(accepted) >= 2:
            (pa, xa, _), (pb, xb, _) = accepted[-2], accepted[-1]
            guess = xb + (xb - xa) * (target - math.log(pb)) / (math.log(pb) - math.log(pa))
        else:
            guess = accepted[-1][1]
        try:
            x, info = solve_at(value, guess)
        except Exception as err:     # any failure ends the step
            failed.append((value, str(err).splitlines()[0][:70]))
            step /= 2.0
            continue
        accepted.append((value, np.asarray(x, float), info))
        if value == limit:
            break
        step = min(step * 1.3, math.log(max_factor))
    return accepted, failed
