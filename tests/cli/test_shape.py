"""vesfem.cli.shape: solve, render, export and gallery -- JSON keys, exit codes,
pictures and HTML pages, mesh round trips, seeding a solve from a contour file,
and the FEM hooks.

Literal numbers below come from analytic results, with the source named:
a sphere has G = 8π and, with spontaneous curvature, E = 2π(2 − c0)² in R_A = 1
units (2.29, 3.32); R_A = 1 fixes A = 4π and V = 4πv/3 (docs/CONVENTIONS.md).
Tolerances on the FEM cross-check are those demanded by issue 5 (energies 1e-6
relative, σ and p 1e-4); on the revolved surface those of issue 6 (A and V 1e-3).
"""
from __future__ import annotations

import json
import math
import re
import sys

import numpy as np
import pytest

from tests.cli.helpers import (
    DOCUMENTED_KEYS,
    PROLATE,
    assert_not_blank,
    assert_one_line_error,
    run,
    run_piped,
    solve_json,
)
from vesfem.core.model import Model
from vesfem.io import files as mesh
from vesfem.io import surface
from vesfem.solver.collocation import solve
from vesfem.solver.guesses import guess_from_contour
from vesfem.viz import opengl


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


@pytest.mark.parametrize("c0", [0.0, 1.0])
def test_solve_sphere_energy(c0):
    """E = 2π(2 − c0)² for the unit sphere (2.29, 3.32): 8π at c0 = 0."""
    d = solve_json("--v", 1, "--c0", c0, "--branch", "sphere")
    assert d["energy"] == pytest.approx(2 * math.pi * (2 - c0) ** 2, rel=1e-8)


def test_text_output_lists_the_numbers():
    r = run("solve", *PROLATE)
    assert r.exit_code == 0
    assert re.search(r"energy_over_8pi: 1\.\d+", r.stdout)


@pytest.mark.slow
def test_solve_necked_branch_json():
    """The issue's form: --branch necked at (V, Δ) returns the N shape with its neck."""
    r = run("solve", "--model", "sc", "--volume", "272", "--excess-area", "0.08",
            "--branch", "necked", "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["branch"] == "necked"
    assert out["volume_c0"] == pytest.approx(272, rel=1e-9)
    assert out["excess_area"] == pytest.approx(0.08, abs=1e-9)
    # a narrow neck, in both unit systems (a_C0 = a_RA · c0 with c0 = C0 R_A)
    assert 1e-3 < out["neck_radius_c0"] < 0.03
    assert out["neck_radius_c0"] == pytest.approx(out["neck_radius"] * out["c0"], rel=1e-12)
    assert out["sigma_c0"] > 0.5


@pytest.mark.slow
def test_ade_necked_is_the_pear_with_the_narrowest_neck():
    """In the wing of D^pear (v = 0.85, α = 2) two ADE pears share m0: --branch pear gives
    the lower, necked the one with the narrower neck; both solve the ADE equations at
    the requested m0."""
    state = ["--model", "ade", "--v", "0.85", "--c0", "0", "--m0", "18.1", "--alpha", "2",
             "--json"]
    pear = json.loads(run("solve", *state, "--branch", "pear").stdout)
    necked = run("solve", *state, "--branch", "necked")
    assert necked.exit_code == 0, necked.output
    necked = json.loads(necked.stdout)
    shapes = [pear, *pear["other_pears"]]
    assert len(shapes) >= 2
    narrowest = min(shapes, key=lambda s: s["neck_radius"])
    assert necked["neck_radius"] == pytest.approx(narrowest["neck_radius"], rel=1e-6)
    assert necked["energy"] == pytest.approx(narrowest["energy"], rel=1e-9)
    assert necked["m0"] == pytest.approx(18.1, rel=1e-12)


# --------------------------------------------------------------------------
# bad input: one line naming the parameter, exit status 2, nothing written
# --------------------------------------------------------------------------
@pytest.mark.parametrize("command,args,name", [
    ("render", [*PROLATE, "--output", "x.vtu"], "--output"),
    ("render", [*PROLATE], "--output"),
    ("render", ["--v", "1.2", "--output", "x.png"], "v"),
    ("render", [*PROLATE, "--output", "x.png", "--field", "nosuch"], "--field"),
    ("render", [*PROLATE, "--output", "x.png", "--html", "x.htm"], "--html"),
    ("render", [*PROLATE, "--output", "x.html", "--size", "10"], "size"),
    ("export", [*PROLATE, "--output", "x.png"], "--output"),
    ("export", [*PROLATE, "--output", "x.ply", "--contour"], "--output"),
    ("export", ["--v", "nan", "--output", "x.vtu"], "v"),
    ("export", [*PROLATE, "--output", "x.vtu", "--refine", "0"], "refine"),
    ("export", [*PROLATE, "--output", "x.vtu", "--refine", "1000000"], "refine"),
    ("export", [*PROLATE, "--output", "x.vtu", "--max-seconds", "-1"], "max-seconds"),
    ("render", [*PROLATE, "--output", "x.png", "--max-seconds", "nan"], "max-seconds"),
    ("gallery", ["--shape", "prolate", "--output", "g.png"], "--shape"),
    ("gallery", ["--shape", "prolate:1.5", "--output", "g.png"], "v"),
    ("gallery", ["--shape", "prolate:0.8", "--output", "g.html"], "--output"),
])
def test_bad_input_exits_2_and_writes_nothing(command, args, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert_one_line_error(run(command, *args), 2, name)
    assert not any(tmp_path.iterdir())  # nothing written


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
    assert d["surface_points"] > 1000 and d["surface_triangles"] > 2000
    assert_not_blank(out)


@pytest.mark.parametrize("broken, error, name, code, words", [
    # without OpenGL: a clear error
    ("vesfem.viz.opengl.check_gl",
     RuntimeError("no OpenGL library found (looked for libEGL, libGL, libOSMesa); "
                  "To fix: apt-get install -y --no-install-recommends libgl1 libegl1"),
     "x.png", 1, ("OpenGL", "libegl1")),
    # an ImportError from the HTML export itself (a trame piece missing) is exit 2
    ("vesfem.viz.scene.export_html",
     ImportError('export_html needs the HTML export of pyvista: pip install "vesfem[html]"\n'
                 "(more)"),
     "s.html", 2, ("--output", 'pip install "vesfem[html]"')),
], ids=["no-opengl", "html-import-error"])
def test_render_failure_is_one_line_and_writes_nothing(broken, error, name, code, words,
                                                       tmp_path, monkeypatch):
    def fails(*a, **k):
        raise error

    monkeypatch.setattr(broken, fails)
    out = tmp_path / name
    assert_one_line_error(run("render", *PROLATE, "--output", out), code, *words)
    assert not out.exists()


def _assert_html_page(path):
    text = path.read_text(errors="replace")
    assert path.stat().st_size > 100_000          # the vtk.js viewer is inlined
    assert "<html" in text.lower() and "vtk.js" in text.lower()


@pytest.mark.slow   # a fresh process: OpenGL, the solve, pyvista's trame server
def test_render_output_html_writes_the_interactive_page(tmp_path):
    """The installed script, piped: the page, the JSON, and nothing on stderr (no warning,
    no complaint of pyvista's trame server at exit)."""
    out = tmp_path / "sub" / "shape.html"
    p = run_piped("render", *PROLATE, "--output", out, "--field", "c_parallel", "--json")
    assert p.returncode == 0, p.stderr
    assert p.stderr == ""
    d = json.loads(p.stdout)
    assert d["output"] == str(out) and d["field"] == "c_parallel" and d["converged"]
    _assert_html_page(out)
    assert [p.name for p in out.parent.iterdir()] == ["shape.html"]


def test_render_png_and_html(tmp_path):
    png, html = tmp_path / "s.png", tmp_path / "s.html"
    r = run("render", *PROLATE, "--output", png, "--size", 200, "--html", html, "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["html"] == str(html)
    assert_not_blank(png)
    _assert_html_page(html)


@pytest.mark.parametrize("option", ["--output", "--html"])
def test_html_without_its_dependencies_exits_2_before_solving(tmp_path, monkeypatch, option):
    monkeypatch.setitem(sys.modules, "trame", None)      # as if trame were not installed
    monkeypatch.setattr("vesfem.cli.options.SolveRequest.solve",
                        lambda self: pytest.fail("solved before checking the HTML export"))
    args = ["--output", tmp_path / "s.html"] if option == "--output" else \
        ["--output", tmp_path / "s.png", "--html", tmp_path / "s.html"]
    r = run("render", *PROLATE, *args)
    assert_one_line_error(r, 2, option, 'pip install "vesfem[html]"')
    assert not any(tmp_path.iterdir())


def test_picture_is_the_revolved_surface(tmp_path):
    out = tmp_path / "pic.png"
    d = solve_json(*PROLATE, "--picture", out)
    assert d["picture"] == str(out) and d["picture_kind"] == "surface"
    assert_not_blank(out)


def test_picture_falls_back_to_the_contour_without_opengl(tmp_path, monkeypatch):
    def no_gl(*a, **k):
        raise RuntimeError("off-screen OpenGL rendering crashed with a segmentation fault")

    monkeypatch.setattr(opengl, "check_gl", no_gl)
    out = tmp_path / "pic.png"
    r = run("solve", *PROLATE, "--picture", out, "--json")
    assert r.exit_code == 0
    assert json.loads(r.stdout)["picture_kind"] == "contour"
    assert "matplotlib" in r.stderr
    assert_not_blank(out)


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
@pytest.mark.parametrize("ext", ["vtu", "xdmf", "ply", "stl", "obj"])
def test_export_surface_round_trip(tmp_path, ext, prolate08):
    out = tmp_path / f"shape.{ext}"
    r = run("export", *PROLATE, "--output", out, "--json")
    assert r.exit_code == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["kind"] == "surface" and d["format"] == ext
    # closed surface with the contour's A = 4π and V = 4πv/3 to 1e-3 (issue 6)
    assert abs(d["surface_area_error"]) < 1e-3 and abs(d["surface_volume_error"]) < 1e-3
    back = mesh.read_surface(out)
    ref = surface.revolve(prolate08)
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


def test_export_contour_round_trip_seeds_the_same_shape(tmp_path, prolate08):
    out = tmp_path / "mesh.vtu"
    r = run("export", *PROLATE, "--output", out, "--contour", "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["points"] == len(prolate08.s)
    c, scalars = mesh.read_contour(out)
    np.testing.assert_allclose(c.s, prolate08.s, rtol=0, atol=1e-14)
    np.testing.assert_allclose(c.psi, prolate08.psi, rtol=0, atol=1e-14)
    assert scalars["v"] == pytest.approx(0.8)
    # build the Guess from the contour read back and solve again
    r_ = np.array(c.r)
    r_[0] = r_[-1] = 0.0
    guess = guess_from_contour(c.with_radius(r_), symmetric=True, q=0.0, n=80)
    again = solve(Model("sc", v=0.8, c0=0.0), guess, branch="prolate")
    ref = prolate08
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

    from vesfem.fem.newton import FEMConvergenceError

    def broken(shape):
        raise FEMConvergenceError("Newton did not converge")

    monkeypatch.setattr(fem, "fem_report", broken)
    assert_one_line_error(run("solve", *PROLATE, "--check-fem", "--json"), 1, "FEM cross-check")

    def buggy(shape):   # not a convergence failure: a bug, exit 3
        raise RuntimeError("list index out of range")

    monkeypatch.setattr(fem, "fem_report", buggy)
    assert_one_line_error(run("solve", *PROLATE, "--check-fem", "--json"), 3,
                          "internal error: RuntimeError", "--debug")
