"""What every ``vesfem`` command shares: exit codes, one-line errors, JSON output, progress.

Exit status 0 done, 1 not converged / a check failed / cannot render, 2 bad input
(one line on stderr naming the parameter and its range).  Progress bars go to stderr,
and only when both stdout and stderr are terminals.
"""
from __future__ import annotations

import functools
import json
import math
import sys
from enum import Enum
from pathlib import Path

import numpy as np
import typer

from vesfem.core.errors import ConvergenceError, ParameterError

__all__ = [
    "Failure", "fail", "guarded", "interactive", "Steps", "plain", "emit", "check_output",
    "prepare", "epilog", "ModelName", "FieldName", "SURFACE_FIELDS", "IMAGE_FORMATS",
]

SURFACE_FIELDS = ("mean_curvature", "c_meridional", "c_parallel", "bending_energy_density")
IMAGE_FORMATS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")

ModelName = Enum("ModelName", {m: m for m in ("sc", "da", "ade")}, type=str)
FieldName = Enum("FieldName", {f: f for f in SURFACE_FIELDS}, type=str)


# --------------------------------------------------------------------------
# errors: one stderr line and the documented exit code
# --------------------------------------------------------------------------
class Failure(Exception):
    """Raised inside a command; turned into one stderr line and an exit code."""

    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.code = code


def fail(code: int, message: str):
    typer.echo(f"vesfem: {' '.join(str(message).split())}", err=True)
    raise typer.Exit(code)


def guarded(func):
    """Map the library's exceptions to the documented exit codes."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except Failure as e:
            fail(e.code, str(e))
        except ParameterError as e:
            fail(2, str(e))
        except ConvergenceError as e:
            fail(1, f"not converged, no shape returned: {e}")
    return wrapper


# --------------------------------------------------------------------------
# progress (tqdm on stderr, only when attached to a terminal)
# --------------------------------------------------------------------------
def interactive() -> bool:
    """Progress bars only when both stdout and stderr are terminals."""
    try:
        return sys.stdout.isatty() and sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class Steps:
    """A stage bar: ``with Steps("render", 3) as st: st.step("solve"); ...``."""

    def __init__(self, desc: str, total: int):
        from tqdm import tqdm

        self.bar = tqdm(total=total, desc=desc, disable=not interactive(), leave=False,
                        file=sys.stderr,
                        bar_format="{desc}: {n_fmt}/{total_fmt}{postfix} [{elapsed}]")
        self._open = False

    def step(self, label: str):
        if self._open:
            self.bar.update()
        self.bar.set_postfix_str(label)
        self._open = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._open:
            self.bar.update()
        self.bar.close()
        return False


# --------------------------------------------------------------------------
# output
# --------------------------------------------------------------------------
def plain(x):
    """JSON-safe plain values (numpy scalars/arrays, dataclasses, nan → None)."""
    from dataclasses import asdict, is_dataclass

    if is_dataclass(x) and not isinstance(x, type):
        x = asdict(x)
    if isinstance(x, dict):
        return {str(k): plain(v) for k, v in x.items() if not str(k).startswith("_")}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return [plain(v) for v in x.tolist()]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if x is None or isinstance(x, str):
        return x
    return str(x)


def emit(summary: dict, as_json: bool):
    """One JSON object, or one ``key: value`` line per entry."""
    if as_json:
        typer.echo(json.dumps(plain(summary)))
    else:
        for key, value in summary.items():
            if isinstance(value, float):
                value = f"{value:.10g}"
            typer.echo(f"{key:>26}: {value}")


def check_output(path: Path, allowed, what: str, option: str = "--output") -> Path:
    """ParameterError unless ``path`` ends in one of ``allowed`` and is not a directory."""
    ext = path.suffix.lower()
    if ext not in allowed:
        raise ParameterError(f"{option} {what} must end in one of {', '.join(allowed)}, "
                             f"got {str(path)!r}")
    if path.exists() and path.is_dir():
        raise ParameterError(f"{option} {str(path)!r} is a directory")
    return path


def prepare(path: Path) -> Path:
    """Create the parent folder of an output file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def epilog(text: str) -> str:
    """Help epilog: paragraphs split by blank lines, each rewrapped by the help formatter."""
    paras = [" ".join(p.split()) for p in text.strip().split("\n\n")]
    return "\n\n".join(p for p in paras if p)
