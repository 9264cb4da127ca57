"""Candidate phases at fixed volume V in C0 = 1 units (thesis section 3.4).

Each function returns the samples of one phase's energy curve E(Δ) at fixed V
as :class:`PhasePoint` records: the Euler shapes are solved numerically, the
sphere multiplets are analytic (3.25)–(3.34).

* ``S``: the sphere, Δ = 0.
* ``E``: the up/down-symmetric prolate "ellipse", continued in Δ.
* ``N``: the necked (budded) branch, in :mod:`vesfem.phases.fixed_volume.necked`.
* ``S+ns``: one large and n equal small spheres (analytic).
* ``E+ns``: an ellipse and n spheres that share its (σ, p), the spheres
  carried as companions of the Euler body (collocation ``Ensemble``).
* ``S+d2``: a sphere and a symmetric two-part dumbbell, followed in the
  dumbbell's neck radius; a → 0 is S+2s on the σ = p line.

Shapes are solved in C0 = 1 units (c0 = 1 in the solver); the ``Shape``
records of the Euler bodies are in their own R_A = 1 units as everywhere.
"""
from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from vesfem.core.budget import BudgetExceeded
from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.core.model import SC_C0_UNITS, Model
from vesfem.core.shape import Shape
from vesfem.core.state import Ensemble, Guess, R
from vesfem.core.units import area_of, excess_area_of, from_chapter3, radius_of_volume
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow_path
from vesfem.solver.necks import (
    catenoid_neck_guess,
    follow_necks,
    solve_staged,
)
from vesfem.theory.multiplets import (
    Multiplet,
    max_multiplet_excess_area,
    multiplet,
    multiplet_energies,
    multiplet_special_points,
)
from vesfem.theory.perturbation import bifurcation_line
from vesfem.theory.spheres import sphere_energy


@dataclass(frozen=True)
class PhasePoint:
    """One state (V, Δ) of one phase, C0 = 1 units.

    ``energy`` is the total bending energy of all components (κ units);
    ``sigma``, ``pressure`` the shared multipliers σ = Σ/(κC0²), p = P/(κC0³);
    ``radii`` the radii of the spherical components; ``neck_radius`` the
    smallest neck of the Euler body (None without one); ``shape`` the Euler
    body (R_A = 1 units), None for a pure multiplet; ``outline`` its contour
    (r, z) in C0 = 1 units, thinned (:func:`outline_of`); ``nonaxisymmetric`` the
    lowest eigenvalue of every m = 1 … 6 of the body and its spheres, ((m, λ), …), when
    computed (:func:`vesfem.phases.fixed_volume.verdicts.with_verdict`).
    """

    phase: str
    volume: float
    excess_area: float
    energy: float
    sigma: float
    pressure: float
    radii: tuple[float, ...] = ()
    neck_radius: float | None = None
    shape: Shape | None = None
    outline: tuple[np.ndarray, np.ndarray] | None = None
    nonaxisymmetric: tuple | None = None

    def summary(self, contour: bool = False) -> dict:
        """Plain numbers for JSON; with ``contour`` also the body's outline.  The m ≥ 1
        verdict: ``stable_all_m``, ``lowest_nonaxisymmetric`` {m, eigenvalue} and
        ``nonaxisymmetric_lowest`` [[m, λ], …] (nulls when not computed)."""
        out = {"phase": self.phase, "volume": self.volume, "delta": self.excess_area,
               "energy": self.energy, "sigma": self.sigma, "p": self.pressure,
               "radii": list(self.radii), "neck_radius": self.neck_radius}
        if self.nonaxisymmetric is None:
            out.update(stable_all_m=None, lowest_nonaxisymmetric=None,
                       nonaxisymmetric_lowest=None)
        else:
            m, lam = min(self.nonaxisymmetric, key=lambda item: item[1])
            out.update(stable_all_m=all(x > 0 for _, x in self.nonaxisymmetric),
                       lowest_nonaxisymmetric={"m": int(m), "eigenvalue": float(lam)},
                       nonaxisymmetric_lowest=[[int(a), float(b)]
                                               for a, b in self.nonaxisymmetric])
        if contour and self.outline is not None:
            out["r"], out["z"] = (x.tolist() for x in self.outline)
        return out

    @classmethod
    def from_summary(cls, d: dict) -> PhasePoint:
        """The inverse of :meth:`summary` (the outline if stored, no shape)."""
        outline = (np.array(d["r"]), np.array(d["z"])) if "r" in d else None
        lowest = d.get("nonaxisymmetric_lowest")
        return cls(d["phase"], d["volume"], d["delta"], d["energy"], d["sigma"], d["p"],
                   tuple(d["radii"]), d["neck_radius"], outline=outline,
                   nonaxisymmetric=None if lowest is None else
                   tuple((int(a), float(b)) for a, b in lowest))


def outline_of(shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """The contour r, z of ``shape`` in C0 = 1 units, thinned to at most
    ``CONTOUR_POINTS`` nodes plus those around the neck."""
    r, z = shape.r * shape.c0, shape.z * shape.c0
    keep = np.linspace(0, r.size - 1, min(r.size, CONTOUR_POINTS)).astype(int)
    if shape.neck_index is not None:
        keep = np.concatenate([keep, shape.neck_index + np.arange(-20, 21)])
    keep = np.unique(keep.clip(0, r.size - 1))
    return r[keep], z[keep]


CONTOUR_POINTS = 400


def phase_label(n: int, body: str = "S") -> str:
    """Thesis label of one body plus n equal spheres: S, S+s, S+2s, E+s, …"""
    if n == 0:
        return body
    return f"{body}+s" if n == 1 else f"{body}+{n}s"


def _check_volume(volume: float) -> float:
    volume = float(volume)
    if not np.isfinite(volume) or volume <= 0:
        raise ParameterError(f"volume must be > 0 (C0 = 1 units), got {volume}")
    return volume


def from_shape(phase: str, volume: float, shape: Shape) -> PhasePoint:
    """The phase point of a solved Euler body and its companion spheres."""
    companions = shape.state.companions
    n, radius = companions.count, companions.radius
    c0 = shape.c0  # R_A of the body in C0 = 1 units
    area = 4.0 * np.pi * c0**2 + companions.area
    radii = (float(radius),) * n if n else ()
    energy = shape.energy + sum(float(sphere_energy(r)) for r in radii)
    return PhasePoint(phase, volume, excess_area_of(volume, area), float(energy),
                      float(shape.sigma_c0), float(shape.pressure_c0), radii,
                      shape.neck_radius_c0, shape, outline_of(shape))


def sphere_point(volume: float) -> PhasePoint:
    """S: the sphere of volume V, Δ = 0, E = 2π(2 − R_V)² (3.32).

    Its multipliers lie anywhere on the sphere line (3.28); the point
    reported is where the l = 2 sheet leaves it (3.38), where E starts.
    """
    volume = _check_volume(volume)
    radius = radius_of_volume(volume)
    sigma, p = bifurcation_line(2, radius)
    return PhasePoint("S", volume, 0.0, float(sphere_energy(radius)), float(sigma),
                      float(p), (radius,))


def multiplet_points(volume: float, deltas: Iterable[float], n: int = 1) -> list[PhasePoint]:
    """S+ns: one large and n small spheres (analytic, (3.25)–(3.34))."""
    volume = _check_volume(volume)
    label = phase_label(n)
    d_equal = max_multiplet_excess_area(n)
    deltas = [float(d) for d in deltas]
    if deltas and max(deltas) > d_equal:  # include the end, where all radii are equal
        deltas = sorted([d for d in deltas if d < d_equal] + [d_equal])
    out = []
    for d in deltas:
        if 0 < d <= d_equal:
            m = multiplet(volume, d, n)
            out.append(PhasePoint(label, volume, float(d), m.energy, m.sigma, m.p,
                                  (m.R1,) + (m.R2,) * n))
    return out


def _c0_units_guess(model: Model, branch: str) -> Guess:
    """A solved R_A = 1 shape of ``branch`` as a guess in C0 = 1 units."""
    shape = solve_shape(model, branch)
    return shape.state.warm.scaled(model.c0)


def _av(volume: float, excess_area: float, **kw) -> Ensemble:
    return Ensemble("AV", area=area_of(volume, excess_area), volume=volume, **kw)


def ellipse_branch(volume: float, deltas: Iterable[float], *, start: float | None = None
                   ) -> Iterator[PhasePoint]:
    """E: the symmetric prolate at fixed V through increasing ``deltas`` (> 0).

    Starts from the R_A = 1 prolate at the first Δ and continues in Δ.
    """
    volume = _check_volume(volume)
    deltas = [float(d) for d in deltas]
    first = deltas[0] if start is None else start
    model = SC_C0_UNITS
    guess = _c0_units_guess(Model("sc", *from_chapter3(volume, first)), "prolate")
    shape = solve(model, guess, branch="prolate", ensemble=_av(volume, first))
    yield from _follow_delta(shape, "E", volume, first, deltas, {})


def _follow_delta(shape: Shape, phase: str, volume: float, first: float, deltas, ensemble_kw,
                  tol: float = DEFAULT_TOL) -> Iterator[PhasePoint]:
    model = SC_C0_UNITS

    def solve_at(d: float, guess: Guess) -> Shape:
        return solve(model, guess, branch=shape.branch, junction=shape.state.junction,
                     ensemble=_av(volume, d, **ensemble_kw), tol=tol,
                     max_nodes=max(5000, 4 * shape.nodes), remesh=True)

    if deltas and abs(deltas[0] - first) < 1e-15:
        yield from_shape(phase, volume, shape)
        deltas = deltas[1:]
    for s in follow_path(shape, solve_at, first, deltas, name="excess area"):
        yield from_shape(phase, volume, s)


def kissing_point(volume: float, n: int) -> Multiplet:
    """Where the necked family of S+ns closes: S+s on σ = 1/2, S+2s on σ = p."""
    key = "sigma_half" if n == 1 else "sigma_eq_p"
    points = multiplet_special_points(volume, n)[key]
    if not points:
        line = "sigma = 1/2" if n == 1 else "sigma = p"
        raise ParameterError(f"volume {volume:g} has no {phase_label(n)} point on the line {line}")
    return points[0]


# A necked family closes onto its multiplet when its narrowest neck is below
# CLOSING_NECK and lies within these of the multiplet's energy and σ there.
CLOSING_NECK, CLOSING_ENERGY, CLOSING_SIGMA = 0.01, 0.01, 0.05


def closes_onto(points: list[PhasePoint], kiss: Multiplet) -> None:
    """Raise ConvergenceError unless a necked family ends at its kissing point.

    The narrowest computed neck must be small, its energy close to the
    multiplet's at the same Δ (the gap vanishes like a² ln a, (C.19)) and its σ
    close to the kissing value; a family that converged to another sheet
    (other sphere sizes) fails this instead of entering the phase selection.
    """
    necked = [q for q in points if q.neck_radius]
    if not necked:
        raise ConvergenceError("the necked family has no shape with a neck")
    last = min(necked, key=lambda q: q.neck_radius)
    gap = last.energy - float(multiplet_energies(kiss.volume, last.excess_area, kiss.n))
    if (last.neck_radius > CLOSING_NECK or abs(gap) > CLOSING_ENERGY
            or abs(last.sigma - kiss.sigma) > CLOSING_SIGMA):
        raise ConvergenceError(
            f"the {last.phase} family does not close onto {phase_label(kiss.n)}: at neck "
            f"{last.neck_radius:.3g} its energy is {gap:+.3g} from the multiplet's and "
            f"sigma = {last.sigma:.4g} (kissing value {kiss.sigma:.4g})")


def ellipse_plus_spheres(volume: float, deltas: Iterable[float], n: int = 1, *,
                         start_offset: float = 0.02) -> list[PhasePoint]:
    """E+ns: an ellipse and n equal spheres that share its (σ, p).

    The phase starts where the S+ns multiplet has all radii equal,
    Δ = (n+1)^(1/3) − 1 (section 3.5), with the ellipse growing out of one of
    the spheres on the l = 2 threshold.  The branch is started ``start_offset``
    above that point from a prolate body that takes the area left over by n
    spheres of 0.95 times the equal radius, and followed in Δ both ways.
    The companions are the smaller root of (3.28).
    """
    volume = _check_volume(volume)
    deltas = sorted(float(d) for d in deltas)
    d_equal = max_multiplet_excess_area(n)
    first = d_equal + start_offset
    radius = 0.95 * radius_of_volume(volume) * (n + 1) ** (-1.0 / 3.0)
    area = area_of(volume, first) - n * 4.0 * np.pi * radius**2
    body_volume = volume - n * 4.0 * np.pi * radius**3 / 3.0
    body_ra = np.sqrt(area / (4.0 * np.pi))
    body = Model("sc", v=min(body_volume / (4.0 * np.pi * body_ra**3 / 3.0), 0.999), c0=body_ra)
    kw = {"companions": n, "companion_root": -1}
    shape = solve(SC_C0_UNITS, _c0_units_guess(body, "prolate"), branch="prolate",
                  ensemble=_av(volume, first, **kw))
    label = phase_label(n, "E")
    below = [d for d in deltas if d_equal < d < first][::-1]
    above = [d for d in deltas if d >= first]
    points = list(_follow_delta(shape, label, volume, first, below, kw))[::-1]
    points += list(_follow_delta(shape, label, volume, first, above, kw))
    return [_ellipse_onset(volume, n, label)] + points


def _ellipse_onset(volume: float, n: int, label: str) -> PhasePoint:
    """The Δ = (n+1)^(1/3) − 1 end of E+ns: n + 1 equal spheres, one of them on
    its l = 2 threshold (3.38), where the ellipse grows out of it."""
    d_equal = max_multiplet_excess_area(n)
    m = multiplet(volume, d_equal, n)
    sigma, p = bifurcation_line(2, m.R1)
    return PhasePoint(label, volume, d_equal, m.energy, float(sigma), float(p), (m.R2,) * n)


def _open_chain(p: float, parts: int, start_neck: float) -> Shape:
    """A chain of ``parts`` Helfrich-size spheres joined by catenoid necks (C.26) at
    pressure p, on the σ > p side of the kissing line; the guesses tried in turn differ
    in σ and in the neck radius.  (Two spheres joined by a torus neck, the guess of
    :func:`vesfem.solver.necks.kissing_family`, opened the S+d₂ family of R_V = 3.5 on
    another sheet, σ → 0.50 instead of p = 0.334.)"""
    message = ""
    for neck in (start_neck, 2 * start_neck):
        for offset in (0.02, 0.01, 0.005):
            guess = catenoid_neck_guess((2.0,) * parts, neck, p + offset + 0.5, p, -2.0)  # q = −2c0
            try:
                shape = solve_staged(SC_C0_UNITS, guess,
                                     ensemble=Ensemble("neck", p=p, neck_radius=neck))
            except BudgetExceeded:
                raise
            except ConvergenceError as e:
                message = str(e)
                continue
            if shape.sigma_c0 > p:
                return shape
    raise ConvergenceError(f"no {parts}-part dumbbell opened at p = {p:.6g}: {message}")


def dumbbell_plus_sphere(volume: float, necks: Iterable[float], *, parts: int = 2,
                         start_neck: float = 0.05) -> list[PhasePoint]:
    """S+d_n: a large sphere and an n-part dumbbell (``parts`` spheres in a chain, n − 1
    equal necks) sharing (σ, p), per neck radius (section 3.5, Fig. 3.10).

    The dumbbell of Helfrich-size spheres is first solved alone at the p of the S+ns
    point on σ = p (where its necks close, section 3.4) (:func:`_open_chain`).  Then
    the large sphere is attached as a companion (larger root of (3.28)) and the family
    is followed in the radius of the first neck at fixed V; it must close onto S+ns
    (:func:`closes_onto`).  Returns the points in order of decreasing neck radius.
    """
    volume = _check_volume(volume)
    kiss = kissing_point(volume, parts)
    dumbbell = _open_chain(kiss.p, parts, start_neck)
    label = f"S+d{parts}"
    start_neck = float(dumbbell.state.warm.y[R, -1])
    ensemble = lambda a: Ensemble("neck_V", neck_radius=a, volume=volume,  # noqa: E731
                                  companions=1, companion_root=1)
    attached = next(follow_necks(dumbbell, ensemble, [start_neck]))
    necks = sorted(necks, reverse=True)
    wider = [a for a in necks if a > start_neck][::-1]
    narrower = [a for a in necks if a <= start_neck]
    out = [from_shape(label, volume, s) for s in follow_necks(attached, ensemble, wider)]
    out = out[::-1] + [from_shape(label, volume, s)
                       for s in follow_necks(attached, ensemble, narrower)]
    closes_onto(out, kiss)
    return out
