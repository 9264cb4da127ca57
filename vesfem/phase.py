"""Phase selection among computed branches: lowest energy and energy crossings (3.23)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.optimize import brentq

from .collocation import solve
from .models import Model
from .shape import Shape


def lowest(shapes: list[Shape]) -> Shape:
    """The equilibrium shape among candidates at one state point (3.23)."""
    return min(shapes, key=lambda s: s.energy)


def energy_crossing(a: list[Shape], b: list[Shape], model: Model, parameter: str = "v",
                    xtol: float = 1e-10) -> float:
    """Parameter value where the energies of branches ``a`` and ``b`` cross.

    The crossing is bracketed on the common sample points of the two branches
    and located by Brent's method on E_a − E_b, each evaluation a collocation
    solve warm-started from the nearest sampled shape of each branch.
    Raises ValueError when the sampled energies do not cross.
    """
    xa = np.array([getattr(s, parameter) for s in a])
    xb = np.array([getattr(s, parameter) for s in b])
    common = np.intersect1d(np.round(xa, 12), np.round(xb, 12))
    ea = {round(getattr(s, parameter), 12): s for s in a}
    eb = {round(getattr(s, parameter), 12): s for s in b}
    diff = np.array([ea[x].energy - eb[x].energy for x in common])
    change = np.nonzero(np.sign(diff[:-1]) != np.sign(diff[1:]))[0]
    if change.size == 0:
        raise ValueError(f"the energies do not cross on the sampled {parameter} range")
    lo, hi = common[change[0]], common[change[0] + 1]

    def delta(x):
        energies = []
        for table in (ea, eb):
            near = table[lo] if abs(x - lo) < abs(x - hi) else table[hi]
            m = replace(model, **{parameter: x})
            energies.append(solve(m, near.extras["warm"], branch=near.branch,
                                  junction=near.extras["junction"]).energy)
        return energies[0] - energies[1]

    return float(brentq(delta, lo, hi, xtol=xtol))
