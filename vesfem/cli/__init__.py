"""The ``vesfem`` command line (typer): ``vesfem COMMAND --help`` shows each command's
options and examples.  Units: docs/CONVENTIONS.md.

* :mod:`vesfem.cli.guard`: the time budget, exit codes and one-line errors of every command;
* :mod:`vesfem.cli.common`: JSON output, output paths, help epilogs, progress;
* :mod:`vesfem.cli.options`: the shape options of solve, render and export;
* :mod:`vesfem.cli.checks`: the checks a shape passes before it is printed;
* :mod:`vesfem.cli.shape`: solve, render, export, gallery;
* :mod:`vesfem.cli.branch`: branch;
* :mod:`vesfem.cli.phases`: phases, phase-diagram;
* :mod:`vesfem.cli.sweep`: sweep;
* :mod:`vesfem.cli.stability`: stability, fluctuations;
* :mod:`vesfem.cli.explore`: explore;
* :mod:`vesfem.cli.fit`: fit.

Exit status (:mod:`vesfem.cli.guard`): 0 done, 1 not converged / a check failed / cannot
render / the time budget ran out, 2 bad input, 3 internal error (``vesfem --debug ...``
prints its traceback).  numpy, scipy, meshio, pyvista, matplotlib and the solver load
inside the commands, and help is click's plain text (no rich), so ``vesfem --help`` is
fast.
"""
from __future__ import annotations

import sys

import typer
from typer.core import TyperGroup

from vesfem.cli import branch, budding, explore, fit, phases, shape, stability, sweep
from vesfem.cli.guard import EXIT_STATUS, report, reset_debug, set_debug
from vesfem.cli.guard import click_exceptions as _cx

__all__ = ["app", "main"]

_NoArgs = getattr(_cx, "NoArgsIsHelpError", ())


class VesfemGroup(TyperGroup):
    """Typer's group: click's usage errors as a single line (exit 2), and anything a
    command did not handle through :func:`vesfem.cli.guard.report` (one line)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        token = set_debug(False)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except _NoArgs as e:  # its message is the help text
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
        except Exception as e:   # noqa: BLE001 - outside a command: the same mapping (report)
            sys.exit(report(e))
        finally:
            reset_debug(token)
        sys.exit(rv if isinstance(rv, int) else 0)

    def format_commands(self, ctx, formatter):
        """The command list with the whole first paragraph of each command's help (click
        would cut it to one line, or at a full stop such as the one in "Fig. 3.11")."""
        rows = []
        for name in self.list_commands(ctx):
            cmd = self.get_command(ctx, name)
            if cmd is not None and not cmd.hidden:
                rows.append((name, " ".join((cmd.help or "").split("\n\n")[0].split())))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


app = typer.Typer(
    cls=VesfemGroup, add_completion=False, no_args_is_help=True, rich_markup_mode=None,
    pretty_exceptions_show_locals=False,
    help="Equilibrium shapes of fluid lipid-bilayer vesicles (SC, ΔA, ADE): solve, render, "
         "export, gallery, branch, phases, phase-diagram, stability (against every azimuthal "
         "mode m), fluctuations (thermal spectra).  Energies in κ, lengths in R_A "
         "(CONVENTIONS.md).",
    epilog=EXIT_STATUS + "  Every command takes --max-seconds, its time budget.  See "
                         "'vesfem COMMAND --help' for examples.")


@app.callback()
def _options(debug: bool = typer.Option(
        False, "--debug", help="on an internal error (exit 3) print the traceback too")):
    """Equilibrium shapes of fluid lipid-bilayer vesicles."""
    set_debug(debug)


for _module in (shape, branch, phases, sweep, budding, stability, explore, fit):
    _module.register(app)
del _module


def main():  # pragma: no cover - entry point
    app(prog_name="vesfem")
