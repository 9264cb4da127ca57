"""The tricritical points of ADE budding: where C^pear meets D^pear (4.25), (4.42).

At the bifurcation C of the pear branch from the up/down-symmetric branch of the ΔA
model, G_a''(m_C) < 0 (Sec. 4.2.1, property (ii)); at the α with α = −G_a''(v, m_C) the
mapping (4.13) of the pear branch turns non-monotonic and the budding turns from
continuous to discontinuous: v is then the tricritical point v_T(α), at
m0_T = m_C + (2c̄0_C − 2c0)/α_T.  C is reached by branch switching
(:func:`bifurcation`): the FEM second variation locates the loss of stability of the
symmetric branch, and pears seeded just past it sample the pear branch next to C.

Heating a vesicle moves it along m0 = m̂0/v (4.48); the trajectories through T and E
(4.49) sort the budding scenarios (:func:`scenario`, Figs. 4.6–4.7), and α2 is where
they swap (:func:`alpha_2`).
"""
from __future__ import annotations

import numpy as np

from vesfem.core.errors import ConvergenceError
from vesfem.phases.budding.point import EnergyBranch, curvature_at, end_of, lower_part

__all__ = ["bifurcation", "bifurcation_or_end", "lower_end", "tricritical_line",
           "tricritical_point", "trajectory_m0", "special_trajectories", "alpha_2",
           "scenario", "ON_THE_SYMMETRIC_BRANCH"]

#: The asymmetry (vesfem.fem.stability.centroid_offset) of a shape on the symmetric branch.
ON_THE_SYMMETRIC_BRANCH = 1e-6


def lower_end(v: float, ds: float = 0.1, **solve_kwargs) -> dict:
    """:func:`end_of` the lower part of the pear branch at ``v`` (its path down to the
    end only)."""
    return end_of(EnergyBranch.of(v, "pear", lower_part(v, ds, solve_kwargs)))


def bifurcation(v: float, c0_values=None, offsets=(0.005, 0.01, 0.015, 0.02),
                **solve_kwargs) -> dict:
    """The bifurcation C at ``v`` by branch switching, whatever the pear branch of the
    vesiculation limit does.  The loss of stability of the symmetric branch to an
    antisymmetric mode (FEM second variation, :func:`vesfem.fem.stability.pear_instability`
    on the c0 grid ``c0_values``, default 0 … 8, 12 or 16 in steps of 0.5, the first
    that brackets it) gives c̄0_C and m_C.  SC pears seeded just below it, at
    c0 = c̄0_C (1 − δ) for δ in ``offsets``, are ΔA pears at their own m with c̄0 = c0
    (4.3), so they sample c̄0(m) on the pear branch next to C: G_a''(m_C) is 2 dc̄0/dm
    of a quadratic through them, evaluated at m_C.  Keys as
    :func:`vesfem.phases.budding.point.end_of`, plus ``c0_bar_C_branch``, that quadratic's c̄0
    at m_C (equal to c̄0_C when the pears found are the ones that bifurcate at C), and
    ``verdict_C``, the m ≥ 1 verdict of the symmetric shape at C
    (:func:`vesfem.fem.onsets.verdict_fields`)."""
    from vesfem.fem.stability import centroid_offset, pear_instability, pear_seed

    onset = None
    for top in ((8.0, 12.0, 16.0) if c0_values is None else (None,)):
        grid = np.arange(0.0, top + 0.01, 0.5) if top is not None else c0_values
        try:
            onset = pear_instability(v, grid)
            break
        except ValueError:   # no sign change on this grid: a longer one
            continue
    if onset is None:
        raise ConvergenceError(f"the symmetric branch at v = {v:g} stays stable against "
                               "antisymmetric modes on the c0 grid")
    m_c, cbar_c = float(onset.shape.m), float(onset.value)
    pears = []
    for delta in offsets:
        try:
            seed = pear_seed(v, cbar_c * (1.0 - delta), **solve_kwargs)
        except (ConvergenceError, ValueError):   # ValueError: no seed guess at this v
            continue
        if abs(centroid_offset(seed)) > ON_THE_SYMMETRIC_BRANCH:
            pears.append(seed)
    if len(pears) < 3:
        raise ConvergenceError(f"fewer than 3 pears seeded just below c0 = {cbar_c:.6g} at "
                               f"v = {v:g} converged to asymmetric shapes")
    g2, cbar_fit = curvature_at([p.m for p in pears], [p.c0_bar for p in pears], m_c)
    from vesfem.fem.onsets import verdict, verdict_fields

    out = {"v": v, "kind": "bifurcation", "m_C": m_c, "c0_bar_C": cbar_c, "g2_C": g2,
           "alpha_T": None, "m0_T": None, "c0_bar_C_branch": cbar_fit,
           "verdict_C": verdict_fields(verdict(onset.shape))}    # m ≥ 1 of the shape at C
    if g2 < 0:
        out["alpha_T"] = -g2
        out["m0_T"] = m_c + 2.0 * cbar_c / -g2
    return out


def tricritical_line(volumes, *, workers: int | None = None, db=None,
                     **solve_kwargs) -> list[dict]:
    """:func:`bifurcation_or_end` at every v: α_T(v), the α at which v is the tricritical
    point (4.25), and m0_T (Fig. 4.4, c0 = 0).  The volumes run in parallel on
    ``workers`` processes (default one per core; :func:`vesfem.sweeps.pool.run_tasks`);
    each point read from, or saved to, the results database ``db``."""
    from vesfem.sweeps.pool import run_tasks

    return run_tasks(_line_point, [(float(v), solve_kwargs, db) for v in volumes],
                     workers=workers, preload=("vesfem.phases.budding.tricritical",))


def _line_point(v: float, solve_kwargs: dict, db=None) -> dict:
    """One point of :func:`tricritical_line` (a pool task)."""
    return bifurcation_or_end(v, db=db, **solve_kwargs)


def bifurcation_or_end(v: float, pear: EnergyBranch | None = None, db=None,
                       **solve_kwargs) -> dict:
    """:func:`bifurcation` at ``v``, or where no seed converges the lower end of the pear
    branch (``pear``, else :func:`lower_end`) when that end is the bifurcation;
    ConvergenceError when it is a fold.  Read from, or saved to, the results database
    ``db`` (kind ``bifurcation``, keyed by v and the solve options), computed once."""
    from vesfem.io.diagram_store import stored_document

    def compute() -> dict:
        try:
            return bifurcation(v, **solve_kwargs)
        except ConvergenceError:
            end = lower_end(v, **solve_kwargs) if pear is None else end_of(pear)
            if end["kind"] != "bifurcation":
                raise
            return end
    params = {"v": float(v), "settings": {k: solve_kwargs[k] for k in sorted(solve_kwargs)}}
    return stored_document(db, "bifurcation", params, compute,
                           "python -c 'from vesfem.phases.budding.tricritical import "
                           f"bifurcation_or_end; print(bifurcation_or_end({float(v)!r}))'")


def tricritical_point(alpha: float, line: list[dict]) -> tuple[float, float] | None:
    """(v_T, m0_T) at ``alpha``, interpolated linearly in v along a
    :func:`tricritical_line` (its bifurcation ends); None outside its range of α_T."""
    ends = [r for r in line if r["alpha_T"] is not None]
    for a, b in zip(ends, ends[1:], strict=False):
        fa, fb = a["alpha_T"] - alpha, b["alpha_T"] - alpha
        if fa * fb <= 0 and fa != fb:
            t = fa / (fa - fb)
            m0 = (a["m_C"] + t * (b["m_C"] - a["m_C"])
                  + 2.0 * (a["c0_bar_C"] + t * (b["c0_bar_C"] - a["c0_bar_C"])) / alpha)
            return a["v"] + t * (b["v"] - a["v"]), m0
    return None


def trajectory_m0(m0_hat: float, v):
    """m0 on the temperature trajectory of ``m0_hat`` = m0(v = 1): m̂0/v (4.45)–(4.48)."""
    return m0_hat / np.asarray(v, float)


def special_trajectories(alpha: float, line: list[dict]) -> dict:
    """m̂0 of the trajectories through T and E at ``alpha`` (4.49): ``T`` = m0_T v_T
    (None where T is outside the computed line) and ``E`` = 4π + 4/α."""
    point = tricritical_point(alpha, line)
    return {"T": None if point is None else point[0] * point[1],
            "E": 4.0 * np.pi + 4.0 / alpha}


def alpha_2(line: list[dict]) -> float | None:
    """α2, where m̂0_T(α) = m̂0_E(α) (Sec. 4.4.1, Fig. 4.7): interpolated linearly in α
    between the computed tricritical points; None when they do not cross."""
    rows = sorted((r for r in line if r["alpha_T"] is not None), key=lambda r: r["alpha_T"])
    gaps = [(r["alpha_T"], r["m0_T"] * r["v"] - 4.0 * np.pi - 4.0 / r["alpha_T"])
            for r in rows]
    for (a0, g0), (a1, g1) in zip(gaps, gaps[1:], strict=False):
        if g0 * g1 <= 0 and g0 != g1:
            return a0 + (a1 - a0) * g0 / (g0 - g1)
    return None


def scenario(m0_hat: float, alpha: float, line: list[dict]) -> str:
    """The budding on heating from the sphere with m̂0 at ``alpha`` (Sec. 4.4.1, regimes
    (A) m̂0_T < m̂0_E and (B) m̂0_T > m̂0_E, Figs. 4.6–4.7)."""
    special = special_trajectories(alpha, line)
    t, e = special["T"], special["E"]
    if t is None:
        if m0_hat > e:
            return "discontinuous budding with vesiculation"
        raise ValueError(f"the tricritical point of alpha = {alpha:g} is outside the "
                         "computed tricritical line")
    if t < e:
        if m0_hat > e:
            return "discontinuous budding with vesiculation"
        return ("discontinuous budding without vesiculation" if m0_hat > t
                else "continuous budding without vesiculation")
    if m0_hat > t:
        return "discontinuous budding with vesiculation"
    return ("continuous budding with vesiculation" if m0_hat > e
            else "continuous budding without vesiculation")
