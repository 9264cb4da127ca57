"""The ``vesfem`` app (vesfem.cli): the entry point, help, one-line usage errors,
quiet piped output, and a start that loads no heavy library (numpy and the solver
included) and no rich."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest
import typer

from tests.cli.helpers import ANSI, PROLATE, run, run_piped
from vesfem.cli import app

COMMANDS = ["solve", "render", "export", "gallery", "branch", "phases", "phase-diagram"]
# modules (and their submodules) that only a command, not its help, may load
HEAVY = ("numpy", "scipy", "meshio", "pyvista", "matplotlib", "vtk", "vtkmodules", "skfem",
         "rich", "typer.rich_utils", "vesfem.solver", "vesfem.io", "vesfem.phases",
         "vesfem.fem", "vesfem.viz", "vesfem.sweeps")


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


@pytest.mark.parametrize("command", COMMANDS)
def test_examples_in_help_stay_on_one_line(command):
    """Click rewraps help paragraphs; each example of an epilog is printed as typed, on
    one line however long (the ``\\b`` marker of vesfem.cli.common.epilog)."""
    source = typer.main.get_command(app).commands[command].epilog
    examples = [p.removeprefix("\b\n") for p in source.split("\n\n") if p.startswith("\b\n")]
    assert any(e.startswith(f"vesfem {command} ") for e in examples)
    r = run(command, "--help")
    assert r.exit_code == 0 and "\b" not in r.stdout
    lines = [line.strip() for line in r.stdout.splitlines()]
    assert [e for e in examples if e not in lines] == []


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


# loads vesfem.cli, runs ``vesfem ARGV`` (unless ARGV is None), prints the HEAVY modules loaded
PROBE = """
import sys
import vesfem.cli
argv, heavy = {argv!r}, {heavy!r}
if argv is not None:
    sys.argv = ["vesfem", *argv]
    try:
        vesfem.cli.main()
    except SystemExit as e:
        assert e.code == 0, e.code
print(sorted(m for m in sys.modules if m in heavy or m.startswith(tuple(h + "." for h in heavy))))
"""


@pytest.mark.parametrize("argv", [None, ["--help"], ["solve", "--help"], ["phases", "--help"]])
def test_start_loads_no_heavy_library(argv):
    """``import vesfem.cli`` and ``vesfem [COMMAND] --help`` import no numpy, scipy, solver,
    meshio, pyvista, ... and no rich (typer.rich_utils): those load inside the commands."""
    probe = PROBE.format(argv=argv, heavy=HEAVY)
    p = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines()[-1] == "[]", p.stdout.splitlines()[-1]
