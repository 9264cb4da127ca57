"""Outline validation (one ParameterError naming the problem), the pose map, and the
mapping of a fitted ΔA state to the other models ((4.3), (4.13))."""
from __future__ import annotations

import numpy as np
import pytest

from vesfem.core.errors import ParameterError
from vesfem.fitting.geometry import outline, to_image, to_model_frame
from vesfem.fitting.placement import ade_m0, placement
from vesfem.fitting.solved import in_model

CIRCLE = np.column_stack([np.cos(t := np.linspace(0, 2 * np.pi, 60, endpoint=False)),
                          np.sin(t)])


@pytest.mark.parametrize("points, said", [
    (CIRCLE[:19], "at least 20 distinct points, got 19"),
    (CIRCLE[:35], "the outline is open"),
    (np.column_stack([np.sin(2 * t), np.sin(t)]), "intersects itself"),
    (np.column_stack([t, 2 * t]), "enclose no area"),
    (np.where(np.arange(60)[:, None] == 7, np.nan, CIRCLE), "finite"),
])
def test_a_bad_outline_is_one_error_naming_the_problem(points, said):
    with pytest.raises(ParameterError, match=said) as e:
        outline(points, "frame 3")
    assert str(e.value).startswith("frame 3:") and "\n" not in str(e.value)


def test_a_missing_arc_is_a_partial_outline_started_after_the_gap():
    o = outline(np.roll(CIRCLE, 7, axis=0)[:48])
    assert o.partial and 0.15 < o.gap < 0.3
    assert not outline(CIRCLE).partial


def test_the_pose_map_inverts():
    rng = np.random.default_rng(0)
    q = rng.normal(size=(30, 2))
    back = to_model_frame(to_image(q, (3.0, -1.0), 2.5, 0.7), (3.0, -1.0), 2.5, 0.7)
    assert np.allclose(back, q, atol=1e-12)
    axis = to_image(np.array([[0.0, 1.0]]), (0.0, 0.0), 1.0, 0.7)[0]   # +z along the angle
    assert np.allclose(axis, [np.cos(0.7), np.sin(0.7)])


@pytest.mark.parametrize("model", ["sc", "ade"])
def test_the_fitted_da_pear_is_the_same_contour_in_the_other_models(truths, model):
    """SC at c0 = c̄0 (4.3), ADE at m0 = m + 2c̄0/α (4.13): the solver gives back the
    same Δa and c̄0 at that state."""
    pear = truths["pear"]
    other = in_model(pear, model, alpha=3.0)
    assert other.model.name == model
    assert other.reduced_area_difference == pytest.approx(pear.reduced_area_difference, abs=1e-6)
    assert other.c0_bar == pytest.approx(pear.c0_bar, abs=1e-5)
    if model == "ade":
        assert other.model.m0 == pytest.approx(ade_m0(pear.m, pear.c0_bar, 3.0))


def test_a_budded_state_lies_below_the_vesiculation_line(truths):
    s = truths["budded"]
    out = placement(s.v, s.m, s.c0_bar, alpha=3.0)
    assert out["m0"] == pytest.approx(ade_m0(s.m, s.c0_bar, 3.0))
    assert out["distance_to"]["L_pear"] < 0 and out["phase"] is None
    assert placement(s.v, s.m, s.c0_bar + 100.0, alpha=3.0)["phase"] == "vesiculated"


def test_the_pear_is_a_da_minimum_and_an_sc_saddle(truths):
    """The verdict is the chosen model's: the ΔA pear is stable against every m ≤ 6 at
    fixed Δa, the same contour as an SC shape at c0 = c̄0 is unstable to m = 0 (the SC
    pear is the saddle between prolate and budded shape)."""
    from vesfem.fitting.placement import stability_verdict

    pear = truths["pear"]
    assert stability_verdict(in_model(pear, "da"))["stable"] is True
    sc = stability_verdict(in_model(pear, "sc"))
    assert sc["stable"] is False and [u["m"] for u in sc["unstable_modes"]] == [0]
