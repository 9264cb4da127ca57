"""What the explorer reads from a results database (vesfem.explorer.gather, records):
the budding diagram with its stored branches mapped to (m0, W) by (4.13)-(4.14), the
sweeps, the fixed-volume sequence; each shape's record (its outline keeps the volume,
its H is the solver's, its command solves it again); the competing shapes at a state;
the ΔA and ADE planes beyond budding from their stored documents; and the databases with
nothing to draw."""
from __future__ import annotations

import json
import math
import shlex
import sqlite3
import zlib

import numpy as np
import pytest

from tests.cli.helpers import run, solve_json
from tests.explorer.conftest import ALPHA, PLANE, SWEEP_V, VOLUME, V
from vesfem.core.errors import ParameterError
from vesfem.explorer.figures import diagram_figure
from vesfem.explorer.gather import gather
from vesfem.explorer.records import POINTS, outline_record, shape_record
from vesfem.io.database import open_db
from vesfem.io.diagram_store import load_diagrams
from vesfem.io.shape_codec import decode_shapes
from vesfem.phases.ade_plane.ade_plane import transition_name
from vesfem.phases.budding.point import EnergyBranch
from vesfem.phases.fixed_volume.candidates import PhasePoint
from vesfem.phases.fixed_volume.store import load_phase_points
from vesfem.phases.plane.diagram import lines_of, regions_of
from vesfem.sweeps.results import load_results

EIGHT_PI = 8.0 * math.pi


@pytest.fixture(scope="module")
def data(explorer_db):
    return gather(explorer_db)


def _diagram(data, kind):
    found = [d for d in data["diagrams"] if d["kind"] == kind]
    assert len(found) == 1, [d["title"] for d in data["diagrams"]]
    return found[0]


def _stored_branch(db, kind) -> EnergyBranch:
    """The latest stored ``kind`` branch at v = 0.82 (the one a page draws)."""
    with sqlite3.connect(db) as conn:
        blob, = conn.execute("SELECT shapes FROM branches WHERE kind = ? AND v = ? "
                             "ORDER BY finished_at DESC LIMIT 1", (kind, V)).fetchone()
    return EnergyBranch.of(V, kind, decode_shapes(blob))


def test_every_kind_of_diagram_in_the_database_is_gathered(data):
    assert sorted(d["kind"] for d in data["diagrams"]) == ["budding", "plane", "section",
                                                            "section", "sequence", "sweep"]
    ids = [i for d in data["diagrams"] for b in d["branches"] for i in b["shapes"]]
    assert sorted(ids) == list(range(len(data["shapes"])))          # each record drawn once


def test_budding_lines_are_the_stored_document(data, explorer_db):
    doc, = (d.document for d in load_diagrams(explorer_db, "budding"))
    d = _diagram(data, "budding")
    lines = {line["name"]: line for line in d["lines"]}
    for key, name in (("C_pear", "C^pear (continuous budding)"),
                      ("L_pear", "L^pear (vesiculation, 4.26)"),
                      ("L_pear_computed", "L^pear from the necks")):
        (v, m0), = doc[key]
        assert lines[name]["x"] == [pytest.approx(v, rel=1e-9)]
        assert lines[name]["y"] == [pytest.approx(m0, rel=1e-9)]
    assert d["command"] == f"vesfem budding --alpha {ALPHA:g} --c0 0 --v {V:g} --json"


@pytest.mark.parametrize("kind", ["pear", "prolate"])
def test_budding_branches_are_the_stored_shapes_as_ade_shapes(data, explorer_db, kind):
    branch = _stored_branch(explorer_db, kind)
    m0, w = branch.mapped(ALPHA, 0.0)
    drawn, = (b for b in _diagram(data, "budding")["branches"] if b["name"].startswith(kind))
    assert drawn["x"] == pytest.approx(m0, rel=1e-9)
    assert drawn["y"] == pytest.approx(w / EIGHT_PI, rel=1e-9)
    assert [a[0] for a in drawn["at"]] == [V] * m0.size and \
        [a[1] for a in drawn["at"]] == pytest.approx(m0, rel=1e-9)
    records = [data["shapes"][i] for i in drawn["shapes"]]
    assert [r["energy"] for r in records] == pytest.approx(w, rel=1e-9)
    numbers = dict(records[5]["numbers"])
    assert numbers["Δa"] == pytest.approx(branch.shapes[5].reduced_area_difference, rel=1e-9)
    assert numbers["neck radius"] == pytest.approx(branch.shapes[5].neck_radius, rel=1e-9)


def test_a_record_keeps_the_shape(data):
    """The thinned meridian of a pear still encloses v = 0.82 and spans area 4π (R_A = 1),
    starts and ends on the axis and keeps its neck node."""
    pear, = (b for b in _diagram(data, "budding")["branches"] if b["name"].startswith("pear"))
    for index in (pear["shapes"][0], pear["shapes"][-1]):
        piece, = data["shapes"][index]["pieces"]
        r, z = np.array(piece["r"]), np.array(piece["z"])
        assert r.size <= POINTS + 1 and r[0] == 0.0 and r[-1] == 0.0
        volume = abs(np.trapezoid(math.pi * r**2, z))
        area = np.sum(math.pi * (r[1:] + r[:-1]) * np.hypot(np.diff(r), np.diff(z)))
        assert volume / (4.0 * math.pi / 3.0) == pytest.approx(V, rel=3e-3)
        assert area == pytest.approx(4.0 * math.pi, rel=3e-3)
    neck = dict(data["shapes"][pear["shapes"][-1]]["numbers"])["neck radius"]
    assert min(np.array(piece["r"])[1:-1]) == pytest.approx(neck, rel=1e-6)


def test_the_outline_curvature_is_the_solvers(explorer_db):
    """H from a stored (r, z) outline alone (outline_record) is the solver's H of that
    shape (shape_record) at every node both records keep."""
    shape = _stored_branch(explorer_db, "pear").shapes[20]
    solved, = shape_record(shape, 0.0, "E", "")["pieces"]
    point = PhasePoint("N", 1.0, 0.0, 0.0, 0.0, 0.0, (), shape.neck_radius,
                       outline=(shape.r, shape.z))
    outline, = outline_record(point, "")["pieces"]
    h = dict(zip(zip(solved["r"], solved["z"], strict=True), solved["h"], strict=True))
    pairs = [(h[rz], x) for rz, x in zip(zip(outline["r"], outline["z"], strict=True),
                                         outline["h"], strict=True) if rz in h]
    assert len(pairs) > 0.9 * len(outline["h"])
    scale = max(abs(a) for a, _ in pairs)
    assert max(abs(a - b) for a, b in pairs) < 2e-3 * scale


def test_the_command_of_a_shape_solves_it_again(data):
    pear, = (b for b in _diagram(data, "budding")["branches"] if b["name"].startswith("pear"))
    record = data["shapes"][pear["shapes"][len(pear["shapes"]) // 2]]
    words = shlex.split(record["command"])
    assert words[:2] == ["vesfem", "solve"] and words[-1] == "--json"
    out = solve_json(*words[2:-1])
    assert out["energy"] == pytest.approx(record["energy"], rel=1e-6)


def test_competitors_are_the_other_branch_at_the_same_m0(data):
    d = _diagram(data, "budding")
    pear, prolate = sorted(d["branches"], key=lambda b: b["name"])
    lo, hi = min(prolate["coord"]), max(prolate["coord"])
    inside = [k for k, x in enumerate(pear["coord"]) if lo <= x <= hi]
    assert inside
    for k in inside:
        nearest = int(np.argmin(np.abs(np.array(prolate["coord"]) - pear["coord"][k])))
        assert pear["competitors"][k] == [prolate["shapes"][nearest]]
    below = [k for k, x in enumerate(prolate["coord"]) if x < min(pear["coord"])]
    assert below and all(prolate["competitors"][k] == [] for k in below)


def test_sweeps_are_drawn_along_v_with_the_other_branch_competing(data, explorer_db):
    d = _diagram(data, "sweep")
    assert d["x_label"] == "v"
    df = load_results(explorer_db, status="converged")
    for b in d["branches"]:
        branch = b["name"].split(",")[0]
        rows = df[df["branch"] == branch].sort_values("v")
        assert b["x"] == pytest.approx(sorted(float(x) for x in SWEEP_V))
        assert b["y"] == pytest.approx(rows["energy_over_8pi"].tolist(), rel=1e-9)
        assert [data["shapes"][i]["energy"] for i in b["shapes"]] == \
            pytest.approx(rows["energy"].tolist(), rel=1e-9)
    prolate, oblate = sorted(d["branches"], key=lambda b: b["name"], reverse=True)
    assert [c for c, in prolate["competitors"]] == oblate["shapes"]
    assert all(dict(data["shapes"][i]["numbers"])["v"] == x
               for i, x in zip(oblate["shapes"], oblate["x"], strict=True))


def test_the_sequence_has_its_candidates_with_their_stability(data, explorer_db):
    d = _diagram(data, "sequence")
    assert d["command"] == ("vesfem phases --model sc --volume 272 --excess-area 0:0.03 "
                            "--step 0.01 --necks 4 --json")          # as the fixture ran it
    df = load_phase_points(explorer_db, volume=VOLUME)
    for b in d["branches"]:
        rows = df[df["label"] == b["name"]].sort_values("delta")
        assert b["x"] == pytest.approx(rows["delta"].tolist(), rel=1e-9)
        assert [data["shapes"][i]["energy"] for i in b["shapes"]] == \
            pytest.approx(rows["energy"].tolist(), rel=1e-9)
    with sqlite3.connect(explorer_db) as conn:
        blob, = conn.execute("SELECT points FROM candidates WHERE label = 'E'").fetchone()
    stored = PhasePoint.from_summary(json.loads(zlib.decompress(blob))[0])
    euler, = (b for b in d["branches"] if b["name"] == "E")
    record = data["shapes"][euler["shapes"][0]]
    assert record["stability"] == [[m, pytest.approx(x, rel=1e-9)]
                                   for m, x in stored.nonaxisymmetric]
    two, = (b for b in d["branches"] if b["name"] == "S+s")
    record = data["shapes"][two["shapes"][0]]
    numbers = dict(record["numbers"])
    assert [1.0 / piece["h"][0] for piece in record["pieces"]] == pytest.approx(
        [numbers["sphere 1 radius"], numbers["sphere 2 radius"]], rel=1e-5)   # H = 1/R
    lowest = [line for line in d["lines"] if line["name"] == "lowest"]
    assert lowest and lowest[0]["x"] == sorted(lowest[0]["x"])


def _drawn_at(line: dict, points) -> None:
    """The drawn line passes through ``points`` ([x, y] each; the page keeps 10 digits)."""
    np.testing.assert_allclose(np.array([line["x"], line["y"]]).T, np.array(points),
                               rtol=1e-9)


def test_each_traced_section_is_drawn_from_its_document(data, explorer_db):
    """A section diagram per stored plane section: each branch's path, each transition
    and branch point at its (v, E/8π), and the rows' solved energies."""
    docs = {d.document["c0"]: d for d in load_diagrams(explorer_db, "plane-section")}
    assert sorted(docs) == sorted(PLANE[0])
    drawn = [d for d in data["diagrams"] if d["kind"] == "section"]
    for d in drawn:
        stored = next(s for c0, s in docs.items() if d["title"] == f"SC section at c0 = "
                      f"{c0:g} (R_A = 1)")
        doc, lines = stored.document, {line["name"]: line for line in d["lines"]}
        assert d["command"] == stored.command and d["branches"] == []
        for name, pts in doc["branches"].items():
            _drawn_at(lines[name], pts)
            rows = [r for r in doc["rows"] if r[name] is not None]
            assert lines[f"{name}, solved at the rows"]["y"] == pytest.approx(
                [r[name] for r in rows], rel=1e-9)
        for t in doc["transitions"] + doc["branch_points"]:
            _drawn_at(lines[t["name"]], [[t["v"], t["energy_over_8pi"]]])
    assert len(drawn) == len(docs)
    (d_ob,) = [t for t in docs[0.0].document["transitions"] if t["name"] == "D^ob"]
    assert 0.6 < d_ob["v"] < 0.7      # the prolate/oblate crossing of c0 = 0 is in range


def test_the_sections_of_one_grid_make_the_plane_diagram(data, explorer_db):
    """The (v, c0) diagram of the stored sections: the lines of
    :func:`~vesfem.phases.plane.diagram.lines_of` and the lowest solved branch per row."""
    docs = [d.document for d in load_diagrams(explorer_db, "plane-section")]
    d = _diagram(data, "plane")
    lines = {line["name"]: line for line in d["lines"]}
    for line in lines_of(docs):
        _drawn_at(lines[line["name"]], line["points"])
    regions = regions_of(docs)
    assert sum(len(line["x"]) for name, line in lines.items()
               if name.startswith("lowest: ")) == len(regions) == 4
    assert {name.removeprefix("lowest: ") for name in lines if name.startswith("lowest")} \
        == {r["phase"] for r in regions}


# --- the ΔA (v, Δa) and ADE (v, m0) planes beyond budding ----------------------------
#: The settings of tests/cli/test_ade_plane.py and tests/phases/ade_plane (v = 0.64, necks
#: closed to 0.05 R_A): the families are the rows of the run's database that they read.
PLANES = {"da-plane": ["--model", "da", "--plane", "v,delta-a"],
          "ade-plane": ["--model", "ade", "--plane", "v,m0", "--alpha", "4"]}
SAME = ["--v", "0.64", "--neck-end", "0.05", "--workers", "1", "--json"]
PARAMS = {"da-plane": {"v": [0.64], "neck_end": 0.05},
          "ade-plane": {"alpha": 4.0, "v": [0.64], "neck_end": 0.05, "pear": False}}


@pytest.fixture(scope="module")
def plane_db(branch_db, tmp_path_factory):
    """A database holding only the two plane documents, as the commands stored them in
    the run's database (families read from there, or computed once for the run)."""
    path = tmp_path_factory.mktemp("planes") / "planes.sqlite"
    printed = {}
    for kind, args in PLANES.items():
        r = run("phase-diagram", *args, *SAME, "--db", branch_db)
        assert r.exit_code == 0, r.stderr
        printed[kind] = json.loads(r.stdout)
    open_db(path).close()
    conn = sqlite3.connect(path)
    try:
        conn.execute("ATTACH DATABASE ? AS shared", (str(branch_db),))
        for kind in PLANES:
            rowid, = (i for i, params in conn.execute(
                "SELECT rowid, params FROM shared.diagrams WHERE kind = ?", (kind,))
                if json.loads(params) == PARAMS[kind])
            with conn:
                conn.execute("INSERT INTO diagrams SELECT * FROM shared.diagrams WHERE "
                             "rowid = ?", (rowid,))
    finally:
        conn.close()
    return path, printed


def _points(line: dict) -> list[list[float]]:
    return [[x, y] for x, y in zip(line["x"], line["y"], strict=True)]


def test_the_plane_documents_are_drawn_one_diagram_each(plane_db):
    """One diagram per stored plane document, and only those: x = v, y = Δa or m0, the
    command that stored it; the region markers coloured by their branch."""
    path, printed = plane_db
    data = gather(path)
    assert sorted(d["kind"] for d in data["diagrams"]) == sorted(PLANES)
    assert data["shapes"] == []
    for d in data["diagrams"]:
        stored, = load_diagrams(path, d["kind"])
        assert d["command"] == stored.command and d["current"]
        assert (d["x_label"], d["y_label"]) == ("reduced volume v",
                                                "Δa" if d["kind"] == "da-plane" else "m0")
        traces = {t["name"]: t for t in diagram_figure(d)["data"]}
        assert traces["lowest: oblate"]["marker"]["color"] != \
            traces["lowest: stomatocyte"]["marker"]["color"]
        assert stored.document == printed[d["kind"]]


def _regions_drawn(d: dict, rows: list[dict]) -> None:
    """Each region of each row is a marker at the middle of its range, named by its
    lowest branch."""
    want = sorted((g["branch"], r["v"], 0.5 * sum(g["range"])) for r in rows
                  for g in r["regions"])
    got = sorted((line["name"].removeprefix("lowest: "), x, y) for line in d["lines"]
                 if line["name"].startswith("lowest: ")
                 for x, y in zip(line["x"], line["y"], strict=True))
    assert [w[0] for w in want] == [g[0] for g in got]
    np.testing.assert_allclose([w[1:] for w in want], [g[1:] for g in got], rtol=1e-9)


def test_the_da_plane_lines_are_its_documents(plane_db):
    """The ΔA plane: every transition line of the document (keyed by its two branches,
    drawn as D_ob, D_sto, ...) and C^sto through their points, with the numbers in the
    hover text; the regions (stomatocyte, oblate, none, prolate at v = 0.64)."""
    path, _ = plane_db
    doc = load_diagrams(path, "da-plane")[0].document
    d, = (x for x in gather(path)["diagrams"] if x["kind"] == "da-plane")
    lines = {line["name"]: line for line in d["lines"]}
    want = {transition_name(*key.split("-")): [p for p in pts if p[1] is not None]
            for key, pts in doc["transitions"].items()}
    want["C_sto"] = doc["C_sto_computed"]
    assert set(lines) - {n for n in lines if n.startswith("lowest: ")} == \
        {n for n, pts in want.items() if pts}
    for name, pts in want.items():
        if pts:
            _drawn_at(lines[name], pts)
    (v, c), = doc["C_sto_computed"]
    assert f"Δa = {c:.7g}" in lines["C_sto"]["text"][0] and lines["C_sto"]["dash"] == "dash"
    _regions_drawn(d, doc["rows"])
    assert [g["branch"] for g in doc["rows"][0]["regions"]] == ["stomatocyte", "oblate",
                                                                "none", "prolate"]


def test_the_ade_plane_lines_are_its_documents(plane_db):
    """The ADE plane at α = 4: each of the document's lines (D_ob first order, C_sto
    continuous) through its points, the hover text with the transition's m0 and W/8π."""
    path, _ = plane_db
    doc = load_diagrams(path, "ade-plane")[0].document
    d, = (x for x in gather(path)["diagrams"] if x["kind"] == "ade-plane")
    assert d["title"].startswith("ADE (v, m0) diagram, α = 4, c0 = 0")
    lines = {line["name"]: line for line in d["lines"] if not line["name"].startswith("low")}
    assert set(lines) == set(doc["lines"]) == {"D_ob", "C_sto"}
    for name, pts in doc["lines"].items():
        _drawn_at(lines[name], pts)
    for t in doc["rows"][0]["transitions"]:
        text, = lines[t["name"]]["text"]
        assert f"m0 = {t['m0']:.7g}" in text and f"W/8π = {t['W_over_8pi'][0]:.7g}" in text
        assert lines[t["name"]]["dash"] == ("solid" if t["order"] == "first" else "dash")
    _regions_drawn(d, doc["rows"])


def test_nothing_to_draw_and_not_a_results_database(tmp_path):
    empty = tmp_path / "empty.sqlite"
    open_db(empty).close()
    with pytest.raises(ParameterError, match="holds nothing to draw"):
        gather(empty)
    text = tmp_path / "notes.txt"
    text.write_text("my notes\n")
    with pytest.raises(ParameterError, match="is not a results database"):
        gather(text)
    with pytest.raises(ParameterError, match="no such results database"):
        gather(tmp_path / "missing.sqlite")
