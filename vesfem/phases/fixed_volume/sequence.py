"""Phase selection among computed branches: lowest energy and energy crossings (3.23).

:func:`lowest_sequence` turns the candidate phases of :mod:`vesfem.phases.fixed_volume.candidates`
at one volume into the lowest-energy curve E(Δ) and its transitions
(Figs. 3.7–3.9); :func:`fixed_volume_sequence` computes the candidates of one
volume (Sec. 3.4), stored with :mod:`vesfem.phases.fixed_volume.store`.  C0 = 1 units
(``docs/CONVENTIONS.md``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import pairwise

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

from vesfem.core.budget import BudgetExceeded
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.units import radius_of_volume
from vesfem.phases.fixed_volume import candidates as landscape
from vesfem.phases.fixed_volume import necked as necked_phase
from vesfem.phases.fixed_volume import verdicts
from vesfem.phases.fixed_volume.candidates import PhasePoint
from vesfem.phases.fixed_volume.crossings import (
    SOLVED_TOL,
    insert_crossing,
    is_solved,
    multiplet_spheres,
    solved_crossing,
    without_warm_starts,
)
from vesfem.phases.fixed_volume.store import load_candidates, save_candidates
from vesfem.phases.verdicts import transition_fields
from vesfem.solver.collocation import solve
from vesfem.theory.boundaries import necking_boundary
from vesfem.theory.multiplets import (
    max_multiplet_excess_area,
    multiplet,
    multiplet_energies,
    multiplet_special_points,
)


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
            energies.append(solve(m, near.state.warm, branch=near.branch,
                                  junction=near.state.junction).energy)
        return energies[0] - energies[1]

    return float(brentq(delta, lo, hi, xtol=xtol))


# --- the fixed-volume sequence of chapter 3 (section 3.4) ----------------------

@dataclass(frozen=True)
class Transition:
    """A phase boundary crossed as Δ increases at fixed V (C0 = 1 units).

    ``order`` is 1 when σ (the slope −∂E/∂A, (3.22)) jumps by more than
    ``SIGMA_JUMP`` across it, else 2 (Fig. 3.7: open and solid circles).
    The neck radii (C0 = 1 units) are those of the phases on either side,
    None for phases without a neck.  ``located`` says how Δ was found: "solved" (the
    energy crossing of solved shapes, :mod:`vesfem.phases.fixed_volume.crossings`), "analytic" (of
    two multiplets), "interpolated" (of the interpolated samples) or "end point" (where
    a phase starts or ends: a kissing point, the sphere, equal spheres).
    """

    delta: float
    before: str
    after: str
    order: int
    energy: float
    sigma_before: float
    sigma_after: float
    neck_before: float | None = None
    neck_after: float | None = None
    located: str = "interpolated"
    verdict: dict | None = None     # m ≥ 1 of both sides (vesfem.phases.verdicts)

    def summary(self) -> dict:
        return {"delta": self.delta, "from": self.before, "to": self.after,
                "order": self.order, "energy": self.energy,
                "sigma_from": self.sigma_before, "sigma_to": self.sigma_after,
                "neck_radius_from": self.neck_before, "neck_radius_to": self.neck_after,
                "located": self.located, **(self.verdict or transition_fields(None, None))}


SIGMA_JUMP = 0.02


class _Piece:
    """One Δ-monotone run of a candidate's samples, interpolated (PCHIP) in Δ.

    With a ``reference`` energy curve (the analytic multiplet a necked family
    closes onto) the small difference E − E_ref is interpolated instead of E,
    so its sign, which decides the phase, survives the interpolation.
    """

    def __init__(self, points: list[PhasePoint], reference=None):
        points = sorted(points, key=lambda q: q.excess_area)
        self.points, self.phase = points, points[0].phase
        self.reference = reference if reference is not None else np.zeros_like
        d = self._d = np.array([q.excess_area for q in points])
        self.lo, self.hi = d[0], d[-1]
        fields = np.array([[q.energy, q.sigma, q.pressure] for q in points])
        fields[:, 0] -= self.reference(d)
        self._f = PchipInterpolator(d, fields, axis=0) if d.size > 1 else None
        necks = [q.neck_radius for q in points]
        self._necks = None if None in necks else np.array(necks)

    def covers(self, d):
        """Whether Δ = ``d`` (a number or an array) lies in the piece's range."""
        return (self._f is not None) & (self.lo - 1e-12 <= d) & (d <= self.hi + 1e-12)

    def __call__(self, d) -> np.ndarray:
        """Energy, σ, p and neck radius (nan without a neck) at Δ = ``d``."""
        d = np.clip(d, self.lo, self.hi)
        energy, sigma, p = np.moveaxis(self._f(d), -1, 0)
        if self._necks is None:
            neck = np.full_like(d, np.nan)
        else:
            neck = np.interp(d, self._d, self._necks)
        return np.array([energy + self.reference(d), sigma, p, neck])


def _pieces(points: list[PhasePoint], reference=None) -> list[_Piece]:
    """Split a branch (ordered along itself) where Δ turns back (folds)."""
    out, run = [], points[:1]
    for prev, q in pairwise(points):
        if len(run) > 1 and np.sign(q.excess_area - prev.excess_area) != np.sign(
                run[-1].excess_area - run[-2].excess_area):
            out.append(run)
            run = [prev]
        run.append(q)
    out.append(run)
    return [_Piece(r, reference) for r in out if len(r) > 1]


def lowest_sequence(candidates: dict[str, list[PhasePoint]], delta_max: float,
                    references: dict | None = None, grid: int = 4001
                    ) -> tuple[list[PhasePoint], list[Transition]]:
    """The lowest-energy phase at each Δ (3.23) and the transitions between them.

    ``candidates`` maps a phase label to its samples in branch order and
    ``references`` a label to the energy curve its difference is interpolated
    against (:class:`_Piece`).  Each branch is interpolated in Δ on its
    fold-free pieces; the lowest piece is
    found on a fine grid, and a change of phase between two grid nodes is
    located by Brent's method on the energy difference, or at the end of the
    phase that stops existing.  Returns the computed samples of each phase
    inside its interval (the "points") and the transitions.
    """
    references = references or {}
    pieces = [piece for label, pts in candidates.items()
              for piece in _pieces(pts, references.get(label))]
    sphere = candidates.get("S", [])
    xs = np.linspace(0.0, delta_max, grid)
    energies = np.array([np.where(pc.covers(xs), pc(xs)[0], np.inf) for pc in pieces])
    best = np.argmin(energies, axis=0)
    winner = [pieces[k] if np.isfinite(energies[k, i]) else None for i, k in enumerate(best)]
    transitions, intervals = [], []
    start = 0.0
    first = next((w for w in winner if w is not None), None)
    if sphere and first is not None:
        transitions.append(_join(sphere[0], first, 0.0))
    for i in range(1, grid):
        a, b = winner[i - 1], winner[i]
        if a is None or b is None or a.phase == b.phase:
            continue
        d = _locate(a, b, xs[i - 1], xs[i])
        ea, eb = a(d), b(d)
        order = 1 if abs(ea[1] - eb[1]) > SIGMA_JUMP else 2
        transitions.append(Transition(float(d), a.phase, b.phase, order, float(ea[0]),
                                      float(ea[1]), float(eb[1]), _neck(ea), _neck(eb)))
        intervals.append((a, start, d))
        start = d
    if winner[-1] is not None:
        intervals.append((winner[-1], start, delta_max))
    points = list(sphere[:1])
    for piece, lo, hi in intervals:
        points += [q for q in piece.points if lo <= q.excess_area <= hi]
    return points, transitions


def _neck(values) -> float | None:
    return None if np.isnan(values[3]) else float(values[3])


def _join(sphere: PhasePoint, first: _Piece, delta: float) -> Transition:
    """S → the first phase at Δ = 0: second order when σ joins the l = 2 line."""
    sigma = _sigma_at_zero(first)
    order = 1 if abs(sigma - sphere.sigma) > SIGMA_JUMP else 2
    return Transition(delta, "S", first.phase, order, sphere.energy, sphere.sigma, float(sigma))


def _sigma_at_zero(piece: _Piece) -> float:
    """σ(Δ → 0) of a branch, extrapolated as a + b Δ^½ + c Δ from its first samples
    (the quasi-spherical expansion, (3.40))."""
    d = np.array([q.excess_area for q in piece.points[:4]])
    s = np.array([q.sigma for q in piece.points[:4]])
    coef = np.linalg.lstsq(np.stack([np.ones_like(d), np.sqrt(d), d], axis=1), s, rcond=None)[0]
    return float(coef[0])


def _locate(a: _Piece, b: _Piece, lo: float, hi: float) -> float:
    """Where the phase changes from ``a`` to ``b`` between grid nodes lo < hi."""
    if a.covers(lo) and a.covers(hi) and b.covers(lo) and b.covers(hi):
        def diff(x):
            return a(x)[0] - b(x)[0]

        if diff(lo) * diff(hi) <= 0:
            return float(brentq(diff, lo, hi, xtol=1e-12))
    if not a.covers(hi):
        return float(a.hi)  # a stops existing (a neck closes, a sphere boundary)
    return float(b.lo)      # b starts to exist


def kissing_limit(phase: str, multiplet) -> PhasePoint:
    """The a → 0 end of a necked family: the multiplet at its kissing point (C.14)–(C.18)."""
    return PhasePoint(phase, multiplet.volume, multiplet.excess_area, multiplet.energy,
                      multiplet.sigma, multiplet.p,
                      (multiplet.R1,) + (multiplet.R2,) * multiplet.n, 0.0)


def fixed_volume_candidates(volume: float, delta_max: float, *, step: float = 0.005,
                            necks=None, progress=None, known: dict | None = None,
                            failures: dict | None = None, workers: int | None = 1
                            ) -> dict[str, list[PhasePoint]]:
    """All candidate phases at volume V up to Δ = ``delta_max`` (section 3.4).

    S, E, N (:mod:`vesfem.phases.fixed_volume.necked`), S+ns for n up to :func:`multiplet_count`,
    E+ns and S+d_n for n ≤ ``MAX_DUMBBELL_PARTS`` (:mod:`vesfem.phases.fixed_volume.candidates`)
    wherever their σ = p point lies within 0.1 of the range; the necked families N
    and S+d_n end at their kissing limits, the S+s point on σ = 1/2 and the S+ns
    points on σ = p.  E+ns is left out where it starts ``ELLIPSE_MARGIN`` above the
    lowest multiplet (it is followed no further than that, like E).  The Euler
    candidates are independent and run on ``workers`` processes
    (:func:`vesfem.sweeps.pool.run_tasks`; 1: here, one after the other; None: one per
    core), with the same results.
    ``progress(label, points)`` is called here as each candidate is done; candidates
    already in ``known`` (stored ones, :func:`vesfem.phases.fixed_volume.store.load_candidates`) are
    taken from there instead of recomputed.  A candidate that does not converge raises
    ConvergenceError, or, given a ``failures`` dict, is left out and its message
    recorded there.
    """
    from vesfem.sweeps.pool import run_tasks

    necks = np.geomspace(0.3, 1e-3, 15) if necks is None else necks
    grid = _grid(delta_max, step)
    known = known or {}
    out: dict[str, list[PhasePoint]] = {}

    def finished(label, points):
        if isinstance(points, str):         # the message of a ConvergenceError
            if failures is None:
                raise ConvergenceError(points)
            failures[label] = points
            return
        out[label] = points
        if progress is not None:
            progress(label, points)

    finished("S", known.get("S") or [landscape.sphere_point(volume)])
    n_max = multiplet_count(volume, delta_max)
    for n in range(1, n_max + 1):
        label = landscape.phase_label(n)
        finished(label, known.get(label) or landscape.multiplet_points(volume, grid, n))
    euler = ["E", "N"]
    for n in range(1, n_max):
        onset = max_multiplet_excess_area(n)   # E+ns grows out of n + 1 equal spheres
        # like E, E+ns is left where it lies ELLIPSE_MARGIN above the lowest multiplet
        if onset < delta_max and (multiplet(volume, onset, n).energy
                                  < _floor(volume, n_max, onset) + ELLIPSE_MARGIN):
            euler.append(landscape.phase_label(n, "E"))
    for n in range(2, min(n_max, MAX_DUMBBELL_PARTS) + 1):   # S+d_n closes onto S+ns
        eqp = multiplet_special_points(volume, n)["sigma_eq_p"]
        if eqp and eqp[0].excess_area < delta_max + 0.1:
            euler.append(f"S+d{n}")
    for label in euler:
        if label in known:
            finished(label, known[label])
    todo = [label for label in euler if label not in known]
    run_tasks(euler_candidate, [(label, volume, delta_max, step, necks) for label in todo],
              workers=workers, preload=("vesfem.phases.fixed_volume.sequence",),
              on_result=lambda i, points: finished(todo[i], points))
    order = ["S"] + [landscape.phase_label(n) for n in range(1, n_max + 1)] + euler
    return {label: out[label] for label in order if label in out}


def _grid(delta_max: float, step: float) -> np.ndarray:
    grid = step * np.arange(1, int(round(delta_max / step)) + 1)
    return grid[grid <= delta_max + 1e-12]


def _floor(volume: float, n_max: int, delta: float) -> float:
    """The lowest multiplet S+ns (n ≤ n_max) at Δ."""
    return min(multiplet(volume, delta, n).energy for n in range(1, n_max + 1)
               if delta <= max_multiplet_excess_area(n))


def euler_candidate(label: str, volume: float, delta_max: float, step: float, necks
                    ) -> list[PhasePoint] | str:
    """The samples of one Euler candidate of :func:`fixed_volume_candidates` ("E", "N",
    "E+ns" or "S+dn"), or the message of its ConvergenceError (a pool task)."""
    from vesfem.phases.fixed_volume.verdicts import with_verdict

    try:
        points = _euler_samples(label, volume, delta_max, step, necks)
    except BudgetExceeded:
        raise
    except ConvergenceError as e:
        return str(e)
    return [with_verdict(q) for q in points]     # the m ≥ 1 verdict of every sample


def _euler_samples(label: str, volume: float, delta_max: float, step: float, necks
                   ) -> list[PhasePoint]:
    grid = _grid(delta_max, step)
    if label == "E":
        n_max = multiplet_count(volume, delta_max)
        points = []
        near_sphere = [d for d in (0.0005, 0.001, 0.002, 0.0035) if d < step]
        for q in landscape.ellipse_branch(volume, near_sphere + list(grid)):
            points.append(q)
            if q.energy > _floor(volume, n_max, q.excess_area) + ELLIPSE_MARGIN:
                break
        return points
    if label == "N":
        half = multiplet_special_points(volume, 1)["sigma_half"]
        if not half:
            raise ConvergenceError(f"no S+s point on sigma = 1/2 at V = {volume:g}")
        start = float(necking_boundary(radius_of_volume(volume)))
        return (necked_phase.necked_branch(volume, necks, start=start)
                + [kissing_limit("N", half[0])])
    if label.startswith("S+d"):
        parts = int(label[3:])
        closing = multiplet_special_points(volume, parts)["sigma_eq_p"][0]
        return (landscape.dumbbell_plus_sphere(volume, necks, parts=parts)
                + [kissing_limit(label, closing)])
    n = 1 if label == "E+s" else int(label[2:-1])
    return landscape.ellipse_plus_spheres(volume, grid, n)


def multiplet_count(volume: float, delta_max: float) -> int:
    """The largest n of the S+ns multiplets that can be lowest up to Δ = ``delta_max``.

    Enough that S+(n−1)s has run out of area (its small spheres are equal at
    Δ = n^(1/3) − 1), and enough to shed the whole excess area 4πR_V²Δ as Helfrich
    spheres (R = 2, area 16π): at large V the successive vesiculations come every
    ΔΔ ≈ 4/R_V² (section 3.5), so V = 2723 needs S+7s by Δ = 0.3.
    """
    n_max = 1
    while max_multiplet_excess_area(n_max) < delta_max:
        n_max += 1
    return max(n_max, int(np.ceil(delta_max * radius_of_volume(volume) ** 2 / 4.0)) + 1)


# S+d_n is a candidate for n up to this.  S+d4 is a phase only above R_V ≈ 10 (the point
# D_4^(u) of Table 3.1, Fig. 3.11; S+d3 above D_3^(u), R_V ≈ 7.3), beyond the volumes
# swept here; each further part adds a neck inside a solver segment and costs more
# (V = 2723: S+d3 8 s, S+d4 18 s, S+d5 74 s).
MAX_DUMBBELL_PARTS = 3
# The ellipse branch is followed until it lies this far above the lowest multiplet.
ELLIPSE_MARGIN = 2.0


def energy_references(volume: float, n_max: int = 4) -> dict:
    """Analytic energy curves that candidates are interpolated against.

    The multiplets S+ns are their own references (so they are evaluated
    exactly between samples); the necked families N and S+d_n use the
    multiplets they close onto, S+s and S+ns.
    """
    def curve(n):
        return lambda d: multiplet_energies(volume, d, n)

    out = {landscape.phase_label(n): curve(n) for n in range(1, n_max + 1)}
    out.update({f"S+d{n}": out[landscape.phase_label(n)] for n in range(2, n_max + 1)})
    out["N"] = out["S+s"]
    return out


def _solve_crossings(volume: float, candidates: dict[str, list[PhasePoint]],
                     transitions: list[Transition]) -> set[str]:
    """Solve each first-order transition not yet solved
    (:mod:`vesfem.phases.fixed_volume.crossings`)
    and add its two states to the candidates; the labels of the candidates changed."""
    added = set()
    for t in transitions:
        if t.order != 1 or is_solved(candidates, t.before, t.after, t.delta):
            continue
        neck = t.neck_after if t.neck_after else t.neck_before
        pair = solved_crossing(volume, candidates, t.before, t.after, t.delta, neck)
        for state in pair or ():
            if state.shape is not None:        # the Euler phases; multiplets are analytic
                candidates[state.phase] = insert_crossing(candidates[state.phase], state)
                added.add(state.phase)
    return added


def _located(candidates: dict[str, list[PhasePoint]], t: Transition) -> str:
    """How the transition's Δ was found (:class:`Transition`); an analytic state of both
    phases there (the onset of E+ns at equal spheres) is an end point too."""
    if all(multiplet_spheres(label) is not None for label in (t.before, t.after)):
        return "analytic"     # two multiplets: the crossing of their exact energies
    if not is_solved(candidates, t.before, t.after, t.delta):
        return "end point" if t.order == 2 else "interpolated"
    at = [q for label in (t.before, t.after) for q in candidates[label]
          if abs(q.excess_area - t.delta) < SOLVED_TOL]
    return "solved" if any(q.shape is not None for q in at) else "end point"


def fixed_volume_sequence(volume: float, delta_max: float, *, step: float = 0.005,
                          necks=None, progress=None, db=None,
                          workers: int | None = 1) -> dict:
    """The lowest-energy sequence of phases at fixed V for 0 ≤ Δ ≤ ``delta_max``.

    Returns ``{"volume", "radius_v", "transitions", "points", "candidates",
    "failed"}`` with the transitions and points of :func:`lowest_sequence`,
    the samples of every candidate (Figs. 3.7–3.9) and the messages of the
    candidates that did not converge (the sequence is then incomplete).  The Euler
    candidates run on ``workers`` processes (:func:`fixed_volume_candidates`).  Each
    first-order transition is then solved (:mod:`vesfem.phases.fixed_volume.crossings`): its two
    states join the candidates' samples, and the sequence is selected again.  With
    ``db`` (the path of a results database, :mod:`vesfem.phases.fixed_volume.store`) every newly
    computed candidate, and the solved transitions, are committed at once and a rerun
    resumes from it, so an interrupted sweep loses nothing computed; a rerun that
    computes nothing writes nothing.  Candidates stored with other ``delta_max``,
    ``step`` or ``necks`` are not reused; stale ones (other solver code) are ignored with
    a warning and replaced.
    """
    settings = {"delta_max": float(delta_max), "step": float(step),
                "necks": None if necks is None else [float(a) for a in necks]}
    known = load_candidates(db, volume, settings) if db is not None else {}

    def done(label, points):
        if db is not None and known.get(label) is not points:
            save_candidates(db, volume, {label: points}, settings)
        if progress is not None:
            progress(label, points)

    failures: dict[str, str] = {}
    candidates = fixed_volume_candidates(volume, delta_max, step=step, necks=necks,
                                         progress=done, known=known, failures=failures,
                                         workers=workers)
    references = energy_references(volume, multiplet_count(volume, delta_max))
    points, transitions = lowest_sequence(candidates, delta_max, references)
    # a run stopped before its crossings were solved resumes with candidates from the
    # database that carry no warm starts: those of an unsolved crossing are recomputed
    redo = {label for t in transitions if t.order == 1
            and not is_solved(candidates, t.before, t.after, t.delta)
            for label in without_warm_starts(candidates, t.before, t.after)}
    if redo:
        failures.clear()
        candidates = fixed_volume_candidates(
            volume, delta_max, step=step, necks=necks, progress=done, failures=failures,
            known={label: pts for label, pts in known.items() if label not in redo},
            workers=workers)
        points, transitions = lowest_sequence(candidates, delta_max, references)
    changed = _solve_crossings(volume, candidates, transitions)
    if changed:
        if db is not None:
            save_candidates(db, volume, {label: candidates[label] for label in changed},
                            settings)
        points, transitions = lowest_sequence(candidates, delta_max, references)
    transitions = [replace(t, located=_located(candidates, t)) for t in transitions]
    # the m ≥ 1 verdicts: of the solved crossing states, the points, both sides of each
    # transition, and the onsets along every Euler candidate (phases.fixed_volume.verdicts)
    candidates = {label: [verdicts.with_verdict(q) for q in pts]
                  for label, pts in candidates.items()}
    points = [verdicts.with_verdict(q) for q in points]
    transitions = [replace(t, verdict=transition_fields(
        verdicts.phase_at(volume, t.before, candidates.get(t.before, []), t.delta),
        verdicts.phase_at(volume, t.after, candidates.get(t.after, []), t.delta)))
        for t in transitions]
    return {"volume": float(volume), "radius_v": float(radius_of_volume(volume)),
            "transitions": transitions, "points": points, "candidates": candidates,
            "failed": failures,
            "nonaxisymmetric_onsets": verdicts.sequence_onsets(volume, candidates)}
