"""Points of a sweep, vesfem.sweeps.grid: value specs, grids, point lists, chains, keys."""
from __future__ import annotations

import json
import math

import pytest

from vesfem.core.errors import ParameterError
from vesfem.core.units import radius_of_volume
from vesfem.sweeps import grid as g

LABELS = {"v": "--v", "c0": "--c0", "excess_area": "--excess-area", "volume": "--volume",
          "m": "--m", "delta_a": "--delta-a", "m0": "--m0", "alpha": "--alpha"}


def test_value_specs():
    assert g.parse_values("0.9", "v") == [0.9]
    values = g.parse_values("0.95:0.6:36", "v")
    assert len(values) == 36 and values[0] == 0.95 and values[-1] == 0.6
    assert values[1] == 0.94 and values == sorted(values, reverse=True)   # rounded to 12 digits
    assert g.parse_values("0:2:5", "c0") == [0.0, 0.5, 1.0, 1.5, 2.0]
    assert g.parse_values("0.9, 0.8,0.7", "v") == [0.9, 0.8, 0.7]
    assert g.parse_values(0.5, "c0") == [0.5]
    assert g.parse_values([1, 2.5], "c0") == [1.0, 2.5]
    assert g.parse_values("3:3:1", "c0") == [3.0]


@pytest.mark.parametrize("spec", ["0.9:0.8", "a", "0.9:0.8:0", "1:2:x", "nan", "0.9,,0.8",
                                  "0.9,0.9", "1:2:1", "inf:1:3", [], [True], {"a": 1}])
def test_bad_specs_name_the_option(spec):
    with pytest.raises(ParameterError, match="^--c0"):
        g.parse_values(spec, "--c0")


@pytest.mark.parametrize("model, grid, match", [
    ("sc", {"v": "0.9:1.2:4"}, "--v must be in \\(0, 1\\], got 1.1"),
    ("sc", {"v": "0.9", "volume": "272"}, "either --v/--c0 .* or --volume/--excess-area"),
    ("sc", {"volume": "-1", "excess_area": "0.1"}, "--volume must be > 0"),
    ("sc", {"volume": "272", "excess_area": "-0.1"}, "--excess-area must be >= 0"),
    ("sc", {"volume": "272"}, "needs --excess-area"),
    ("sc", {"v": "0.9", "m0": "13"}, "--m0 does not belong to the sc model"),
    ("da", {"v": "0.9"}, "the da model needs --m"),
    ("da", {"v": "0.9", "m": "13", "delta_a": "1.05"}, "either --m or --delta-a"),
    ("da", {"volume": "272", "excess_area": "0.1"}, "no C0 = 1 units"),
    ("ade", {"v": "0.9", "m0": "13"}, "needs --alpha"),
    ("ade", {"v": "0.9", "m0": "13", "alpha": "0:1:3"}, "--alpha must be > 0"),
    ("sc", {"v": "0.9", "kappa": "1"}, "unknown parameter 'kappa'"),
    ("sc", {"v": "0.9:0.6:200000"}, "N in START:STOP:N must lie in 1..100000"),
    ("sc", {"v": "0.9:0.6:400", "c0": "0:1:400"}, "160000 points: a sweep has at most"),
    ("sc", {"v": "1.0"}, "v = 1 is the sphere"),
    ("sc", {}, "at least one parameter"),
])
def test_bad_grids_name_the_option(model, grid, match):
    with pytest.raises(ParameterError, match=match):
        g.grid_points(model, "prolate", grid, LABELS)


def test_branch_is_checked():
    with pytest.raises(ParameterError, match="branch must be one of"):
        g.grid_points("sc", "banana", {"v": 0.9})
    with pytest.raises(ParameterError, match="sphere branch needs v = 1"):
        g.grid_points("sc", "sphere", {"v": [1.0, 0.9]})
    assert g.grid_points("sc", "sphere", {"v": 1.0, "c0": "0:1:3"})[2] == {"v": 1.0, "c0": 1.0}


def test_grid_points_are_normalized():
    pts = g.grid_points("sc", "prolate", {"v": "0.9:0.8:2", "c0": [0, 1]})
    assert pts == [{"v": 0.9, "c0": 0.0}, {"v": 0.9, "c0": 1.0},
                   {"v": 0.8, "c0": 0.0}, {"v": 0.8, "c0": 1.0}]
    assert g.grid_points("sc", "prolate", {"v": 0.9}) == [{"v": 0.9, "c0": 0.0}]
    (da,) = g.grid_points("da", "prolate", {"v": 0.9, "delta_a": 1.05})
    assert da == {"v": 0.9, "m": pytest.approx(4 * math.pi * 1.05, rel=1e-10)}
    (c0,) = g.grid_points("sc", "oblate", {"volume": 272, "excess_area": 0.1})
    m = g.model_of("sc", c0)
    assert m.v == pytest.approx(1.1 ** -1.5)
    assert m.c0 == pytest.approx(radius_of_volume(272) * 1.1 ** 0.5, rel=1e-12)
    both = g.derived({"v": 0.9, "c0": 2.0})
    assert both["volume"] == pytest.approx(4 * math.pi * 0.9 * 8 / 3)
    assert g.derived({"v": 0.9, "c0": 0.0})["volume"] is None


def test_point_lists():
    pts = g.list_points("sc", "prolate", [{"v": 0.9, "c0": 1}, {"v": 0.8, "c0": 1}])
    assert pts == [{"v": 0.9, "c0": 1.0}, {"v": 0.8, "c0": 1.0}]
    with pytest.raises(ParameterError, match="every point names the same parameters"):
        g.list_points("sc", "prolate", [{"v": 0.9, "c0": 1}, {"v": 0.8}])
    with pytest.raises(ParameterError, match="point 1: --v must be a finite number"):
        g.list_points("sc", "prolate", [{"v": 0.9}, {"v": "x"}], LABELS)
    with pytest.raises(ParameterError, match="same point is given twice"):
        g.list_points("sc", "prolate", [{"v": 0.9}, {"v": 0.9, "c0": 0}][:1] * 2)
    with pytest.raises(ParameterError, match="at least one point"):
        g.list_points("sc", "prolate", [])
    with pytest.raises(ParameterError, match="point 0 must map"):
        g.list_points("sc", "prolate", [0.9])


def test_chains_group_along_one_parameter():
    pts = g.grid_points("sc", "prolate", {"c0": [0, 1], "v": "0.9:0.7:5"})
    chains = g.chains(pts, "v")
    assert [c.fixed for c in chains] == [(("c0", 0.0),), (("c0", 1.0),)]
    assert chains[1].values == (0.9, 0.85, 0.8, 0.75, 0.7)
    assert [pts[i] for i in chains[1].indices] == [{"v": x, "c0": 1.0} for x in chains[1].values]
    assert chains[0].name == "v at c0=0"
    split = g.chains(pts, "v", 2)
    assert [len(c.indices) for c in split] == [2, 2, 1, 2, 2, 1]
    assert len(g.chains(pts, "c0")) == 5
    with pytest.raises(ParameterError, match="chain parameter --m0 is not a parameter"):
        g.chains(pts, "m0", labels=LABELS)
    with pytest.raises(ParameterError, match="chain length must be an integer >= 1"):
        g.chains(pts, "v", 0)


def test_point_keys_are_canonical():
    a = g.point_key("sc", "prolate", {"v": 0.9, "c0": 1.0}, {"tol": 1e-7})
    b = g.point_key("sc", "prolate", {"c0": 1.0, "v": 0.9}, {"tol": 1e-7})
    assert a == b and json.loads(a)["units"] == "R_A"
    assert a != g.point_key("sc", "prolate", {"v": 0.9, "c0": 1.0}, {"tol": 1e-8})
    assert a != g.point_key("sc", "oblate", {"v": 0.9, "c0": 1.0}, {"tol": 1e-7})
    assert json.loads(g.point_key("sc", "oblate", {"volume": 272.0, "excess_area": 0.1},
                                  {"tol": 1e-7}))["units"] == "C0"
