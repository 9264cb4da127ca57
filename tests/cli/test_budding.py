"""``vesfem budding``: bad input is exit 2 naming the option; the JSON of a real run."""
from __future__ import annotations

import json

import pytest

from tests.cli.helpers import run


@pytest.mark.parametrize("args, name", [
    (["--alpha", "0"], "alpha"), (["--alpha", "nan"], "alpha"), (["--c0", "inf"], "c0"),
    (["--v", "0.7"], "--v"), (["--v", "1"], "--v"), (["--v", "0.8:0.9:x"], "--v"),
    (["--picture", "x.jpg"], "--picture"),
])
def test_bad_input_is_exit_2_naming_the_option(args, name):
    r = run("budding", *args)
    assert r.exit_code == 2, r.output
    assert name in r.stderr and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("args, name", [
    (["--model", "ade", "--alpha", "-1"], "alpha"), (["--model", "ade", "--v", "2"], "--v"),
    (["--model", "da"], "--model"),
])
def test_phase_diagram_model_ade_is_budding_with_its_checks(args, name):
    r = run("phase-diagram", *args)
    assert r.exit_code == 2, r.output
    assert name in r.stderr and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_json_has_every_line_of_the_diagram(branch_db):
    # v = 0.8: the pear branch there is the one the budding tests and examples read from
    # the run's branch database (computed once)
    r = run("budding", "--alpha", "2", "--v", "0.8", "--db", branch_db, "--json")
    assert r.exit_code == 0, r.stderr
    out = json.loads(r.stdout)
    for key in ("C_pear", "M_pro", "D_pear", "M_pear", "L_pear", "L_pear_computed", "E"):
        assert key in out
    row, = out["rows"]
    # α = 2 < α_T(0.8): the budding at v = 0.8 is discontinuous, C^pear is the spinodal
    assert row["lower_end"] == "bifurcation" and row["g2_C"] < -2.0
    assert out["M_pro"] and not out["C_pear"] and out["D_pear"]
    assert abs(row["L_computed"] - row["L"]) < 1e-3 * row["L"]
