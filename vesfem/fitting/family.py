"""The model-outline families of the fit: solved meridian sections stored on a grid, and
their interpolation for the coarse search.

Every stored member is a solved shape, and each is a ΔA state (v, Δa) with its c̄0
(an SC shape at c0 is the ΔA shape at its own m with c̄0 = c0, (4.3)):

* ``prolate``, ``oblate``, ``stomatocyte``: the SC branches at c0 = 0 (c̄0 = 0), one
  parameter, on a grid uniform in w = √(1 − v) (the l = 2 deformation grows as √(1 − v),
  (3.39)).  The SC prolates and oblates span only a thin band of Δa at each v as c0
  varies (README: dΔa/dc0 ≈ 1e-6), so their outline fixes v and Δa(v) but not c̄0 (the
  second sheet of ΔA prolates, :mod:`vesfem.solver.da_prolate`, is not in the family).
* ``pear``, ``budded``: the ΔA pear branch of the shipped atlas (:mod:`vesfem.solver.atlas`)
  at each of its volumes, every stored path point re-solved (ΔA, own equations) for its
  section; split where c̄0(m) has its minimum along the path: c̄0 falling with m is the
  pear (the SC saddle), rising the budded shape (the SC minimum; the neck closes at
  L^pear (4.26)).  Two parameters: v and the position u ∈ [0, 1] along the piece.

Sections are stored on :data:`K` points by normalised arclength from the north pole
(r = 0, z > 0) to the south pole, R_A = 1, centred at the centroid of the section's
enclosed area, asymmetric ones turned so that +z points to the bud / the mouth.
Rebuild with ``python -m vesfem.fitting.family [PATH]`` (262 s on 2 busy cores; equal to
the shipped file to 6e-6, its float32 sections).
"""
from __future__ import annotations

import functools
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.errors import ConvergenceError

__all__ = ["FAMILY_BRANCHES", "K", "PATH", "Member", "Family", "Corrected", "load", "build",
           "section_of",
           "symmetric_volumes"]

#: The branches a fit can use.
FAMILY_BRANCHES = ("prolate", "oblate", "stomatocyte", "pear", "budded")
#: Points per stored meridian section (north pole to south pole).
K = 161
PATH = Path(__file__).resolve().parent.parent / "data" / "fit_family.npz"
FORMAT = 1
#: (v_max, v_min, number of volumes) of the c0 = 0 branches, uniform in √(1 − v).
SYMMETRIC_RANGE = {"prolate": (0.995, 0.62, 40), "oblate": (0.995, 0.56, 40),
                   "stomatocyte": (0.62, 0.32, 16)}


def symmetric_volumes(branch: str) -> np.ndarray:
    """The reduced volumes of a c0 = 0 family, largest first."""
    hi, lo, n = SYMMETRIC_RANGE[branch]
    return 1.0 - np.linspace(np.sqrt(1.0 - hi), np.sqrt(1.0 - lo), n) ** 2


def section_of(r: np.ndarray, z: np.ndarray, flip: bool = False) -> np.ndarray:
    """(K, 2) array of (r, z) on :data:`K` points by normalised arclength, centred at the
    centroid of the body of revolution's cross-section (the area enclosed by ±r)."""
    r, z = np.asarray(r, float), np.asarray(z, float)
    if flip:
        r, z = r[::-1], -z[::-1]
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r), np.diff(z)))])
    t = np.linspace(0.0, s[-1], K)
    rr, zz = np.interp(t, s, r), np.interp(t, s, z)
    w = -np.diff(zz) * 0.5 * (rr[1:] + rr[:-1])      # ∫ r dz along the half section
    zc = np.sum(w * 0.5 * (zz[1:] + zz[:-1])) / np.sum(w)
    return np.column_stack([rr, zz - zc])


def _bud_down(r: np.ndarray, z: np.ndarray) -> bool:
    """True when the smaller part of a pear (the bud, split at the narrowest waist)
    or the mouth of a stomatocyte lies at negative z."""
    inner = slice(len(r) // 20, len(r) - len(r) // 20)
    k = inner.start + int(np.argmin(r[inner]))
    north = np.sum(np.abs(np.diff(z[:k + 1])) * r[:k])
    south = np.sum(np.abs(np.diff(z[k:])) * r[k:-1])
    return south < north


@dataclass(frozen=True)
class Member:
    """One stored solved shape: its state, its section and (c0 = 0 branches) its warm start."""

    branch: str
    v: float
    delta_a: float
    c0_bar: float
    neck_radius: float | None
    section: np.ndarray


@dataclass(frozen=True)
class Family:
    """One branch's members on its grid: ``sections`` (n_v, n_u, K, 2) with the scalars
    ``delta_a``, ``c0_bar`` (n_v, n_u) at the volumes ``volumes`` (n_u = 1 for c0 = 0
    branches); pear pieces hold ``counts`` points per volume (the rest is padding)."""

    branch: str
    volumes: np.ndarray
    sections: np.ndarray
    delta_a: np.ndarray
    c0_bar: np.ndarray
    neck: np.ndarray
    counts: np.ndarray
    warm: tuple

    @property
    def dimension(self) -> int:
        return 1 if self.sections.shape[1] == 1 else 2

    @property
    def symmetric(self) -> bool:
        return self.branch in ("prolate", "oblate")

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the family coordinates: (v) or (v, u)."""
        lo, hi = float(self.volumes.min()), float(self.volumes.max())
        if self.dimension == 1:
            return np.array([lo]), np.array([hi])
        return np.array([lo, 0.0]), np.array([hi, 1.0])

    def _piece(self, k: int, u: float):
        n = int(self.counts[k])
        x = u * (n - 1)
        j = min(int(x), n - 2)
        return j, x - j

    def _blend(self, field: np.ndarray, p) -> np.ndarray:
        """``field`` (n_v, n_u, ...) linearly interpolated at the coordinates ``p``."""
        vols = self.volumes
        order = np.argsort(vols)
        v = float(np.clip(p[0], vols.min(), vols.max()))
        kk = order[np.clip(np.searchsorted(vols[order], v) - 1, 0, len(vols) - 2)]
        k2 = order[list(order).index(kk) + 1]
        t = (v - vols[kk]) / (vols[k2] - vols[kk])
        if self.dimension == 1:
            return (1 - t) * field[kk, 0] + t * field[k2, 0]
        u = float(np.clip(p[1], 0.0, 1.0))
        out = 0.0
        for k, wk in ((kk, 1 - t), (k2, t)):
            j, f = self._piece(k, u)
            out = out + wk * ((1 - f) * field[k, j] + f * field[k, j + 1])
        return out

    def section(self, p) -> np.ndarray:
        """The interpolated (K, 2) section at the family coordinates ``p``."""
        return self._blend(self.sections, p)

    def state(self, p) -> dict:
        """v, Δa, c̄0 and the neck radius (None without one) interpolated at ``p``."""
        neck = float(self._blend(self.neck, p))
        return {"v": float(np.clip(p[0], self.volumes.min(), self.volumes.max())),
                "delta_a": float(self._blend(self.delta_a, p)),
                "c0_bar": float(self._blend(self.c0_bar, p)),
                "neck_radius": None if not np.isfinite(neck) else neck}

    def starts(self, n: int = 5) -> list[np.ndarray]:
        """Coordinates spread over the family, for the coarse search."""
        lo, hi = self.bounds()
        if self.dimension == 1:
            return [np.array([v]) for v in np.linspace(lo[0], hi[0], n)]
        vs = np.linspace(lo[0], hi[0], n)
        return [np.array([v, u]) for v in vs for u in np.linspace(0.1, 0.9, n)]

    def nearest_warm(self, v: float):
        """The stored warm start (c0 = 0 branches) at the grid volume nearest ``v``."""
        k = int(np.argmin(np.abs(self.volumes - v)))
        return self.warm[k]


@dataclass(frozen=True)
class Corrected:
    """``base`` with every section shifted by ``shift`` (K, 2): the interpolation error
    near a fit, so that the fit lands on solved shapes (:mod:`vesfem.fitting.ensemble`)."""

    base: Family
    shift: np.ndarray

    def section(self, p) -> np.ndarray:
        return self.base.section(p) + self.shift

    def __getattr__(self, name):
        return getattr(self.base, name)


# --------------------------------------------------------------------------
# the file
# --------------------------------------------------------------------------
def settings(tol: float = DEFAULT_TOL) -> dict:
    from vesfem.solver import atlas

    return {"format": FORMAT, "K": K, "tol": tol, "symmetric": SYMMETRIC_RANGE,
            "atlas_grid": list(atlas.GRID)}


@functools.lru_cache(maxsize=2)
def load(path: str | None = None) -> dict[str, Family]:
    """The families of :data:`FAMILY_BRANCHES` from ``path`` (default :data:`PATH`);
    ConvergenceError when the file is missing or was made with other settings."""
    from vesfem.core.state import Guess

    path = str(PATH if path is None else path)
    if not Path(path).exists():
        raise ConvergenceError(f"no fit family at {path} (python -m vesfem.fitting.family "
                               "makes it)")
    with np.load(path) as f:
        data = {k: f[k] for k in f.files}
    made = json.loads(str(data["settings"]))
    if made != json.loads(json.dumps(settings())):
        raise ConvergenceError(f"the fit family {path} was made with other settings; "
                               "python -m vesfem.fitting.family rebuilds it")
    out = {}
    for b in FAMILY_BRANCHES:
        warm = ()
        if f"{b}_warm_x" in data:
            offs = data[f"{b}_warm_offsets"]
            warm = tuple(
                Guess(data[f"{b}_warm_x"][offs[i]:offs[i + 1]].astype(float),
                      data[f"{b}_warm_y"][:, offs[i]:offs[i + 1]].astype(float),
                      tuple(float(x) for x in data[f"{b}_warm_lengths"][i] if x > 0),
                      *(float(x) for x in data[f"{b}_warm_params"][i]))
                for i in range(len(offs) - 1))
        out[b] = Family(b, data[f"{b}_volumes"], data[f"{b}_sections"].astype(float),
                        data[f"{b}_delta_a"], data[f"{b}_c0_bar"], data[f"{b}_neck"],
                        data[f"{b}_counts"], warm)
    return out


def _symmetric_members(branch: str, tol: float) -> list:
    """(Member, warm Guess) along the c0 = 0 branch, followed in v from its direct start."""
    from vesfem.core.model import Model
    from vesfem.solver.branches import solve_shape
    from vesfem.solver.continuation import follow
    from vesfem.solver.mesh_adaptation import adapted

    volumes = symmetric_volumes(branch)
    order = volumes if branch != "stomatocyte" else volumes[::-1]
    start = 0.7 if branch != "stomatocyte" else 0.5
    first = int(np.argmin(np.abs(order - start)))
    out = {}
    for part in (order[first:], order[first::-1]):
        shape = solve_shape(Model("sc", v=float(part[0]), c0=0.0), branch, tol=tol)
        shapes = [shape, *follow(shape, shape.model, "v", [float(v) for v in part[1:]],
                                 on_failure="raise", solve_kwargs={"tol": tol})]
        for v, s in zip(part, shapes, strict=True):
            flip = branch == "stomatocyte" and _bud_down(s.r, s.z)
            out[float(v)] = (Member(branch, float(v), s.reduced_area_difference, s.c0_bar,
                                    s.neck_radius, section_of(s.r, s.z, flip)),
                             adapted(s.state.warm, 12.0))
    return [out[float(v)] for v in volumes]


def _pear_path(v: float, tol: float) -> list[Member]:
    """Every point of the atlas path at ``v`` re-solved as a ΔA pear (its own equations)."""
    from vesfem.core.model import Model
    from vesfem.solver import atlas
    from vesfem.solver.collocation import solve

    points = atlas.load(tol).branch(v)
    out = []
    for i, p in enumerate(points):
        s = solve(Model("da", v=v, m=p.m), atlas.warm_near(points, i), branch="pear",
                  junction="neck", remesh=True, tol=tol)
        out.append(Member("pear", v, s.reduced_area_difference, s.c0_bar, s.neck_radius,
                          section_of(s.r, s.z, _bud_down(s.r, s.z))))
    return out


def _pieces(path: list[Member]) -> tuple[list[Member], list[Member]]:
    """The path split at the minimum of c̄0: (pear, budded), sharing the minimum."""
    k = int(np.argmin([m.c0_bar for m in path]))
    return path[:k + 1], path[k:]


def _pack(branch: str, volumes, rows: list[list[Member]]) -> dict:
    n_u = max(len(r) for r in rows)
    sec = np.zeros((len(rows), n_u, K, 2))
    da, cb, neck = (np.zeros((len(rows), n_u)) for _ in range(3))
    for k, row in enumerate(rows):
        for j in range(n_u):
            m = row[min(j, len(row) - 1)]
            sec[k, j], da[k, j], cb[k, j] = m.section, m.delta_a, m.c0_bar
            neck[k, j] = np.nan if m.neck_radius is None else m.neck_radius
    return {f"{branch}_volumes": np.asarray(volumes, float),
            f"{branch}_sections": sec.astype(np.float32), f"{branch}_delta_a": da,
            f"{branch}_c0_bar": cb, f"{branch}_neck": neck,
            f"{branch}_counts": np.array([len(r) for r in rows])}


def _pack_warm(branch: str, guesses: list) -> dict:
    sizes = [g.x.size for g in guesses]
    rows = max(g.y.shape[0] for g in guesses)
    y = np.zeros((rows, sum(sizes)), np.float32)
    lengths = np.zeros((len(guesses), 2))
    for i, g in enumerate(guesses):
        y[:g.y.shape[0], sum(sizes[:i]):sum(sizes[:i + 1])] = g.y
        lengths[i, :len(g.lengths)] = g.lengths
    return {f"{branch}_warm_x": np.concatenate([g.x for g in guesses]),
            f"{branch}_warm_y": y, f"{branch}_warm_lengths": lengths,
            f"{branch}_warm_params": np.array([[g.sigma_hat, g.p, g.q] for g in guesses]),
            f"{branch}_warm_offsets": np.concatenate([[0], np.cumsum(sizes)])}


def build(path: Path = PATH, tol: float = DEFAULT_TOL, processes: int = 2) -> Path:
    """Make the family file: the c0 = 0 branches and the re-solved atlas paths."""
    from multiprocessing import Pool

    from vesfem.solver import atlas

    made = settings(tol)
    with Pool(processes) as pool:
        sym = pool.starmap_async(_symmetric_members, [(b, tol) for b in SYMMETRIC_RANGE],
                                 chunksize=1)
        paths = pool.starmap(_pear_path, [(v, tol) for v in atlas.GRID], chunksize=1)
        sym = sym.get()
    arrays = {"settings": json.dumps(made)}
    for branch, members in zip(SYMMETRIC_RANGE, sym, strict=True):
        arrays.update(_pack(branch, symmetric_volumes(branch), [[m] for m, _ in members]))
        arrays.update(_pack_warm(branch, [g for _, g in members]))
    pieces = [_pieces(p) for p in paths]
    for i, branch in enumerate(("pear", "budded")):
        arrays.update(_pack(branch, atlas.GRID, [pc[i] for pc in pieces]))
    np.savez_compressed(path, **arrays)
    load.cache_clear()
    return Path(path)


if __name__ == "__main__":   # python -m vesfem.fitting.family [PATH]
    import time

    t0 = time.perf_counter()
    out = build(Path(sys.argv[1]) if len(sys.argv) > 1 else PATH)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB) in {time.perf_counter() - t0:.0f} s")
