"""The m ≥ 1 verdicts of the chapter-4 diagrams: one ΔA pear branch and one symmetric
branch per v (:mod:`vesfem.phases.verdicts` has the keys they add)."""
from __future__ import annotations

import numpy as np

from vesfem.core.units import FOUR_PI
from vesfem.fem.onsets import scan_branch, verdict_fields
from vesfem.phases.verdicts import branch_scan, interpolated, mapped_onsets, transition_fields

__all__ = ["budding_verdicts", "oblate_verdicts"]


def budding_verdicts(row: dict, pear, prolate, alpha: float, c0: float) -> dict:
    """Add to a row of :func:`vesfem.phases.budding.ade_diagram.budding_row` the onsets along its
    pear branch (in m) and its symmetric branch (in c0), each with m0 of (4.13) at
    (α, c0), Δa and c̄0 (``nonaxisymmetric_onsets``), and the verdict at C (the
    symmetric branch at c̄0_C), at D^pear (prolate → pear), at M^pear (the pear branch
    at its cusp) and at the narrowest neck computed (toward L^pear)."""
    from vesfem.solver.area_difference import mapped_m0

    ps, ss = branch_scan(pear, "m"), branch_scan(prolate, "c0")

    def mapping(shape):
        return {"m0": float(mapped_m0(shape, alpha, c0)), "delta_a": shape.m / FOUR_PI,
                "c0_bar": float(shape.c0_bar)}

    row["nonaxisymmetric_onsets"] = mapped_onsets(ps, mapping) + mapped_onsets(ss, mapping)
    m0_p, w_p = pear.mapped(alpha, c0)
    m0_s, _ = prolate.mapped(alpha, c0)
    c0s = [s.c0 for s in prolate.shapes]
    row["verdict_C"] = verdict_fields(interpolated(ss.verdicts, c0s, row["c0_bar_C"]))
    d, spin = row.get("D"), row.get("M_pear")
    row["verdict_D"] = None if d is None else transition_fields(
        interpolated(ss.verdicts, m0_s, d), interpolated(ps.verdicts, m0_p, d, w_p))
    row["verdict_M_pear"] = None if spin is None else verdict_fields(
        interpolated(ps.verdicts, m0_p, spin, w_p))
    row["verdict_L"] = verdict_fields(ps.verdicts[-1])
    return row


def oblate_verdicts(onset) -> dict:
    """The m ≥ 1 verdict of the oblate at C^sto (an :class:`~vesfem.fem.stability.
    Instability` of :func:`~vesfem.fem.stability.stomatocyte_instability`) and the onsets
    along the oblates: its branch (c0 from 0 down) continued to c0 = 2 (larger Δa,
    toward the prolates), in increasing c0, each with Δa and c̄0 (Fig. 4.1)."""
    from vesfem.fem.onsets import verdict
    from vesfem.solver.continuation import follow

    lower = [st.shape for st in onset.branch][::-1]
    start = lower[-1]                                  # c0 = 0
    upper = list(follow(start, start.model, "c0", list(np.arange(0.5, 2.01, 0.5)),
                        on_failure="stop"))
    scan = scan_branch(lower + upper, "c0", branch="oblate")
    return {**verdict_fields(verdict(onset.shape)),
            "nonaxisymmetric_onsets": mapped_onsets(
                scan, lambda s: {"delta_a": s.m / FOUR_PI, "c0_bar": float(s.c0_bar)})}
