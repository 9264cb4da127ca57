"""Observed convergence orders, shared by the FEM tests."""
import numpy as np


def observed_orders(values):
    """Observed orders from a sequence computed on meshes halved each time."""
    d = np.abs(np.diff(values))
    return np.log2(d[:-1] / d[1:])
