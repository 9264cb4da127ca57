"""Arclength meshes for the collocation solver that resolve narrow necks.

Nodes are equidistributed in the integrated curvature scale
∫ (|C| + 1/ℓ) ds with |C| = (C_m² + C_p²)^½, so the spacing is proportional to
the local radius of curvature.  Near a neck of radius a the curvatures decay
like 1/(a + |s − s_neck|) away from it, so the node count grows like
ln(1/a), not like 1/a.  solve_bvp then adds nodes only where its residual
asks for them; re-meshing after every continuation step keeps node counts from
accumulating.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from vesfem.core.state import NSTATE, Guess
from vesfem.solver.equations import meridional_curvature, parallel_curvature

#: The fine density: neck solves, re-meshed continuation predictors and the pear guess.
FINE_NODES_PER_RADIAN = 40.0


def curvature_density(g: Guess) -> np.ndarray:
    """Nodes needed per unit t at each node of ``g.x`` (per radian of turning)."""
    total = sum(g.lengths)
    density = np.zeros_like(g.x)
    for k, length in enumerate(g.lengths):
        y = g.y[k * NSTATE:(k + 1) * NSTATE]
        scale = np.hypot(meridional_curvature(y), parallel_curvature(y)) + 2 * np.pi / total
        density = np.maximum(density, length * scale)
    return density


def adapted(g: Guess, nodes_per_radian: float = 12.0, min_nodes: int = 30) -> Guess:
    """Re-mesh ``g`` by equidistributing :func:`curvature_density`."""
    d = curvature_density(g)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (d[1:] + d[:-1]) * np.diff(g.x))])
    n = max(min_nodes, int(np.ceil(nodes_per_radian * cum[-1])) + 1)
    x = np.interp(np.linspace(0.0, cum[-1], n), cum, g.x)
    x[0], x[-1] = 0.0, 1.0
    x = np.unique(x)
    return replace(g, x=x, y=g.rows_on(x))
