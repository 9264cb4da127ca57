"""Parameter recovery from synthetic outlines of the solver's own shapes: turned, shifted,
scaled and noised single frames, and series of frames wiggled by thermal-like modes; each
branch found by ``branch="auto"`` and its v, Δa, c̄0 (pears), R_A, centre and axis within
the reported uncertainty.  (A single wiggled frame is not asked to: the part of its
wiggle the fit absorbs is a change of shape, which only the spread of a series shows.)"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vesfem.fitting.ensemble import fit_outlines
from vesfem.fitting.synthetic import section_of_shape, synthetic_outline

POSE = {"centre": (12.0, -3.0), "radius": 7.5, "angle": 2.2}
#: recovery within this many reported sigmas
K = 3.0
#: the rms of the thermal-like wiggle of a series' frames (R_A units)
WIGGLE = 0.004
BRANCHES = ["prolate", "oblate", "stomatocyte", "pear", "budded"]


def _outline(shape, seed, **kw):
    args = {**POSE, "n_points": 240, "wiggle": 0.0, "noise": 0.02, **kw}
    return synthetic_outline(section_of_shape(shape), rng=seed, **args)


def _assert_recovered(out, shape, frame_sigma_v=0.01):
    u = out["uncertainty"]
    truth = {"v": shape.v, "delta_a": shape.reduced_area_difference,
             "radius": POSE["radius"]}
    if shape.branch in ("pear", "budded"):   # c̄0 is fixed by the outline on pears only
        truth["c0_bar"] = shape.c0_bar
    for key, x in truth.items():
        assert 0 < u[key] < (frame_sigma_v if key == "v" else 0.05 * max(1.0, abs(x))), (key, u)
        assert abs(out[key] - x) <= K * u[key], (key, out[key], x, u[key])


@pytest.fixture(scope="module")
def single(truths):
    """The fit (branch "auto") of one noised outline of each branch, made when asked."""
    made = {}

    def fit(branch):
        if branch not in made:
            made[branch] = fit_outlines(_outline(truths[branch], 1)).to_json()
        return made[branch]
    return fit


@pytest.mark.parametrize("branch", BRANCHES)
def test_one_outline_recovers_the_state(truths, single, branch):
    shape = truths[branch]
    out = single(branch)
    assert out["branch"] == branch, out["frames"][0]["branches_tried"]
    _assert_recovered(out, shape)
    assert np.allclose(out["centre"], POSE["centre"], atol=0.01 * POSE["radius"])
    period = 180.0 if branch in ("prolate", "oblate") else 360.0
    turn = (out["axis_angle"] - math.degrees(POSE["angle"])) % period
    assert min(turn, period - turn) < 1.0, out["axis_angle"]
    assert 0.8 * 0.02 < out["rms_distance"] < 1.1 * 0.02   # the noise
    assert out["stable"] is not None


@pytest.mark.parametrize("branch", BRANCHES)
def test_a_wiggled_series_recovers_the_state(truths, branch):
    shape = truths[branch]
    fit = fit_outlines([(f"f{k}", _outline(shape, 40 + k, wiggle=WIGGLE)) for k in range(6)],
                       branch=branch)
    out = fit.to_json()
    assert out["branch"] == branch and out["uncertainty"]["frames_used"] == 6
    _assert_recovered(out, shape)
    frame_v = [f["v"] for f in out["frames"]]
    assert min(frame_v) < out["v"] < max(frame_v)


def test_the_area_and_volume_are_the_solved_shapes(single):
    out = single("prolate")
    r = out["radius"]
    assert out["area"] == pytest.approx(4 * math.pi * r * r)
    assert out["volume"] == pytest.approx(out["v"] * 4 * math.pi * r**3 / 3)
    assert out["m"] == pytest.approx(4 * math.pi * out["delta_a"])


def test_a_partial_outline_still_recovers_the_state(truths):
    shape = truths["pear"]
    fit = fit_outlines(_outline(shape, 3, missing=0.2))
    out = fit.to_json()
    assert out["frames"][0]["partial"] is True
    assert out["branch"] == "pear"
    _assert_recovered(out, shape)


def test_a_series_gives_mean_spread_and_rejects_frames_with_reasons(truths):
    """Six wiggled frames of one prolate, plus a frame of another size (an outlier), a
    square (not a vesicle) and a frame of 12 points (broken): those three rejected, each
    with its reason; the series' state within its uncertainty, which is at least the
    spread over frames / √n."""
    shape = truths["prolate"]
    frames = [(f"f{k}", _outline(shape, 10 + k, wiggle=0.01)) for k in range(6)]
    t = np.linspace(0, 1, 200, endpoint=False)
    side = np.column_stack([t, np.zeros_like(t)])
    square = 8.0 * np.vstack([side, side[:, ::-1] * [-1, 1] + [1, 0],
                              1 - side, side[:, ::-1] * [1, -1] + [0, 1]])
    frames.insert(3, ("big", _outline(shape, 30, radius=1.6 * POSE["radius"])))
    frames.insert(5, ("square", square))
    frames.append(("few", _outline(shape, 31, n_points=12)))
    fit = fit_outlines(frames, branch="prolate")
    out = fit.to_json()
    why = {f["frame"]: f["rejected"] for f in out["frames"]}
    assert why["big"].startswith("outlier: radius"), why["big"]
    assert why["square"].startswith("not a vesicle outline"), why["square"]
    assert why["few"].startswith("broken outline") and "at least 20" in why["few"]
    assert [k for k, w in why.items() if w is None] == [f"f{k}" for k in range(6)]
    u = out["uncertainty"]
    assert u["frames_used"] == 6
    for key in ("v", "delta_a", "radius"):
        assert u[key] >= u["spread"][key] / math.sqrt(6) > 0
    _assert_recovered(out, shape)
