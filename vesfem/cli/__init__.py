"""The ``vesfem`` command line (typer): ``vesfem COMMAND --help`` shows each command's
options and examples.  Units: docs/CONVENTIONS.md.

* :mod:`vesfem.cli.common`: exit codes, one-line errors, JSON output, progress;
* :mod:`vesfem.cli.options`: the shape options of solve, render and export;
* :mod:`vesfem.cli.shape`: solve, render, export, gallery;
* :mod:`vesfem.cli.branch`: branch;
* :mod:`vesfem.cli.phases`: phases, phase-diagram.

Exit status 0 done, 1 not converged / a check failed / cannot render, 2 bad input.
Heavy libraries (scipy, meshio, pyvista, matplotlib) load inside the commands.
"""
from __future__ import annotations

import sys

import typer
from typer.core import TyperGroup

try:  # typer >= 0.2x vendors click; its exceptions are the ones raised
    from typer._click import exceptions as _cx
except ImportError:  # pragma: no cover - older typer on top of click
    from click import exceptions as _cx

from vesfem.cli import branch, phases, shape

__all__ = ["app", "main"]

_NoArgs = getattr(_cx, "NoArgsIsHelpError", ())


class VesfemGroup(TyperGroup):
    """Typer's group with click's usage errors printed as a single line (exit 2)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except _NoArgs as e:  # the help text (rich prints it while building the error)
            text = e.format_message()
            if text.strip():
                typer.echo(text)
            sys.exit(0)
        except _cx.UsageError as e:
            where = e.ctx.command_path if getattr(e, "ctx", None) is not None else "vesfem"
            msg = " ".join(e.format_message().split())
            typer.echo(f"vesfem: {msg} (see '{where} --help')", err=True)
            sys.exit(2)
        except _cx.ClickException as e:
            typer.echo(f"vesfem: {' '.join(e.format_message().split())}", err=True)
            sys.exit(e.exit_code)
        except typer.Abort:
            typer.echo("vesfem: aborted", err=True)
            sys.exit(1)
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    cls=VesfemGroup, add_completion=False, no_args_is_help=True,
    pretty_exceptions_show_locals=False,
    help="Equilibrium shapes of fluid lipid-bilayer vesicles (SC, ΔA, ADE): solve, render, "
         "export, gallery, branch, phases, phase-diagram.  Energies in κ, lengths in R_A "
         "(CONVENTIONS.md).",
    epilog="Exit status: 0 converged, 1 not converged / check failed / cannot render, "
           "2 bad input.  See 'vesfem COMMAND --help' for examples.")

for _module in (shape, branch, phases):
    _module.register(app)
del _module


def main():  # pragma: no cover - entry point
    app(prog_name="vesfem")
