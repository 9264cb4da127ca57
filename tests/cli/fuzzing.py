"""What the property-based tests (tests/cli/test_fuzz.py, tests/test_fuzz_api.py) demand of
every outcome, and the tallies they print.

A call either returns a shape that passes its own checks (exit 0, strict JSON, residual
<= tol, the Hamiltonian check of (3.13), A = 4π and V = 4πv/3 in R_A = 1 units, the
requested state) or fails with exactly one line on stderr (exit 1 or 2), within its time
budget: no traceback, no hang, no NaN or Infinity in the JSON.  Exit 3 (a bug) fails.
"""
from __future__ import annotations

import json
import math
from collections import Counter

FOUR_PI = 4.0 * math.pi
# the budget is checked at every collocation step and backed by a watchdog
# (vesfem.cli.guard.WATCHDOG_GRACE, 1 s); the rest covers start-up, rendering, teardown
WALL_MARGIN = 4.0


class Tally:
    """Counts of what the fuzzed calls did, printed at the end of each profile; the
    ``bad`` counts must stay 0."""

    def __init__(self, name: str, bad=None):
        self.name = name
        self.bad = BAD if bad is None else tuple(bad)
        self.counts = Counter()

    def add(self, key: str, n: int = 1):
        self.counts[key] += n

    def line(self) -> str:
        c = self.counts
        parts = [f"cases: {c['cases']}"]
        parts += [f"{k}: {c[k]}" for k in sorted(c) if k.startswith("exit ")]
        parts += [f"{k}: {c[k]}" for k in sorted(c)
                  if not k.startswith("exit ") and k not in self.bad and k != "cases"]
        parts += [f"{k}: {c[k]}" for k in self.bad]
        return f"[{self.name}] " + ", ".join(parts)

    def assert_clean(self):
        print("\n" + self.line())
        bad = {k: self.counts[k] for k in self.bad if self.counts[k]}
        assert not bad, self.line()


BAD = ("tracebacks", "hangs", "NaN in JSON", "shapes failing their own checks",
       "internal errors (exit 3)", "not one stderr line")


def strict_json(text: str):
    """json.loads refusing NaN, Infinity and -Infinity (what allow_nan=False writes)."""
    def refuse(name):
        raise ValueError(f"non-finite JSON constant {name}")
    return json.loads(text, parse_constant=refuse)


def shape_problems(d: dict, tol: float, want: dict | None = None) -> list[str]:
    """What is wrong with a shape summary (the JSON of solve, or Shape.summary())."""
    out = []
    if d.get("converged") is not True:
        out.append(f"converged = {d.get('converged')!r}")
    for key in ("residual", "hamiltonian_max", "sigma", "pressure", "energy", "area", "volume",
                "v"):
        if not isinstance(d.get(key), (int, float)) or not math.isfinite(d[key]):
            return out + [f"{key} = {d.get(key)!r}"]
    if d["residual"] > tol * (1 + 1e-9):
        out.append(f"residual {d['residual']:.3g} > tol {tol:.3g}")
    scale = max(1.0, abs(d["sigma"]), abs(d["pressure"]))
    if d["hamiltonian_max"] > 10 * tol * scale * (1 + 1e-9):
        out.append(f"Hamiltonian {d['hamiltonian_max']:.3g} > {10 * tol * scale:.3g}")
    if not 0 < d["v"] <= 1:
        out.append(f"v = {d['v']}")
    if abs(d["area"] - FOUR_PI) > 1e-8 * FOUR_PI + 10 * tol:
        out.append(f"area {d['area']} != 4π")
    if abs(d["volume"] - FOUR_PI * d["v"] / 3) > 1e-8 + 10 * tol:
        out.append(f"volume {d['volume']} != 4πv/3")
    for key, value in (want or {}).items():
        got = d.get(key)
        if value is None:
            continue
        if not isinstance(got, (int, float)) or \
                abs(got - value) > 1e-6 * max(1.0, abs(value)) + 10 * tol:
            out.append(f"{key} = {got!r}, requested {value!r}")
    return out


def one_error_line(stderr: str) -> bool:
    lines = [x for x in stderr.splitlines() if x.strip()]
    return len(lines) == 1 and lines[0].startswith("vesfem: ")
