"""What the ``vesfem`` commands share besides their exit status (:mod:`vesfem.cli.guard`):
JSON output, output paths, help epilogs, progress.

Progress bars go to stderr, and only when stderr is a terminal.
"""
from __future__ import annotations

import contextlib
import json
import math
import sys
import threading
from enum import Enum
from pathlib import Path

import typer

from vesfem.cli.guard import stage
from vesfem.core.budget import remaining
from vesfem.core.errors import ParameterError

__all__ = [
    "interactive", "Steps", "Ticker", "progress_bar", "ticking", "plain", "dumps", "emit",
    "numbers", "check_output", "not_a_directory", "results_db", "prepare", "epilog", "ModelName",
    "FieldName", "SURFACE_FIELDS", "IMAGE_FORMATS",
]

SURFACE_FIELDS = ("mean_curvature", "c_meridional", "c_parallel", "bending_energy_density")
IMAGE_FORMATS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")

ModelName = Enum("ModelName", {m: m for m in ("sc", "da", "ade")}, type=str)
FieldName = Enum("FieldName", {f: f for f in SURFACE_FIELDS}, type=str)


# --------------------------------------------------------------------------
# progress (tqdm on stderr, only when stderr is a terminal)
# --------------------------------------------------------------------------
def interactive() -> bool:
    """Progress on stderr only when stderr is a terminal (piped stderr stays quiet)."""
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class Ticker:
    """Redraw a tqdm bar twice a second (its elapsed time) while a long solve runs."""

    def __init__(self, bar, every: float = 0.5):
        self.bar, self.every = bar, every
        self._stop = threading.Event()
        self._thread = None

    def __enter__(self):
        if not getattr(self.bar, "disable", True):
            self._thread = threading.Thread(target=self._run, daemon=True, name="vesfem-progress")
            self._thread.start()
        return self

    def _run(self):
        while not self._stop.wait(self.every):
            with contextlib.suppress(Exception):   # a closed bar: nothing to redraw
                self.bar.refresh()

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2 * self.every)
        return False


def progress_bar(**kw):
    """A tqdm bar on stderr, disabled unless stderr is a terminal."""
    from tqdm import tqdm

    return tqdm(disable=not interactive(), file=sys.stderr, **kw)


@contextlib.contextmanager
def ticking(**kw):
    """A :func:`progress_bar` that a :class:`Ticker` redraws while the block runs; closed
    when it ends."""
    bar = progress_bar(**kw)
    with bar, Ticker(bar):
        yield bar


@contextlib.contextmanager
def volume_ticks(name: str, total: int, what: str = "v"):
    """A :func:`ticking` bar over ``total`` values of ``what`` (volumes by default; a
    number or a name) for the command ``name``; yields ``tick(x)``, which advances it and
    names the stage for a budget message."""
    with ticking(total=total, desc=name, leave=False) as bar:

        def tick(x) -> None:
            label = f"{x:g}" if isinstance(x, (int, float)) else str(x)
            bar.update()
            bar.set_postfix_str(f"{what}={label}")
            stage(f"{name} after {what} = {label}")

        stage(name)
        yield tick


class Steps:
    """A stage bar: ``with Steps("render", 3) as st: st.step("solve"); ...``.

    The bar shows the elapsed time (redrawn while a step runs) and, when a budget is
    set, the seconds it allows; each step also names the stage for a budget message.
    """

    def __init__(self, desc: str, total: int):
        left = remaining()
        limit = f" of {left:.0f} s" if left is not None else ""
        self.bar = progress_bar(total=total, desc=desc, leave=False,
                                bar_format="{desc}: {n_fmt}/{total_fmt}{postfix} "
                                           "[{elapsed}" + limit + "]")
        self._ticker = Ticker(self.bar)
        self._open = False

    def step(self, label: str):
        if self._open:
            self.bar.update()
        self.bar.set_postfix_str(label)
        stage(label)
        self._open = True

    def __enter__(self):
        self._ticker.__enter__()
        return self

    def __exit__(self, *exc):
        self._ticker.__exit__(*exc)
        if self._open and exc[0] is None:
            self.bar.update()
        self.bar.close()
        return False


# --------------------------------------------------------------------------
# output
# --------------------------------------------------------------------------
def plain(x):
    """:func:`vesfem.io.plain.plain`, imported when first used (the CLI starts without
    vesfem.io)."""
    from vesfem.io.plain import plain as plain_values

    return plain_values(x)


def dumps(obj) -> str:
    """The one way the CLI writes JSON: :func:`plain` values (non-finite floats become
    null) and ``allow_nan=False``, so every line parses as strict JSON."""
    return json.dumps(plain(obj), allow_nan=False)


def emit(summary: dict, as_json: bool):
    """One JSON object, or one ``key: value`` line per entry."""
    if as_json:
        typer.echo(dumps(summary))
    else:
        for key, value in summary.items():
            if isinstance(value, float):
                value = f"{value:.10g}"
            typer.echo(f"{key:>26}: {value}")


def numbers(r: dict) -> str:
    """The energy, σ, p and Δa of a shape summary, for a one-line text row."""
    return (f"E/8π={r['energy_over_8pi']:.8f}  σ={r['sigma']:.6f}  p={r['pressure']:.6f}  "
            f"Δa={r['reduced_area_difference']:.6f}")


def not_a_directory(path: Path, option: str) -> Path:
    """ParameterError when the output file ``path`` of ``option`` is a directory."""
    if path.is_dir():
        raise ParameterError(f"{option} {str(path)!r} is a directory")
    return path


def results_db(path: Path | None, option: str = "--db") -> Path | None:
    """``path`` checked as a results database (created when missing): ParameterError
    naming ``option`` when it is a directory or another kind of file."""
    if path is None:
        return None
    from vesfem.io.database import open_db

    open_db(not_a_directory(path, option)).close()
    return path


def pear_branch_volumes(text: str) -> list[float]:
    """The --v of the chapter-4 commands (VALUE, START:STOP:N or V1,V2,...), each inside
    (√2/2, 1) where the pear branch ends at two spheres; ParameterError naming --v."""
    from vesfem.sweeps.grid import parse_values

    volumes = parse_values(text, "--v")
    bad = [x for x in volumes if not math.sqrt(0.5) < x < 1.0]
    if bad:
        raise ParameterError(f"--v must lie in (√2/2, 1) = (0.7071, 1), got {bad[0]:g}")
    return volumes


def check_output(path: Path, allowed, what: str, option: str = "--output") -> Path:
    """ParameterError unless ``path`` ends in one of ``allowed`` and is not a directory."""
    ext = path.suffix.lower()
    if ext not in allowed:
        raise ParameterError(f"{option} {what} must end in one of {', '.join(allowed)}, "
                             f"got {str(path)!r}")
    return not_a_directory(path, option)


def prepare(path: Path) -> Path:
    """Create the parent folder of an output file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def epilog(text: str) -> str:
    """Help epilog: paragraphs split by blank lines, each joined into one line that the
    help formatter rewraps, except an example (``vesfem ...``): click's ``\\b`` marker
    keeps it on one line, as typed."""
    paras = [" ".join(p.split()) for p in text.strip().split("\n\n")]
    return "\n\n".join("\b\n" + p if p.startswith("vesfem ") else p for p in paras if p)
