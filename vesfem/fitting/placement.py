"""Where a fitted state sits: its ADE m0 (4.13), its stability against every azimuthal
mode m, and its place relative to the budding lines of Fig. 4.2 at the given α.

* m0 = m + (2c̄0 − 2c0)/α (4.13): the ΔA shape at (v, m) with multiplier c̄0 is the ADE
  shape at that m0 for every α.
* L^pear in closed form, m0_L = 4πΔa_L + (4/α) Δa_L/(Δa_L² − 1) − 2c0/α (4.26)–(4.27)
  (:func:`vesfem.theory.vesiculation.limit_m0`), cheap.
* D^pear, the first-order budding line (equal W, (4.39)–(4.40)), from the ΔA energy
  branches at the fitted v (:func:`vesfem.phases.budding.point.budding_point`): about 45 s,
  or read from the results database ``db`` when it holds them; computed only when asked.
"""
from __future__ import annotations

import math

__all__ = ["ade_m0", "stability_verdict", "placement"]

SQRT_HALF = math.sqrt(0.5)


def ade_m0(m: float, c0_bar: float, alpha: float, c0: float = 0.0) -> float:
    """m0 of (4.13) for the ΔA state (m, c̄0) at (α, c0)."""
    return m + (2.0 * c0_bar - 2.0 * c0) / alpha


def stability_verdict(shape, m_max: int = 6) -> dict:
    """The second-variation verdict of ``shape`` against every m = 0 … m_max
    (:func:`vesfem.fem.cross_check.stability_all_m`): stable, unstable modes."""
    from vesfem.fem.cross_check import stability_all_m

    out = stability_all_m(shape, m_max=m_max)["stability_all_m"]
    return {"stable": bool(out["stable"]), "unstable_modes": out["unstable_modes"],
            "m_max": m_max}


def placement(v: float, m: float, c0_bar: float, alpha: float, c0: float = 0.0, *,
              budding: bool = False, db=None) -> dict:
    """``m0``, ``phase`` and ``distance_to`` {"D_pear", "L_pear"} (m0 − m0_line, None where
    the line is not computed or does not exist at v) of the state at (α, c0).  ``phase``:
    "vesiculated" beyond L^pear, "budded" between D^pear and L^pear, "symmetric" below
    D^pear (None below L^pear without ``budding``)."""
    from vesfem.theory.vesiculation import limit_area_difference, limit_m0

    m0 = ade_m0(m, c0_bar, alpha, c0)
    lines = {"D_pear": None, "L_pear": None}
    if SQRT_HALF < v < 1.0:
        lines["L_pear"] = float(limit_m0(limit_area_difference(v), alpha, c0))
        if budding:
            from vesfem.phases.budding.point import budding_point

            lines["D_pear"] = budding_point(v, alpha, c0, db=db).m0_discontinuous
    distance = {k: (None if x is None else m0 - x) for k, x in lines.items()}
    phase = None
    if distance["L_pear"] is not None and distance["L_pear"] >= 0:
        phase = "vesiculated"
    elif distance["D_pear"] is not None:
        phase = "budded" if distance["D_pear"] >= 0 else "symmetric"
    return {"m0": m0, "phase": phase, "distance_to": distance, "lines": lines}
