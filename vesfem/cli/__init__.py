"""The ``vesfem`` command line (typer)."""
from vesfem.cli.main import app

__all__ = ["app"]
