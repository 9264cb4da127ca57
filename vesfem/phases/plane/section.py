"""A fixed-c0 section of the SC model over v from traced branches: the prolate, oblate,
stomatocyte and (c0 > 0) pear branches through their folds
(:mod:`vesfem.phases.plane.traced`), the first-order transitions between their lowest
shapes located on solved shapes, the limit shapes and the branch points (R_A = 1
units, energies as E/8π).

The pear path at fixed c0 leaves the prolates in a pitchfork (``M^pro``), rises in v to
its fold ``M^pear`` and comes back as the budded shapes towards L^pear; its sheet up to
the fold is the ``pear`` branch (the saddle), the rest the ``budded`` branch.

* ``D^ob`` (prolate ↔ oblate), ``D^sto`` (oblate ↔ stomatocyte), ``D^pear`` (prolate
  ↔ budded, or ↔ pear where the pear path has no fold in the range): Brent's method on
  the energy difference of the two branches' lowest shapes, each evaluation a solve at v
  warm-started from the nearest traced shape of the sheet that is lowest there.
  ``from`` is the branch lowest at the larger v.
* ``L^pear`` and ``L^sto`` (continuous): the kissing spheres outside and nested
  (:func:`vesfem.theory.vesiculation.sc_limit_state`).
* Every transition carries the verdict against cos(mφ), m = 1..6, of both its shapes
  (``stable_all_m_from``, ``..._to``), every branch point and every row's shape its own
  (:mod:`vesfem.fem.onsets`); ``nonaxisymmetric_onsets`` lists where a branch's λ_min(m)
  changes sign between neighbouring rows (interpolated between them).
* Branch points: every located fold (``M^sto``, ``M^pear``, the limits of metastability
  of the stomatocytes and budded shapes; ``F^pro``, ``F^ob`` on the symmetric branches,
  such as the prolate's turn near v = √2/2 at large c0; kind ``fold``) and the
  symmetric folds where the stomatocyte leaves the oblate branch (``C^sto``) and the
  pear the prolate (``M^pro``), and, below c0 = 2√2, where the budded sheet turns into
  the symmetric necked dumbbell (``C^dumbbell``), kind ``bifurcation``.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.fem.onsets import verdict, verdict_fields
from vesfem.phases.fixed_volume.crossings import sign_change_bracket
from vesfem.phases.plane.traced import ASYMMETRIC, TracedBranch, trace_sc_branch
from vesfem.phases.verdicts import onset_rows, transition_fields
from vesfem.solver.collocation import solve
from vesfem.theory.vesiculation import sc_limit_state

__all__ = ["PLANE_BRANCHES", "TRANSITIONS", "branches_at", "trace_branches", "named_paths",
           "traced_section"]

EIGHT_PI = 8.0 * math.pi
PLANE_BRANCHES = ("prolate", "oblate", "stomatocyte", "pear")
#: (name, branch a, branch b) of the first-order transitions between lowest shapes.
TRANSITIONS = (("D^ob", "prolate", "oblate"), ("D^sto", "oblate", "stomatocyte"),
               ("D^pear", "prolate", "budded"))
#: the branch point names: the folds (M^sto and M^pear the limits of metastability of the
#: stomatocytes and budded shapes, F^… a fold of a symmetric branch), and each
#: bifurcation's name and the symmetric branch it sits on (C^dumbbell: below c0 = 2√2,
#: where no kissing spheres end it, the budded sheet turns into the symmetric necked
#: dumbbell near v = 1/√2).
FOLD_NAMES = {"prolate": "F^pro", "oblate": "F^ob", "stomatocyte": "M^sto",
              "pear": "M^pear", "budded": "M^pear"}
BIFURCATION = {"stomatocyte": ("C^sto", "oblate"), "pear": ("M^pro", "prolate"),
               "budded": ("C^dumbbell", "prolate")}
#: v of a solved transition is located to this.
V_XTOL = 1e-10
#: A root of an energy difference this near (in v) to where the two branches meet in a
#: bifurcation is that meeting, not a transition.
MEETING_TOL = 1e-4
#: The asymmetric branches are traced up to this v, past their folds.
ASYMMETRIC_V_MAX = 0.99


def branches_at(c0: float, branches=PLANE_BRANCHES) -> list[str]:
    """The branches of ``branches`` a section at ``c0`` traces: the pear only for c0 > 0
    (at c0 <= 0 the up/down asymmetric shapes of v < 1 are the stomatocytes)."""
    return [b for b in branches if b != "pear" or c0 > 0.0]


def trace_branches(c0: float, v_min: float, v_max: float, *, branches=PLANE_BRANCHES,
                   progress=None, **solve_kwargs) -> tuple[dict[str, TracedBranch], dict]:
    """Every branch of ``branches`` at ``c0`` traced over [v_min, v_max] (the pear only
    for c0 > 0; ``progress(branch)`` after each), and {branch: reason} for those that
    could not be started.  The asymmetric branches are traced up to ``ASYMMETRIC_V_MAX``:
    their second sheet (budded, the lower stomatocytes) comes back into the range from
    their fold, a maximum of v that may lie above it."""
    traced, missing = {}, {}
    for branch in branches_at(c0, branches):
        top = max(v_max, ASYMMETRIC_V_MAX) if branch in ASYMMETRIC else v_max
        try:
            traced[branch] = trace_sc_branch(branch, c0, v_min, top,
                                             solve_kwargs=solve_kwargs)
        except ConvergenceError as e:
            missing[branch] = str(e)
        if progress is not None:
            progress(branch)
    return traced, missing


def named_paths(traced: dict[str, TracedBranch]) -> dict[str, list[Shape]]:
    """The traced paths under their branch names: the pear path cut at its first fold
    into ``pear`` (from M^pro) and ``budded`` (the rest), each in path order (a trace
    may reach outside the section's range: :func:`_in_range`)."""
    out = {}
    for name, t in traced.items():
        if name != "pear" or not t.folds:
            out[name] = t.shapes
            continue
        fold = t.folds[0].shape
        k = next(i for i, s in enumerate(t.shapes) if s is fold)
        first, rest = t.shapes[:k + 1], t.shapes[k:]
        out["pear"], out["budded"] = (first, rest) if _saddle_first(t, k) else (rest, first)
    return out


def _saddle_first(t: TracedBranch, k: int) -> bool:
    """Whether the pear path's part before its fold (at index ``k``) is the saddle: the
    pear's neck is the wider of the two next to the fold; without necks to compare, the
    part that starts at the bifurcation from the prolates."""
    before, after = t.shapes[max(k - 1, 0)], t.shapes[min(k + 1, len(t.shapes) - 1)]
    if before.neck_radius is not None and after.neck_radius is not None:
        return before.neck_radius > after.neck_radius
    return t.ends[0].kind == "bifurcation"


def _in_range(path: list[Shape], v_min: float, v_max: float) -> list[list[Shape]]:
    """The contiguous pieces of ``path`` inside [v_min, v_max]."""
    pieces, piece = [], []
    for s in path:
        if v_min - 1e-12 <= s.v <= v_max + 1e-12:
            piece.append(s)
        elif piece:
            pieces, piece = [*pieces, piece], []
    return [*pieces, piece] if piece else pieces


def _sheets(path: list[Shape]) -> list[list[Shape]]:
    """A path cut at its turning points into sheets monotone in v (each sorted by v)."""
    cuts = [0]
    for k in range(1, len(path) - 1):
        if (path[k].v - path[k - 1].v) * (path[k + 1].v - path[k].v) < 0.0:
            cuts.append(k)
    cuts.append(len(path) - 1)
    sheets = [path[a:b + 1] for a, b in zip(cuts, cuts[1:], strict=False)]
    return [sorted(s, key=lambda x: x.v) for s in sheets if len(s) >= 2]


def _energy_on(sheet: list[Shape], v: float) -> float:
    x = np.array([s.v for s in sheet])
    if not x[0] <= v <= x[-1]:
        return math.inf
    return float(np.interp(v, x, [s.energy for s in sheet]))


def _lowest_sheet(sheets, v: float):
    """(the sheet lowest in energy at v, its interpolated energy), (None, None) if none
    covers v."""
    energies = [_energy_on(s, v) for s in sheets]
    k = int(np.argmin(energies)) if energies else -1
    return (sheets[k], energies[k]) if k >= 0 and math.isfinite(energies[k]) else (None, None)


def _energy_or_nan(sheets, v: float) -> float:
    energy = _lowest_sheet(sheets, v)[1]
    return math.nan if energy is None else energy


def _solved_on(sheet: list[Shape], v: float, solve_kwargs: dict) -> Shape:
    near = min(sheet, key=lambda s: abs(s.v - v))
    return solve(Model("sc", v=v, c0=near.c0), near.state.warm, branch=near.branch,
                 junction=near.state.junction, **solve_kwargs)


def _transitions(sheets: dict[str, list], v_min: float, v_max: float, meetings,
                 solve_kwargs: dict) -> list[dict]:
    """The first-order transitions of :data:`TRANSITIONS` in [v_min, v_max]; a root of
    the energy difference where the two branches meet (``meetings``: (the pair of
    branch names, v) of each bifurcation) is their common shape, not a transition."""
    out = []
    for name, a, b in TRANSITIONS:
        if b == "budded" and "budded" not in sheets:
            b = "pear"   # a pear path without a fold: no separate budded sheet
        sa, sb = sheets.get(a), sheets.get(b)
        if not sa or not sb:
            continue
        lo = max(min(s[0].v for s in sa), min(s[0].v for s in sb), v_min)
        hi = min(max(s[-1].v for s in sa), max(s[-1].v for s in sb), v_max)
        if not lo < hi:
            continue
        grid = np.linspace(lo, hi, 400)
        diff = [_energy_or_nan(sa, v) - _energy_or_nan(sb, v) for v in grid]
        for k in range(len(grid) - 1):
            if not (np.isfinite(diff[k]) and np.isfinite(diff[k + 1])
                    and diff[k] * diff[k + 1] < 0.0):
                continue
            sheet_a, sheet_b = _lowest_sheet(sa, grid[k])[0], _lowest_sheet(sb, grid[k])[0]

            solved = {}   # v -> the two shapes: bracket, Brent and the record share them

            def gap(v, sheet_a=sheet_a, sheet_b=sheet_b, solved=solved):
                if v not in solved:
                    solved[v] = (_solved_on(sheet_a, v, solve_kwargs),
                                 _solved_on(sheet_b, v, solve_kwargs))
                return solved[v][0].energy - solved[v][1].energy
            try:
                # the interpolated crossing is off the solved one by the interpolation error
                bracket = sign_change_bracket(gap, 0.5 * (grid[k] + grid[k + 1]), (lo, hi))
                if bracket is None:
                    continue
                v_t = brentq(gap, *bracket, xtol=V_XTOL)
                gap(v_t)
            except ConvergenceError:
                continue
            shapes = dict(zip((a, b), solved[v_t], strict=True))
            if any(r["name"] == name and abs(r["v"] - v_t) < 1e-6 for r in out):
                continue   # the same root from the neighbouring grid interval
            if any(pair == {a, b} and abs(v_m - v_t) < MEETING_TOL for pair, v_m in meetings):
                continue   # the bifurcation where the two branches are one shape
            upper = a if diff[k + 1] < 0.0 else b   # lowest at the larger v
            lower = b if upper == a else a
            out.append({"name": name, "v": float(v_t), "from": upper, "to": lower,
                        "order": 1, "energy_over_8pi": shapes[a].energy / EIGHT_PI,
                        **transition_fields(verdict(shapes[upper]), verdict(shapes[lower]))})
    return out


def _branch_points(traced: dict[str, TracedBranch],
                   paths: dict[str, list]) -> list[tuple[dict, Shape]]:
    """Every located fold and bifurcation of the traced paths: (its record, its shape)."""
    out = []
    budded = {id(s) for s in paths.get("budded", [])}
    for name, t in traced.items():
        for k, fold in enumerate(t.folds):
            kind = "budded" if name == "pear" and k == 0 else name
            out.append(({"name": FOLD_NAMES[kind], "kind": "fold", "branch": kind,
                         "v": float(fold.value),
                         "energy_over_8pi": fold.shape.energy / EIGHT_PI}, fold.shape))
        for end in t.ends:
            if end.kind == "bifurcation":
                sheet = "budded" if id(end.shape) in budded else name
                label, on = BIFURCATION[sheet]
                out.append(({"name": label, "kind": "bifurcation", "branch": on,
                             "from_branch": sheet, "v": float(end.v),
                             "energy_over_8pi": end.shape.energy / EIGHT_PI}, end.shape))
    return out


def _limits(c0: float, v_min: float, v_max: float) -> list[dict]:
    out = []
    for name, inner, before, after in (("L^pear", False, "budded", "vesiculated"),
                                       ("L^sto", True, "stomatocyte", "inner-vesiculated")):
        limit = sc_limit_state(c0, inner=inner)
        if limit is not None and v_min <= limit[0] <= v_max:
            out.append({"name": name, "v": limit[0], "from": before, "to": after,
                        "order": 2, "energy_over_8pi": limit[2]})
    return out


def _rows(sheets: dict[str, list], volumes, solve_kwargs: dict) -> tuple[list, list]:
    """Per v of ``volumes``, each branch's lowest shape solved there (E/8π; None where
    the branch has no shape at that v or the solve fails) and, under ``verdicts``, its
    verdict against the modes cos(mφ), m = 1..6; and the onsets where a branch's λ_min(m)
    changes sign between neighbouring volumes (interpolated, :func:`onset_rows`)."""
    rows, per_branch = [], {name: [] for name in sheets}
    for v in volumes:
        row, verdicts = {"v": v}, {}
        for name, s in sheets.items():
            sheet, _ = _lowest_sheet(s, v)
            try:
                shape = None if sheet is None else _solved_on(sheet, v, solve_kwargs)
            except ConvergenceError:
                shape = None
            row[name] = None if shape is None else shape.energy / EIGHT_PI
            found = None if shape is None else verdict(shape)
            per_branch[name].append(found)
            if found is not None:
                verdicts[name] = verdict_fields(found)
        rows.append({**row, "verdicts": verdicts})
    onsets = [o for name, found in per_branch.items()
              for o in onset_rows(list(volumes), found, name)]
    return rows, onsets


def _checked_traced(given, c0: float, branches) -> tuple[dict, dict]:
    """``given`` as the (traced, missing) pair of :func:`trace_branches` at ``c0`` for
    ``branches``; ValueError naming ``traced`` where it is not."""
    try:
        traced, missing = given
    except (TypeError, ValueError):
        raise ValueError("traced must be the (traced, missing) pair of trace_branches, "
                         f"got {type(given).__name__}") from None
    if not isinstance(traced, dict) or not isinstance(missing, dict):
        raise ValueError("traced must be the (traced, missing) pair of trace_branches "
                         "(two dicts)")
    expected = set(branches_at(c0, branches))
    if set(traced) | set(missing) != expected or set(traced) & set(missing):
        raise ValueError(f"traced covers branches {sorted(set(traced) | set(missing))}, "
                         f"the section asks for {sorted(expected)}")
    for name, t in traced.items():
        if not isinstance(t, TracedBranch) or t.branch != name or t.c0 != c0:
            raise ValueError(f"traced[{name!r}] is not the {name} branch traced at "
                             f"c0 = {c0}")
    return traced, missing


def traced_section(c0: float, volumes, *, branches=PLANE_BRANCHES, progress=None,
                   traced=None, **solve_kwargs) -> dict:
    """The SC section at ``c0`` over the range of ``volumes`` from the traced
    ``branches``: the JSON document of ``vesfem phases --c0`` (``branches`` as [v, E/8π]
    in path order, ``branch_ends``, ``missing``, ``transitions``, ``branch_points``,
    ``rows``, each branch solved at every v of ``volumes``, and
    ``nonaxisymmetric_onsets``, where a branch changes its stability to an m ≥ 1 between
    neighbouring rows).  ``traced``: the (traced, missing) pair of :func:`trace_branches`
    at this ``c0``, over the range of ``volumes``, with these ``branches`` and
    ``solve_kwargs``, already computed (traced here when None)."""
    v_min, v_max = min(volumes), max(volumes)
    if traced is None:
        traced, missing = trace_branches(c0, v_min, v_max, branches=branches,
                                         progress=progress, **solve_kwargs)
    else:
        traced, missing = _checked_traced(traced, c0, branches)
    paths = named_paths(traced)
    pieces = {name: _in_range(path, v_min, v_max) for name, path in paths.items()}
    sheets = {name: _sheets(path) for name, path in paths.items()}
    located = _branch_points(traced, paths)
    meetings = [({b["branch"], b["from_branch"]}, b["v"]) for b, _ in located
                if b["kind"] == "bifurcation"]
    transitions = (_transitions(sheets, v_min, v_max, meetings, solve_kwargs)
                   + _limits(c0, v_min, v_max))
    # the verdicts of those in the range only (the asymmetric paths reach beyond it)
    points = [{**b, **verdict_fields(verdict(shape))} for b, shape in located
              if v_min <= b["v"] <= v_max]
    rows, onsets = _rows(sheets, volumes, solve_kwargs)
    return {
        "model": "sc", "c0": c0,
        "branches": {name: [[s.v, s.energy / EIGHT_PI] for piece in p for s in piece]
                     for name, p in pieces.items()},
        "branch_ends": {name: [{"kind": e.kind, "v": e.v, **({"message": e.message}
                                                          if e.message else {})}
                               for e in t.ends] for name, t in traced.items()},
        "missing": missing,
        "transitions": sorted(transitions, key=lambda r: -r["v"]),
        "branch_points": sorted(points, key=lambda r: -r["v"]),
        "rows": rows,
        "nonaxisymmetric_onsets": onsets,
    }
