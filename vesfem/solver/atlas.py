"""The atlas of the ΔA pear branch: its points at a grid of v, shipped with the package.

:func:`vesfem.solver.area_difference.pears` finds every pear at a state as the roots of
c̄0(m) = c0 (SC, (4.3)) or m0(m) = m0 (ADE, (4.13)) along the ΔA pear branch at fixed v,
which it otherwise follows by pseudo-arclength from the SC pear at v = 0.85, c0 = 3 on
every call (10–20 s on 2 cores).  The atlas holds, for each v of :data:`GRID`, the points of
that very path (:func:`~vesfem.solver.pear_path.pear_path` both ways from its
start, ds = :data:`DS`): the scalars m, c̄0, G and the neck radius, and a compact warm
start (the converged Guess re-meshed by curvature, :func:`adapted`, its five core rows
ψ, J, γ, r, D per segment in float32; z, A, V, M, G are integrated back from them).
The roots are bracketed on the stored scalars and every pear is solved from the
stored warm start with the model's own equations, so nothing returned comes from the
file but a starting point.

The file records the settings it was made with (:func:`settings`); it is refused
(:class:`AtlasMismatch`) when they are not this code's.  Rebuild it with
``python -m vesfem.solver.atlas [PATH]`` (14 minutes on 2 busy cores).
"""
from __future__ import annotations

import functools
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import vesfem
from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.errors import ConvergenceError
from vesfem.core.state import BENDING, DIFF, GAMMA, NSTATE, PSI, Guess, J, R, Z
from vesfem.solver import pear_path as path_of
from vesfem.solver.equations import integral_rates

__all__ = ["GRID", "DS", "PATH", "Atlas", "AtlasPoint", "AtlasMismatch", "AtlasFallback",
           "settings", "load", "neighbours", "warm_near", "build"]

#: The reduced volumes of the atlas: the pear branch of L needs √2/2 < v < 1.
GRID = tuple(round(0.72 + 0.02 * k, 2) for k in range(14))   # 0.72 … 0.98
#: The pseudo-arclength step of the stored paths (that of the full route of ``pears``).
DS = 0.1
#: The shipped file.
PATH = Path(__file__).resolve().parent.parent / "data" / "pear_atlas.npz"
#: Warm starts are stored on a curvature mesh of this many nodes per radian, at every
#: WARM_EVERY-th point of a path (and its ends and start): a pear converges from a stored
#: neighbour several points away, and the atlas test re-solves every stored one.
NODES_PER_RADIAN, WARM_EVERY = 24.0, 8
FORMAT = 1
CORE = (PSI, J, GAMMA, R, DIFF)


class AtlasMismatch(ConvergenceError):
    """The atlas file is missing or was made with other settings than this code's."""


class AtlasFallback(UserWarning):
    """The atlas could not answer a state; the branch was followed instead (slow)."""


def settings(tol: float = DEFAULT_TOL) -> dict:
    """What a path of the atlas depends on: the collocation tolerance, the route's
    constants (:mod:`vesfem.solver.pear_path`), the grid and the file format."""
    start = [path_of.START_V, path_of.PEAR_SC_C0, path_of.START_FRACTION]
    return {"format": FORMAT, "vesfem": vesfem.__version__, "tol": tol, "ds": DS,
            "min_neck": path_of.MIN_NECK, "start": start,
            "grid": list(GRID), "nodes_per_radian": NODES_PER_RADIAN, "warm_every": WARM_EVERY}


@dataclass(frozen=True)
class AtlasPoint:
    """One stored point of the branch at ``v``: the ΔA shape at m (c̄0 = −q/2, bending
    energy G, neck radius or None); ``start`` marks where both paths began; ``guess``
    is its warm start, where one is stored (else None)."""

    v: float
    m: float
    c0_bar: float
    energy: float
    neck_radius: float | None
    start: bool
    guess: Guess | None

    @property
    def value(self) -> float:   # the path parameter λ = m, as on an ArclengthPoint
        return self.m


def _compact(g: Guess) -> Guess:
    from vesfem.solver.mesh_adaptation import adapted

    return adapted(g, NODES_PER_RADIAN)


def _rebuilt(x: np.ndarray, core: np.ndarray, params: np.ndarray) -> Guess:
    """A full Guess from the core rows: z, A, V, M, G by the trapezoidal rule."""
    lengths = tuple(float(length) for length in params[:2])
    y = np.zeros((2 * NSTATE, x.size))
    dt = np.diff(x)
    for k, length in enumerate(lengths):
        seg = y[k * NSTATE:(k + 1) * NSTATE]
        seg[list(CORE)] = core[5 * k:5 * (k + 1)]
        rates = integral_rates(seg[PSI], seg[J], seg[R], seg[DIFF])
        for row, rate in zip(range(Z, BENDING + 1), rates, strict=True):
            seg[row, 1:] = np.cumsum(0.5 * (rate[1:] + rate[:-1]) * dt) * length
    return Guess(x, y, lengths, *(float(a) for a in params[2:]))


@dataclass(frozen=True)
class Atlas:
    """The loaded atlas: per grid v, its points in path order (fold end first)."""

    settings: dict
    data: dict

    def branch(self, v: float) -> list[AtlasPoint]:
        """The stored points at the grid volume ``v`` ([] where the path was not made)."""
        k = GRID.index(v)
        d = self.data
        out = []
        for i in np.flatnonzero(d["which"] == k):
            m, c0_bar, energy, neck = d["scalars"][i]
            w = d["warm"][i]
            guess = None if w < 0 else _rebuilt(
                d["x"][d["offsets"][w]:d["offsets"][w + 1]],
                d["core"][:, d["offsets"][w]:d["offsets"][w + 1]].astype(float), d["params"][w])
            out.append(AtlasPoint(v, float(m), float(c0_bar), float(energy),
                                  None if np.isnan(neck) else float(neck),
                                  bool(self.data["start"][i]), guess))
        return out


def neighbours(v: float) -> tuple[float, ...]:
    """The grid volumes next to ``v``, nearest first: (v,) on the grid, () outside it."""
    for g in GRID:
        if abs(v - g) < 1e-9:
            return (g,)
    if not GRID[0] < v < GRID[-1]:
        return ()
    hi = next(g for g in GRID if g > v)
    lo = GRID[GRID.index(hi) - 1]
    return (lo, hi) if v - lo <= hi - v else (hi, lo)


def warm_near(points: list[AtlasPoint], i: int) -> Guess:
    """The stored warm start nearest (in path order) to point ``i``."""
    _, j = min((abs(k - i), k) for k, p in enumerate(points) if p.guess is not None)
    return points[j].guess


@functools.lru_cache(maxsize=4)
def _read(path: str) -> tuple[dict, dict]:
    with np.load(path) as f:
        return json.loads(str(f["settings"])), {k: f[k] for k in f.files if k != "settings"}


def load(tol: float = DEFAULT_TOL, path: Path | None = None) -> Atlas:
    """The atlas at ``path`` (default :data:`PATH`); AtlasMismatch when it is missing or
    its settings are not :func:`settings` (``tol``)."""
    path = PATH if path is None else path
    if not Path(path).exists():
        raise AtlasMismatch(f"no pear atlas at {path} (python -m vesfem.solver.atlas makes it)")
    made, data = _read(str(path))
    want = settings(tol)
    if made != want:
        diff = ", ".join(f"{k} {made.get(k)!r} (not {want[k]!r})" for k in want
                         if made.get(k) != want[k])
        raise AtlasMismatch(f"the pear atlas {path} was made with other settings: {diff}; "
                            "python -m vesfem.solver.atlas rebuilds it")
    return Atlas(made, data)


def _branch(v: float, tol: float) -> list[tuple]:
    """(m, c̄0, G, neck, start, compact Guess) of the path of ``pears`` at ``v``."""
    kw = dict(ds=DS, through_folds=False, start=path_of.pear_start(v, {"tol": tol}),
              solve_kwargs={"tol": tol})
    points = list(path_of.pear_path(v, -1, **kw))[::-1]
    points += [p for p in path_of.pear_path(v, 1, **kw) if p.s != 0.0]
    if any(p.shape.state.junction != "neck" for p in points):
        raise ValueError(f"a pear at v = {v:g} has its junction off the neck")
    last = len(points) - 1
    return [(p.value, p.shape.c0_bar, p.shape.bending_energy, p.shape.neck_radius, p.s == 0.0,
             _compact(p.shape.state.warm) if i % WARM_EVERY == 0 or i == last or p.s == 0.0
             else None) for i, p in enumerate(points)]


def build(path: Path = PATH, tol: float = DEFAULT_TOL, processes: int = 2) -> Path:
    """Make the atlas at ``path``: the path of ``pears`` at every v of :data:`GRID`."""
    from multiprocessing import Pool

    made = settings(tol)   # the solver is imported before the workers fork
    far_first = sorted(GRID, key=lambda v: -abs(v - made["start"][0]))
    with Pool(processes) as pool:
        done = dict(zip(far_first, pool.starmap(_branch, [(v, tol) for v in far_first],
                                                chunksize=1), strict=True))
    branches = [done[v] for v in GRID]
    rows = [(k, *p) for k, branch in enumerate(branches) for p in branch]
    guesses = [r[6] for r in rows if r[6] is not None]
    stored = np.array([r[6] is not None for r in rows])
    sizes = [g.x.size for g in guesses]
    np.savez_compressed(
        path, settings=json.dumps(made),
        which=np.array([r[0] for r in rows], np.int16),
        scalars=np.array([[r[1], r[2], r[3], np.nan if r[4] is None else r[4]]
                          for r in rows]),
        start=np.array([r[5] for r in rows]),
        warm=np.where(stored, np.cumsum(stored) - 1, -1),
        params=np.array([[*g.lengths, g.sigma_hat, g.p, g.q] for g in guesses]),
        offsets=np.concatenate([[0], np.cumsum(sizes)]),
        x=np.concatenate([g.x for g in guesses]),
        core=np.concatenate([np.vstack([g.y[k * NSTATE + np.array(CORE)] for k in range(2)])
                             for g in guesses], axis=1).astype(np.float32))
    _read.cache_clear()
    return Path(path)


if __name__ == "__main__":   # python -m vesfem.solver.atlas [PATH]
    import time

    t0 = time.perf_counter()
    out = build(Path(sys.argv[1]) if len(sys.argv) > 1 else PATH)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB) in {time.perf_counter() - t0:.0f} s")
