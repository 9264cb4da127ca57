"""Fixed-c0 sections of the SC model in v: the classic SC budding diagrams (chapter 4's
α → 0 limit), from solved shapes (R_A = 1 units).

An SC shape at (v, c0) is the ΔA shape at its own m with c̄0 = c0 (4.3), so at every v
the pears at c0 are the roots of c̄0(m) = c0 along the ΔA pear branch of the
vesiculation limit (:func:`vesfem.phases.budding.point.pear_energy_branch`), each solved
with the SC equations from its nearest branch shape.  A root where c̄0 rises with m
(G_a'' = 2 dc̄0/dm > 0, a minimum of the SC energy in m) is the ``budded`` shape, one
where it falls is the ``pear`` saddle.  Along v:

* ``M^pro`` (bifurcation, prolate): the pear branch leaves the prolates where
  c̄0_C(v) = c0, the FEM loss of stability of the symmetric branch
  (:func:`vesfem.phases.budding.tricritical.bifurcation_or_end`); G_a''(m_C) < 0 there, so the
  bifurcation is subcritical and this is the prolates' limit of metastability;
* ``M^pear`` (fold, budded): the pear and budded shapes merge where the minimum of
  c̄0 along the branch equals c0;
* ``D^pear`` (first order): the budded shape's energy crosses the prolate's;
* ``L^pear`` (vesiculation, continuous): the budded neck closes where the kissing
  multiplier c̄0_L(v) of (4.26), (E.4) equals c0 (closed form, on c0 ≥ 2√2).

Every solved shape also gets its verdict against m ≥ 1 (:mod:`vesfem.phases.budding.verdicts`),
the transitions and branch points theirs (interpolated per m between the volumes), and
``nonaxisymmetric_onsets`` lists where a branch changes it between neighbouring volumes.
"""
from __future__ import annotations

import math

import numpy as np

from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.fem.onsets import verdict_fields
from vesfem.phases.budding.point import pear_energy_branch
from vesfem.phases.budding.tricritical import bifurcation_or_end
from vesfem.phases.budding.verdicts import section_verdicts
from vesfem.phases.verdicts import onset_rows, transition_fields
from vesfem.phases.verdicts import verdict_of_lowest as _verdict
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow
from vesfem.theory.vesiculation import sc_limit_state

__all__ = ["section_point", "fixed_c0_sections"]

EIGHT_PI = 8.0 * math.pi


def section_point(v: float, c0_values, solve_kwargs: dict | None = None, db=None) -> dict:
    """The shapes at one v for every c0 of ``c0_values`` (a pool task of
    :func:`fixed_c0_sections`): ``c0_bar_C`` (the bifurcation), ``c0_bar_min`` and
    ``fold_energy`` (the branch's minimum of c̄0 and, per c0, the SC energy there), and
    per c0 the ``prolate`` energy and the ``roots`` ({kind, energy_over_8pi, m,
    neck_radius}, kind "pear" or "budded"), energies as E/8π.  A root whose solve
    leaves the branch (its m outside the bracketing shapes' m, widened by their gap) is
    dropped.  The ΔA branch comes from, or goes to, the results database ``db``."""
    solve_kwargs = solve_kwargs or {}
    pear = pear_energy_branch(v, db=db, **solve_kwargs)
    c = bifurcation_or_end(v, pear, **solve_kwargs)
    g2 = pear.second_derivative
    k_min = int(np.argmin(pear.c0_bar))
    out = {"v": v, "c0_bar_C": c["c0_bar_C"], "c0_bar_min": float(pear.c0_bar[k_min]),
           "fold_energy": float(pear.sc_energy[k_min]) / EIGHT_PI,
           "sections": {}}
    # the prolates by continuation in c0 from c0 = 0 (a guess at large c0 may not converge)
    prolate_at = {}
    shape, at = solve_shape(Model("sc", v=v, c0=0.0), "prolate", **solve_kwargs), 0.0
    for c0 in sorted(c0_values):
        steps = np.linspace(at, c0, max(1, math.ceil(abs(c0 - at) / 0.5)) + 1)[1:]
        if c0 != at:
            shape = list(follow(shape, Model("sc", v=v, c0=at), "c0", list(steps),
                                on_failure="raise", solve_kwargs=solve_kwargs))[-1]
        prolate_at[c0], at = shape, c0
    shapes = {}
    for c0 in c0_values:
        model = Model("sc", v=v, c0=c0)
        prolate = prolate_at[c0]
        shapes[(c0, "prolate")] = prolate
        roots = []
        excess = pear.c0_bar - c0
        for k in np.flatnonzero(excess[:-1] * excess[1:] <= 0.0):
            near = int(k if abs(excess[k]) <= abs(excess[k + 1]) else k + 1)
            start = pear.shapes[near]
            try:
                shape = solve(model, start.state.warm, branch="pear",
                              junction=start.state.junction, **solve_kwargs)
            except ConvergenceError:
                continue
            gap = abs(pear.m[k + 1] - pear.m[k])
            if not min(pear.m[k], pear.m[k + 1]) - gap <= shape.m <= \
                    max(pear.m[k], pear.m[k + 1]) + gap:
                continue
            shapes[(c0, len(roots))] = shape
            roots.append({"kind": "budded" if g2[near] > 0 else "pear",
                          "energy_over_8pi": shape.energy / EIGHT_PI, "m": shape.m,
                          "neck_radius": shape.neck_radius})
        out["sections"][c0] = {"prolate": prolate.energy / EIGHT_PI, "roots": roots}
    section_verdicts(out, shapes)
    return out


def _crossings(v, f):
    """(v, t, k) for every sign change of ``f`` between neighbours k and k + 1 of ``v``,
    t the linear fraction between them."""
    out = []
    for k in range(len(v) - 1):
        a, b = f[k], f[k + 1]
        if np.isfinite(a) and np.isfinite(b) and a * b < 0.0:
            t = a / (a - b)
            out.append((v[k] + t * (v[k + 1] - v[k]), t, k))
    return out


def _lowest(roots, kind):
    energies = [r["energy_over_8pi"] for r in roots if r["kind"] == kind]
    return min(energies) if energies else math.nan


def _lowest_verdict(roots, kind):
    """The stored verdict of the lowest root of ``kind`` (None without one)."""
    found = [r for r in roots if r["kind"] == kind and "nonaxisymmetric_lowest" in r]
    if not found:
        return None
    return _verdict(min(found, key=lambda r: r["energy_over_8pi"])["nonaxisymmetric_lowest"])


def _between(a, b, t):
    """The verdict a fraction t of the way from row verdict a to b (per m, linear)."""
    if a is None or b is None:
        return None
    return _verdict([[m, (1 - t) * x + t * b.of(m)] for m, x in a.lowest])


def _section(c0: float, points: list[dict]) -> dict:
    v = np.array([p["v"] for p in points])
    s = [p["sections"][c0] for p in points]
    prolate = np.array([x["prolate"] for x in s])
    branches = {"prolate": prolate, "pear": np.array([_lowest(x["roots"], "pear") for x in s]),
                "budded": np.array([_lowest(x["roots"], "budded") for x in s])}

    verdicts = {"prolate": [_verdict(x["prolate_verdict"]["nonaxisymmetric_lowest"])
                            if "prolate_verdict" in x else None for x in s],
                "pear": [_lowest_verdict(x["roots"], "pear") for x in s],
                "budded": [_lowest_verdict(x["roots"], "budded") for x in s]}

    def at(y, t, k):
        return float(y[k] + t * (y[k + 1] - y[k]))

    def verdict_at(kind, t, k):
        return _between(verdicts[kind][k], verdicts[kind][k + 1], t)

    transitions, branch_points = [], []
    for x, t, k in _crossings(v, branches["budded"] - prolate):
        high = "prolate" if branches["budded"][k + 1] > prolate[k + 1] else "budded"
        low = "budded" if high == "prolate" else "prolate"
        transitions.append({"name": "D^pear", "v": float(x), "from": high,
                            "to": low, "order": 1,
                            "energy_over_8pi": at(prolate, t, k),
                            **transition_fields(verdict_at(high, t, k), verdict_at(low, t, k))})
    limit = sc_limit_state(c0)
    if limit is not None and v.min() <= limit[0] <= v.max():
        v_l, _, energy = limit
        transitions.append({"name": "L^pear", "v": v_l, "from": "budded",
                            "to": "vesiculated", "order": 2, "energy_over_8pi": energy,
                            **transition_fields(None, None)})
    for x, t, k in _crossings(v, np.array([p["c0_bar_C"] for p in points]) - c0):
        branch_points.append({"name": "M^pro", "kind": "bifurcation", "branch": "prolate",
                              "v": float(x), "energy_over_8pi": at(prolate, t, k),
                              **verdict_fields(verdict_at("prolate", t, k))})
    fold = np.array([p["fold_energy"] for p in points])
    for x, t, k in _crossings(v, np.array([p["c0_bar_min"] for p in points]) - c0):
        near = [verdict_at(kind, t, k) for kind in ("budded", "pear")]
        branch_points.append({"name": "M^pear", "kind": "fold", "branch": "budded",
                              "v": float(x), "energy_over_8pi": at(fold, t, k),
                              **verdict_fields(next((w for w in near if w), None))})
    lines = {name: [[float(a), float(b)] for a, b in zip(v, y, strict=True) if np.isfinite(b)]
             for name, y in branches.items()}
    onsets = [o for kind, rows in verdicts.items() for o in onset_rows(v, rows, kind)]
    return {"model": "sc", "c0": c0, "branches": lines,
            "nonaxisymmetric_onsets": sorted(onsets, key=lambda r: -r["v"]),
            "transitions": sorted(transitions, key=lambda r: -r["v"]),
            "branch_points": sorted(branch_points, key=lambda r: -r["v"]),
            "rows": [{"v": p["v"], "c0_bar_C": p["c0_bar_C"], "c0_bar_min": p["c0_bar_min"],
                      **p["sections"][c0]} for p in points]}


def fixed_c0_sections(c0_values, volumes, *, workers: int | None = None,
                      progress=None, db=None, **solve_kwargs) -> dict[float, dict]:
    """The SC section at every c0 of ``c0_values`` over ``volumes`` (the ΔA branch of
    each v is computed once for all of them; the volumes run in parallel on ``workers``
    processes, :func:`vesfem.sweeps.pool.run_tasks`).  Per c0: ``branches`` ({prolate,
    pear, budded}: lists of [v, E/8π], the lowest of each kind), ``transitions``
    (D^pear, L^pear: {name, v, from, to, order, energy_over_8pi}), ``branch_points``
    (M^pro, M^pear: {name, kind, branch, v, energy_over_8pi}), in decreasing v, and
    ``rows``, the numbers per v.  The ΔA branches come from the results database ``db``
    when it holds them, and are saved to it when computed."""
    from vesfem.sweeps.pool import run_tasks

    c0_values = [float(c) for c in c0_values]
    volumes = sorted(float(v) for v in volumes)
    points = run_tasks(_task, [(v, c0_values, solve_kwargs, db) for v in volumes],
                       workers=workers, on_message=progress,
                       preload=("vesfem.phases.budding.section",))
    return {c0: _section(c0, points) for c0 in c0_values}


def _task(v: float, c0_values, solve_kwargs: dict, db) -> dict:
    from vesfem.sweeps.pool import emit

    out = section_point(v, c0_values, solve_kwargs, db)
    emit(v)
    return out
