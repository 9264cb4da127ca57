"""The phase diagram of the ΔA model in the (v, Δa) plane (Fig. 4.1), from solved shapes.

An SC shape at (v, c0) is the ΔA shape at its own m with c̄0 = c0 (4.3), so the lines
where the ΔA model breaks up/down symmetry continuously are where the SC symmetric
branches lose stability to an antisymmetric mode (FEM second variation):

* C^pear, prolates (dumbbells) → pears, at Δa_C = m_C/4π of the bifurcation C
  (:func:`vesfem.phases.budding.tricritical.bifurcation_or_end`);
* C^sto, oblates → stomatocytes (:func:`vesfem.fem.stability.stomatocyte_instability`);

each with the m ≥ 1 verdict of its shape (:mod:`vesfem.phases.budding.verdicts`) and the
lines where the oblates lose stability to some m ≥ 1; and the vesiculation lines are
closed forms: L^pear (4.26), external buds, Δa in
[1, √2], and L^sto, internal ones, Δa in [0, 1] (the same cubic v = (3Δa − Δa³)/2,
:mod:`vesfem.theory.vesiculation`).
"""
from __future__ import annotations

import math

import numpy as np

from vesfem.theory.vesiculation import inner_limit_volume, limit_volume

__all__ = ["stomatocyte_line", "da_diagram"]


def stomatocyte_line(volumes, *, workers: int | None = None) -> list[dict]:
    """C^sto at every v: ``v``, ``c0_bar`` (the SC c0 of the loss of stability) and
    ``delta_a`` = m/4π of the oblate there; the volumes run in parallel on ``workers``
    processes (:func:`vesfem.sweeps.pool.run_tasks`)."""
    from vesfem.sweeps.pool import run_tasks

    return run_tasks(_stomatocyte_point, [(float(v),) for v in volumes], workers=workers,
                     preload=("vesfem.phases.budding.da_diagram",))


def _stomatocyte_point(v: float) -> dict:
    from vesfem.fem.stability import stomatocyte_instability
    from vesfem.phases.budding import verdicts

    onset = stomatocyte_instability(v)
    return {"v": v, "c0_bar": float(onset.value),
            "delta_a": float(onset.shape.m / (4.0 * math.pi)),
            **verdicts.oblate_verdicts(onset)}


def da_diagram(pear_volumes, stomatocyte_volumes, *, workers: int | None = None,
               points: int = 200) -> dict:
    """Fig. 4.1: ``C_pear`` and ``C_sto`` (computed, [v, Δa] per volume), ``L_pear``
    and ``L_sto`` (closed forms, ``points`` each), and ``rows`` with the numbers (the
    C^pear rows with ``verdict_C``, the C^sto rows with ``stable_all_m`` and
    ``lowest_nonaxisymmetric`` of the oblate there and the onsets along the oblates);
    ``nonaxisymmetric_onsets``: lines {branch, m, kind, points [[v, Δa], ...]} where the
    oblates (c0 from C^sto up to 2) lose or regain stability to some m ≥ 1."""
    from vesfem.phases.budding.tricritical import tricritical_line
    from vesfem.phases.verdicts import lines_of

    line = tricritical_line(pear_volumes, workers=workers)
    sto = stomatocyte_line(stomatocyte_volumes, workers=workers)
    outer = np.linspace(1.0, math.sqrt(2.0), points)
    inner = np.linspace(0.0, 1.0, points)
    return {"C_pear": [[r["v"], r["m_C"] / (4.0 * math.pi)] for r in line],
            "C_sto": [[r["v"], r["delta_a"]] for r in sto],
            "L_pear": np.column_stack([limit_volume(outer), outer]).tolist(),
            "L_sto": np.column_stack([inner_limit_volume(inner), inner]).tolist(),
            "rows": {"pear": line, "stomatocyte": sto},
            "nonaxisymmetric_onsets": lines_of(sto, "delta_a")}
