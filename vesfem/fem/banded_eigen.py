"""Lowest eigenpairs of a banded symmetric pencil H u = λ M u, optionally on {C u = 0}.

The solver of :mod:`vesfem.fem.azimuthal` (``docs/second_variation.md`` §7): a shift
certified by banded Cholesky factorisations, and shift-invert Lanczos on the standard
symmetric problem L⁻¹ M L⁻ᵀ y = y/(λ − τ), so that neither M nor the shifted matrix
needs to be well conditioned beyond what the factorisation tolerates.
"""
from __future__ import annotations

from functools import cache

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg.lapack import dpbtrf, dtbtrs
from threadpoolctl import ThreadpoolController

from vesfem.core.errors import ConvergenceError

__all__ = ["MAX_LANCZOS", "lowest_eigenpairs"]

#: Restarts of the shift-invert Lanczos iteration (k + 20 vectors) before the solve
#: gives up.
MAX_LANCZOS = 300
#: A first, short Lanczos try: k + SHORT_NCV vectors, SHORT_LANCZOS restarts; when it
#: does not converge, the full iteration above runs.
SHORT_NCV, SHORT_LANCZOS = 8, 10


def _banded_upper(A: sp.spmatrix, bw: int) -> np.ndarray:
    A = A.tocsr()
    n = A.shape[0]
    ab = np.zeros((bw + 1, n))
    for k in range(bw + 1):
        ab[bw - k, k:] = A.diagonal(k)
    return ab


def _factor(h: np.ndarray, m: np.ndarray, tau: float) -> np.ndarray | None:
    """The banded (upper) Cholesky factor of H − τM, None where H − τM is not positive
    definite, i.e. where τ is not below the spectrum."""
    upper, info = dpbtrf(h - tau * m)
    return upper if info == 0 else None


def _shift_below(h: np.ndarray, m: np.ndarray, hint: float | None = None
                 ) -> tuple[float, np.ndarray]:
    """A shift τ just below every eigenvalue of H u = λ M u (banded upper storage h, m),
    and the banded Cholesky factor of H − τM, which exists exactly when τ is below the
    spectrum.

    With a ``hint`` of λ_min (the same m of a neighbouring shape), δ = ¼|hint| + ½: τ =
    hint − δ is taken when H − τM factorises and H − (hint + δ)M does not, so that
    λ_min − τ < 2δ (two factorisations).  Otherwise, and with no hint, τ is bracketed
    by factorisations at τ = ±4^j and bisected to within 1/64 of the bracket:
    shift-invert Lanczos converges in a few steps when λ_min − τ is small against the
    gaps of the spectrum (a far shift, such as −1 below λ_min = 2000 or below the soft
    modes of a narrow neck, took thousands of steps)."""
    if hint is not None and np.isfinite(hint):
        delta = 0.25 * abs(hint) + 0.5
        chol = _factor(h, m, hint - delta)
        if chol is not None and _factor(h, m, hint + delta) is None:
            return hint - delta, chol
    scale = max(1.0, float(np.max(np.abs(h[-1]) / np.maximum(m[-1], 1e-300))))
    below, chol, above = -1.0, _factor(h, m, -1.0), None
    if chol is None:
        above = below
        while chol is None:
            below *= 4.0
            if -below > 1e8 * scale:
                raise ConvergenceError("no shift below the spectrum of the second variation "
                                       "(the Hessian is not bounded below on this mesh)")
            chol = _factor(h, m, below)
            if chol is None:
                above = below
    else:
        trial = 1.0
        while above is None and trial < 1e8 * scale:
            f = _factor(h, m, trial)
            if f is None:
                above = trial
            else:
                below, chol, trial = trial, f, 4.0 * trial
    for _ in range(6 if above is not None else 0):
        mid = 0.5 * (below + above)
        f = _factor(h, m, mid)
        if f is None:
            above = mid
        else:
            below, chol = mid, f
    return below, chol


def lowest_eigenpairs(H, M, C: np.ndarray, ranks: tuple | None, k: int,
                      hint: float | None = None) -> np.ndarray:
    """M-normalised eigenvectors (columns) of the k lowest eigenvalues of H u = λ M u on
    {C u = 0} (plus an optional PSD term ρ g gᵀ, passed as ``ranks`` = (ρ, g)).

    With a shift τ below the unconstrained spectrum, A = H − τM (+ ρggᵀ) = LLᵀ is
    positive definite, and the lowest λ are the largest μ = 1/(λ − τ) of the
    *standard* symmetric problem L⁻¹ M L⁻ᵀ y = μ y, u = L⁻ᵀ y, restricted to
    y ⊥ L⁻¹Cᵀ (Lanczos, ``eigsh``).  Unlike the M-inner-product iteration of the
    generalised problem, this needs no well-conditioned M: the metric ∫ r u² of a
    graded mesh with tiny neck elements is not.  L is a banded Cholesky factor, the
    rank-one ADE term a factor (I + β ĝĝᵀ) beside it.  ``hint``: an estimate of the
    lowest unconstrained λ for the shift (:func:`_shift_below`).  Lanczos first runs
    short (k + SHORT_NCV vectors), then, if that does not converge, as before (k + 20
    vectors, MAX_LANCZOS restarts, else ConvergenceError); either way only converged
    vectors are returned (their Rayleigh quotients are the eigenvalues).  One BLAS thread: the
    banded solves and the Lanczos vectors are too small to share between threads."""
    with _blas().limit(limits=1, user_api="blas"):
        return _lowest(H, M, C, ranks, k, hint)


@cache
def _blas() -> ThreadpoolController:
    """The loaded BLAS libraries, found once (a search costs milliseconds)."""
    return ThreadpoolController()


def _lowest(H, M, C, ranks, k, hint):
    n = H.shape[0]
    # symmetric diagonal scaling: on graded meshes the Hermite dofs differ in size by
    # powers of h (value ~ r/h³, slope ~ r/h on the diagonal of H)
    d = 1.0 / np.sqrt(np.abs(H.diagonal()) + M.diagonal())
    Ds = sp.diags(d)
    h, M = _banded_upper((Ds @ H @ Ds).tocsr(), 3), (Ds @ M @ Ds).tocsr()
    tau, upper = _shift_below(h, _banded_upper(M, 3), hint)       # A = UᵀU, L = Uᵀ
    lower = np.zeros_like(upper)
    for j in range(4):
        lower[j, : n - j] = upper[3 - j, j:]

    def l_inv(b):                                       # L⁻¹ b
        return dtbtrs(lower, b.reshape(n, -1), uplo="L")[0].reshape(b.shape)

    def lt_inv(b):                                      # L⁻ᵀ b
        return dtbtrs(upper, b.reshape(n, -1), uplo="U")[0].reshape(b.shape)

    if ranks is None:
        def r_inv(y):
            return y
    else:                                               # A + ρggᵀ = L R² Lᵀ, R = I + βĝĝᵀ
        g = l_inv(ranks[1] * d)
        g2 = float(g @ g)
        gamma = (1.0 / np.sqrt(1.0 + ranks[0] * g2) - 1.0) / g2     # R⁻¹ = I + γĝĝᵀ

        def r_inv(y):
            return y + gamma * np.outer(g, g @ y).reshape(y.shape)
    if len(C):
        Q, _ = np.linalg.qr(r_inv(l_inv((C * d[None, :]).T)))     # y ⊥ R⁻¹L⁻¹Cᵀ

        def project(y):
            return y - Q @ (Q.T @ y)
    else:
        def project(y):
            return y

    def op(y):
        y = project(y)
        return project(r_inv(l_inv(M @ lt_inv(r_inv(y)))))

    kk = min(k, n - len(C) - 1)
    B = spla.LinearOperator((n, n), matvec=op, dtype=float)
    # a fixed start vector: ARPACK's random one makes λ differ between runs at 1e-12,
    # and a resumed diagram must print what an uninterrupted one does
    v0 = project(np.random.default_rng(0).standard_normal(n))
    try:        # a short try, enough when τ is close below λ_min (a hinted shift)
        mu, Y = spla.eigsh(B, k=kk, which="LA", ncv=min(n - 1, max(2 * kk + 1, kk + SHORT_NCV)),
                           tol=1e-10, maxiter=SHORT_LANCZOS, v0=v0)
    except spla.ArpackNoConvergence:
        try:
            mu, Y = spla.eigsh(B, k=kk, which="LA", ncv=min(n - 1, max(2 * kk + 1, kk + 20)),
                               tol=1e-10, maxiter=MAX_LANCZOS, v0=v0)
        except spla.ArpackNoConvergence as e:
            raise ConvergenceError(f"the mode eigenproblem did not converge in {MAX_LANCZOS} "
                                   f"Lanczos restarts ({len(e.eigenvalues)} of {kk} "
                                   "eigenvalues)") from None
    Y = Y[:, np.argsort(-mu)]
    U = lt_inv(r_inv(project(Y)))
    U = U / np.sqrt(np.einsum("ij,ij->j", U, M @ U))
    return d[:, None] * U
