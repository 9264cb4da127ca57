"""The (α, c0, m0) budding and vesiculation sheets of the ADE model at fixed v (Fig. 4.5)
and the model's two limits: SC as α → 0 and ΔA as α → ∞ (Secs. 4.2.2 and 4.3).

At fixed (v, α) the budding happens at one m0 for c0 = 0, continuously at C^pear
(4.22) where α > α_T(v) = −G_a''(m_C) and discontinuously at D^pear (4.39)–(4.40)
below; any other c0 shifts it by −2c0/α (4.38), (4.41).  So is vesiculation, at L^pear
(4.26).  Every number comes from the ΔA branches of :mod:`vesfem.phases.budding.point`,
computed once per v and mapped for every α.

The limits, from the same branches by a different condition:

* α → 0 (SC): the SC energy of the ΔA shape whose c̄0 = c0 is F = G − 2c0 m + 2πc0²
  (its Legendre transform, (4.3)); the SC budding c̄0_D is where F_s = F_a, with the
  two shapes' m_s,D and m_a,D.  Expanding the equal-W condition (4.40) about it gives
  m0_D(α) = 2c̄0_D/α + (m_s,D + m_a,D)/2 + O(α) (4.31): the O(1) term is the m0 of the
  point P where the budding sheet's split ends (Fig. 4.5).  Likewise
  m0_L(α) = 2c̄0_L/α + m_L (4.32).
* α → ∞ (ΔA): m0_C(α) → m_C and m0_L(α) → m_L, as 1/α (4.22), (4.27).
"""
from __future__ import annotations

import math

import numpy as np

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.phases.budding.point import (
    EnergyBranch,
    budding_point,
    lowest,
    pear_energy_branch,
    prolate_energy_branch,
    smooth,
    symmetric_c0_needed,
)
from vesfem.phases.budding.tricritical import bifurcation_or_end
from vesfem.theory.vesiculation import limit_area_difference, limit_m0, limit_multiplier

__all__ = ["sc_budding", "budding_sheets"]


def sc_budding(prolate: EnergyBranch, pear: EnergyBranch, grid_points: int = 4001) -> dict:
    """The discontinuous budding of the SC model at the branches' v: ``c0_bar_D``, the
    c0 where the lowest pear's SC energy first falls below the prolate's, with
    ``m_s_D`` and ``m_a_D``, the m of the two shapes there.  ConvergenceError when the
    computed branches do not cross."""
    lo = max(prolate.c0_bar.min(), pear.c0_bar.min())
    hi = min(prolate.c0_bar.max(), pear.c0_bar.max())
    grid = np.linspace(lo, hi, grid_points)
    symmetric = smooth(prolate.c0_bar, prolate.sc_energy)
    f_pear, m_pear = lowest(pear.c0_bar, pear.sc_energy, grid, also=pear.m)
    below = f_pear < symmetric(grid)
    k = int(np.argmax(below))
    if not below.any() or k == 0:
        raise ConvergenceError(f"the SC prolate and pear branches at v = {pear.v:g} do not "
                               f"cross for c0 in [{lo:.4g}, {hi:.4g}]")
    da, db = (f_pear[i] - symmetric(grid[i]) for i in (k - 1, k))
    t = da / (da - db)
    c = grid[k - 1] + t * (grid[k] - grid[k - 1])
    return {"c0_bar_D": float(c), "m_s_D": float(np.interp(c, prolate.c0_bar, prolate.m)),
            "m_a_D": float(m_pear[k - 1] + t * (m_pear[k] - m_pear[k - 1]))}


def budding_sheets(v: float, alphas, *, db=None, **solve_kwargs) -> dict:
    """The budding and vesiculation of the ADE model at ``v`` for every α of ``alphas``.

    ``rows`` (per α): ``kind`` ("C" continuous, "D" discontinuous), ``m0_budding`` and
    ``m0_limit`` at c0 = 0; at any other c0 both are shifted by −2c0/α (4.38), (4.41),
    which makes the sheets of Fig. 4.5.  Also ``alpha_T``, ``m_C``,
    ``c0_bar_C`` (the bifurcation), ``m_L`` = 4πΔa_L and ``c0_bar_L`` (4.26), ``sc``
    (:func:`sc_budding`) and ``P`` = [0, c̄0_D, (m_s,D + m_a,D)/2].  The ΔA branches come
    from, or go to, the results database ``db``.
    """
    alphas = sorted(float(a) for a in alphas)
    if not alphas or alphas[0] <= 0.0:
        raise ParameterError(f"every alpha must be > 0, got {alphas}")
    pear = pear_energy_branch(v, db=db, **solve_kwargs)
    c = bifurcation_or_end(v, pear, db=db, **solve_kwargs)
    alpha_t = -c["g2_C"] if c["g2_C"] < 0 else 0.0
    discontinuous = [a for a in alphas if a < alpha_t]
    needed = [symmetric_c0_needed(pear, a) for a in discontinuous] or [(0.0, 0.0)]
    c0_range = (min(0.0, *(lo for lo, _ in needed)), max(hi for _, hi in needed))
    # the SC limit needs the prolates over the pear branch's c̄0 too
    c0_range = (min(c0_range[0], float(pear.c0_bar.min()) - 0.5),
                max(c0_range[1], float(pear.c0_bar.max()) + 0.5))
    prolate = prolate_energy_branch(v, c0_range, db=db, **solve_kwargs)
    da_limit = float(limit_area_difference(v))
    rows = []
    for a in alphas:
        if a < alpha_t:
            m0 = budding_point(v, a, prolate=prolate, pear=pear).m0_discontinuous
            if m0 is None:
                raise ConvergenceError(f"no D^pear found at v = {v:g}, alpha = {a:g}")
            kind = "D"
        else:
            m0, kind = c["m_C"] + 2.0 * c["c0_bar_C"] / a, "C"
        limit = float(limit_m0(da_limit, a, 0.0))
        rows.append({"alpha": a, "kind": kind, "m0_budding": m0, "m0_limit": limit})
    sc = sc_budding(prolate, pear)
    return {"v": v, "alpha_T": alpha_t or None,
            "m_C": c["m_C"], "c0_bar_C": c["c0_bar_C"], "m_L": 4.0 * math.pi * da_limit,
            "c0_bar_L": float(limit_multiplier(da_limit)), "sc": sc,
            "P": [0.0, sc["c0_bar_D"], 0.5 * (sc["m_s_D"] + sc["m_a_D"])], "rows": rows}
