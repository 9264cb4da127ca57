"""The symmetric ΔA prolate at fixed v beyond the band of the SC prolates (chapter 4).

A ΔA shape at (v, m) is a stationary SC shape at c0 = c̄0 = −q/2, the multiplier of M
(4.3), and G'(m) = 2c̄0 at fixed v (4.4).  The up/down-symmetric ΔA shapes of one v lie
on two sheets:

* the SC prolates reached from c0 = 0 by natural continuation in c0, on which Δa hardly
  moves: at v = 0.85 they span Δa ∈ (1.08473, 1.0893) for c0 from −∞ to +∞
  (dΔa/dc0 ≈ 1e-6 for |c0| ≲ 15, 3e-5 near c0 = 22, falling again at large |c0|), so
  natural continuation in m from the SC prolate at c0 = 0 stalls where c̄0 runs off to
  ±∞ at the ends of that band;
* the prolates of larger Δa, which the spheroid guess reaches directly at larger c0
  (at v = 0.85 for c0 = 8 … 20): at v = 0.85 this sheet turns at a fold in m at
  Δa = 1.084841 (c̄0 = 23.2, G/8π = 1.286356, above the first sheet's energy at that Δa);
  above the fold c̄0 falls with Δa (G'' < 0, (4.4); Δa = 1.10 at c̄0 = 8.9, a minimum
  c̄0 ≈ 3.5 near Δa = 1.34), past it c̄0 keeps growing.  Upwards the sheet ends at the
  sphere with two equal buds on its axis, R² + 2r² = 1, R³ + 2r³ = v, Δa = R + 2r
  (1.4350 at v = 0.85, followed to 1.4269, where the necks cost ever more nodes).  At
  v = 0.75 the fold is at Δa = 1.17623 (c̄0 = 17.4), below the SC prolate at c0 = 0
  (1.17876), and the end at 1.5598; at v = 0.95 the fold is at Δa ≈ 1.0232 (c̄0 = 19.4),
  the SC prolate at 1.02209, the end at 1.2535.

:func:`da_prolate` solves a ΔA prolate on the second sheet: from each SC prolate solved
from the guess at :data:`ANCHOR_C0`, or solved at (v, c0) = :data:`CARRIED` and followed
in v (an exact ΔA shape at its own m, c̄0 = c0), the carried one first, the sheet is
followed in m by pseudo-arclength (:mod:`vesfem.solver.arclength`, small steps, so that
the path does not jump onto the first sheet near the fold) towards the requested m, up
to a fold or the requested m, where one natural step solves it.
:func:`vesfem.solver.branches.solve_shape` uses it where natural continuation from the
SC prolate at c0 = 0 fails, or runs off to |c̄0| > :data:`C0_BAR_MAX` (:func:`bounded`).
"""
from __future__ import annotations

from dataclasses import replace

from vesfem.core.budget import BudgetExceeded
from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.core.shape import Shape
from vesfem.core.units import FOUR_PI
from vesfem.solver.arclength import ArclengthPoint, arclength_path
from vesfem.solver.collocation import solve
from vesfem.solver.sc_shapes import continued, from_guess

__all__ = ["ANCHOR_C0", "CARRIED", "DS", "UP", "MAX_POINTS", "C0_BAR_MAX", "PATH_C0_BAR_MAX",
           "RunAway", "bounded", "prolate_anchors", "prolate_path", "da_prolate"]

#: The c0 of the SC prolates, solved from the spheroid guess, that start the paths.
ANCHOR_C0 = (6.0, 8.0, 10.0, 12.0, 15.0, 20.0)
#: (v, c0) of an SC prolate on the sheet of larger Δa (the guess converges to it there),
#: followed in v to the requested v where the guess at that v lands on the first sheet.
CARRIED = (0.85, 10.0)
#: The largest pseudo-arclength step (θ-metric of the first secant) and the path length.
DS, MAX_POINTS = 0.02, 200
#: How much larger the largest step is upwards in m, away from the fold.
UP = 4.0
#: Natural continuation in m whose |c̄0| passes this runs along the end of the first
#: sheet's band (c̄0 → ±∞).
C0_BAR_MAX = 1e3
#: The same for the paths of the second sheet, whose |c̄0| stays below 30 at v = 0.75,
#: 0.85, 0.95 up to its fold: one past this runs along the first sheet (or past the fold).
PATH_C0_BAR_MAX = 100.0


class RunAway(Exception):
    """Natural continuation in m reached |c̄0| > :data:`C0_BAR_MAX`: it runs along the end of
    the first sheet's band, where it would stall (slowly) short of any m beyond it."""


def bounded(shape: Shape) -> None:
    """Raise :class:`RunAway` where |c̄0| of ``shape`` exceeds :data:`C0_BAR_MAX` (the
    ``check`` of the natural continuation in m of the ΔA prolate)."""
    if abs(shape.c0_bar) > C0_BAR_MAX:
        raise RunAway(f"|c̄0| = {abs(shape.c0_bar):.4g} > {C0_BAR_MAX:g} at Δa = "
                      f"{shape.m / FOUR_PI:.6g}")


def prolate_anchors(v: float, solve_kwargs: dict, near: float | None = None) -> list[Shape]:
    """The ΔA prolates (ΔA equations, c̄0 = c0) at the SC prolate of :data:`CARRIED`
    followed in v to ``v``, then at the SC prolates of :data:`ANCHOR_C0` at ``v`` that
    converge from the guess, nearest to ``near`` (an m) first; one per distinct m."""
    v0, c0 = CARRIED

    def carried():
        start = from_guess(Model("sc", v=v0, c0=c0), "prolate", solve_kwargs)
        return continued(start, Model("sc", v=v0, c0=c0), "v", v, solve_kwargs)

    carried_out = _as_da(v, [carried], solve_kwargs)
    rest = _as_da(v, [lambda c0=c0: from_guess(Model("sc", v=v, c0=c0), "prolate",
                                               solve_kwargs) for c0 in ANCHOR_C0],
                  solve_kwargs)
    if near is not None:
        rest.sort(key=lambda s: abs(s.m - near))
    out: list[Shape] = []
    for shape in carried_out + rest:
        if all(abs(shape.m - s.m) > 1e-7 * s.m for s in out):
            out.append(shape)
    return out


def _as_da(v: float, makers, solve_kwargs: dict) -> list[Shape]:
    """The ΔA shapes (solved with the ΔA equations at their own m) of the SC shapes the
    ``makers`` return, leaving out those that raise ConvergenceError."""
    out = []
    for make in makers:
        try:
            sc = make()
            out.append(solve(Model("da", v=v, m=sc.m), sc.state.warm, branch="prolate",
                             junction=sc.state.junction, **solve_kwargs))
        except BudgetExceeded:
            raise
        except ConvergenceError:
            continue
    return out


def prolate_path(start: Shape, direction: int, *, target: float | None = None,
                 solve_kwargs: dict | None = None) -> list[ArclengthPoint]:
    """The symmetric ΔA branch through ``start`` followed in m by pseudo-arclength in the
    sense of ``direction``, with steps from DS/16 (the first a natural step in m) to
    :data:`DS` downwards (small: near the fold a larger one lands on the first sheet) and
    :data:`UP` times that upwards, towards the two-bud end: up to the
    first point past ``target`` (an m), past the first fold, where |c̄0| passes
    :data:`PATH_C0_BAR_MAX`, after :data:`MAX_POINTS` or where a step fails.  The last point
    is the one past the target or the fold."""
    points: list[ArclengthPoint] = []
    model = Model("da", v=start.v, m=start.m)
    for point in arclength_path(start, model, "m", ds=DS / 16, ds_min=DS / 16,
                                ds_max=DS if direction < 0 else UP * DS,
                                max_points=MAX_POINTS, direction=direction,
                                locate_folds=False, on_failure="stop",
                                solve_kwargs=solve_kwargs):
        points.append(point)
        if abs(point.shape.c0_bar) > PATH_C0_BAR_MAX:
            return points
        if len(points) < 2:
            continue
        step = point.value - points[-2].value
        if step * direction < 0.0:
            return points   # the fold: m turned back
        if target is not None and (points[-2].value - target) * (point.value - target) <= 0:
            return points
    return points


def da_prolate(model: Model, solve_kwargs: dict) -> Shape:
    """The symmetric ΔA prolate at (v, m) of ``model`` on the sheet of larger Δa (module
    docstring), followed from the anchors of :func:`prolate_anchors` in their order.
    ConvergenceError, naming the fold or the Δa span followed, where no path reaches m."""
    anchors = prolate_anchors(model.v, solve_kwargs, near=model.m)
    low, high, fold = [], [], None
    for start in anchors:
        if start.m == model.m:
            return start
        direction = 1 if model.m > start.m else -1
        points = prolate_path(start, direction, target=model.m, solve_kwargs=solve_kwargs)
        ms = [p.value for p in points]
        if len(ms) > 1 and (ms[-2] - model.m) * (ms[-1] - model.m) <= 0:
            near = min(points[-2:], key=lambda p: abs(p.value - model.m))
            try:
                return continued(near.shape, replace(model, m=near.value), "m", model.m,
                                 solve_kwargs)
            except ConvergenceError:
                pass
        low.append(min(ms))
        high.append(max(ms))
        if len(ms) > 2 and (ms[-1] - ms[-2]) * direction < 0:
            fold = ms[-2]   # the sheet turns before m: no other anchor on it gets further
            break
    if not anchors:
        reason = (f"no SC prolate converged from the guess at c0 = "
                  f"{', '.join(f'{c:g}' for c in ANCHOR_C0)}")
    elif fold is not None:
        reason = f"the branch of larger Δa turns at a fold at Δa = {fold / FOUR_PI:.6g}"
    else:
        reason = (f"the branch of larger Δa was followed over Δa in "
                  f"[{min(low) / FOUR_PI:.6g}, {max(high) / FOUR_PI:.6g}]")
    raise ConvergenceError(
        f"no symmetric ΔA prolate at v = {model.v:g}, Δa = {model.m / FOUR_PI:.6g}: natural "
        f"continuation in m from the SC prolate at c0 = 0 does not reach it and {reason}")
