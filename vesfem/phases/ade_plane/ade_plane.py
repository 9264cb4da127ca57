"""The ADE diagram in (v, m0) at fixed α and c0 = 0 beyond budding (Sec. 4.2).

Each ΔA family of one v (:mod:`vesfem.phases.ade_plane.branches`) is mapped onto m0 by
(4.13), m0 = m + 2c̄0/α, with W = G + (α/2)(m − m0)² (4.15)
(:meth:`vesfem.phases.budding.point.EnergyBranch.mapped`); the lowest W over the
monotonic pieces of each mapped branch (:func:`vesfem.phases.budding.point.lowest`, the
wings of (4.17) included) labels the region.  Where two branches exchange the lowest
place the transition is first order, D^ob (prolate ↔ oblate), D^sto (oblate ↔
stomatocyte) or D^pear (prolate ↔ pear), located by Brent's method on the energy
difference of ADE shapes solved at that m0 (Model "ade"); where the lowest place
passes to a branch at its bifurcation end (the stomatocyte leaving the oblates) the
transition is continuous, C^sto at m0 = m_C + 2c̄0_C/α (4.22).  With the pear branch
the budding lines of :func:`vesfem.phases.budding.point.budding_point` are added.
As α → ∞, m0 → m and W → G: the diagram tends to the ΔA one
(:mod:`vesfem.phases.ade_plane.da_plane`).
"""
from __future__ import annotations

import math

import numpy as np

from vesfem.core.errors import ParameterError
from vesfem.core.model import Model
from vesfem.phases.ade_plane.branches import FAMILIES, family_ends
from vesfem.phases.ade_plane.da_plane import (
    Solved,
    families_at,
    located_transitions,
    lowest_labels,
    neck_end_of,
    regions_of,
    solve_near,
)
from vesfem.phases.budding.point import lowest

__all__ = ["NAMES", "transition_name", "ade_volume", "ade_plane"]

NAMES = {frozenset(("prolate", "oblate")): "D_ob", frozenset(("oblate", "stomatocyte")): "D_sto",
         frozenset(("prolate", "pear")): "D_pear", frozenset(("prolate", "stomatocyte")):
         "D_pro_sto", frozenset(("oblate", "pear")): "D_ob_pear"}


def transition_name(a: str, b: str) -> str:
    """D^ob, D^sto, D^pear, ... of a first-order transition between branches a and b."""
    return NAMES.get(frozenset((a, b)), f"D_{a}_{b}")


def ade_volume(v: float, alpha: float, names=FAMILIES, *, with_pear: bool = False,
               m0_range: tuple[float, float] | None = None, grid_points: int = 4001,
               verdicts: bool = False, db=None, family_kwargs: dict | None = None,
               **solve_kwargs) -> dict:
    """The ADE diagram's row at (v, α), c0 = 0: ``transitions`` (``name``, ``m0``,
    ``from``/``to`` (the lower branch below/above), ``order``, ``W_over_8pi`` of the
    two ADE shapes solved there, ``m`` of each), ``regions`` (the lowest branch over m0
    ranges) and, with the pear branch (``with_pear``, √2/2 < v < 1), ``budding``: m0 of
    D^pear, M^pear and L^pear of :func:`vesfem.phases.budding.point.budding_point`."""
    if not alpha > 0.0:
        raise ParameterError(f"alpha must be > 0, got {alpha}")
    pear = None
    if with_pear and math.sqrt(0.5) < v < 1.0:
        from vesfem.phases.budding.point import pear_energy_branch

        pear = pear_energy_branch(v, db=db, **solve_kwargs)
    fams, missing = families_at(v, names, pear=pear, db=db, family_kwargs=family_kwargs,
                                **solve_kwargs)
    mapped = {n: b.mapped(alpha, 0.0) for n, b in fams.items()}
    if m0_range is None:
        m0_range = (min(m0.min() for m0, _ in mapped.values()),
                    max(m0.max() for m0, _ in mapped.values()))
    grid = np.linspace(m0_range[0], m0_range[1], grid_points)
    curves = {n: lowest(m0, w, grid) for n, (m0, w) in mapped.items()}
    labels = lowest_labels(curves)

    def energy_at(name, m0):
        b = fams[name]
        shape = solve_near(b, mapped[name][0], mapped[name][1], m0,
                           Model("ade", v=v, c0=0.0, m0=m0, alpha=alpha), solve_kwargs)
        return Solved(shape, shape.energy)

    transitions = []
    for a, b, m0, sa, sb in located_transitions(grid, curves, labels, energy_at):
        if sb is None:
            transitions.append({"v": v, "name": transition_name(a, b), "m0": None, "from": a,
                                "to": b, "order": "first", "located": "failed",
                                "bracket": list(m0), "message": sa})
            continue
        row = {"v": v, "name": transition_name(a, b), "m0": m0, "from": a, "to": b,
               "order": "first", "located": "solved",
               "W_over_8pi": [sa.energy_value / (8 * math.pi), sb.energy_value / (8 * math.pi)],
               "m": [sa.shape.m, sb.shape.m]}
        if verdicts:
            from vesfem.fem.onsets import verdict
            from vesfem.phases.verdicts import transition_fields

            row.update(transition_fields(verdict(sa.shape), verdict(sb.shape)))
        transitions.append(row)
    transitions += _continuous(fams, mapped, grid, labels, neck_end_of(family_kwargs), v)
    transitions.sort(key=lambda t: t["m0"] if t["m0"] is not None else t["bracket"][0])
    out = {"v": v, "alpha": alpha, "transitions": transitions,
           "regions": regions_of(grid, labels), "missing": missing}
    if pear is not None and "prolate" in fams:
        from vesfem.phases.budding.point import budding_point

        point = budding_point(v, alpha, prolate=fams["prolate"], pear=pear, db=db,
                              **solve_kwargs)
        out["budding"] = {"D_pear": point.m0_discontinuous, "M_pear": point.m0_pear_spinodal,
                          "L_pear": point.m0_limit_extrapolated}
    return out


def _continuous(fams, mapped, grid, labels, neck_end, v, window: float = 0.01) -> list[dict]:
    """C^sto: the stomatocyte's bifurcation end on the oblates, where it is the lowest
    branch just inside its end (within ``window`` of the m0 grid's span; the grid's
    splines are coarse next to the end) and another one just outside."""
    out, width = [], window * (grid[-1] - grid[0])
    for name, b in fams.items():
        if name not in FAMILIES:
            continue
        ends = family_ends(b, neck_end)
        for k, kind in zip((0, -1), ends, strict=True):
            if kind != "bifurcation":
                continue
            m0s = mapped[name][0]
            m0 = float(m0s[k])
            order = range(1, m0s.size) if k == 0 else range(m0s.size - 2, -1, -1)
            inner = next((m0s[i] for i in order if abs(m0s[i] - m0) > 0.1 * width), m0)
            inward = np.sign(inner - m0)
            near = (grid - m0) * inward
            inside = labels[(near > 0) & (near < width)]
            outside = labels[(near < 0) & (near > -width)]
            if name not in set(inside) or outside.size == 0 or outside[0] == name:
                continue
            other = str(outside[-1] if inward > 0 else outside[0])
            low, high = (other, name) if inward > 0 else (name, other)
            out.append({"v": v, "name": "C_sto" if name == "stomatocyte" else f"C_{name}",
                        "m0": m0, "from": low, "to": high,
                        "order": "continuous", "located": "branch end",
                        "W_over_8pi": [float(mapped[name][1][k] / (8 * math.pi))] * 2,
                        "m": [float(b.m[k])] * 2, "on": other})
    return out


def ade_plane(volumes, alpha: float, names=FAMILIES, *, with_pear: bool = False, db=None,
              workers: int | None = None, verdicts: bool = False,
              family_kwargs: dict | None = None, **solve_kwargs) -> dict:
    """The ADE (v, m0) diagram at α (c0 = 0) over ``volumes``: ``rows`` (:func:`ade_volume`
    per v, in parallel on ``workers`` processes) and ``lines``: [v, m0] per transition
    name (D_ob, D_sto, C_sto, D_pear, ...; with the pear, the budding lines D_pear,
    M_pear, L_pear of budding_point as ``budding_*``)."""
    from vesfem.sweeps.pool import run_tasks

    tasks = [(float(v), alpha, tuple(names), with_pear, verdicts, db, family_kwargs,
              solve_kwargs) for v in volumes]
    rows = run_tasks(_row_task, tasks, workers=workers,
                     preload=("vesfem.phases.ade_plane.ade_plane",))
    lines: dict[str, list] = {}
    for r in rows:
        for t in r["transitions"]:
            if t["m0"] is not None:
                lines.setdefault(t["name"], []).append([r["v"], t["m0"]])
        for key, m0 in (r.get("budding") or {}).items():
            if m0 is not None:
                lines.setdefault(f"budding_{key}", []).append([r["v"], m0])
    return {"alpha": alpha, "c0": 0.0, "rows": rows, "lines": lines}


def _row_task(v, alpha, names, with_pear, verdicts, db, family_kwargs, solve_kwargs):
    return ade_volume(v, alpha, names, with_pear=with_pear, verdicts=verdicts, db=db,
                      family_kwargs=family_kwargs, **solve_kwargs)
