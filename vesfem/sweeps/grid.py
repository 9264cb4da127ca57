"""The points of a sweep: value specs, grids and lists of points, their validation and chains.

A parameter is given as one value (``0.9``), a range ``START:STOP:N`` (N evenly spaced
values, both ends included, in that order) or a list ``V1,V2,...``.  A grid is the
product of its parameters' values; a list of points names the same parameters in every
point.  Values are rounded to 12 significant digits, so ``0.95:0.6:36`` gives 0.94
exactly and a point keys the same in every run.

Parameters (docs/CONVENTIONS.md): R_A = 1 units ``v``, ``c0`` (SC, ADE), ``m`` or
``delta_a`` (ΔA: m = 4πΔa), ``m0`` and ``alpha`` (ADE); or, for SC and ADE, C0 = 1 units
``volume`` and ``excess_area`` in place of ``v`` and ``c0`` (m0 and α stay in R_A = 1
units).  Points are grouped into :class:`Chain` s: the points that share every parameter
but the chain parameter, in the order given, so that each is reached from its
neighbour by continuation.
"""
from __future__ import annotations

import itertools
import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from vesfem.core.defaults import BRANCHES
from vesfem.core.errors import ParameterError
from vesfem.core.model import MODELS, Model
from vesfem.core.units import Units, from_chapter3, to_chapter3

__all__ = ["MAX_POINTS", "PARAMETERS", "Chain", "parse_values", "grid_points", "list_points",
           "normalize", "model_of", "point_key", "chains", "derived"]

MAX_POINTS = 100_000
PARAMETERS = ("v", "c0", "volume", "excess_area", "m", "delta_a", "m0", "alpha")
# the parameters of a point, per model and unit system, after normalize()
_NAMES = {("sc", Units.R_A): ("v", "c0"), ("da", Units.R_A): ("v", "m"),
          ("ade", Units.R_A): ("v", "c0", "m0", "alpha"),
          ("sc", Units.C0): ("volume", "excess_area"),
          ("ade", Units.C0): ("volume", "excess_area", "m0", "alpha")}
# (test, range text) per parameter: each value is checked before any point is built
_RANGES = {"v": (lambda x: 0.0 < x <= 1.0, "in (0, 1]"), "volume": (lambda x: x > 0.0, "> 0"),
           "excess_area": (lambda x: x >= 0.0, ">= 0"), "alpha": (lambda x: x > 0.0, "> 0")}


def _label(name: str, labels: Mapping[str, str] | None) -> str:
    return (labels or {}).get(name, name)


def _round(x: float) -> float:
    return float(f"{x:.12g}")


def parse_values(spec, label: str) -> list[float]:
    """The values of one parameter: a number, a sequence of numbers, or a text
    ``VALUE``, ``START:STOP:N`` or ``V1,V2,...``; ParameterError naming ``label``."""
    form = f"{label} must be VALUE, START:STOP:N or V1,V2,... (finite numbers)"
    if isinstance(spec, str):
        text = spec.strip()
        try:
            if ":" in text:
                start, stop, count = text.split(":")
                n = int(count)
                if n < 1 or n > MAX_POINTS:
                    raise ParameterError(f"{label}: N in START:STOP:N must lie in "
                                         f"1..{MAX_POINTS}, got {count.strip()}")
                a, b = float(start), float(stop)
                if n == 1 and a != b:
                    raise ParameterError(f"{label}: START:STOP:1 needs START = STOP, "
                                         f"got {text!r}")
                values = [a + (b - a) * i / (n - 1) for i in range(n)] if n > 1 else [a]
                if n > 1:
                    values[-1] = b
            else:
                values = [float(x) for x in text.split(",")]
        except ParameterError:
            raise
        except ValueError:
            raise ParameterError(f"{form}, got {spec!r}") from None
    elif isinstance(spec, (int, float)) and not isinstance(spec, bool):
        values = [float(spec)]
    else:
        try:
            values = [float(x) for x in spec]
        except (TypeError, ValueError):
            raise ParameterError(f"{form}, got {spec!r}") from None
        if any(isinstance(x, bool) for x in spec):
            raise ParameterError(f"{form}, got {spec!r}")
    if not values or not all(math.isfinite(x) for x in values):
        raise ParameterError(f"{form}, got {spec!r}")
    values = [_round(x) for x in values]
    if len(set(values)) != len(values):
        raise ParameterError(f"{label}: values repeat in {spec!r}")
    return values


def _units_of(names: Iterable[str], labels) -> Units:
    names = set(names)
    bad = names - set(PARAMETERS)
    if bad:
        raise ParameterError(f"unknown parameter {sorted(bad)[0]!r}: the parameters are "
                             f"{', '.join(PARAMETERS)}")
    if names & {"volume", "excess_area"}:
        if names & {"v", "c0"}:
            raise ParameterError(f"give either {_label('v', labels)}/{_label('c0', labels)} "
                                 f"(R_A = 1 units) or {_label('volume', labels)}/"
                                 f"{_label('excess_area', labels)} (C0 = 1 units), not both")
        return Units.C0
    return Units.R_A


def normalize(model: str, point: Mapping[str, float], labels=None) -> dict[str, float]:
    """``point`` with ΔA's delta_a as m and SC/ADE's c0 defaulting to 0, holding exactly
    the parameters of the model's state (ParameterError for a missing or foreign one)."""
    if model not in MODELS:
        raise ParameterError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    units = _units_of(point, labels)
    p = {k: float(x) for k, x in point.items()}
    if "delta_a" in p:
        if "m" in p:
            raise ParameterError(f"give either {_label('m', labels)} or "
                                 f"{_label('delta_a', labels)}, not both")
        p["m"] = _round(4.0 * math.pi * p.pop("delta_a"))
    if units is Units.R_A and model != "da":
        p.setdefault("c0", 0.0)
    names = _NAMES.get((model, units))
    if names is None:
        raise ParameterError(f"the {model} model has no C0 = 1 units: give "
                             f"{_label('v', labels)} and {_label('m', labels)}")
    extra, missing = set(p) - set(names), [n for n in names if n not in p]
    if extra:
        raise ParameterError(f"{_label(sorted(extra)[0], labels)} does not belong to the "
                             f"{model} model (its parameters: "
                             f"{', '.join(_label(n, labels) for n in names)})")
    if missing:
        raise ParameterError(f"the {model} model needs {_label(missing[0], labels)}")
    return {n: p[n] for n in names}


def model_of(model: str, point: Mapping[str, float]) -> Model:
    """The :class:`Model` (R_A = 1 units) at a normalized point."""
    if "volume" in point:
        v, c0 = from_chapter3(point["volume"], point["excess_area"])
        v = min(v, 1.0)
    else:
        v, c0 = point["v"], point.get("c0", 0.0)
    return Model(model, v=v, c0=c0, m=point.get("m"), m0=point.get("m0"),
                 alpha=point.get("alpha"))


def derived(point: Mapping[str, float]) -> dict[str, float | None]:
    """Both unit systems of a point: v, c0, volume, excess_area (None where undefined)."""
    if "volume" in point:
        v, c0 = from_chapter3(point["volume"], point["excess_area"])
        return {"v": v, "c0": c0, "volume": point["volume"],
                "excess_area": point["excess_area"]}
    v, c0 = point["v"], point.get("c0", 0.0)
    volume, delta = to_chapter3(v, c0) if c0 > 0 else (None, None)
    return {"v": v, "c0": c0, "volume": volume, "excess_area": delta}


def _check_ranges(point: dict, labels) -> None:
    for name, value in point.items():
        ok, text = _RANGES.get(name, (None, ""))
        if ok is not None and not ok(value):
            raise ParameterError(f"{_label(name, labels)} must be {text}, got {value:g}")


def _check(model: str, branch: str, point: dict, labels) -> None:
    try:
        m = model_of(model, point)
    except ParameterError as e:
        raise ParameterError(f"at the point {point}: {e}") from None
    if branch == "sphere" and m.v != 1.0:
        raise ParameterError(f"the sphere branch needs v = 1, got v = {m.v:g} at {point}")
    if branch != "sphere" and m.v >= 1.0:
        raise ParameterError(f"v = 1 is the sphere; the {branch} branch needs v < 1 "
                             f"(at {point})")


def _validated(model: str, branch: str, points: list[dict], labels) -> list[dict]:
    if branch not in BRANCHES:
        raise ParameterError(f"branch must be one of {', '.join(BRANCHES)}, got {branch!r}")
    if not points:
        raise ParameterError("a sweep needs at least one point")
    if len(points) > MAX_POINTS:
        raise ParameterError(f"{len(points)} points: a sweep has at most {MAX_POINTS}")
    out = [normalize(model, p, labels) for p in points]
    for p in out:
        _check_ranges(p, labels)
    for p in out:
        _check(model, branch, p, labels)
    keys = [json.dumps(p, sort_keys=True) for p in out]
    if len(set(keys)) != len(keys):
        raise ParameterError("the same point is given twice")
    return out


def grid_points(model: str, branch: str, grid: Mapping, labels=None) -> list[dict]:
    """The validated points of a grid ``{parameter: values}`` (values as in
    :func:`parse_values`), the last parameter varying fastest."""
    if not grid:
        raise ParameterError("a sweep grid needs at least one parameter")
    _units_of(grid, labels)
    axes = {name: parse_values(spec, _label(name, labels)) for name, spec in grid.items()}
    total = math.prod(len(a) for a in axes.values())
    if total > MAX_POINTS:
        raise ParameterError(f"the grid has {total} points: a sweep has at most {MAX_POINTS}")
    names = list(axes)
    points = [dict(zip(names, combo, strict=True))
              for combo in itertools.product(*axes.values())]
    return _validated(model, branch, points, labels)


def list_points(model: str, branch: str, points: Iterable[Mapping], labels=None) -> list[dict]:
    """The validated points of a list of ``{parameter: value}`` that name the same
    parameters."""
    out = []
    for i, p in enumerate(points):
        if not isinstance(p, Mapping):
            raise ParameterError(f"point {i} must map parameter names to numbers, got {p!r}")
        q = {}
        for name, x in p.items():
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                raise ParameterError(f"point {i}: {_label(name, labels)} must be a finite "
                                     f"number, got {x!r}")
            q[name] = _round(float(x))
        if out and set(q) != set(out[0]):
            raise ParameterError(f"point {i} names {sorted(q)}, point 0 names "
                                 f"{sorted(out[0])}: every point names the same parameters")
        out.append(q)
    return _validated(model, branch, out, labels)


def point_key(model: str, branch: str, point: Mapping[str, float], settings: Mapping) -> str:
    """The database key of a point: canonical JSON of model, branch, units, the point's
    parameters and the solver settings."""
    units = "C0" if "volume" in point else "R_A"
    return json.dumps({"model": model, "branch": branch, "units": units,
                       "point": dict(sorted(point.items())),
                       "settings": dict(sorted(settings.items()))},
                      separators=(",", ":"))


@dataclass(frozen=True)
class Chain:
    """Points that differ only in ``parameter``, in order: ``indices`` into the sweep's
    points and the chain parameter's ``values``; ``fixed`` holds the other parameters."""

    parameter: str
    fixed: tuple[tuple[str, float], ...]
    indices: tuple[int, ...]
    values: tuple[float, ...]

    @property
    def name(self) -> str:
        fixed = ", ".join(f"{k}={x:.12g}" for k, x in self.fixed)
        return f"{self.parameter} at {fixed}" if fixed else self.parameter


def chains(points: list[dict], parameter: str, length: int | None = None,
           labels=None) -> list[Chain]:
    """Group normalized points into chains along ``parameter`` (order of first
    appearance; at most ``length`` points each when given)."""
    if parameter == "delta_a":
        parameter = "m"
    if any(parameter not in p for p in points):
        raise ParameterError(f"the chain parameter {_label(parameter, labels)} is not a "
                             f"parameter of these points ({', '.join(points[0])})")
    if length is not None and (isinstance(length, bool) or not isinstance(length, int)
                               or length < 1):
        raise ParameterError(f"chain length must be an integer >= 1, got {length!r}")
    groups: dict[tuple, list[int]] = {}
    for i, p in enumerate(points):
        fixed = tuple((k, x) for k, x in p.items() if k != parameter)
        groups.setdefault(fixed, []).append(i)
    out = []
    for fixed, idx in groups.items():
        step = length or len(idx)
        for lo in range(0, len(idx), step):
            part = idx[lo:lo + step]
            out.append(Chain(parameter, fixed, tuple(part),
                             tuple(points[i][parameter] for i in part)))
    return out
