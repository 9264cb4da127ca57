"""Phase selection among computed branches: lowest energy and energy crossings (3.23).

:func:`lowest_sequence` turns the candidate phases of :mod:`vesfem.phases.candidates`
at one volume into the lowest-energy curve E(Δ) and its transitions
(Figs. 3.7–3.9); :func:`fixed_volume_sequence` computes the candidates of one
volume (Sec. 3.4), checkpointed with :mod:`vesfem.phases.store`.  C0 = 1 units
(``docs/CONVENTIONS.md``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial
from itertools import pairwise

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

from vesfem.core.budget import BudgetExceeded
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.units import radius_of_volume
from vesfem.phases import candidates as landscape
from vesfem.phases.candidates import PhasePoint
from vesfem.phases.store import load_candidates, save_candidates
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
    None for phases without a neck.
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

    def summary(self) -> dict:
        return {"delta": self.delta, "from": self.before, "to": self.after,
                "order": self.order, "energy": self.energy,
                "sigma_from": self.sigma_before, "sigma_to": self.sigma_after,
                "neck_radius_from": self.neck_before, "neck_radius_to": self.neck_after}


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
                            failures: dict | None = None) -> dict[str, list[PhasePoint]]:
    """All candidate phases at volume V up to Δ = ``delta_max`` (section 3.4).

    S, E, N, S+ns, E+ns and S+d₂ (:mod:`vesfem.phases.candidates`); the necked
    families N and S+d₂ end at their kissing limits, the S+s point on σ = 1/2
    and the S+2s point on σ = p.  ``progress(label, points)`` is called as
    each candidate is done; candidates already in ``known`` (a checkpoint,
    :func:`vesfem.phases.store.load_candidates`) are taken from there instead of recomputed.  A
    candidate that does not converge raises ConvergenceError, or, given a
    ``failures`` dict, is left out and its message recorded there.
    """
    necks = np.geomspace(0.3, 1e-3, 15) if necks is None else necks
    grid = step * np.arange(1, int(round(delta_max / step)) + 1)
    grid = grid[grid <= delta_max + 1e-12]
    out: dict[str, list[PhasePoint]] = {}

    known = known or {}

    def done(label, compute):
        try:
            out[label] = known[label] if label in known else compute()
        except BudgetExceeded:
            raise
        except ConvergenceError as e:
            if failures is None:
                raise
            failures[label] = str(e)
            return
        if progress is not None:
            progress(label, out[label])

    done("S", lambda: [landscape.sphere_point(volume)])
    n_max = 1
    while max_multiplet_excess_area(n_max) < delta_max:
        n_max += 1
    for n in range(1, n_max + 1):
        done(landscape.phase_label(n), partial(landscape.multiplet_points, volume, grid, n))

    def floor(d):
        return min(multiplet(volume, d, n).energy for n in range(1, n_max + 1)
                   if d <= max_multiplet_excess_area(n))

    def ellipse():
        out = []
        near_sphere = [d for d in (0.0005, 0.001, 0.002, 0.0035) if d < step]
        for q in landscape.ellipse_branch(volume, near_sphere + list(grid)):
            out.append(q)
            if q.energy > floor(q.excess_area) + ELLIPSE_MARGIN:
                break
        return out

    done("E", ellipse)

    half = multiplet_special_points(volume, 1)["sigma_half"]
    eqp = multiplet_special_points(volume, 2)["sigma_eq_p"]

    def necked():
        if not half:
            raise ConvergenceError(f"no S+s point on sigma = 1/2 at V = {volume:g}")
        start = float(necking_boundary(radius_of_volume(volume)))
        return landscape.necked_branch(volume, necks, start=start) + [kissing_limit("N", half[0])]

    def dumbbell():
        return landscape.dumbbell_plus_sphere(volume, necks) + [kissing_limit("S+d2", eqp[0])]

    done("N", necked)
    for n in range(1, n_max):
        if max_multiplet_excess_area(n) < delta_max:
            done(landscape.phase_label(n, "E"),
                 partial(landscape.ellipse_plus_spheres, volume, grid, n))
    if eqp and eqp[0].excess_area < delta_max + 0.1:
        done("S+d2", dumbbell)
    return out


# The ellipse branch is followed until it lies this far above the lowest multiplet.
ELLIPSE_MARGIN = 2.0


def energy_references(volume: float, n_max: int = 4) -> dict:
    """Analytic energy curves that candidates are interpolated against.

    The multiplets S+ns are their own references (so they are evaluated
    exactly between samples); the necked families N and S+d₂ use the
    multiplets they close onto, S+s and S+2s.
    """
    def curve(n):
        return lambda d: multiplet_energies(volume, d, n)

    out = {landscape.phase_label(n): curve(n) for n in range(1, n_max + 1)}
    out.update({"N": out["S+s"], "S+d2": out["S+2s"]})
    return out


def fixed_volume_sequence(volume: float, delta_max: float, *, step: float = 0.005,
                          necks=None, progress=None, checkpoint=None) -> dict:
    """The lowest-energy sequence of phases at fixed V for 0 ≤ Δ ≤ ``delta_max``.

    Returns ``{"volume", "radius_v", "transitions", "points", "candidates",
    "failed"}`` with the transitions and points of :func:`lowest_sequence`,
    the samples of every candidate (Figs. 3.7–3.9) and the messages of the
    candidates that did not converge (the sequence is then incomplete).  With ``checkpoint`` (a JSON
    path) every newly computed candidate is saved at once and a rerun resumes
    from it, so an interrupted sweep loses nothing computed; a rerun that
    computes nothing leaves the file untouched.  A checkpoint made with other
    ``delta_max``, ``step`` or ``necks``, or a stale or corrupt one
    (:mod:`vesfem.phases.store`), is ignored with a warning and overwritten.
    """
    settings = {"delta_max": float(delta_max), "step": float(step),
                "necks": None if necks is None else [float(a) for a in necks]}
    known = load_candidates(checkpoint, volume, settings) if checkpoint is not None else {}
    saved: dict[str, list[PhasePoint]] = {}

    def done(label, points):
        saved[label] = points
        if checkpoint is not None and known.get(label) is not points:
            save_candidates(checkpoint, volume, saved, settings)
        if progress is not None:
            progress(label, points)

    failures: dict[str, str] = {}
    candidates = fixed_volume_candidates(volume, delta_max, step=step, necks=necks,
                                         progress=done, known=known, failures=failures)
    points, transitions = lowest_sequence(candidates, delta_max, energy_references(volume))
    return {"volume": float(volume), "radius_v": float(radius_of_volume(volume)),
            "transitions": transitions, "points": points, "candidates": candidates,
            "failed": failures}
