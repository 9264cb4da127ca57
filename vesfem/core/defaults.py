"""Names and defaults shared by the solver and the command line.

Plain Python (no numpy), so the CLI can offer them as choices and option defaults
without loading the solver: ``vesfem --help`` stays fast.
"""
from __future__ import annotations

__all__ = ["BRANCHES", "DEFAULT_TOL", "DEFAULT_MAX_ANGLE"]

# the named branches of vesfem.solver.branches.solve_shape
BRANCHES = ("prolate", "oblate", "pear", "stomatocyte", "sphere")
# collocation tolerance of vesfem.solver.collocation.solve (solve_bvp tol)
DEFAULT_TOL = 1e-7
# rad: max turn of the surface normal across one edge (vesfem.io.surface.revolve)
DEFAULT_MAX_ANGLE = 0.035
