"""The checks a shape must pass before the command line prints it as solved.

They live in :mod:`vesfem.solver.checks` (the sweep runner, below the command line,
applies the same ones to every point it stores); this module re-exports them.  A
shape that fails one is a :class:`~vesfem.core.errors.ConvergenceError` (exit 1)
naming the failed check.
"""
from __future__ import annotations

from vesfem.solver.checks import checked, checked_summary, shape_problems

__all__ = ["shape_problems", "checked", "checked_summary"]
