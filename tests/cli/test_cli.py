"""The command line: JSON keys, exit codes, one-line errors, render, export round trips,
seeding a solve from a contour file, gallery, the FEM hooks, quiet piped output.

Most commands run in-process through typer's CliRunner (which goes through the
same click ``main`` as the ``vesfem`` script); a few run the installed entry
point in a subprocess, to see what a user piping the output sees.

Literal numbers below come from analytic results, with the source named:
a sphere has G = 8π and, with spontaneous curvature, E = 2π(2 − c0)² in R_A = 1
units (2.29, 3.32); R_A = 1 fixes A = 4π and V = 4πv/3 (CONVENTIONS.md); the
chapter-3 conversion is v = (1 + Δ)^(−3/2), c0 = R_V(1 + Δ)^½ (ch. 4 footnote 3).
Tolerances on the FEM cross-check are those demanded by issue 5 (energies 1e-6
relative, σ and p 1e-4); on the revolved surface those of issue 6 (A and V 1e-3).
"""
from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.image import imread
from typer.testing import CliRunner

from vesfem.cli import main as cli
from vesfem.core.model import Model
from vesfem.io import files as mesh
from vesfem.io import surface
from vesfem.solver.collocation import solve
from vesfem.solver.guesses import guess_from_contour
from vesfem.viz import opengl as render

PROLATE = ["--model", "sc", "--v", "0.8", "--c0", "0", "--branch", "prolate"]
DOCUMENTED_KEYS = {  # README "Command line" and the solve --help epilog
    "model", "branch", "v", "c0", "energy", "reduced_area_difference", "sigma", "pressure",
    "sigma_c0", "pressure_c0", "area", "volume", "neck_radius", "nodes", "residual",
    "hamiltonian_max", "converged",
}
ANSI = re.compile(r"\x1b\[")


def run(*args, env=None):
    """Invoke the CLI in-process; returns the click Result (stdout, stderr separate)."""
    return CliRunner().invoke(cli.app, [str(a) for a in args], prog_name="vesfem", env=env)


def vesfem_exe():
    exe = shutil.which("vesfem")
    return [exe] if exe else [sys.executable, "-m", "vesfem.cli.main"]


def run_piped(*args, timeout=120):
    """Run the installed entry point with stdout/stderr piped (not terminals)."""
    return subprocess.run([*vesfem_exe(), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def solve_json(*args):
    r = run("solve", *args, "--json")
    assert r.exit_code == 0, r.stderr
    return json.loads(r.stdout)


def image_stats(path):
    """(fraction of background pixels, number of distinct colours)."""
    img = imread(os.fspath(path))
    if img.dtype != np.uint8:
        img = np.round(img * 255).astype(np.uint8)
    flat = img[..., :3].reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    return counts.max() / counts.sum(), len(colours)


def assert_not_blank(path):
    assert os.path.getsize(path) > 1000
    bg, n_colours = image_stats(path)
    assert bg < 0.97, f"{path}: {bg:.1%} background"
    assert n_colours > 50, f"{path}: only {n_colours} colours"


def assert_one_line_error(r, code, *names):
    assert r.exit_code == code, (r.exit_code, r.stdout, r.stderr)
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    for name in names:
        assert name in lines[0], (name, lines[0])
    assert "Traceback" not in r.stderr


# --------------------------------------------------------------------------
# solve: JSON and exit status 0
# --------------------------------------------------------------------------
def test_solve_json_keys_and_units():
    d = solve_json(*PROLATE)
    assert DOCUMENTED_KEYS <= set(d)
    assert d["converged"] is True and d["model"] == "sc" and d["branch"] == "prolate"
    assert d["area"] == pytest.approx(4 * math.pi, rel=1e-9)             # R_A = 1
    assert d["volume"] == pytest.approx(4 * math.pi * 0.8 / 3, rel=1e-9)  # V = 4πv/3
    assert d["energy"] > 8 * math.pi          # the sphere (G = 8π) is the minimum
    assert d["sigma_c0"] is None and d["pressure_c0"] is None            # c0 = 0
    assert d["hamiltonian_max"] < 1e-6 and d["residual"] < 1e-6


def test_solve_chapter3_units():
    d = solve_json("--model", "sc", "--volume", 272, "--excess-area", 0.05, "--branch", "prolate")
    r_v = (3 * 272 / (4 * math.pi)) ** (1 / 3)
    assert d["v"] == pytest.approx(1.05 ** -1.5, rel=1e-12)
    assert d["c0"] == pytest.approx(r_v * math.sqrt(1.05), rel=1e-12)
    assert d["volume_c0"] == pytest.approx(272, rel=1e-8)
    assert d["sigma_c0"] == pytest.approx(d["sigma"] / d["c0"] ** 2, rel=1e-12)
    assert d["pressure_c0"] == pytest.approx(d["pressure"] / d["c0"] ** 3, rel=1e-12)


@pytest.mark.parametrize("c0", [0.0, 1.0])
def test_solve_sphere_energy(c0):
    """E = 2π(2 − c0)² for the unit sphere (2.29, 3.32): 8π at c0 = 0."""
    d = solve_json("--v", 1, "--c0", c0, "--branch", "sphere")
    assert d["energy"] == pytest.approx(2 * math.pi * (2 - c0) ** 2, rel=1e-8)


def test_text_output_lists_the_numbers():
    r = run("solve", *PROLATE)
    assert r.exit_code == 0
    assert re.search(r"energy_over_8pi: 1\.\d+", r.stdout)


# --------------------------------------------------------------------------
# bad input: one line naming the parameter, exit status 2
# --------------------------------------------------------------------------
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
]


@pytest.mark.parametrize("args,name", BAD, ids=[" ".join(a) or "no-args" for a, _ in BAD])
def test_bad_input_exits_2_with_one_line(args, name):
    assert_one_line_error(run("solve", *args), 2, name)


@pytest.mark.parametrize("command,args,name", [
    ("render", [*PROLATE, "--output", "x.vtu"], "--output"),
    ("render", [*PROLATE], "--output"),
    ("render", ["--v", "1.2", "--output", "x.png"], "v"),
    ("render", [*PROLATE, "--output", "x.png", "--field", "nosuch"], "--field"),
    ("export", [*PROLATE, "--output", "x.png"], "--output"),
    ("export", [*PROLATE, "--output", "x.ply", "--contour"], "--output"),
    ("export", ["--v", "nan", "--output", "x.vtu"], "v"),
    ("export", [*PROLATE, "--output", "x.vtu", "--refine", "0"], "refine"),
    ("gallery", ["--shape", "prolate", "--output", "g.png"], "--shape"),
    ("gallery", ["--shape", "prolate:1.5", "--output", "g.png"], "v"),
    ("branch", ["--step", "-0.01"], "step"),
    ("branch", ["--v-from", "1.3"], "v"),
])
def test_bad_input_other_commands(command, args, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert_one_line_error(run(command, *args), 2, name)
    assert not any(tmp_path.iterdir())  # nothing written


def test_usage_error_from_the_installed_script_is_one_line():
    p = run_piped("solve", "--v", "0.8", "--branch", "nosuch")
    assert p.returncode == 2 and p.stdout == ""
    assert len(p.stderr.strip().splitlines()) == 1 and "--branch" in p.stderr


# --------------------------------------------------------------------------
# exit status 1: no converged shape
# --------------------------------------------------------------------------
def test_not_converged_exits_1_and_prints_nothing(tmp_path):
    seed = tmp_path / "seed.vtu"
    assert run("export", *PROLATE, "--output", seed, "--contour").exit_code == 0
    # a v = 0.8 contour cannot be pulled to v = 0.05 in one solve: solve_bvp gives up
    r = run("solve", "--seed", seed, "--v", "0.05", "--json")
    assert_one_line_error(r, 1, "not converged")


# --------------------------------------------------------------------------
# render, --picture, gallery
# --------------------------------------------------------------------------
@pytest.mark.parametrize("field", ["mean_curvature", "c_parallel"])
def test_render_writes_a_non_blank_png(tmp_path, field):
    out = tmp_path / f"{field}.png"
    r = run("render", *PROLATE, "--output", out, "--field", field, "--size", 400, "--json")
    assert r.exit_code == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["output"] == str(out) and d["field"] == field and d["converged"]
    assert_not_blank(out)


def test_render_without_opengl_is_a_clear_error(tmp_path, monkeypatch):
    def no_gl(*a, **k):
        raise RuntimeError("no OpenGL library found (looked for libEGL, libGL, libOSMesa); "
                           "To fix: apt-get install -y --no-install-recommends libgl1 libegl1")

    monkeypatch.setattr(render, "check_gl", no_gl)
    out = tmp_path / "x.png"
    assert_one_line_error(run("render", *PROLATE, "--output", out), 1, "OpenGL", "libegl1")
    assert not out.exists()


def test_picture_is_the_revolved_surface(tmp_path):
    out = tmp_path / "pic.png"
    d = solve_json(*PROLATE, "--picture", out)
    assert d["picture"] == str(out) and d["picture_kind"] == "surface"
    assert_not_blank(out)


def test_picture_falls_back_to_the_contour_without_opengl(tmp_path, monkeypatch):
    def no_gl(*a, **k):
        raise RuntimeError("off-screen OpenGL rendering crashed with a segmentation fault")

    monkeypatch.setattr(render, "check_gl", no_gl)
    out = tmp_path / "pic.png"
    r = run("solve", *PROLATE, "--picture", out, "--json")
    assert r.exit_code == 0
    assert json.loads(r.stdout)["picture_kind"] == "contour"
    assert "matplotlib" in r.stderr
    assert_not_blank(out)


def test_html_export_or_a_clear_error(tmp_path):
    png, html = tmp_path / "s.png", tmp_path / "s.html"
    r = run("render", *PROLATE, "--output", png, "--size", 200, "--html", html)
    if r.exit_code == 0:   # trame-pyvista installed
        assert "<html" in html.read_text(errors="replace").lower()
    else:
        assert_one_line_error(r, 1, "--html", "trame")


def test_gallery(tmp_path):
    out = tmp_path / "gallery.png"
    r = run("gallery", "--shape", "prolate:0.8", "--shape", "oblate:0.8", "--output", out,
            "--height", 300, "--json")
    assert r.exit_code == 0, r.stderr
    d = json.loads(r.stdout)
    assert [s["branch"] for s in d["shapes"]] == ["prolate", "oblate"]
    assert_not_blank(out)


# --------------------------------------------------------------------------
# export and read back
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def prolate_shape():
    from vesfem.solver.branches import solve_shape

    return solve_shape(Model("sc", v=0.8, c0=0.0), "prolate")


@pytest.mark.parametrize("ext", ["vtu", "xdmf", "ply", "stl", "obj"])
def test_export_surface_round_trip(tmp_path, ext, prolate_shape):
    out = tmp_path / f"shape.{ext}"
    r = run("export", *PROLATE, "--output", out, "--json")
    assert r.exit_code == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["kind"] == "surface" and d["format"] == ext
    # closed surface with the contour's A = 4π and V = 4πv/3 to 1e-3 (issue 6)
    assert abs(d["surface_area_error"]) < 1e-3 and abs(d["surface_volume_error"]) < 1e-3
    back = mesh.read_surface(out)
    ref = surface.revolve(prolate_shape)
    assert back.n_triangles == ref.n_triangles == d["cells"]
    assert back.area() == pytest.approx(ref.area(), rel=1e-12)
    assert back.volume() == pytest.approx(ref.volume(), rel=1e-12)
    if ext == "stl":   # facets only: meshio merges vertices, order differs
        np.testing.assert_allclose(np.sort(back.points, axis=0), np.sort(ref.points, axis=0),
                                   rtol=0, atol=1e-12)
    else:
        np.testing.assert_allclose(back.points, ref.points, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(back.triangles, ref.triangles)
    if ext in ("vtu", "xdmf", "ply"):
        for name, values in ref.point_data.items():
            np.testing.assert_allclose(back.point_data[name], values, rtol=1e-12, atol=1e-12)


def test_export_contour_round_trip_seeds_the_same_shape(tmp_path, prolate_shape):
    out = tmp_path / "mesh.vtu"
    r = run("export", *PROLATE, "--output", out, "--contour", "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["points"] == len(prolate_shape.s)
    c, scalars = mesh.read_contour(out)
    np.testing.assert_allclose(c.s, prolate_shape.s, rtol=0, atol=1e-14)
    np.testing.assert_allclose(c.psi, prolate_shape.psi, rtol=0, atol=1e-14)
    assert scalars["v"] == pytest.approx(0.8)
    # build the Guess from the contour read back and solve again
    r_ = np.array(c.r)
    r_[0] = r_[-1] = 0.0
    guess = guess_from_contour(c.with_radius(r_),
                               symmetric=True, q=0.0, n=80)
    again = solve(Model("sc", v=0.8, c0=0.0), guess, branch="prolate")
    ref = prolate_shape
    assert again.energy == pytest.approx(ref.energy, rel=1e-8)
    assert again.sigma == pytest.approx(ref.sigma, rel=1e-5)
    assert again.pressure == pytest.approx(ref.pressure, rel=1e-5)
    assert again.length == pytest.approx(ref.length, rel=1e-8)
    # ... and the same through the command line
    d = solve_json("--seed", out)
    assert d["v"] == pytest.approx(0.8) and d["energy"] == pytest.approx(ref.energy, rel=1e-8)


def test_seeded_asymmetric_branch(tmp_path):
    """A full (two-segment) contour: the stomatocyte, with its narrow neck."""
    from vesfem.solver.branches import solve_shape

    ref = solve_shape(Model("sc", v=0.5), "stomatocyte")
    out = tmp_path / "sto.vtu"
    mesh.write_contour(ref, out)
    d = solve_json("--seed", out, "--branch", "stomatocyte")
    assert d["symmetric"] is False
    assert d["energy"] == pytest.approx(ref.energy, rel=1e-8)
    assert d["neck_radius"] == pytest.approx(ref.neck_radius, rel=1e-4)


# --------------------------------------------------------------------------
# --check-fem and --stability (vesfem.fem.cross_check)
# --------------------------------------------------------------------------
def test_check_fem_and_stability():
    from vesfem.fem import cross_check as fem

    r = run("solve", *PROLATE, "--check-fem", "--stability", "--json")
    if not (hasattr(fem, "fem_report") and hasattr(fem, "stability_report")):
        assert_one_line_error(r, 1, "vesfem.fem.cross_check")
        return
    assert r.exit_code == 0, r.stderr
    d = json.loads(r.stdout)
    for key in ("fem_energy", "fem_sigma", "fem_pressure", "fem_energy_difference",
                "fem_sigma_difference", "fem_pressure_difference", "stability_eigenvalues",
                "stable"):
        assert key in d, key
    assert abs(d["fem_energy"] / d["energy"] - 1) < 1e-6                 # issue 5
    assert abs(d["fem_sigma"] - d["sigma"]) < 1e-4 and abs(d["fem_pressure"] - d["pressure"]) < 1e-4
    assert isinstance(d["stable"], bool)
    lam = d["stability_eigenvalues"]
    assert lam == sorted(lam) and d["stable"] == (lam[0] > 0)


def test_fem_hooks_are_merged_into_the_json(monkeypatch):
    """The wiring alone, with stand-ins for fem.fem_report / fem.stability_report."""
    from vesfem.fem import cross_check as fem

    monkeypatch.setattr(fem, "fem_report", lambda shape: {"fem_energy": np.float64(shape.energy),
                                                          "fem_sigma": shape.sigma},
                        raising=False)
    monkeypatch.setattr(fem, "stability_report",
                        lambda shape: {"stability_eigenvalues": np.array([1.0, 2.0]),
                                       "stable": np.bool_(True)}, raising=False)
    d = solve_json(*PROLATE, "--check-fem", "--stability")
    assert d["fem_energy"] == d["energy"] and d["stability_eigenvalues"] == [1.0, 2.0]
    assert d["stable"] is True
    monkeypatch.delattr(fem, "stability_report")
    assert_one_line_error(run("solve", *PROLATE, "--stability"), 1, "stability_report")

    def broken(shape):
        raise RuntimeError("Newton did not converge")

    monkeypatch.setattr(fem, "fem_report", broken)
    assert_one_line_error(run("solve", *PROLATE, "--check-fem", "--json"), 1, "FEM cross-check")


# --------------------------------------------------------------------------
# help, piping, branch
# --------------------------------------------------------------------------
@pytest.mark.parametrize("command", ["solve", "render", "export", "gallery", "branch"])
def test_every_command_has_examples_in_help(command):
    r = run(command, "--help")
    assert r.exit_code == 0
    assert "Examples" in r.stdout and f"vesfem {command}" in r.stdout


def test_shared_options_are_the_same_for_solve_render_export():
    import typer.main

    group = typer.main.get_command(cli.app)
    names = {c: {p.name for p in group.commands[c].params} for c in ("solve", "render", "export")}
    shared = set(cli._SOLVE_NAMES)
    for c, params in names.items():
        assert shared <= params, (c, shared - params)


def test_piped_output_is_quiet_json():
    p = run_piped("solve", *PROLATE, "--json")
    assert p.returncode == 0
    assert p.stderr == ""                      # no progress bar, no warnings
    assert not ANSI.search(p.stdout)           # no colour
    assert json.loads(p.stdout)["branch"] == "prolate"
    h = run_piped("render", "--help")
    assert h.returncode == 0 and "Examples" in h.stdout and not ANSI.search(h.stdout)


def test_branch_json(tmp_path):
    out = tmp_path / "b.jsonl"
    r = run("branch", "--branch", "prolate", "--v-from", 0.95, "--v-to", 0.85, "--step", 0.05,
            "--output", out, "--json")
    assert r.exit_code == 0, r.stderr
    rows = json.loads(r.stdout)
    assert [round(x["v"], 10) for x in rows] == [0.95, 0.9, 0.85]
    assert len(out.read_text().splitlines()) == 3


def test_phases_json_from_checkpoint(sweep272, tmp_path):
    """vesfem phases resumes from a checkpoint and prints the documented keys."""
    _, path = sweep272
    copy = tmp_path / "phases.json"   # the command rewrites its checkpoint
    shutil.copy(path, copy)
    runner = CliRunner()
    res = runner.invoke(cli.app, ["phases", "--model", "sc", "--volume", "272",
                                  "--excess-area", "0:0.35", "--step", "0.01", "--necks", "8",
                                  "--checkpoint", str(copy), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert {"model", "volume", "radius_v", "excess_area", "transitions", "points",
            "complete", "failed"} <= set(out)
    assert out["complete"] and out["radius_v"] == pytest.approx((3 * 272 / (4 * math.pi)) ** (1 / 3))
    pairs = [(t["from"], t["to"]) for t in out["transitions"]]
    assert pairs == [("S", "E"), ("E", "N"), ("N", "S+s"), ("S+s", "E+s"), ("E+s", "S+d2"),
                     ("S+d2", "S+2s")]
    assert {"delta", "from", "to", "order"} <= set(out["transitions"][0])
    assert {"phase", "delta", "energy", "sigma", "p"} <= set(out["points"][0])
    deltas = [q["delta"] for q in out["points"]]
    assert deltas == sorted(deltas)


@pytest.mark.parametrize("args, word", [
    (["--volume", "272", "--excess-area", "0.3:0.1"], "excess-area"),
    (["--volume", "-5"], "volume"),
    (["--volume", "272", "--model", "da"], "model"),
    (["--volume", "272", "--step", "0"], "step"),
    (["--volume", "272", "--necks", "2"], "necks"),
])
def test_phases_bad_input(args, word):
    res = CliRunner().invoke(cli.app, ["phases", *args])
    assert res.exit_code == 2
    assert word in res.output


def test_necked_branch_bad_input():
    runner = CliRunner()
    res = runner.invoke(cli.app, ["solve", *PROLATE, "--neck-guess", "0.1"])
    assert res.exit_code == 2 and "neck-guess" in res.output
    res = runner.invoke(cli.app, ["solve", "--model", "da", "--v", "0.9", "--delta-a", "1.05",
                                  "--branch", "necked"])
    assert res.exit_code == 2 and "sc" in res.output


def test_solve_necked_branch_json():
    """The issue's form: --branch necked at (V, Δ) returns the N shape with its neck."""
    res = CliRunner().invoke(cli.app, ["solve", "--model", "sc", "--volume", "272",
                                       "--excess-area", "0.08", "--branch", "necked", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["branch"] == "necked"
    assert out["volume_c0"] == pytest.approx(272, rel=1e-9)
    assert out["excess_area"] == pytest.approx(0.08, abs=1e-9)
    # a narrow neck, in both unit systems (a_C0 = a_RA · c0 with c0 = C0 R_A)
    assert 1e-3 < out["neck_radius_c0"] < 0.03
    assert out["neck_radius_c0"] == pytest.approx(out["neck_radius"] * out["c0"], rel=1e-12)
    assert out["sigma_c0"] > 0.5


def test_phase_diagram_json():
    """vesfem phase-diagram: the documented keys and H_2 = (2^(1/3) − 1, 2·2^(1/3)) (Table 3.1)."""
    res = CliRunner().invoke(cli.app, ["phase-diagram", "--n-max", "2", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert {"units", "radius_v_range", "delta_max", "n_max", "boundaries", "special_points",
            "grey_region", "numeric"} <= set(out)
    h2 = next(p for p in out["special_points"] if p["name"] == "H_2")
    assert (h2["delta"], h2["radius_v"]) == pytest.approx((2 ** (1 / 3) - 1, 2 * 2 ** (1 / 3)))
    # first- and second-order phase boundaries, and kissing curves (no order)
    assert all(b["order"] in (1, 2) or b["name"].startswith("kissing") for b in out["boundaries"])


@pytest.mark.parametrize("args, word", [
    (["--radius-v", "3:2"], "radius-v"), (["--delta-max", "2"], "delta-max"),
    (["--n-max", "0"], "n-max"), (["--volume", "-1"], "volume")])
def test_phase_diagram_bad_input(args, word):
    res = CliRunner().invoke(cli.app, ["phase-diagram", *args])
    assert res.exit_code == 2 and word in res.output
