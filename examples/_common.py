"""Shared command-line handling of the figure scripts in ``examples/``.

Every script takes ``--quick`` (small resolution, for CI: tests/test_examples.py),
``--out DIR`` (where the PNG goes, default ``examples/figures``) and
``--meshes DIR`` (where meshes go, default ``meshes``) and ``--db FILE`` (a results
database that the scripts computing ΔA energy branches read them from and store them in,
:mod:`vesfem.phases.budding.branch_store`; default none), and prints the paths it wrote.
"""
from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FIGURES = ROOT / "examples" / "figures"
MESHES = ROOT / "meshes"


def parse_args(doc: str, argv=None) -> argparse.Namespace:
    first = (doc or "").strip().splitlines()[0] if doc else None
    ap = argparse.ArgumentParser(description=first,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="small resolution (seconds; used by tests/test_examples.py)")
    ap.add_argument("--out", type=Path, default=FIGURES,
                    help=f"figure directory (default {FIGURES})")
    ap.add_argument("--meshes", type=Path, default=MESHES,
                    help=f"mesh directory (default {MESHES})")
    ap.add_argument("--db", type=Path, default=None,
                    help="results database of the energy branches (pear, symmetric): read "
                         "when it holds them for this code, stored when computed "
                         "(default: none)")
    args = ap.parse_args(argv)
    # floating-point warnings of failed continuation steps (retried with smaller
    # steps) are noise here: the result is a converged shape or an exception
    warnings.simplefilter("ignore", RuntimeWarning)
    args.out.mkdir(parents=True, exist_ok=True)
    args.meshes.mkdir(parents=True, exist_ok=True)
    return args


def wrote(path) -> None:
    print(os.fspath(path))
    sys.stdout.flush()


def save_figure(fig, path, tight: bool = True) -> None:
    """Draw a matplotlib figure on an Agg canvas, write it to ``path`` and report it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if tight:
        fig.tight_layout()
    FigureCanvasAgg(fig)
    fig.savefig(path)
    wrote(path)


def progress(iterable, **kw):
    """tqdm on stderr, only on a terminal (quiet in CI and when piped)."""
    from tqdm import tqdm

    return tqdm(iterable, disable=not (sys.stderr.isatty() and sys.stdout.isatty()),
                file=sys.stderr, leave=False, **kw)
