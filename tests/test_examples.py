"""Every figure script in examples/ runs with --quick and writes a non-blank PNG.

The scripts run in subprocesses, all started at once (they are independent),
writing into a temporary directory (``--out``, ``--meshes``) so the committed
full-resolution figures in examples/figures and the meshes in meshes/ are not
touched.  Meshes the scripts write are read back with vesfem.io.files.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import SWEEP272_COPY
from tests.viz.pixels import rgb, stats
from vesfem.io import files as mesh

# every example runs once (the fixture below), about a minute in all
pytestmark = pytest.mark.slow

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCRIPTS = sorted(p.name for p in EXAMPLES.glob("fig_*.py"))
TIMEOUT = 300


# The V = 272 phase sweep is computed once, by this script, and its results database
# (phases.sqlite in its --meshes directory) is read by the scripts that draw the same sweep.
# Where the run's sweep272 fixture (tests/conftest.py: the same volume, Δ_max, step and
# necks) has finished first, the script starts from a copy of its database and resumes.
SWEEP_PRODUCER = "fig_3_7_energy_v272.py"
# The scripts that take ``--db`` get the run's branch database (tests/conftest.py
# ``branch_db``, which the budding tests share): each ΔA branch is computed once, by
# whichever process needs it first, while the others wait for it (the branch store's
# lock per branch) and read it.


def _uses_sweep(name: str) -> bool:
    text = (EXAMPLES / name).read_text()
    return "phases.sqlite" in text or f"from {SWEEP_PRODUCER[:-3]} import" in text


def _uses_branch_db(name: str) -> bool:
    return "args.db" in (EXAMPLES / name).read_text()


SWEEP_USERS = sorted(n for n in SCRIPTS if n != SWEEP_PRODUCER and _uses_sweep(n))


def _start(name, d, meshes, env, db=None):
    cmd = [sys.executable, str(EXAMPLES / name), "--quick", "--out", str(d / "figures"),
           "--meshes", str(meshes)]
    if db is not None and _uses_branch_db(name):
        cmd += ["--db", str(db)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=d, env=env)


def _finish(p):
    try:
        stdout, stderr = p.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        p.kill()
        stdout, stderr = p.communicate()
    return p.returncode, stdout, stderr


@pytest.fixture(scope="module")
def runs(tmp_path_factory, branch_db, run_dir, request):
    # one BLAS thread each: the scripts run side by side; the sweep's producer starts
    # from the run's sweep272 (computed once for the run: tests/conftest.py), and those
    # that draw the sweep start when the producer is done
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    dirs = {name: tmp_path_factory.mktemp(name[:-3]) for name in SCRIPTS}
    shared = dirs.get(SWEEP_PRODUCER, tmp_path_factory.mktemp("sweep")) / "meshes"

    def start(name):
        meshes = shared if name == SWEEP_PRODUCER or name in SWEEP_USERS else dirs[name] / "meshes"
        return _start(name, dirs[name], meshes, env, branch_db)

    running = {name: start(name) for name in dirs
               if name not in SWEEP_USERS and name != SWEEP_PRODUCER}
    out = {}
    if SWEEP_PRODUCER in dirs:
        request.getfixturevalue("sweep272")   # its database copied to the run's directory
        shared.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(run_dir / SWEEP272_COPY, shared / "phases.sqlite")
        out[SWEEP_PRODUCER] = (dirs[SWEEP_PRODUCER], *_finish(start(SWEEP_PRODUCER)))
    running.update({name: start(name) for name in SWEEP_USERS})
    for name, p in running.items():
        out[name] = (dirs[name], *_finish(p))
    return out


def test_there_are_examples():
    assert {"fig_3_3_sigma_p.py", "fig_3_4_multiplet_energies.py", "fig_sc_branches_c0_0.py",
            "fig_gallery.py"} <= set(SCRIPTS)


@pytest.mark.parametrize("name", SCRIPTS)
def test_example_runs_quick_and_writes_its_png(runs, name):
    d, code, stdout, stderr = runs[name]
    assert code == 0, f"{name} failed:\n{stderr[-3000:]}"
    png = d / "figures" / name.replace(".py", ".png")
    assert str(png) in stdout.splitlines(), stdout
    background, n_colours, _, _ = stats(rgb(png))
    assert background < 0.97 and n_colours > 20, f"{png} looks blank"
    for line in stdout.splitlines():   # meshes it wrote read back
        if line.endswith(".vtu") and "/meshes/" in line:
            c, scalars = mesh.read_contour(line)
            assert c.r.min() >= -1e-12 and c.s[-1] > 0 and "v" in scalars
        elif line.endswith(".ply"):
            s = mesh.read_surface(line)
            assert s.n_triangles > 0 and s.volume() > 0



# --- examples/nonaxisymmetric_scan.py: the m >= 1 scans of issue 21, item 4 -----------
def _quick_with_record(tmp_path_factory, script: str):
    """Run ``script`` --quick in a fresh directory: (the directory, its stdout, the JSON
    record ``<name>_quick.json`` it writes there)."""
    import json

    name = script.removesuffix(".py")
    d = tmp_path_factory.mktemp(name)
    p = subprocess.run([sys.executable, str(EXAMPLES / script), "--quick", "--out", str(d),
                        "--meshes", str(d)], capture_output=True, text=True, timeout=TIMEOUT,
                       cwd=d)
    assert p.returncode == 0, p.stderr[-3000:]
    return d, p.stdout, json.loads((d / f"{name}_quick.json").read_text())


@pytest.fixture(scope="module")
def nonaxisymmetric(tmp_path_factory):
    """The quick scans, by the script's own main (its JSON records and its PNG)."""
    return _quick_with_record(tmp_path_factory, "nonaxisymmetric_scan.py")


def test_nonaxisymmetric_scan_quick_writes_its_png(nonaxisymmetric):
    d, stdout, _ = nonaxisymmetric
    png = d / "nonaxisymmetric_scan.png"
    assert str(png) in stdout.splitlines()
    background, n_colours, _, _ = stats(rgb(png))
    assert background < 0.97 and n_colours > 20


def test_nonaxisymmetric_scan_finds_the_oblate_m2_onset(nonaxisymmetric):
    """SC, c0 = 0: the oblate is a saddle toward the triaxial shapes (m = 2) near the
    sphere and a minimum against every m ≤ 6 below an onset between v = 0.7 and 0.8,
    located (solved) where its m = 2 eigenvalue changes sign between the bracketing
    shapes; the prolate at v = 0.8 stays stable for every m over c0 in [0, 4]."""
    _, _, out = nonaxisymmetric
    records = {r["name"]: r for r in out["records"]}
    obl = records["oblate/discocyte"]
    (onset,) = obl["onsets"]
    assert onset["m"] == 2 and onset["kind"] == "regains" and onset["located"] == "solved"
    assert 0.7 < onset["value"] < 0.8
    lo, hi = onset["eigenvalues"]
    assert lo < 0 < hi                                      # v decreases along the branch
    assert records["prolate (symmetric)"]["onsets"] == []


def test_nonaxisymmetric_scan_ade_oblate_is_the_mapped_da_oblate(nonaxisymmetric):
    """The ΔA oblate at v = 0.7 first goes unstable to m = 2 as Δa grows; the ADE shape
    solved at m0 = m + 2c̄0/α of that onset (α = 1.4 and 4) has the same vanishing
    eigenvalue (the m ≥ 1 spectrum depends only on the contour and multipliers)."""
    _, _, out = nonaxisymmetric
    da = next(r for r in out["records"] if r["name"] == "oblate (ΔA)")
    assert da["first_unstable"]["m"] == 2
    assert len(out["ade_checks"]) == 2
    for c in out["ade_checks"]:
        assert abs(c["lambda_ade"]) < 1e-5 and abs(c["lambda_ade"] - c["lambda_da"]) < 1e-6


# --- examples/fit_outline.py: fitting a measured vesicle (issue 22) --------------------
@pytest.fixture(scope="module")
def fit_outline(tmp_path_factory):
    """The quick series fit, by the script's own main (its JSON record and its PNG)."""
    return _quick_with_record(tmp_path_factory, "fit_outline.py")


def test_fit_outline_quick_writes_its_png(fit_outline):
    d, stdout, _ = fit_outline
    png = d / "fit_outline.png"
    assert str(png) in stdout.splitlines()
    background, n_colours, _, _ = stats(rgb(png))
    assert background < 0.97 and n_colours > 20


def test_fit_outline_recovers_the_pear_and_rejects_the_bad_frames(fit_outline):
    """The series' state is the solved pear's within its reported one-sigma × 3, the broken
    and the square frames are rejected with their reasons, the rest used; the image of a
    frame gives the same branch and v within 0.005."""
    _, _, out = fit_outline
    fit, truth, u = out["fit"], out["truth"], out["fit"]["uncertainty"]
    assert fit["branch"] == truth["branch"] == "pear"
    for key in ("v", "delta_a", "c0_bar", "radius"):
        assert abs(fit[key] - truth[key]) <= 3 * u[key], key
    assert out["rejected"]["broken"].startswith("broken outline")
    assert out["rejected"]["square"].startswith("not a vesicle outline")
    assert u["frames_used"] == out["frames"] - 2
    assert fit["m0"] == pytest.approx(fit["m"] + 2 * fit["c0_bar"] / 4.0)
    assert fit["distance_to"]["L_pear"] < 0
    image = out["image"]
    assert image["branch"] == "pear" and abs(image["v"] - truth["v"]) < 0.005
