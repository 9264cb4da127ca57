"""The (v, c0) diagram: lines joined across sections, regions from solved rows, every
section saved as it finishes and read back (not traced again) on a rerun."""
import pytest

from vesfem.phases.plane import diagram
from vesfem.phases.plane.diagram import lines_of, plane_diagram, regions_of


def _section(c0, volumes):
    """A section document of the shape traced_section returns, its numbers made from c0
    (a line D^ob at v = 0.65 + 0.01 c0, a fold M^sto at 0.66 − 0.02 c0)."""
    return {"model": "sc", "c0": c0, "branches": {}, "branch_ends": {}, "missing": {},
            "transitions": [{"name": "D^ob", "v": 0.65 + 0.01 * c0, "from": "prolate",
                             "to": "oblate", "order": 1, "energy_over_8pi": 1.8}],
            "branch_points": [{"name": "M^sto", "kind": "fold", "branch": "stomatocyte",
                               "v": 0.66 - 0.02 * c0, "energy_over_8pi": 1.96}],
            "rows": [{"v": v, "prolate": 1.0 + v * c0, "oblate": 1.0 + 0.5 * v,
                      "stomatocyte": None} for v in volumes]}


def test_lines_join_each_name_across_c0():
    sections = [_section(c0, [0.6, 0.7]) for c0 in (1.0, -1.0, 0.0)]
    lines = {line["name"]: line for line in lines_of(sections)}
    assert lines["D^ob"]["kind"] == "first-order" and lines["M^sto"]["kind"] == "fold"
    assert lines["D^ob"]["points"] == [[0.64, -1.0], [0.65, 0.0], [0.66, 1.0]]
    assert [p[1] for p in lines["M^sto"]["points"]] == [-1.0, 0.0, 1.0]


def test_regions_take_the_lowest_solved_branch():
    (low, high) = regions_of([_section(1.0, [0.2, 0.9])])
    assert (low["phase"], high["phase"]) == ("oblate", "oblate")
    (neg,) = regions_of([_section(-1.0, [0.9])])
    assert neg["phase"] == "prolate" and neg["energy_over_8pi"] == pytest.approx(0.1)
    assert neg["stable_all_m"] is None                 # no verdict in the row
    section = _section(-1.0, [0.9])
    section["rows"][0]["verdicts"] = {"prolate": {"stable_all_m": False,
                                                  "lowest_nonaxisymmetric": {"m": 2}},
                                      "oblate": {"stable_all_m": True,
                                                 "lowest_nonaxisymmetric": {"m": 3}}}
    (neg,) = regions_of([section])
    assert neg["stable_all_m"] is False and neg["lowest_nonaxisymmetric"] == {"m": 2}


def test_a_rerun_reads_the_sections_back(monkeypatch, tmp_path):
    calls = []

    def fake(c0, volumes, **kwargs):
        calls.append(c0)
        return _section(c0, volumes)

    monkeypatch.setattr(diagram, "traced_section", fake)
    db = tmp_path / "plane.sqlite"
    first = plane_diagram([0.0, -1.0], [0.6, 0.7], workers=1, db=db)
    assert sorted(calls) == [-1.0, 0.0] and first["reused"] == []
    again = plane_diagram([0.0, -1.0, 1.0], [0.6, 0.7], workers=1, db=db)
    assert sorted(calls) == [-1.0, 0.0, 1.0]            # only the new c0 was traced
    assert again["reused"] == [-1.0, 0.0]
    assert again["sections"][:2] == first["sections"]
    plane_diagram([0.0], [0.6, 0.8], workers=1, db=db)  # other volumes: traced again
    assert calls[-1] == 0.0 and len(calls) == 4


def test_other_branches_are_not_reused(monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(diagram, "traced_section",
                        lambda c0, volumes, **kw: calls.append(kw["branches"])
                        or _section(c0, volumes))
    db = tmp_path / "plane.sqlite"
    plane_diagram([0.0], [0.6, 0.7], workers=1, db=db, branches=("prolate",))
    plane_diagram([0.0], [0.6, 0.7], workers=1, db=db, branches=("prolate", "oblate"))
    plane_diagram([0.0], [0.6, 0.7], workers=1, db=db, branches=("prolate",))
    assert calls == [("prolate",), ("prolate", "oblate")]
