"""A fixed-c0 section of the SC model over v from traced branches: the prolate, oblate
and stomatocyte branches through their folds (:mod:`vesfem.phases.plane.traced`), the
first-order transitions between their lowest shapes located on solved shapes, the
limit shape L^sto and the branch points (R_A = 1 units, energies as E/8π).

* ``D^ob`` (prolate ↔ oblate) and ``D^sto`` (oblate ↔ stomatocyte): Brent's method on
  the energy difference of the two branches' lowest shapes, each evaluation a solve at
  v warm-started from the nearest traced shape of the sheet that is lowest there.
  ``from`` is the branch that is lowest at the larger v, ``to`` the one below it.
* ``L^sto`` (continuous, the inner vesiculation): two nested spheres r1 > r2 joined by a
  vanishing neck, r1² + r2² = 1, Δa = r1 − r2, v = r1³ − r2³, at the kissing multiplier
  1/r1 − 1/r2 = c0, i.e. 2Δa/(Δa² − 1) = c0 as for the outer buds (E.4) with Δa < 1,
  and E = 16π − 8π c0 Δa + 2π c0² (c0 < 0 only).
* Branch points: every located fold (``M^pro``, ``M^ob``, ``M^sto``, kind ``fold``) and
  the symmetric fold where the stomatocyte leaves the oblate branch (``C^sto``, kind
  ``bifurcation``, on the oblate branch).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.phases.plane.traced import TracedBranch, trace_sc_branch
from vesfem.solver.collocation import solve
from vesfem.theory.vesiculation import inner_limit_volume

__all__ = ["PLANE_BRANCHES", "TRANSITIONS", "trace_branches", "traced_section",
           "inner_limit_state"]

EIGHT_PI = 8.0 * math.pi
PLANE_BRANCHES = ("prolate", "oblate", "stomatocyte")
#: name, the branch lowest at larger v is either of the pair.
TRANSITIONS = (("D^ob", "prolate", "oblate"), ("D^sto", "oblate", "stomatocyte"))
SHORT = {"prolate": "pro", "oblate": "ob", "stomatocyte": "sto"}
#: v of a solved transition is located to this.
V_XTOL = 1e-10


def inner_limit_state(c0: float) -> tuple[float, float, float] | None:
    """(v, Δa, E/8π) of L^sto at c0 < 0 (None for c0 >= 0): Δa = (1 − √(1 + c0²))/c0."""
    if not c0 < 0.0:
        return None
    delta_a = (1.0 - math.sqrt(1.0 + c0 * c0)) / c0
    energy = 16.0 * math.pi - 8.0 * math.pi * c0 * delta_a + 2.0 * math.pi * c0**2
    return float(inner_limit_volume(delta_a)), delta_a, energy / EIGHT_PI


def _sheets(traced: TracedBranch) -> list[list[Shape]]:
    """The path cut at its turning points into sheets monotone in v (each sorted by v)."""
    shapes = traced.shapes
    cuts = [0]
    for k in range(1, len(shapes) - 1):
        if (shapes[k].v - shapes[k - 1].v) * (shapes[k + 1].v - shapes[k].v) < 0.0:
            cuts.append(k)
    cuts.append(len(shapes) - 1)
    sheets = [shapes[a:b + 1] for a, b in zip(cuts, cuts[1:], strict=False)]
    return [sorted(s, key=lambda x: x.v) for s in sheets if len(s) >= 2]


def _energy_on(sheet: list[Shape], v: float) -> float:
    x = np.array([s.v for s in sheet])
    if not x[0] <= v <= x[-1]:
        return math.inf
    return float(np.interp(v, x, [s.energy for s in sheet]))


def _lowest_sheet(sheets, v: float):
    energies = [_energy_on(s, v) for s in sheets]
    k = int(np.argmin(energies)) if energies else -1
    return (sheets[k], energies[k]) if k >= 0 and math.isfinite(energies[k]) else (None, None)


def _solved_on(sheet: list[Shape], v: float, solve_kwargs: dict) -> Shape:
    near = min(sheet, key=lambda s: abs(s.v - v))
    return solve(Model("sc", v=v, c0=near.c0), near.state.warm, branch=near.branch,
                 junction=near.state.junction, **solve_kwargs)


def _transitions(traced: dict[str, TracedBranch], solve_kwargs: dict) -> list[dict]:
    out = []
    for name, a, b in TRANSITIONS:
        if a not in traced or b not in traced:
            continue
        sa, sb = _sheets(traced[a]), _sheets(traced[b])
        lo = max(min(s[0].v for s in sa + sb), 0.0)
        hi = min(max(s[-1].v for s in sa), max(s[-1].v for s in sb))
        grid = np.linspace(lo, hi, 400)
        diff = []
        for v in grid:
            ea, eb = _lowest_sheet(sa, v)[1], _lowest_sheet(sb, v)[1]
            diff.append(ea - eb if ea is not None and eb is not None else math.nan)
        for k in range(len(grid) - 1):
            if not (np.isfinite(diff[k]) and np.isfinite(diff[k + 1])
                    and diff[k] * diff[k + 1] < 0.0):
                continue
            sheet_a = _lowest_sheet(sa, grid[k])[0]
            sheet_b = _lowest_sheet(sb, grid[k])[0]
            solved = {}

            def gap(v, sheet_a=sheet_a, sheet_b=sheet_b, solved=solved):
                shapes = (_solved_on(sheet_a, v, solve_kwargs),
                          _solved_on(sheet_b, v, solve_kwargs))
                solved[v] = shapes
                return shapes[0].energy - shapes[1].energy
            try:
                v_t = brentq(gap, *_bracket(gap, 0.5 * (grid[k] + grid[k + 1]), lo, hi),
                             xtol=V_XTOL)
            except (ConvergenceError, ValueError):
                continue
            shape_a, _ = solved.get(v_t) or (_solved_on(sheet_a, v_t, solve_kwargs), None)
            upper = a if diff[k + 1] < 0.0 else b   # lowest at the larger v
            out.append({"name": name, "v": float(v_t), "from": upper,
                        "to": b if upper == a else a, "order": 1,
                        "energy_over_8pi": shape_a.energy / EIGHT_PI})
    return out


def _bracket(f, x: float, lo: float, hi: float, first: float = 1e-3) -> tuple[float, float]:
    """An interval around ``x`` within [lo, hi] where the solved ``f`` changes sign (the
    interpolated crossing ``x`` is off the solved one by the interpolation error),
    widened by doubling; ValueError where none is found."""
    h = first
    while h < hi - lo:
        a, b = max(lo, x - h), min(hi, x + h)
        if f(a) * f(b) < 0.0:
            return a, b
        h *= 2.0
    raise ValueError("no solved sign change")


def _branch_points(traced: dict[str, TracedBranch]) -> list[dict]:
    out = []
    for name, t in traced.items():
        for fold in t.folds:
            out.append({"name": f"M^{SHORT[name]}", "kind": "fold", "branch": name,
                        "v": float(fold.value),
                        "energy_over_8pi": fold.shape.energy / EIGHT_PI})
        for end in t.ends:
            if end.kind == "bifurcation":
                out.append({"name": f"C^{SHORT[name]}", "kind": "bifurcation",
                            "branch": "oblate", "from_branch": name, "v": float(end.v),
                            "energy_over_8pi": end.shape.energy / EIGHT_PI})
    return out


def trace_branches(c0: float, v_min: float, v_max: float, *, branches=PLANE_BRANCHES,
                   progress=None, **solve_kwargs) -> tuple[dict[str, TracedBranch], dict]:
    """Every branch of ``branches`` at ``c0`` traced over [v_min, v_max]
    (``progress(branch)`` after each), and {branch: reason} for those that could not be
    started."""
    traced, missing = {}, {}
    for branch in branches:
        try:
            traced[branch] = trace_sc_branch(branch, c0, v_min, v_max,
                                             solve_kwargs=solve_kwargs)
        except ConvergenceError as e:
            missing[branch] = str(e)
        if progress is not None:
            progress(branch)
    return traced, missing


def _rows(traced: dict[str, TracedBranch], volumes, solve_kwargs: dict) -> list[dict]:
    """Per v of ``volumes``, each branch's lowest shape solved there (E/8π; None where
    the branch has no shape at that v or the solve fails)."""
    sheets = {name: _sheets(t) for name, t in traced.items()}
    rows = []
    for v in volumes:
        row = {"v": v}
        for name, s in sheets.items():
            sheet, _ = _lowest_sheet(s, v)
            try:
                row[name] = None if sheet is None else \
                    _solved_on(sheet, v, solve_kwargs).energy / EIGHT_PI
            except ConvergenceError:
                row[name] = None
        rows.append(row)
    return rows


def traced_section(c0: float, volumes, *, branches=PLANE_BRANCHES, progress=None,
                   **solve_kwargs) -> dict:
    """The SC section at ``c0`` over the range of ``volumes`` from the traced
    ``branches``: the JSON document of ``vesfem phases --c0`` (``branches`` as [v, E/8π]
    in path order, ``branch_ends``, ``missing``, ``transitions``, ``branch_points`` and
    ``rows``, each branch solved at every v of ``volumes``)."""
    v_min, v_max = min(volumes), max(volumes)
    traced, missing = trace_branches(c0, v_min, v_max, branches=branches, progress=progress,
                                     **solve_kwargs)
    transitions = _transitions(traced, solve_kwargs)
    limit = inner_limit_state(c0)
    if limit is not None and v_min <= limit[0] <= v_max:
        transitions.append({"name": "L^sto", "v": limit[0], "from": "stomatocyte",
                            "to": "inner-vesiculated", "order": 2,
                            "energy_over_8pi": limit[2]})
    return {
        "model": "sc", "c0": c0,
        "branches": {name: [[s.v, s.energy / EIGHT_PI] for s in t.shapes]
                     for name, t in traced.items()},
        "branch_ends": {name: [{"kind": e.kind, "v": e.v, **({"message": e.message}
                                                          if e.message else {})}
                               for e in t.ends] for name, t in traced.items()},
        "missing": missing,
        "transitions": sorted(transitions, key=lambda r: -r["v"]),
        "branch_points": sorted(_branch_points(traced), key=lambda r: -r["v"]),
        "rows": _rows(traced, volumes, solve_kwargs),
    }
