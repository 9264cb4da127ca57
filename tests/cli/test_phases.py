"""vesfem.cli.phases: the fixed-volume phase sequence and the phase diagram (C0 = 1 units)."""
from __future__ import annotations

import json
import math
import shutil

import pytest

from tests.cli.helpers import assert_one_line_error, run


@pytest.mark.slow   # the V = 272 sweep of tests/conftest.py takes about half a minute
def test_phases_json_from_its_database(sweep272, tmp_path):
    """vesfem phases resumes from a results database and prints the documented keys."""
    _, path = sweep272
    copy = tmp_path / "phases.sqlite"   # the command may write to its database
    shutil.copy(path, copy)
    res = run("phases", "--model", "sc", "--volume", "272", "--excess-area", "0:0.35",
              "--step", "0.01", "--necks", "8", "--db", copy, "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert {"model", "volume", "radius_v", "excess_area", "transitions", "points",
            "complete", "failed"} <= set(out)
    assert out["complete"]
    assert out["radius_v"] == pytest.approx((3 * 272 / (4 * math.pi)) ** (1 / 3))  # V = 4πR_V³/3
    pairs = [(t["from"], t["to"]) for t in out["transitions"]]
    assert pairs == [("S", "E"), ("E", "N"), ("N", "S+s"), ("S+s", "E+s"), ("E+s", "S+d2"),
                     ("S+d2", "S+2s")]
    assert {"delta", "from", "to", "order"} <= set(out["transitions"][0])
    assert {"phase", "delta", "energy", "sigma", "p"} <= set(out["points"][0])
    deltas = [q["delta"] for q in out["points"]]
    assert deltas == sorted(deltas)


@pytest.mark.parametrize("args, word", [
    (["--volume", "272", "--excess-area", "0.3:0.1"], "excess-area"),
    (["--volume", "272", "--excess-area", "0.1"], "excess-area"),
    (["--volume", "-5"], "volume"),
    (["--volume", "272", "--model", "da"], "model"),
    (["--volume", "272", "--step", "0"], "step"),
    (["--volume", "272", "--necks", "2"], "necks"),
    (["--volume", "272", "--picture", "e.jpg"], "--picture"),
    ([], "--volume"),
    (["--c0", "3"], "--v"),
    (["--v", "0.8,0.9"], "--c0"),
    (["--c0", "3", "--v", "0.4:0.9:4"], "--v"),
    (["--c0", "3", "--v", "0.8"], "--v"),
    (["--c0", "nan", "--v", "0.8,0.9"], "c0"),
    (["--c0", "-1", "--v", "0.45:0.9:4"], "--v"),
    (["--c0", "3", "--v", "0.8,0.9", "--volume", "272"], "--volume"),
    (["--c0", "3", "--v", "0.8,0.9", "--picture", "f.svg"], "--picture"),
])
def test_phases_bad_input(args, word):
    assert_one_line_error(run("phases", *args), 2, word)


def test_fixed_c0_section_prints_the_computed_section(monkeypatch, tmp_path):
    """--c0 > 0 runs the traced section too (with the pear path) at (c0, the parsed
    volumes) and prints what it returns, with the picture of its branches."""
    from vesfem.phases.plane import section

    section_out = {"model": "sc", "c0": 3.0,
                   "branches": {"prolate": [[0.8, 0.3], [0.9, 0.2]], "pear": [],
                                "budded": [[0.8, 0.25], [0.9, 0.3]]},
                   "transitions": [{"name": "D^pear", "v": 0.85, "from": "prolate",
                                    "to": "budded", "order": 1, "energy_over_8pi": 0.27}],
                   "branch_points": [], "rows": [],
                   "missing": {"stomatocyte": "it turned back"}}
    seen = {}

    def fake(c0, volumes, **kwargs):
        seen["args"] = (c0, list(volumes))
        return dict(section_out)

    monkeypatch.setattr(section, "traced_section", fake)
    picture = tmp_path / "s.png"
    r = run("phases", "--c0", "3", "--v", "0.9,0.8", "--picture", picture, "--json")
    assert r.exit_code == 0, r.output
    assert seen["args"] == (3.0, [0.8, 0.9])
    out = json.loads(r.stdout)
    assert out["transitions"] == section_out["transitions"]
    assert out["picture"] == str(picture) and picture.stat().st_size > 0
    text = run("phases", "--c0", "3", "--v", "0.8,0.9")
    assert "D^pear" in text.stdout and "no stomatocyte branch: it turned back" in text.stdout


def test_section_at_nonpositive_c0_is_traced(monkeypatch, tmp_path):
    """--c0 <= 0 runs the traced section (prolate, oblate, stomatocyte) at (c0, the
    parsed volumes, down to v = 0.5) and draws its branches."""
    from vesfem.phases.plane import section

    section_out = {"model": "sc", "c0": 0.0,
                   "branches": {"oblate": [[0.55, 2.1], [0.7, 1.7]],
                                "stomatocyte": [[0.55, 1.98], [0.66, 1.96], [0.6, 2.0]]},
                   "transitions": [{"name": "D^sto", "v": 0.59, "from": "oblate",
                                    "to": "stomatocyte", "order": 1,
                                    "energy_over_8pi": 1.98}],
                   "branch_points": [{"name": "M^sto", "kind": "fold",
                                      "branch": "stomatocyte", "v": 0.66,
                                      "energy_over_8pi": 1.96}], "rows": [], "missing": {}}
    seen = {}

    def fake(c0, volumes, **kwargs):
        seen["args"] = (c0, list(volumes))
        return dict(section_out)

    monkeypatch.setattr(section, "traced_section", fake)
    picture = tmp_path / "s.png"
    r = run("phases", "--c0", "0", "--v", "0.5:0.7:3", "--picture", picture, "--json")
    assert r.exit_code == 0, r.output
    assert seen["args"] == (0.0, [0.5, 0.6, 0.7])
    out = json.loads(r.stdout)
    assert out["branch_points"] == section_out["branch_points"]
    assert picture.stat().st_size > 0


def test_plane_diagram_prints_lines_and_draws_them(monkeypatch, tmp_path):
    """--plane v,c0 runs plane_diagram at the parsed c0 values and volumes and prints
    and draws what it returns."""
    from vesfem.phases.plane import diagram

    seen = {}

    def fake(c0_values, volumes, **kwargs):
        seen["args"] = (list(c0_values), list(volumes), kwargs["workers"])
        return {"model": "sc", "plane": "v,c0", "sections": [], "reused": [],
                "lines": [{"name": "D^ob", "kind": "first-order",
                           "points": [[0.64, -1.0], [0.65, 0.0]]}],
                "regions": [{"v": 0.6, "c0": 0.0, "phase": "oblate",
                             "energy_over_8pi": 1.9},
                            {"v": 0.7, "c0": 0.0, "phase": "prolate",
                             "energy_over_8pi": 1.7}]}

    monkeypatch.setattr(diagram, "plane_diagram", fake)
    picture = tmp_path / "sbl.png"
    r = run("phase-diagram", "--model", "sc", "--plane", "v,c0", "--v", "0.6:0.7:2",
            "--c0", "-1:0:2", "--workers", "1", "--picture", picture, "--json")
    assert r.exit_code == 0, r.output
    assert seen["args"] == ([-1.0, 0.0], [0.6, 0.7], 1)
    out = json.loads(r.stdout)
    assert out["lines"][0]["points"] == [[0.64, -1.0], [0.65, 0.0]]
    assert picture.stat().st_size > 0


@pytest.mark.parametrize("args, word", [
    (["--plane", "v,m0"], "--plane"),
    (["--plane", "v,c0", "--model", "ade"], "--plane"),
    (["--plane", "v,c0", "--v", "0.3:0.9:3", "--c0", "0,1"], "--v"),
    (["--plane", "v,c0", "--v", "0.6:0.9:3", "--c0", "abc"], "--c0"),
    (["--plane", "v,c0", "--v", "0.6:0.9:3", "--c0", "0,1", "--workers", "0"], "--workers"),
    (["--model", "ade", "--c0", "abc"], "--c0"),
])
def test_plane_diagram_bad_input(args, word):
    assert_one_line_error(run("phase-diagram", *args), 2, word)


def test_phase_diagram_json():
    """vesfem phase-diagram: the documented keys and H_2 = (2^(1/3) − 1, 2·2^(1/3)) (Table 3.1)."""
    res = run("phase-diagram", "--n-max", "2", "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert {"units", "radius_v_range", "delta_max", "n_max", "boundaries", "special_points",
            "grey_region", "numeric"} <= set(out)
    h2 = next(p for p in out["special_points"] if p["name"] == "H_2")
    assert (h2["delta"], h2["radius_v"]) == pytest.approx((2 ** (1 / 3) - 1, 2 * 2 ** (1 / 3)))
    # first- and second-order phase boundaries, and kissing curves (no order)
    assert all(b["order"] in (1, 2) or b["name"].startswith("kissing") for b in out["boundaries"])


@pytest.mark.parametrize("args, word", [
    (["--radius-v", "3:2"], "radius-v"), (["--radius-v", "3"], "radius-v"),
    (["--delta-max", "2"], "delta-max"), (["--n-max", "0"], "n-max"),
    (["--volume", "-1"], "volume")])
def test_phase_diagram_bad_input(args, word):
    assert_one_line_error(run("phase-diagram", *args), 2, word)
