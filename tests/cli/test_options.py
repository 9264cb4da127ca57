"""vesfem.cli.options: the shape options shared by solve, render and export, their units,
and bad input (exit 2, one line naming the parameter).

The chapter-3 conversion is v = (1 + Δ)^(−3/2), c0 = R_V(1 + Δ)^½ (ch. 4 footnote 3;
docs/CONVENTIONS.md).
"""
from __future__ import annotations

import math

import pytest
import typer.main

from tests.cli.helpers import PROLATE, assert_one_line_error, run, solve_json
from vesfem.cli import app
from vesfem.cli.options import SOLVE_NAMES, SolveRequest
from vesfem.core.errors import ParameterError


def test_shared_options_are_the_same_for_solve_render_export():
    group = typer.main.get_command(app)
    for c in ("solve", "render", "export"):
        params = [p.name for p in group.commands[c].params]
        assert list(SOLVE_NAMES) == params[:len(SOLVE_NAMES)], c   # first, in one order


def test_solve_chapter3_units():
    d = solve_json("--model", "sc", "--volume", 272, "--excess-area", 0.05, "--branch", "prolate")
    r_v = (3 * 272 / (4 * math.pi)) ** (1 / 3)
    assert d["v"] == pytest.approx(1.05 ** -1.5, rel=1e-12)
    assert d["c0"] == pytest.approx(r_v * math.sqrt(1.05), rel=1e-12)
    assert d["volume_c0"] == pytest.approx(272, rel=1e-8)
    assert d["sigma_c0"] == pytest.approx(d["sigma"] / d["c0"] ** 2, rel=1e-12)
    assert d["pressure_c0"] == pytest.approx(d["pressure"] / d["c0"] ** 3, rel=1e-12)


BAD = [
    (["--v", "1.5"], "v"),
    (["--v", "0"], "v"),
    (["--v", "-0.2"], "v"),
    (["--v", "nan"], "v"),
    (["--v", "0.8", "--c0", "nan"], "c0"),
    (["--v", "0.8", "--c0", "inf"], "c0"),
    (["--volume", "272", "--excess-area", "-0.1"], "excess_area"),
    (["--volume", "272", "--excess-area", "nan"], "excess_area"),
    (["--volume", "-5", "--excess-area", "0.1"], "volume"),
    (["--volume", "272"], "--excess-area"),
    (["--v", "0.8", "--branch", "nosuch"], "--branch"),
    (["--v", "0.8", "--model", "nosuch"], "--model"),
    (["--v", "1", "--branch", "prolate"], "v"),
    (["--v", "1", "--branch", "oblate"], "v"),
    (["--v", "0.9", "--branch", "sphere"], "v"),
    (["--v", "abc"], "--v"),
    ([], "--v"),
    (["--v", "0.8", "--tol", "0.5"], "tol"),
    (["--v", "0.8", "--tol", "nan"], "tol"),
    (["--model", "da", "--v", "0.8"], "m"),
    (["--model", "ade", "--v", "0.8", "--m0", "13", "--alpha", "-1"], "alpha"),
    (["--v", "0.8", "--m0", "13"], "--m0"),
    (["--v", "0.8", "--picture", "x.txt"], "--picture"),
    (["--v", "0.8", "--nosuch-flag"], "--nosuch-flag"),
    (["--v", "0.8", "--seed", "no/such/file.vtu"], "seed"),
    (["--v", "0.8", "--volume", "272", "--excess-area", "0.1"], "--volume"),
    (["--model", "da", "--v", "0.8", "--m", "13", "--delta-a", "1"], "--delta-a"),
    (["--model", "da", "--v", "1", "--delta-a", "1.05", "--branch", "sphere"], "Δa"),
    (["--v", "0.8", "--c0", "1e-200"], "c0"),
    (["--v", "0.8", "--c0", "1e200"], "c0"),
    (["--volume", "1e-300", "--excess-area", "0.1"], "c0"),
    ([*PROLATE, "--neck-guess", "0.1"], "neck-guess"),
    (["--model", "ade", "--v", "0.85", "--m0", "18", "--alpha", "2", "--neck-guess", "0.1",
      "--branch", "necked"], "--neck-guess"),
    (["--model", "da", "--volume", "272", "--excess-area", "0.08", "--m", "14", "--branch",
      "necked"], "--v"),
    (["--volume", "272", "--excess-area", "0", "--branch", "necked"], "Δ > 0"),
    (["--v", "1", "--c0", "4", "--branch", "necked"], "Δ > 0"),
]


@pytest.mark.parametrize("args,name", BAD, ids=[" ".join(a) or "no-args" for a, _ in BAD])
def test_bad_input_exits_2_with_one_line(args, name):
    assert_one_line_error(run("solve", *args), 2, name)


def test_necked_branch_gets_the_users_volume_and_excess_area(monkeypatch):
    """(V, Δ) from the command line reach necked_shape unchanged (no round trip via v, c0)."""
    from vesfem.phases.fixed_volume import necked

    calls = []
    monkeypatch.setattr(necked, "necked_shape",
                        lambda volume, delta, **kw: calls.append((volume, delta, kw)) or "N")
    monkeypatch.setattr("vesfem.solver.checks.checked", lambda shape, tol, want=None: shape)
    req = SolveRequest(branch="necked", volume=272.1, excess_area=0.0817, neck_guess=0.01)
    assert req.solve() == "N"
    assert calls == [(272.1, 0.0817, {"neck_guess": 0.01})]
    # with --v/--c0 the state is converted once, by vesfem.core.units.to_chapter3
    from vesfem.core.units import to_chapter3

    calls.clear()
    assert SolveRequest(branch="necked", v=0.9, c0=4.0).solve() == "N"
    assert calls == [(*to_chapter3(0.9, 4.0), {"neck_guess": None})]


def test_build_model_validates_before_any_solve():
    m = SolveRequest(model="da", v=0.85, delta_a=1.0848).build_model()
    assert m.name == "da" and m.m == pytest.approx(4 * math.pi * 1.0848, rel=1e-15)  # Δa = m/4π
    with pytest.raises(ParameterError, match="--volume and --excess-area go together"):
        SolveRequest(volume=272.0).build_model()
