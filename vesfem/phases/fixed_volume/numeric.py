"""Numerical transition points of the phase diagram: fixed-volume sweeps as dots (Fig. 3.11).

Each volume asked for is swept with
:func:`vesfem.phases.fixed_volume.sequence.fixed_volume_sequence`; its transitions become
:class:`NumericTransition` dots and the outcome a :class:`NumericVolume`.  A
volume whose sweep fails is recorded as failed with the error message, never
replaced by an estimate.  C0 = 1 units (``docs/CONVENTIONS.md``).
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from vesfem.core.budget import BudgetExceeded
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.units import radius_of_volume
from vesfem.phases.fixed_volume.candidates import closes_onto, kissing_point
from vesfem.phases.fixed_volume.sequence import fixed_volume_sequence

__all__ = ["NumericTransition", "NumericVolume", "closure_warnings", "numeric_volumes"]


@dataclass(frozen=True)
class NumericTransition:
    """A transition of a numerical fixed-volume sweep, a dot in the (Δ, R_V) plane."""

    radius_v: float
    volume: float
    delta: float
    before: str
    after: str
    order: int
    energy: float
    located: str = "interpolated"   # as Transition.located
    verdict: dict | None = None     # m ≥ 1 of both sides, as Transition.verdict

    def summary(self) -> dict:
        from vesfem.phases.verdicts import transition_fields

        return {"radius_v": self.radius_v, "volume": self.volume, "delta": self.delta,
                "from": self.before, "to": self.after, "order": self.order,
                "energy": self.energy, "located": self.located,
                **(self.verdict or transition_fields(None, None))}


@dataclass
class NumericVolume:
    """The outcome of :func:`vesfem.phases.fixed_volume.sequence.fixed_volume_sequence` at one
    volume.

    ``status`` is "ok", "partial" (some candidate phases did not converge,
    ``message`` names them and ``warnings`` gives their errors; the
    transitions are those among the remaining candidates, so a missing phase
    can make them wrong) or "failed" (the sweep raised: ``message`` holds the
    error and ``transitions`` is empty).  Transitions at Δ = 0 (S → E) and those
    within half a sweep step of the sweep's upper end (artefacts of a
    candidate's samples ending there) are not kept as dots; the latter are
    listed in ``dropped``.  ``warnings`` also lists necked candidates that do
    not close onto their kissing limits (:func:`closure_warnings`); the
    transitions are kept as computed, but those next to such a phase are suspect.
    """

    volume: float
    radius_v: float
    delta_max: float
    status: str
    message: str = ""
    transitions: list[NumericTransition] = field(default_factory=list)
    dropped: list[NumericTransition] = field(default_factory=list)
    seconds: float = 0.0
    warnings: list[str] = field(default_factory=list)
    onsets: list[dict] = field(default_factory=list)   # nonaxisymmetric_onsets of the sweep

    def summary(self) -> dict:
        def finite(x):
            return x if math.isfinite(x) else None

        return {"volume": finite(self.volume), "radius_v": finite(self.radius_v),
                "delta_max": self.delta_max,
                "status": self.status, "message": self.message, "seconds": self.seconds,
                "transitions": [t.summary() for t in self.transitions],
                "dropped": [t.summary() for t in self.dropped], "warnings": list(self.warnings),
                "nonaxisymmetric_onsets": [dict(o, radius_v=finite(self.radius_v))
                                           for o in self.onsets]}


def closure_warnings(candidates: dict) -> list[str]:
    """Necked candidates (N, S+d2) that do not close onto the multiplet at their
    kissing point (:func:`vesfem.phases.fixed_volume.candidates.closes_onto`): a sign that the
    continuation followed another family, so the phase sequence next to it is
    suspect.  Fresh sweeps refuse such families; a database may still hold one.
    """
    out = []
    for label, n in (("N", 1), ("S+d2", 2)):
        necked = [q for q in candidates.get(label, []) if q.neck_radius]
        if not necked:
            continue
        try:
            closes_onto(necked, kissing_point(necked[0].volume, n))
        except BudgetExceeded:
            raise
        except ConvergenceError as e:
            out.append(f"{label}: {e}")
    return out


def numeric_volumes(volumes: Iterable, delta_max: float, sweep_options: dict,
                    progress: Callable[[str], None] | None = None,
                    db=None, *, workers: int | None = None) -> list[NumericVolume]:
    """Sweep each volume (V, or (V, Δ_max)) up to its Δ_max
    (default ``delta_max``); see :func:`vesfem.phases.fixed_volume.diagram.phase_diagram`.

    The volumes are independent and run in parallel on ``workers`` processes (default
    one per core, at most one per volume; 1 runs them here, one after the other) through
    :func:`vesfem.sweeps.pool.run_tasks`, with the same results as the serial run;
    ``progress`` lines come as each candidate of any volume is done.
    """
    from vesfem.sweeps.pool import run_tasks

    tasks = [(item, delta_max, sweep_options, db) for item in volumes]
    return run_tasks(_one_volume, tasks, workers=workers, on_message=progress,
                     preload=("vesfem.phases.fixed_volume.numeric",))


def _one_volume(item, delta_max: float, sweep_options: dict, db) -> NumericVolume:
    """The :class:`NumericVolume` of one item of :func:`numeric_volumes` (a pool task:
    its progress lines go to the parent through :func:`vesfem.sweeps.pool.emit`)."""
    from vesfem.sweeps.pool import emit

    step = float(sweep_options.get("step", 0.005))
    if isinstance(item, (tuple, list)):
        V, dmax = float(item[0]), float(item[1])
    else:
        V, dmax = float(item), delta_max
    R = float(radius_of_volume(V)) if math.isfinite(V) and V > 0 else math.nan
    where = f"V = {V:g} (R_V = {R:.3f})"
    t0 = time.perf_counter()

    def say(label, pts):
        emit(f"{where}: {label} done, {len(pts)} points, {time.perf_counter() - t0:.1f} s")

    try:
        res = fixed_volume_sequence(V, dmax, progress=say, db=db, **sweep_options)
    except BudgetExceeded:
        raise
    except (ConvergenceError, ParameterError) as exc:  # recorded; any other error is a bug
        emit(f"{where}: failed: {type(exc).__name__}: {exc}")
        return NumericVolume(V, R, dmax, "failed", f"{type(exc).__name__}: {exc}",
                             seconds=time.perf_counter() - t0)
    missing = dict(res.get("failed") or {})
    notes = [f"{label} did not converge: {msg}" for label, msg in missing.items()]
    notes += closure_warnings(res.get("candidates", {}))
    for w in notes:
        emit(f"{where}: warning: {w}")
    keep, dropped = [], []
    for t in res["transitions"]:
        if t.delta <= 0.0:
            continue
        nt = NumericTransition(R, V, float(t.delta), t.before, t.after, int(t.order),
                               float(t.energy), t.located, t.verdict)
        (dropped if t.delta > dmax - 0.5 * step else keep).append(nt)
    status = "partial" if missing else "ok"
    message = f"candidates not computed: {', '.join(missing)}" if missing else ""
    return NumericVolume(V, R, dmax, status, message, keep, dropped,
                         time.perf_counter() - t0, notes,
                         list(res.get("nonaxisymmetric_onsets", [])))
