"""The up/down mirror t → 1 − t (z → −z), on shapes and on FEM states.

Next to a symmetry-breaking bifurcation the Hessian of the discrete Lagrangian is
nearly singular in the antisymmetric direction, so a guess symmetric only to the
collocation tolerance, or Newton's round-off, would leave a visibly asymmetric
solution (an antisymmetric component of size ε/λ).  A symmetric guess on a symmetric
mesh, and the projection of the solution onto the mirror-symmetric states, keep it
symmetric to round-off (:func:`vesfem.fem.newton.fem_solve`, ``mirror_symmetric``).
Conventions: ``docs/CONVENTIONS.md``.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from vesfem.core.shape import Shape
from vesfem.fem.weak_form import _Problem

__all__ = ["mirror_maps", "mirror_symmetrised", "symmetrise_state"]


def mirror_symmetrised(shape: Shape) -> Shape:
    """The shape with ψ(s) + ψ(L − s) = π and r(s) = r(L − s) imposed exactly."""
    s = np.asarray(shape.s, float)
    L = s[-1]

    def mirror(f):
        return np.interp(L - s, s, np.asarray(f, float))

    psi = 0.5 * (np.asarray(shape.psi, float) + np.pi - mirror(shape.psi))
    r = 0.5 * (np.asarray(shape.r, float) + mirror(shape.r))
    return replace(shape, contour=replace(shape.contour, psi=psi, r=r))


def mirror_maps(prob: _Problem):
    """Dof permutations (P2, DG-P1) of the mirror on a mesh symmetric about t = ½,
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


def symmetrise_state(prob: _Problem, x, maps):
    """½(x + Mx) for the mirror M with dof ``maps`` (:func:`mirror_maps`):
    ψ(t) → π − ψ(1 − t), r(t) → r(1 − t), γ(t) → −γ(1 − t) (the kinematic multiplier
    is odd); the globals are unchanged."""
    mp, mg = maps
    y = x.copy()
    psi, r, gam = x[prob.sl_psi], x[prob.sl_r], x[prob.sl_gam]
    y[prob.sl_psi] = 0.5 * (psi + np.pi - psi[mp])
    y[prob.sl_r] = 0.5 * (r + r[mp])
    y[prob.sl_gam] = 0.5 * (gam - gam[mg])
    return prob.apply_bc(y)
