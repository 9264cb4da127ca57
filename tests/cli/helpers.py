"""Running the ``vesfem`` command in tests, and what its output must look like.

Most commands run in-process through typer's CliRunner (which goes through the
same click ``main`` as the ``vesfem`` script); a few run the installed entry
point in a subprocess, to see what a user piping the output sees.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys

from typer.testing import CliRunner

from vesfem.cli import app

PROLATE = ["--model", "sc", "--v", "0.8", "--c0", "0", "--branch", "prolate"]
DOCUMENTED_KEYS = {  # README "Command line" and the solve --help epilog
    "model", "branch", "v", "c0", "energy", "reduced_area_difference", "sigma", "pressure",
    "sigma_c0", "pressure_c0", "area", "volume", "neck_radius", "nodes", "residual",
    "hamiltonian_max", "converged", "m", "c0_bar",
}
ANSI = re.compile(r"\x1b\[")


def run(*args, env=None):
    """Invoke the CLI in-process; returns the click Result (stdout, stderr separate)."""
    return CliRunner().invoke(app, [str(a) for a in args], prog_name="vesfem", env=env)


def vesfem_exe():
    exe = shutil.which("vesfem")
    return [exe] if exe else [sys.executable, "-m", "vesfem.cli"]


def run_piped(*args, timeout=120):
    """Run the installed entry point with stdout/stderr piped (not terminals)."""
    return subprocess.run([*vesfem_exe(), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def solve_json(*args):
    r = run("solve", *args, "--json")
    assert r.exit_code == 0, r.stderr
    return json.loads(r.stdout)


def assert_not_blank(path):
    from tests.viz.pixels import rgb, stats

    assert os.path.getsize(path) > 1000
    bg, n_colours, _, _ = stats(rgb(path))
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
