"""Where axisymmetric branches stop being minima: the m ≥ 1 scans of issue 21, item 4.

Every branch of the thesis's diagrams is an axisymmetric stationary shape; here each is
scanned against normal perturbations u(s) cos(mφ), m = 1 … 6 (vesfem.fem.azimuthal),
and each sign change of the lowest eigenvalue λ_min(m) along the branch is located by
Brent's method on solved shapes (vesfem.fem.onsets.scan_branch, to 1e-6 in the chord
between neighbouring branch shapes).  For m ≥ 1 the spectrum of a shape depends only
on its contour and its multipliers, so a ΔA shape at m has the m ≥ 1 spectrum of the
SC shape at c0 = c̄0 (4.3) and of the ADE shape at m0 = m + (2c̄0 − 2c0)/α (4.13): the
ΔA oblates scanned in Δa give the ADE oblates at α = 1.4 and 4 by that map (checked by a
direct ADE solve at the first onset).  Branches:

* SC, c0 = 0, in v: the oblate/discocyte from v = 0.95 to 0.5 and the stomatocyte;
* SC prolate at fixed v in c0 (the symmetric branch of Figs. 4.1, 4.2);
* the ΔA pear branch at fixed v in m (Figs. 4.1, 4.2: pear and budded shapes; also the
  pears and budded shapes of the SC sections, c0 = c̄0);
* the SC sections at c0 = 2.4 and 3 in v: the prolate (natural continuation) and the
  budded/pear branch by pseudo-arclength in v through its fold M^pear;
* the ΔA oblates at v = 0.55 … 0.8 in Δa (the SC oblate followed in c0 = c̄0);

The figure shows λ_min(m) against each branch's parameter, the onsets marked.

    python examples/nonaxisymmetric_scan.py
    python examples/nonaxisymmetric_scan.py --quick
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
from _common import parse_args, save_figure, wrote
from matplotlib.figure import Figure

from vesfem.core.errors import ConvergenceError
from vesfem.core.model import Model
from vesfem.fem.onsets import M_MAX, BranchScan, lowest_of_m, scan_branch
from vesfem.solver.area_difference import mapped_m0
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve
from vesfem.solver.continuation import follow

FOUR_PI = 4.0 * math.pi


@dataclass
class ScanRecord:
    """One scanned branch: what it is, the parameter range covered and its onsets."""

    name: str
    model: str
    fixed: dict
    parameter: str
    covered: tuple[float, float]
    scan: BranchScan = field(repr=False)
    note: str = ""
    # the onsets in other coordinates (Δa, c̄0, m0 at α): one dict per onset
    mapped: list = field(default_factory=list)

    @property
    def first(self):
        return self.scan.first_loss

    def summary(self) -> dict:
        first = self.first
        return {"name": self.name, "model": self.model, "fixed": self.fixed,
                "parameter": self.parameter, "covered": [float(x) for x in self.covered],
                "note": self.note,
                "first_unstable": None if first is None else
                {"m": first.m, "value": first.value, "located": first.located},
                "onsets": [dict(o.summary(), **mp)
                           for o, mp in zip(self.scan.onsets, self.mapped, strict=True)]}


def _record(name, model, fixed, parameter, scan, note="", mapping=None):
    values = scan.values
    mapped = [mapping(o) if mapping is not None and o.shape is not None else {}
              for o in scan.onsets]
    return ScanRecord(name, model, fixed, parameter, (float(values.min()), float(values.max())),
                      scan, note, mapped)


def _natural(start, model, parameter, values):
    """Shapes by natural continuation; the note says where it stopped."""
    shapes = [start]
    for s in follow(start, model, parameter, values, on_failure="stop"):
        shapes.append(s)
    reached = getattr(shapes[-1], parameter) if parameter != "m" else shapes[-1].m
    note = "" if len(shapes) == len(values) + 1 else \
        f"natural continuation stalled after {parameter} = {reached:.5g}"
    return shapes, note


def _both_ways(start, model, c0_range, step):
    """The branch followed in c0 from 0 to each end of ``c0_range``."""
    sides, notes = [], []
    for end in c0_range:
        if end == 0.0:
            sides.append([])
            continue
        n = max(1, int(round(abs(end) / step)))
        got, note = _natural(start, model, "c0", list(np.linspace(0.0, end, n + 1)[1:]))
        sides.append(got[1:])
        notes += [note] if note else []
    return sides, notes


# ---------------------------------------------------------------------------
# the scans
# ---------------------------------------------------------------------------
def sc_oblate_c0_0(step: float = 0.025, v_end: float = 0.5) -> ScanRecord:
    """The SC oblate/discocyte at c0 = 0 from v = 0.95 down to ``v_end``."""
    model = Model("sc", v=0.95, c0=0.0)
    start = solve_shape(model, "oblate")
    n = int(round((0.95 - v_end) / step))
    shapes, note = _natural(start, model, "v", list(np.round(np.linspace(0.95, v_end, n + 1)[1:],
                                                             10)))
    return _record("oblate/discocyte", "sc", {"c0": 0.0}, "v", scan_branch(shapes, "v"), note)


def sc_stomatocyte_c0_0(ds: float = 0.02, max_points: int = 40) -> ScanRecord:
    """The SC stomatocyte at c0 = 0 from v = 0.5, by pseudo-arclength in v (both ways,
    through its fold) until a step fails or v leaves [0.3, 0.95]."""
    from vesfem.solver.arclength import arclength_path

    model = Model("sc", v=0.5, c0=0.0)
    start = solve_shape(model, "stomatocyte")
    paths = []
    for direction in (-1, 1):
        pts = list(arclength_path(start, model, "v", ds=ds, max_points=max_points,
                                  direction=direction, on_failure="stop", bounds=(0.3, 0.95)))
        paths.append(pts)
    points = paths[0][::-1] + paths[1][1:]
    shapes = [p.shape for p in points]
    folds = [p.fold.value for path in paths for p in path if p.fold is not None]
    note = "; ".join(f"fold at v = {f:.5f}" for f in folds)
    return _record("stomatocyte", "sc", {"c0": 0.0}, "v",
                   scan_branch(shapes, "v", values=[p.value for p in points]), note)


def sc_prolate_in_c0(v: float, c0_range=(-4.0, 8.0), step: float = 0.25) -> ScanRecord:
    """The SC prolate (dumbbell) at fixed ``v`` in c0 (= c̄0: the ΔA prolate at its m)."""
    model = Model("sc", v=v, c0=0.0)
    start = solve_shape(model, "prolate")
    sides, notes = _both_ways(start, model, c0_range, step)
    shapes = sides[0][::-1] + [start] + sides[1]
    return _record("prolate (symmetric)", "sc = ΔA", {"v": v}, "c0", scan_branch(shapes, "c0"),
                   "; ".join(notes), mapping=_da_mapping)


def _da_mapping(onset) -> dict:
    s = onset.shape
    return {"delta_a": s.m / FOUR_PI, "c0_bar": s.c0_bar, "m0_alpha_4": mapped_m0(s, 4.0),
            "m0_alpha_1.4": mapped_m0(s, 1.4)}


def da_pear_branch(v: float, ds: float = 0.1) -> ScanRecord:
    """The ΔA pear branch at ``v`` in m, from its lower end to a neck of 0.005
    (:func:`vesfem.phases.budding.point.pear_energy_branch`)."""
    from vesfem.phases.budding.point import pear_energy_branch

    pear = pear_energy_branch(v, ds=ds)
    scan = scan_branch(pear.shapes, "m", values=list(pear.m))
    neck = pear.neck[np.isfinite(pear.neck)]
    note = f"lower end at Δa = {pear.m[0] / FOUR_PI:.5f}, last neck {neck.min():.4f}" \
        if neck.size else ""
    return _record("pear/budded (ΔA)", "da", {"v": v}, "m", scan, note, mapping=_da_mapping)


def sc_section(c0: float, v_starts=(0.85, 0.8, 0.75), v_range=(0.7, 0.98),
               ds: float = 0.02, max_points: int = 40) -> list[ScanRecord]:
    """A fixed-c0 SC section in v: the prolate (natural continuation from v_start, both
    ways) and the lowest pear at (v_start, c0) followed by pseudo-arclength in v both
    ways (through the fold M^pear, where budded turns into pear)."""
    from vesfem.solver.arclength import arclength_path
    from vesfem.solver.area_difference import pears

    out = []
    for v_start in v_starts:     # the first v with an SC pear at this c0
        try:
            budded = pears(Model("sc", v=v_start, c0=c0))[0]
            break
        except ConvergenceError:
            continue
    else:
        raise ConvergenceError(f"no SC pear at c0 = {c0:g} for v in {v_starts}")
    model = Model("sc", v=v_start, c0=0.0)
    prolate = list(follow(solve_shape(model, "prolate"), model, "c0",
                          list(np.linspace(0.0, c0, int(math.ceil(c0 / 0.5)) + 1)[1:]),
                          on_failure="raise"))[-1]
    model = Model("sc", v=v_start, c0=c0)
    lo, hi, notes = [], [], []
    for end, side in ((v_range[0], lo), (v_range[1], hi)):
        n = max(1, int(round(abs(end - v_start) / 0.01)))
        got, note = _natural(prolate, model, "v",
                             list(np.round(np.linspace(v_start, end, n + 1)[1:], 10)))
        side.extend(got[1:])
        notes += [note] if note else []
    shapes = lo[::-1] + [prolate] + hi
    out.append(_record("prolate", "sc", {"c0": c0}, "v", scan_branch(shapes, "v"),
                       "; ".join(notes)))
    paths = []
    for direction in (-1, 1):
        paths.append(list(arclength_path(budded, model, "v", ds=ds, max_points=max_points,
                                         direction=direction, on_failure="stop",
                                         bounds=v_range)))
    points = paths[0][::-1] + paths[1][1:]
    folds = [p.fold.value for path in paths for p in path if p.fold is not None]
    necks = [p.shape.neck_radius for p in points if p.shape.neck_radius is not None]
    note = "; ".join([f"fold (M^pear) at v = {f:.5f}" for f in folds]
                     + ([f"narrowest neck {min(necks):.4f}"] if necks else []))
    out.append(_record("budded → pear", "sc", {"c0": c0}, "v",
                       scan_branch([p.shape for p in points], "v",
                                   values=[p.value for p in points]), note))
    return out


def da_oblate(v: float, bounds=(-25.0, 6.0), ds: float = 0.25, max_points: int = 60
              ) -> ScanRecord:
    """The ΔA oblate at ``v`` over its Δa range: the SC oblate followed in c0 = c̄0 by
    pseudo-arclength from c0 = 0 both ways, through folds, until a step fails or c0
    leaves ``bounds`` (each shape is the ΔA oblate at its own m)."""
    from vesfem.solver.arclength import arclength_path

    model = Model("sc", v=v, c0=0.0)
    start = solve_shape(model, "oblate")
    paths = [list(arclength_path(start, model, "c0", ds=ds, max_points=max_points,
                                 direction=d, on_failure="stop", bounds=bounds))
             for d in (-1, 1)]
    points = paths[0][::-1] + paths[1][1:]
    shapes = [p.shape for p in points]
    folds = [p.fold.value for path in paths for p in path if p.fold is not None]
    da = np.array([s.m for s in shapes]) / FOUR_PI
    ends = [f"c0 from {points[0].value:.4g} to {points[-1].value:.4g}"]
    note = "; ".join(ends + [f"fold at c0 = {f:.5f}" for f in folds])
    scan = scan_branch(shapes, "c0", values=[p.value for p in points])
    rec = _record("oblate (ΔA)", "da", {"v": v}, "c0", scan, note, mapping=_da_mapping)
    rec.fixed["delta_a_range"] = [float(da.min()), float(da.max())]
    return rec


def ade_check(record: ScanRecord, alpha: float) -> dict | None:
    """The first onset of a ΔA-oblate record solved directly as an ADE shape at
    (α, m0 of (4.13), c0 = 0) from the onset shape: its λ_min(m) (≈ 0 if the m ≥ 1
    spectrum is the same) and its m0."""
    first = record.first
    if first is None or first.shape is None:
        return None
    s = first.shape
    m0 = mapped_m0(s, alpha)
    ade = solve(Model("ade", v=s.v, c0=0.0, m0=m0, alpha=alpha), s.state.warm,
                branch=s.branch, junction=s.state.junction)
    return {"alpha": alpha, "m0": m0, "m": first.m, "lambda_ade": lowest_of_m(ade, first.m),
            "lambda_da": first.eigenvalue, "delta_a_ade": ade.m / FOUR_PI}


def scan_all(quick: bool = False) -> list[ScanRecord]:
    """Every scan of the issue (``quick``: the SC oblate at c0 = 0, coarse, one SC
    prolate and one ΔA oblate: seconds)."""
    if quick:
        return [sc_oblate_c0_0(step=0.05, v_end=0.6), sc_prolate_in_c0(0.8, (0.0, 4.0), 0.5),
                da_oblate(0.7, (-3.0, 1.0), 0.5, 12)]
    out = [sc_oblate_c0_0(), sc_stomatocyte_c0_0()]
    for v in (0.8, 0.85, 0.9):
        out.append(sc_prolate_in_c0(v))
        try:
            out.append(da_pear_branch(v))
        except ConvergenceError as e:
            print(f"pear branch at v = {v}: {e}")
    for c0 in (2.4, 3.0):
        out += sc_section(c0)
    for v in (0.55, 0.6, 0.65, 0.7, 0.75, 0.8):
        out.append(da_oblate(v))
    return out


# ---------------------------------------------------------------------------
# the figure
# ---------------------------------------------------------------------------
def draw(records: list[ScanRecord], path, quick: bool) -> None:
    n = len(records)
    cols = 3 if n > 4 else n
    rows = int(math.ceil(n / cols))
    fig = Figure(figsize=(4.2 * cols, 3.2 * rows), dpi=90 if quick else 110)
    for i, rec in enumerate(records):
        ax = fig.add_subplot(rows, cols, i + 1)
        x = rec.scan.values
        for m in range(1, M_MAX + 1):
            lam = rec.scan.lowest(m)
            ax.plot(x, np.sign(lam) * np.log10(1 + np.abs(lam)), ".-", ms=2, lw=1,
                    color=f"C{m - 1}", label=f"m = {m}")
        for o in rec.scan.onsets:
            ax.axvline(o.value, color=f"C{o.m - 1}", ls=":", lw=0.9)
            ax.annotate(f"m={o.m}\n{o.value:.4f}", (o.value, 0.0), fontsize=6,
                        color=f"C{o.m - 1}", ha="left", va="bottom")
        ax.axhline(0.0, color="k", lw=0.6)
        fixed = ", ".join(f"{k} = {v:g}" for k, v in rec.fixed.items() if not isinstance(v, list))
        ax.set_title(f"{rec.model}: {rec.name}, {fixed}", fontsize=8)
        ax.set_xlabel(rec.parameter, fontsize=8)
        ax.set_ylabel("sign(λ) log10(1 + |λ|)", fontsize=7)
        ax.tick_params(labelsize=7)
        if i == 0:
            ax.legend(fontsize=6, ncol=2)
    save_figure(fig, path)


def main(argv=None):
    args = parse_args(__doc__, argv)
    records = scan_all(args.quick)
    checks = [c for rec in records if rec.name == "oblate (ΔA)"
              for c in (ade_check(rec, 1.4), ade_check(rec, 4.0)) if c is not None][:2]
    for rec in records:
        first = rec.first
        where = "stable for every m ≤ 6" if first is None and not rec.scan.onsets else (
            "no loss along it" if first is None else
            f"first unstable: m = {first.m} at {rec.parameter} = {first.value:.6f}")
        print(f"{rec.model:8} {rec.name:22} {rec.fixed} {rec.parameter} in "
              f"[{rec.covered[0]:.4f}, {rec.covered[1]:.4f}]: {where} {rec.note}")
        for o, mp in zip(rec.scan.onsets, rec.mapped, strict=True):
            extra = " ".join(f"{k} = {v:.6f}" for k, v in mp.items())
            print(f"    m = {o.m} {o.kind} at {rec.parameter} = {o.value:.6f} ({o.located}) "
                  f"{extra}")
    for c in checks:
        print(f"ADE check α = {c['alpha']:g}, m0 = {c['m0']:.6f}: λ_min(m = {c['m']}) = "
              f"{c['lambda_ade']:.2e} (ΔA {c['lambda_da']:.2e})")
    out = args.meshes / ("nonaxisymmetric_scan_quick.json" if args.quick
                         else "nonaxisymmetric_scan.json")
    out.write_text(json.dumps({"records": [r.summary() for r in records], "ade_checks": checks},
                              indent=1))
    wrote(out)
    draw(records, args.out / "nonaxisymmetric_scan.png", args.quick)


if __name__ == "__main__":
    main()
