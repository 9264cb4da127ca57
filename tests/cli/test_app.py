"""The ``vesfem`` app (vesfem.cli): the entry point, help, one-line usage errors,
quiet piped output, and a start that loads no heavy library."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.cli.helpers import ANSI, PROLATE, run, run_piped

COMMANDS = ["solve", "render", "export", "gallery", "branch", "phases", "phase-diagram"]
HEAVY = ("scipy", "meshio", "pyvista", "matplotlib", "vtk", "vtkmodules", "skfem")


def test_top_level_help_lists_every_command_in_order():
    r = run("--help")
    assert r.exit_code == 0
    where = [r.stdout.find(f" {c} ") for c in COMMANDS]
    assert all(w >= 0 for w in where), dict(zip(COMMANDS, where, strict=True))
    assert where == sorted(where)
    assert "Exit status" in r.stdout


def test_no_arguments_prints_help_and_exits_0():
    r = run()
    assert r.exit_code == 0 and "Usage" in r.stdout


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_examples_in_help(command):
    r = run(command, "--help")
    assert r.exit_code == 0
    assert "Examples" in r.stdout and f"vesfem {command}" in r.stdout


def test_unknown_command_is_one_line_exit_2():
    r = run("nosuch")
    assert r.exit_code == 2 and r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1 and "nosuch" in r.stderr


def test_usage_error_from_the_installed_script_is_one_line():
    p = run_piped("solve", "--v", "0.8", "--branch", "nosuch")
    assert p.returncode == 2 and p.stdout == ""
    assert len(p.stderr.strip().splitlines()) == 1 and "--branch" in p.stderr


def test_piped_output_is_quiet_json():
    p = run_piped("solve", *PROLATE, "--json")
    assert p.returncode == 0
    assert p.stderr == ""                      # no progress bar, no warnings
    assert not ANSI.search(p.stdout)           # no colour
    assert json.loads(p.stdout)["branch"] == "prolate"
    h = run_piped("render", "--help")
    assert h.returncode == 0 and "Examples" in h.stdout and not ANSI.search(h.stdout)


def test_python_dash_m_runs_the_same_app():
    p = subprocess.run([sys.executable, "-m", "vesfem.cli", "solve", "--help"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and "Usage: vesfem solve" in p.stdout and "Examples" in p.stdout


@pytest.mark.parametrize("code", [
    "import vesfem.cli",
    "import sys; from vesfem.cli import app; sys.argv = ['vesfem', '--help']; app()",
    "import sys; from vesfem.cli import app; sys.argv = ['vesfem', 'solve', '--help']; app()",
])
def test_start_loads_no_heavy_library(code):
    """``vesfem --help`` and ``vesfem solve --help`` import no scipy, meshio, pyvista, ...:
    those load inside the commands."""
    probe = (f"import atexit, sys\n"
             f"atexit.register(lambda: print('HEAVY', sorted(m for m in sys.modules "
             f"if m.split('.')[0] in {HEAVY!r})))\n"
             f"{code}\n")
    p = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    heavy = [line for line in p.stdout.splitlines() if line.startswith("HEAVY")]
    assert heavy == ["HEAVY []"], heavy
