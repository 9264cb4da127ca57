"""First-order transitions at fixed V located on solved shapes (section 3.4, (3.23)).

:func:`~vesfem.phases.fixed_volume.sequence.lowest_sequence` finds where two candidate phases
swap by interpolating their samples in Δ.  Here that crossing is solved: Brent's
method on the energy difference E_a − E_b, each evaluation a solve of every Euler
phase involved, warm-started from its nearest sample.

* A phase followed in Δ at fixed (A, V) (E, E+ns) is solved at fixed (A(Δ), V).
* A necked family followed in its neck radius at fixed V (N, S+d₂; the ``neck_V``
  ensemble) is solved at fixed V and neck radius a.  Δ is then a result, so the
  root is sought in ln a, between the two family samples that bracket the crossing,
  and the other phase is solved at that Δ(a).
* A multiplet (S+ns) is analytic (3.25)–(3.34).

The two solved states at the root join their phases' samples (:func:`insert_crossing`).
The interpolated curves then pass through them, so the sequence puts the transition
there, and the results database keeps them.  C0 = 1 units.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.optimize import brentq

from vesfem.core.budget import BudgetExceeded
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import SC_C0_UNITS
from vesfem.core.units import area_of
from vesfem.phases.fixed_volume.candidates import PhasePoint, from_shape, multiplet_points
from vesfem.solver.collocation import solve
from vesfem.solver.necks import prepared

#: Δ and ln a of a solved crossing are located to these.
DELTA_XTOL, LOG_NECK_XTOL = 1e-10, 1e-10
#: The collocation tolerance of the crossing solves (that of the necked families).
SOLVE_TOL = 1e-6
#: A transition whose two phases both have samples this close to its Δ is solved.
SOLVED_TOL = 1e-7


def multiplet_spheres(label: str) -> int | None:
    """n of a multiplet's label "S+ns", None for any other phase."""
    if label == "S+s":
        return 1
    if label.startswith("S+") and label.endswith("s") and label[2:-1].isdigit():
        return int(label[2:-1])
    return None


def _is_necked_family(points: list[PhasePoint]) -> bool:
    shapes = [q.shape for q in points if q.shape is not None]
    return bool(shapes) and all(s.state.ensemble.kind == "neck_V" for s in shapes)


def _solved_samples(points: list[PhasePoint]) -> list[PhasePoint]:
    """The samples that carry their solved shape (a warm start): all but an analytic end
    point (a kissing limit, an onset), none when loaded from the results database."""
    return [q for q in points if q.shape is not None]


def _at_delta(label: str, volume: float, points: list[PhasePoint], delta: float) -> PhasePoint:
    """The phase at Δ: analytic for a multiplet, else solved at fixed (A(Δ), V) from the
    sample nearest in Δ."""
    n = multiplet_spheres(label)
    if n is not None:
        return multiplet_points(volume, [delta], n)[0]
    near = min(points, key=lambda q: abs(q.excess_area - delta))
    shape = near.shape
    ensemble = replace(shape.state.ensemble, kind="AV", area=area_of(volume, delta),
                       volume=volume, neck_radius=None)
    solved = solve(SC_C0_UNITS, shape.state.warm, branch=shape.branch,
                   junction=shape.state.junction, ensemble=ensemble, tol=SOLVE_TOL,
                   max_nodes=max(5000, 4 * shape.nodes))
    return from_shape(label, volume, solved)


def _at_neck(label: str, volume: float, points: list[PhasePoint], log_a: float) -> PhasePoint:
    """A necked family member at fixed V and neck radius e^log_a, from the sample
    nearest in ln a, re-meshed for the neck as :func:`~vesfem.solver.necks.follow_necks`
    does."""
    near = min(points, key=lambda q: abs(np.log(q.neck_radius) - log_a))
    shape = near.shape
    ensemble = replace(shape.state.ensemble, neck_radius=float(np.exp(log_a)))
    solved = solve(SC_C0_UNITS, prepared(shape.state.warm), branch=shape.branch,
                   junction=shape.state.junction, ensemble=ensemble, tol=SOLVE_TOL,
                   max_nodes=max(20000, 4 * shape.nodes))
    return from_shape(label, volume, solved)


def solved_crossing(volume: float, candidates: dict[str, list[PhasePoint]], before: str,
                    after: str, delta: float, neck: float | None = None
                    ) -> tuple[PhasePoint, PhasePoint] | None:
    """The states of ``before`` and ``after`` at their solved energy crossing next to Δ
    = ``delta`` (the interpolated transition, with the interpolated ``neck`` radius of
    its necked phase), or None where it cannot be solved: a phase without warm starts
    (loaded from the results database), two necked families, no sign change of E_a − E_b
    between the samples that bracket it, or a solve that fails.

    The root is bracketed from a narrow interval about the interpolated crossing,
    widened fourfold until E_a − E_b changes sign, up to the bracketing samples.
    """
    labels = (before, after)
    points = [_solved_samples(candidates[label]) for label in labels]
    euler = [i for i in (0, 1) if multiplet_spheres(labels[i]) is None]
    if not euler or any(len(points[i]) < 2 for i in euler):
        return None
    necked = [i for i in euler if _is_necked_family(points[i])]
    if len(necked) > 1:
        return None
    solved: dict[float, tuple[PhasePoint, PhasePoint]] = {}

    def solved_states(i: int) -> list[PhasePoint]:
        return [pair[i] for pair in solved.values() if pair[i].shape is not None]

    if necked:
        k = necked[0]
        family = [q for q in points[k] if q.neck_radius]
        pairs = [(q0, q1) for q0, q1 in zip(family, family[1:], strict=False)
                 if min(q0.excess_area, q1.excess_area) <= delta
                 <= max(q0.excess_area, q1.excess_area)]
        if not pairs or not neck:
            return None
        q0, q1 = min(pairs, key=lambda pair: abs(np.log(pair[0].neck_radius / neck)))

        def solve_at(log_a: float) -> None:
            # warm starts: the family's samples and the states solved so far
            member = _at_neck(labels[k], volume, points[k] + solved_states(k), log_a)
            other = _at_delta(labels[1 - k], volume, points[1 - k] + solved_states(1 - k),
                              member.excess_area)
            solved[log_a] = (member, other) if k == 0 else (other, member)

        centre, bounds = np.log(neck), sorted(np.log([q0.neck_radius, q1.neck_radius]))
        xtol = LOG_NECK_XTOL
    else:
        samples = sorted({q.excess_area for i in euler for q in points[i]})
        below = [d for d in samples if d < delta]
        above = [d for d in samples if d > delta]
        if not below or not above:
            return None

        def solve_at(d: float) -> None:
            solved[d] = tuple(_at_delta(labels[i], volume, points[i] + solved_states(i), d)
                              for i in (0, 1))

        centre, bounds, xtol = delta, (below[-1], above[0]), DELTA_XTOL

    def difference(x: float) -> float:   # E_a − E_b, each x solved once
        if x not in solved:
            solve_at(x)
        return solved[x][0].energy - solved[x][1].energy

    try:
        bracket = sign_change_bracket(difference, centre, bounds)
        if bracket is None:
            return None
        root = brentq(difference, *bracket, xtol=xtol)
    except BudgetExceeded:
        raise
    except ConvergenceError:
        return None
    return solved[root] if root in solved else solved[min(solved, key=lambda x: abs(x - root))]


def sign_change_bracket(f, centre: float, bounds,
                        first: float = 1e-3) -> tuple[float, float] | None:
    """An interval about ``centre`` inside ``bounds`` where ``f`` changes sign, widened
    fourfold from ``first`` of the bounds' width; None where there is none."""
    lo_bound, hi_bound = bounds
    width = first * (hi_bound - lo_bound)
    while True:
        lo, hi = max(lo_bound, centre - width), min(hi_bound, centre + width)
        if np.sign(f(lo)) != np.sign(f(hi)):
            return lo, hi
        if lo == lo_bound and hi == hi_bound:
            return None
        width *= 4.0


def without_warm_starts(candidates: dict[str, list[PhasePoint]], before: str,
                        after: str) -> list[str]:
    """The Euler phases of a transition whose samples carry no solved shapes (loaded
    from the results database), so that :func:`solved_crossing` cannot start from them."""
    return [label for label in (before, after) if multiplet_spheres(label) is None
            and len(_solved_samples(candidates[label])) < 2]


def insert_crossing(points: list[PhasePoint], state: PhasePoint) -> list[PhasePoint]:
    """``points`` (in branch order) with ``state`` placed between the neighbours it lies
    between: in ln a on a necked family, in Δ otherwise."""
    if state.neck_radius and all(q.neck_radius is not None for q in points):
        def key(q):   # necks shrink along a necked family, to 0 at its kissing limit
            return np.inf if q.neck_radius == 0.0 else -np.log(q.neck_radius)
    else:
        def key(q):
            return q.excess_area
    for i, (q0, q1) in enumerate(zip(points, points[1:], strict=False)):
        if min(key(q0), key(q1)) <= key(state) <= max(key(q0), key(q1)):
            return points[:i + 1] + [state] + points[i + 1:]
    return points + [state] if key(state) > key(points[-1]) else [state] + points


def is_solved(candidates: dict[str, list[PhasePoint]], before: str, after: str,
              delta: float) -> bool:
    """Whether both phases have a sample at Δ = ``delta`` (a crossing inserted by
    :func:`insert_crossing`, or analytic for a multiplet)."""
    def sampled(label):
        return (multiplet_spheres(label) is not None
                or any(abs(q.excess_area - delta) < SOLVED_TOL for q in candidates[label]))
    return sampled(before) and sampled(after)
