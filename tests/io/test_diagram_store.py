"""Computed diagrams in the results database (vesfem.io.diagram_store): a round trip, a
later save of the same kind and params replacing the row, rows of other code marked
not current, unreadable rows and unknown kinds refused; and the diagram commands with
--db storing what they print, with the command that computes it again."""
from __future__ import annotations

import json
import shlex
import sqlite3

import pytest

from tests.cli.helpers import run
from vesfem.core.errors import ParameterError
from vesfem.io.diagram_store import load_diagrams, save_diagram

SECTION = {"model": "sc", "c0": 3.0,
           "branches": {"prolate": [[0.8, 0.3], [0.9, 0.2]], "pear": [],
                        "budded": [[0.8, 0.25], [0.9, 0.3]]},
           "transitions": [{"name": "D^pear", "v": 0.85, "from": "prolate", "to": "budded",
                            "order": 1, "energy_over_8pi": 0.27}],
           "branch_points": [], "rows": [], "missing": {}}


def test_a_round_trip_and_a_replacing_save(tmp_path):
    db = tmp_path / "r.sqlite"
    save_diagram(db, "plane-section", {"c0": 3.0, "v": [0.8, 0.9]}, SECTION, "vesfem phases ...")
    save_diagram(db, "plane-section", {"c0": 2.4, "v": [0.8, 0.9]}, {"c0": 2.4}, "vesfem phases")
    save_diagram(db, "plane-section", {"v": [0.8, 0.9], "c0": 3.0}, dict(SECTION, rows=[{"v": 1}]),
                 "again")                                   # the same params, other order
    first, second = load_diagrams(db)
    assert (first.params, second.params) == ({"c0": 2.4, "v": [0.8, 0.9]},
                                             {"c0": 3.0, "v": [0.8, 0.9]})
    assert second.document == dict(SECTION, rows=[{"v": 1}]) and second.command == "again"
    assert first.current and second.current
    assert load_diagrams(db, "budding") == []


def test_other_code_unreadable_rows_and_unknown_kinds(tmp_path):
    db = tmp_path / "r.sqlite"
    save_diagram(db, "budding", {"alpha": 4.0}, {"alpha": 4.0}, "vesfem budding")
    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE diagrams SET code_hash = 'old'")
    stored, = load_diagrams(db)
    assert not stored.current and stored.document == {"alpha": 4.0}
    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE diagrams SET document = x'00ff'")
    with pytest.raises(ValueError, match="budding diagram .* cannot be read"):
        load_diagrams(db)
    with pytest.raises(ValueError, match="kind must be one of budding, sequence, plane-section"):
        save_diagram(db, "picture", {}, {}, "")
    with pytest.raises(ValueError, match="NaN|Out of range"):
        save_diagram(db, "budding", {"alpha": 1.0}, {"x": float("nan")}, "")
    with pytest.raises(ParameterError, match="no such results database"):
        load_diagrams(tmp_path / "missing.sqlite")


def test_a_section_with_db_stores_what_it_prints(monkeypatch, tmp_path):
    """phases --c0 --db stores the section under the key of the (v, c0) diagram's
    sections (so phase-diagram reuses it) and a rerun reads it instead of tracing."""
    from vesfem.phases.plane import section
    from vesfem.phases.plane.diagram import stored_sections

    calls = []
    monkeypatch.setattr(section, "traced_section",
                        lambda c0, volumes, **kwargs: calls.append(c0) or dict(SECTION))
    db = tmp_path / "r.sqlite"
    r = run("phases", "--c0", "3", "--v", "0.8:0.9:2", "--db", db, "--json")
    assert r.exit_code == 0, r.stderr
    stored, = load_diagrams(db, "plane-section")
    assert stored.document == json.loads(r.stdout)
    assert stored_sections(db, [0.8, 0.9]) == {3.0: stored.document}
    words = shlex.split(stored.command)
    assert words[0] == "vesfem"
    again = run(*words[1:], "--db", db)                    # the stored command runs
    assert again.exit_code == 0, again.stderr
    assert json.loads(again.stdout) == stored.document and len(load_diagrams(db)) == 1
    assert calls == [3.0]                                   # read back, not traced again


def test_a_budding_diagram_with_db_stores_what_it_prints(monkeypatch, tmp_path):
    from vesfem.phases.budding import ade_diagram

    out = {"alpha": 4.0, "c0": 0.0, "rows": [{"v": 0.85, "D": 17.6}], "C_pear": [],
           "M_pro": [], "D_pear": [[0.85, 17.6]], "M_pear": [], "L_pear": [],
           "L_pear_computed": [], "tricritical": None, "E": [0.7071, 19.2],
           "nonaxisymmetric_onsets": []}
    monkeypatch.setattr(ade_diagram, "budding_diagram", lambda *a, **k: dict(out))
    db = tmp_path / "r.sqlite"
    r = run("budding", "--alpha", "4", "--v", "0.85", "--db", db, "--json")
    assert r.exit_code == 0, r.stderr
    stored, = load_diagrams(db, "budding")
    assert stored.document == json.loads(r.stdout) == out
    assert stored.params == {"alpha": 4.0, "c0": 0.0, "v": [0.85]}
    assert stored.command == "vesfem budding --alpha 4 --c0 0 --v 0.85 --json"


def test_a_stored_document_is_computed_once_per_params_and_code(tmp_path, monkeypatch):
    """stored_document: computed and saved the first time, read back the second (the
    same document), computed again for other params or for a row of other code, and
    just computed without a database."""
    from vesfem.io import diagram_store
    from vesfem.io.diagram_store import stored_document

    calls = []

    def compute(x):
        return lambda: calls.append(x) or {"x": x, "pair": [x, None]}

    db = tmp_path / "r.sqlite"
    first = stored_document(db, "bifurcation", {"v": 0.8}, compute(1.5), "cmd")
    again = stored_document(db, "bifurcation", {"v": 0.8}, compute(9.0), "cmd")
    assert first == again == {"x": 1.5, "pair": [1.5, None]} and calls == [1.5]
    assert stored_document(db, "bifurcation", {"v": 0.9}, compute(2.5), "cmd")["x"] == 2.5
    monkeypatch.setattr(diagram_store, "current_code", lambda: ("0", "other"))
    assert stored_document(db, "bifurcation", {"v": 0.8}, compute(3.5), "cmd")["x"] == 3.5
    assert stored_document(None, "bifurcation", {"v": 0.8}, compute(4.5), "cmd")["x"] == 4.5
    assert calls == [1.5, 2.5, 3.5, 4.5]
