"""vesfem stability, vesfem fluctuations and solve --stability's all-m verdict: JSON keys
and types, --m parsing, exit status 0 (an unstable verdict is a result), 1 (no
converged shape, no verdict) and 2 (one line naming the parameter), pictures.

Physics checked through the command line: the m = 0 eigenvalues agree with the
independent m = 0 second variation of solve --stability, the rigid motions vanish,
the printed modes have ∫ δn² dA = 1, and the amplitudes scale as 1/κ.
"""
from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from tests.cli.helpers import PROLATE, assert_one_line_error, run, solve_json
from vesfem.cli.stability import MAX_M, parse_m
from vesfem.core.errors import ParameterError

# the c0 = 3 prolate past M^pro (v = 0.7525): two axisymmetric modes go unstable
UNSTABLE = ["--model", "sc", "--v", "0.74", "--c0", "3", "--branch", "prolate"]
QUASI = ["--model", "sc", "--v", "0.99", "--c0", "0", "--branch", "prolate"]
STABILITY_KEYS = {"modes", "zero_modes", "stable", "unstable_modes", "sigma", "pressure", "c0",
                  "m", "m0", "alpha", "energy", "model", "branch", "v", "elements", "k"}


def stability_json(*args):
    r = run("stability", *args, "--json")
    assert r.exit_code == 0, r.stderr
    return json.loads(r.stdout)


@pytest.fixture(scope="module")
def prolate_spectrum():
    return stability_json(*PROLATE, "--m", "0:6")


# --------------------------------------------------------------------------
# --m
# --------------------------------------------------------------------------
@pytest.mark.parametrize("text,values", [
    ("0:6", tuple(range(7))), ("2:4", (2, 3, 4)), ("3", (0, 1, 2, 3)), ("0", (0,)),
    ("5,2,2", (2, 5)), (f"{MAX_M}", tuple(range(MAX_M + 1))),
])
def test_parse_m(text, values):
    assert parse_m(text) == values


@pytest.mark.parametrize("text", ["-1", "4:2", "x", "1:x", "2,-3", f"{MAX_M + 1}", "0:1:2", ""])
def test_parse_m_rejects(text):
    with pytest.raises(ParameterError, match="--m"):
        parse_m(text)


# --------------------------------------------------------------------------
# stability: JSON and the physics it carries
# --------------------------------------------------------------------------
def test_stability_json_keys_and_types(prolate_spectrum):
    d = prolate_spectrum
    assert STABILITY_KEYS <= set(d)
    assert [item["m"] for item in d["modes"]] == list(range(7)) and d["k"] == 4
    for item in d["modes"]:
        lam = item["eigenvalues"]
        assert len(lam) == 4 and all(isinstance(x, float) for x in lam) and lam == sorted(lam)
    assert d["stable"] is True and d["unstable_modes"] == []
    assert sorted(z["m"] for z in d["zero_modes"]) == [0, 1, 1]     # translations, rotation
    assert max(abs(z["eigenvalue"]) for z in d["zero_modes"]) < 1e-5
    assert d["m"] == pytest.approx(solve_json(*PROLATE)["m"], rel=1e-9)   # the shape's m, 4πΔa
    assert all(isinstance(d[key], float) for key in ("sigma", "pressure", "c0", "energy"))
    assert d["m0"] is None and d["alpha"] is None and isinstance(d["elements"], int)


def test_solve_stability_adds_every_m(prolate_spectrum):
    d = solve_json(*PROLATE, "--stability")
    lam0 = d["stability_eigenvalues"]
    assert d["stable"] == (lam0[0] > 0)                       # the m = 0 keys are kept
    all_m = d["stability_all_m"]
    assert {"modes", "zero_modes", "stable", "unstable_modes", "elements", "m_max"} <= set(all_m)
    assert all_m["m_max"] == 6 and [i["m"] for i in all_m["modes"]] == list(range(7))
    for mine, theirs in zip(all_m["modes"], prolate_spectrum["modes"], strict=True):
        assert np.allclose(mine["eigenvalues"], theirs["eigenvalues"], rtol=1e-9)
    # m = 0 of the Hermite modes against the independent P2 second variation of fem.stability
    assert np.allclose(all_m["modes"][0]["eigenvalues"], lam0, rtol=1e-5)


def test_an_unstable_verdict_is_a_result():
    """The prolate at (0.74, c0 = 3) lies between its fold F^pro (v = 0.707) and M^pro
    (0.7526), where the pear branch leaves it: unstable to exactly one mode, the m = 0
    one towards the pears."""
    r = run("stability", *UNSTABLE, "--m", "0:2", "--k", "3", "--json")
    assert r.exit_code == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["stable"] is False
    negative = sorted((i["m"], x) for i in d["modes"] for x in i["eigenvalues"] if x <= 0)
    assert sorted((u["m"], u["eigenvalue"]) for u in d["unstable_modes"]) == negative
    assert [u["m"] for u in d["unstable_modes"]] == [0]
    text = run("stability", *UNSTABLE, "--m", "0:2", "--k", "3")
    assert text.exit_code == 0 and "verdict: unstable to m = 0" in text.stdout
    assert text.stdout.count("*") >= 2          # the marked eigenvalue and the legend


def test_m_list_k_and_mode_shapes():
    d = stability_json(*PROLATE, "--m", "2,3", "--k", "2", "--mode-shapes", "--samples", "801")
    assert [i["m"] for i in d["modes"]] == [2, 3] and d["zero_modes"] == []
    for item in d["modes"]:
        assert len(item["vectors"]) == 2
        for vec in item["vectors"]:
            assert set(vec) == {"s", "r", "z", "psi", "delta_n"}
            s, r, u = (np.array(vec[key]) for key in ("s", "r", "delta_n"))
            assert len(s) == 801 and s[0] == 0.0
            assert abs(u[0]) < 1e-8 and abs(u[-1]) < 1e-8          # u ∝ s^m at the poles
            # ∫ δn² dA = ∫ u² r ds ∫cos² mφ dφ = π ∫ u² r ds = 1
            assert math.pi * np.trapezoid(u * u * r, s) == pytest.approx(1.0, rel=1e-4)


def test_text_table_and_picture(tmp_path):
    out = tmp_path / "spectrum.png"
    r = run("stability", *PROLATE, "--m", "0:3", "--picture", out)
    assert r.exit_code == 0, r.stderr
    assert "verdict: stable" in r.stdout and "rigid motions" in r.stdout
    assert os.path.getsize(out) > 5000


def test_help_lists_both_commands():
    r = run("--help")
    assert r.exit_code == 0 and " stability " in r.stdout and " fluctuations " in r.stdout
    for command in ("stability", "fluctuations"):
        h = run(command, "--help")
        assert h.exit_code == 0 and f"vesfem {command} " in h.stdout and "Examples" in h.stdout


# --------------------------------------------------------------------------
# fluctuations
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def quasi_fluct():
    r = run("fluctuations", *QUASI, "--kappa", "20", "--m-max", "8", "--k", "8", "--q-max", "6",
            "--samples", "21", "--json")
    assert r.exit_code == 0, r.stderr
    return json.loads(r.stdout)


def test_fluctuations_json(quasi_fluct):
    d = quasi_fluct
    assert {"modes", "cutoff", "modes_summed", "total_mean_square", "truncation_estimate",
            "contour", "section_spectrum", "equatorial_spectrum", "effective_tension",
            "kappa", "quasi_spherical", "mean_square_normal_average"} <= set(d)
    assert d["kappa"] == 20.0 and d["m_max"] == 8 and d["k"] == 8 and d["quasi_spherical"]
    for item in d["modes"]:
        lam, amp = np.array(item["eigenvalues"]), np.array(item["mean_square_amplitudes"])
        assert np.allclose(amp, 1 / (2 * 20.0 * lam), rtol=1e-12)            # k_BT/(2κλ)
        assert item["multiplicity"] == (1 if item["m"] == 0 else 2)
    assert len(d["contour"]["mean_square_normal"]) == 21
    sec, eq = d["section_spectrum"], d["equatorial_spectrum"]
    assert sec["q"] == list(range(7)) and len(sec["milner_safran"]) == 7
    assert eq["m"] == list(range(9)) and len(eq["milner_safran"]) == 9
    assert eq["r"] == pytest.approx(max(d["contour"]["r"]), rel=1e-3)       # the widest point
    assert 0 < d["truncation_estimate"] < 0.05 * d["total_mean_square"]


def test_fluctuations_scale_as_one_over_kappa(quasi_fluct, tmp_path):
    out = tmp_path / "f.png"
    r = run("fluctuations", *QUASI, "--kappa", "40", "--m-max", "8", "--k", "8", "--q-max", "6",
            "--samples", "21", "--json", "--picture", out)
    assert r.exit_code == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["total_mean_square"] == pytest.approx(quasi_fluct["total_mean_square"] / 2, rel=1e-9)
    assert np.allclose(d["section_spectrum"]["mean_square"],
                       np.array(quasi_fluct["section_spectrum"]["mean_square"]) / 2, rtol=1e-9)
    assert d["picture"] == str(out) and os.path.getsize(out) > 5000


def test_fluctuations_text():
    r = run("fluctuations", *PROLATE, "--kappa", "20", "--m-max", "4", "--k", "4")
    assert r.exit_code == 0, r.stderr
    assert "axis section" in r.stdout and "equator" not in r.stdout     # v = 0.8: not quasi


# --------------------------------------------------------------------------
# exit status 1 and 2
# --------------------------------------------------------------------------
@pytest.mark.parametrize("command,args,name", [
    ("stability", [*PROLATE, "--m=-1"], "--m"),
    ("stability", [*PROLATE, "--m", "3:1"], "--m"),
    ("stability", [*PROLATE, "--m", "x"], "--m"),
    ("stability", [*PROLATE, "--m", str(MAX_M + 1)], "--m"),
    ("stability", [*PROLATE, "--m", "0:40", "--elements", "16"], "--elements"),
    ("stability", [*PROLATE, "--k", "0"], "--k"),
    ("stability", [*PROLATE, "--elements", "3"], "--elements"),
    ("stability", [*PROLATE, "--picture", "x.jpg"], "--picture"),
    ("stability", [*PROLATE, "--samples", "1"], "--samples"),
    ("stability", ["--v", "1.2"], "v"),
    ("stability", [*PROLATE, "--area-difference", "12"], "--area-difference"),
    ("stability", [*PROLATE, "--max-seconds", "-1"], "max-seconds"),
    ("fluctuations", [*PROLATE], "--kappa"),
    ("fluctuations", [*PROLATE, "--kappa", "0"], "--kappa"),
    ("fluctuations", [*PROLATE, "--kappa", "nan"], "--kappa"),
    ("fluctuations", [*PROLATE, "--kappa=-20"], "--kappa"),
    ("fluctuations", [*PROLATE, "--kappa", "20", "--m-max=-1"], "--m-max"),
    ("fluctuations", [*PROLATE, "--kappa", "20", "--q-max", "500"], "--q-max"),
    ("fluctuations", [*PROLATE, "--kappa", "20", "--picture", "f.svg"], "--picture"),
    ("fluctuations", [*UNSTABLE, "--kappa", "20", "--m-max", "2", "--k", "3"], "unstable"),
])
def test_bad_input_exits_2_with_one_line(command, args, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert_one_line_error(run(command, *args), 2, name)
    assert not any(tmp_path.iterdir())


def test_a_shape_that_did_not_converge_gets_no_verdict(tmp_path):
    seed = tmp_path / "seed.vtu"
    assert run("export", *PROLATE, "--output", seed, "--contour").exit_code == 0
    # a v = 0.8 contour cannot be pulled to v = 0.05 in one solve (tests/cli/test_shape.py)
    for command, extra in (("stability", []), ("fluctuations", ["--kappa", "20"])):
        r = run(command, "--seed", seed, "--v", "0.05", *extra, "--json")
        assert_one_line_error(r, 1, "not converged")
