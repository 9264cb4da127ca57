"""The fit of a series of outlines (one or more frames) to a model state: per-frame fits
warm-started from the previous frame, broken and outlier frames rejected with their
reasons, the series' mean and spread, and the fit of the mean shape (as Döbereiner et al.,
Phys. Rev. E 55, 4458 (1997)): every accepted frame's points put into its own fitted frame
(centre, axis, R_A) and fitted together, then solved at the optimum
(:mod:`vesfem.fitting.solved`), so the reported state is a solved shape.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from vesfem.core.errors import ConvergenceError, ParameterError
from vesfem.fitting.family import FAMILY_BRANCHES, load
from vesfem.fitting.frame import FrameFit, coarse, fit_frame, refit_pose
from vesfem.fitting.geometry import Outline, outline, to_model_frame

__all__ = ["MODELS", "RMS_LIMIT", "OUTLIER_SIGMAS", "FrameResult", "FitResult", "fit_outlines",
           "check_request"]

MODELS = ("da", "sc", "ade")
#: A frame whose best section is farther than this (rms, R_A units) is not a vesicle.
RMS_LIMIT = 0.03
#: Deviation from the series median (in widths, :func:`_reject_outliers`) of an outlier.
OUTLIER_SIGMAS = 6.0
#: A warm-started fit is kept while its rms stays below this multiple of the previous one.
WARM_SLACK = 1.2
#: The score (BIC) margin by which another branch must beat the previous frame's.
STRONG = 10.0
#: A branch whose best coarse start is this many times farther (rms) than the best
#: branch's is not refined.
GATE = 3.0
#: Rounds of the correction onto the solved shapes (:func:`_on_solved`).
CORRECTIONS = 3


@dataclass
class FrameResult:
    """One frame: its fit (None when rejected before fitting), the rms of each branch tried
    and why it was rejected (None when accepted)."""

    label: str
    outline: Outline | None
    fit: FrameFit | None
    tried: dict = field(default_factory=dict)
    rejected: str | None = None

    def values(self) -> dict:
        f = self.fit
        s = f.state()
        return {"v": s["v"], "delta_a": s["delta_a"], "c0_bar": s["c0_bar"], "radius": f.radius}

    def summary(self) -> dict:
        out = {"frame": self.label, "accepted": self.rejected is None, "rejected": self.rejected,
               "partial": None if self.outline is None else self.outline.partial}
        if self.fit is not None:
            f = self.fit
            out.update(branch=f.branch, **self.values(), axis_angle=axis_degrees(f),
                       centre=[float(x) for x in f.centre], rms_distance=f.rms,
                       uncertainty=f.sigmas(), branches_tried=self.tried)
        return out


def axis_degrees(fit: FrameFit) -> float:
    """The axis angle in degrees: mod 180 for up/down-symmetric branches, else the
    direction (mod 360) of the bud or the stomatocyte's mouth."""
    period = 180.0 if fit.family.symmetric else 360.0
    return float(np.degrees(fit.angle) % period)


@dataclass
class FitResult:
    """The fitted state of a series: the solved ``shape`` at the final fit, the frames,
    ``values`` (the final v, Δa, c̄0, R_A, pose, rms) and ``uncertainty``; ``extra`` the
    stability verdict and the placement when they were computed."""

    model: str
    alpha: float | None
    c0: float
    branch: str
    shape: object
    values: dict
    uncertainty: dict
    frames: list[FrameResult]
    extra: dict = field(default_factory=dict)

    @property
    def accepted(self) -> list[FrameResult]:
        return [f for f in self.frames if f.rejected is None]

    def to_json(self) -> dict:
        """The keys of ``vesfem fit --json`` (lengths in input units, angles in degrees)."""
        v = self.values
        r = v["radius"]
        m = 4.0 * math.pi * v["delta_a"]
        place = self.extra.get("placement") or {}
        return {"model": self.model, "branch": self.branch, "v": v["v"], "delta_a": v["delta_a"],
                "m": m, "c0_bar": v["c0_bar"], "c0": v["c0_bar"] if self.model == "sc" else None,
                "m0": place.get("m0"), "radius": r, "area": 4.0 * math.pi * r * r,
                "volume": v["v"] * 4.0 * math.pi * r**3 / 3.0, "axis_angle": v["axis_angle"],
                "centre": v["centre"], "rms_distance": v["rms_distance"],
                "uncertainty": self.uncertainty, "frames": [f.summary() for f in self.frames],
                "stable": (self.extra.get("stable") or {}).get("stable"),
                "stability": self.extra.get("stable"), "phase": place.get("phase"),
                "distance_to": place.get("distance_to")}


def check_request(model: str, branch: str, alpha, c0) -> None:
    """ParameterError for a model, branch, α or c0 the fit does not take."""
    if model not in MODELS:
        raise ParameterError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    if branch != "auto" and branch not in FAMILY_BRANCHES:
        raise ParameterError(f"branch must be auto or one of {', '.join(FAMILY_BRANCHES)}, "
                             f"got {branch!r}")
    if model == "ade" and alpha is None:
        raise ParameterError("the ade model needs alpha (α = κ̄/κ > 0, (4.12))")
    if alpha is not None and not (math.isfinite(alpha) and alpha > 0):
        raise ParameterError(f"alpha must be a finite number > 0, got {alpha}")
    if not math.isfinite(c0) or (c0 != 0.0 and model != "ade"):
        raise ParameterError(f"c0 (the ADE spontaneous curvature) must be finite and is for "
                             f"--model ade only, got {c0}")


def _frames(outlines) -> list[tuple[str, np.ndarray]]:
    pairs = isinstance(outlines, dict) or (isinstance(outlines, list | tuple) and outlines
                                           and isinstance(outlines[0], tuple)
                                           and isinstance(outlines[0][0], str))
    if not pairs:
        return [("0", np.asarray(outlines, float))]
    items = outlines.items() if isinstance(outlines, dict) else outlines
    out = [(str(k), p if isinstance(p, ParameterError) else np.asarray(p, float))
           for k, p in items]
    if not out:
        raise ParameterError("outlines: no frames given")
    return out


def _best(o: Outline, families: dict, branches, previous: FrameFit | None, tried: dict):
    """The fit of ``o``: warm from ``previous`` while it stays good, else the branch of
    the lowest :meth:`FrameFit.score` (of those within :data:`GATE` at the coarse search;
    ``tried`` gets the rms of each refined one), where the previous frame's branch is kept unless
    another scores lower by :data:`STRONG` (a 2D outline near an ellipse fits a prolate
    and an oblate about equally well)."""
    warm = None
    if previous is not None and previous.branch in branches:
        warm = fit_frame(o, families[previous.branch], previous)
        tried[warm.branch] = warm.rms
        if warm.rms <= WARM_SLACK * previous.rms:
            return warm
    fits, starts = {}, {b: coarse(o, families[b]) for b in branches}
    first = min(c[0][0] for c in starts.values())
    for b in branches:
        if starts[b][0][0] > GATE * first:   # far off already at the coarse search
            continue
        try:
            fits[b] = fit_frame(o, families[b], candidates=starts[b])
        except ConvergenceError:
            continue
        tried[b] = fits[b].rms
    if warm is not None and (warm.branch not in fits or warm.rms < fits[warm.branch].rms):
        fits[warm.branch] = warm
        tried[warm.branch] = warm.rms
    if not fits:
        raise ConvergenceError("no branch could be fitted")
    n = min(f.n_points / f.tau for f in fits.values())   # the independent points
    best = min(fits.values(), key=lambda f: f.score(n))
    if warm is not None and fits[warm.branch].score(n) < best.score(n) + STRONG:
        return fits[warm.branch]
    return best


def _reject_outliers(frames: list[FrameResult]) -> None:
    """Reject accepted frames whose v, Δa, R_A (either way) or rms / R_A (above) lie more
    than :data:`OUTLIER_SIGMAS` widths from the series median; the width is the larger of
    the robust spread (1.4826 × the median absolute deviation) and the frames' median
    one-sigma (a tenth of the median, for the rms), so frames that agree within their own
    uncertainty stay.  Needs five frames."""
    good = [f for f in frames if f.rejected is None]
    if len(good) < 5:
        return
    sigmas = [f.fit.sigmas() for f in good]
    for key in ("v", "delta_a", "radius", "rms/R_A"):
        if key == "rms/R_A":
            x = np.array([f.fit.rms / f.fit.radius for f in good])
            floor = 0.1 * float(np.median(x))
        else:
            x = np.array([f.values()[key] for f in good])
            floor = float(np.median([s[key] or 0.0 for s in sigmas]))
        med = float(np.median(x))
        width = max(1.4826 * float(np.median(np.abs(x - med))), floor)
        if width <= 0:
            continue
        for f, xi in zip(good, x, strict=True):
            z = (xi - med) / width
            if f.rejected is None and (abs(z) if key != "rms/R_A" else z) > OUTLIER_SIGMAS:
                f.rejected = (f"outlier: {key} = {xi:.5g} is {abs(z):.1f} widths from the series "
                              f"median {med:.5g} (limit {OUTLIER_SIGMAS:g})")


def _mean_shape_fit(on: list[FrameResult], family) -> tuple[FrameFit, Outline]:
    """The fit of the pooled, normalised outlines of ``on`` (one branch), and that cloud."""
    cloud = _cloud(on)
    coords = np.mean([f.fit.coords for f in on], axis=0)
    start = FrameFit(family, np.concatenate([coords, [0.0, 0.0, 0.0, 0.0]]), None, np.inf,
                     len(cloud.points), np.zeros(0), cloud.centroid)
    return fit_frame(cloud, family, start), cloud


def _on_solved(fit: FrameFit, points: Outline, family):
    """(fit, solved shape, the last shift): the fit corrected until its section is the
    solved shape's at its state: each round refits with the family's sections shifted by
    the solved minus the interpolated section at the last fit
    (:class:`~vesfem.fitting.family.Corrected`), until (v, Δa) move by less than a tenth
    of their sigma."""
    from vesfem.fitting.family import Corrected
    from vesfem.fitting.solved import solved_shape
    from vesfem.fitting.synthetic import section_of_shape

    shape = solved_shape(family, fit.state())
    for _ in range(CORRECTIONS):
        shift = section_of_shape(shape) - family.section(fit.coords)
        new = fit_frame(points, Corrected(family, shift), fit)
        old, now, sig = fit.state(), new.state(), new.sigmas()
        fit, shape = new, solved_shape(family, new.state())
        if all(abs(now[k] - old[k]) <= 0.1 * (sig[k] or 0.0) for k in ("v", "delta_a")):
            break
    return fit, shape, section_of_shape(shape) - family.section(fit.coords)


def fit_outlines(outlines, *, model: str = "da", branch: str = "auto", alpha: float | None = None,
                 c0: float = 0.0, stability: bool = True, budding: bool = False,
                 db=None) -> FitResult:
    """Fit measured outlines (an (n, 2) array, a list of (label, points) or a dict; a
    ParameterError in place of points rejects that frame with its message) to the
    ``model`` state of ``branch`` ("auto": the best of :data:`FAMILY_BRANCHES`).  Lengths in
    the input's units.  ``stability`` adds the verdict (in ``model``) against every m ≤ 6;
    ``alpha`` the ADE m0 and the distance to L^pear, ``budding`` the distance to D^pear
    (slow, ``db`` reused).
    ParameterError for bad input (a single broken outline, or every outline broken);
    ConvergenceError when no frame can be fitted or the solve at the fitted state fails."""
    check_request(model, branch, alpha, c0)
    frames = _frames(outlines)
    families = load()
    branches = FAMILY_BRANCHES if branch == "auto" else (branch,)
    results, previous = [], None
    for label, pts in frames:
        try:
            if isinstance(pts, ParameterError):   # no outline found in the frame's image
                raise pts
            o = outline(pts, f"frame {label}")
        except ParameterError as e:
            if len(frames) == 1:
                raise
            results.append(FrameResult(label, None, None, rejected=f"broken outline: {e}"))
            continue
        r = FrameResult(label, o, None)
        try:
            r.fit = _best(o, families, branches, previous, r.tried)
        except ConvergenceError as e:
            r.rejected = f"fit failed: {e}"
        else:
            rel = r.fit.rms / r.fit.radius
            if rel > RMS_LIMIT:
                r.rejected = (f"not a vesicle outline: the nearest {r.fit.branch} section is "
                              f"{rel:.3g} R_A away (rms; limit {RMS_LIMIT:g})")
            else:
                previous = r.fit
        results.append(r)
    if all(f.outline is None for f in results):   # bad input, not a failed fit
        raise ParameterError(f"no frame has an outline to fit ({len(results)} frames; "
                             f"{results[0].label}: {results[0].rejected})")
    _reject_outliers(results)
    accepted = [f for f in results if f.rejected is None]
    if not accepted:
        reasons = "; ".join(f"{f.label}: {f.rejected}" for f in results[:3])
        raise ConvergenceError(f"no frame could be fitted ({reasons})")
    return _result(model, alpha, c0, results, accepted, families, stability, budding, db)


def _result(model, alpha, c0, results, accepted, families, stability, budding, db) -> FitResult:
    from vesfem.fitting.solved import in_model
    from vesfem.fitting.synthetic import section_of_shape

    main = Counter(f.fit.branch for f in accepted).most_common(1)[0][0]
    on = [f for f in accepted if f.fit.branch == main]
    for f in accepted:
        if f.fit.branch != main:
            f.rejected = (f"another branch: fitted as {f.fit.branch}, the series is {main} "
                          f"({len(on)} of {len(accepted)} frames)")
    fit, points = (on[0].fit, on[0].outline) if len(on) == 1 else _mean_shape_fit(on,
                                                                                 families[main])
    fit, solved, shift = _on_solved(fit, points, families[main])
    if len(on) > 1:   # every frame refitted with the series' correction
        from vesfem.fitting.family import Corrected

        corrected = Corrected(families[main], shift)
        for f in on:
            f.fit = fit_frame(f.outline, corrected, f.fit)
    shape = in_model(solved, model, alpha, c0)
    scale = float(np.mean([f.fit.radius for f in on]))
    jac = fit.sigmas()
    sig, spread = dict(jac), None
    if len(on) == 1:
        rms, centre, radius, angle = refit_pose(on[0].outline, section_of_shape(shape), fit)
    else:   # the pooled outlines are in R_A = 1 units of each frame
        cloud_rms, *_ = refit_pose(points, section_of_shape(shape), fit)
        rms, radius = cloud_rms * scale, scale * fit.radius
        jac["radius"] = None if jac["radius"] is None else scale * jac["radius"]
        centre = np.mean([f.fit.centre for f in on], axis=0)
        turns = 2.0 if families[main].symmetric else 1.0   # up/down-symmetric: mod π
        angles = turns * np.array([f.fit.angle for f in on])
        angle = float(np.arctan2(np.mean(np.sin(angles)), np.mean(np.cos(angles)))) / turns
        table = [f.values() for f in on]
        spread = {k: float(np.std([t[k] for t in table], ddof=1)) for k in table[0]}
        if families[main].dimension == 1:
            spread["c0_bar"] = None
        sig = {k: None if jac[k] is None else max(jac[k], spread[k] / math.sqrt(len(on)))
               for k in jac}
    values = {"v": shape.v, "delta_a": shape.reduced_area_difference, "c0_bar": shape.c0_bar,
              "radius": radius, "centre": [float(x) for x in centre], "rms_distance": rms,
              "axis_angle": float(np.degrees(angle) % (180.0 if families[main].symmetric
                                                       else 360.0))}
    uncertainty = {**sig, "jacobian": jac, "spread": spread, "frames_used": len(on)}
    res = FitResult(model, alpha, c0, main, shape, values, uncertainty, results)
    if stability:
        from vesfem.fitting.placement import stability_verdict

        res.extra["stable"] = stability_verdict(shape)
    if alpha is not None:
        from vesfem.fitting.placement import placement

        res.extra["placement"] = placement(shape.v, shape.m, shape.c0_bar, alpha, c0,
                                           budding=budding, db=db)
    return res


def _cloud(on: list[FrameResult]) -> Outline:
    """The pooled normalised points of :func:`_mean_shape_fit`, as an Outline."""
    pts = np.vstack([to_model_frame(f.outline.points, f.fit.centre, f.fit.radius, f.fit.angle)
                     for f in on])[:, ::-1] * np.array([1.0, -1.0])
    return Outline(pts, 0.0, True)
