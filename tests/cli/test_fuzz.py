"""Property-based tests of every command (hypothesis): random, extreme and malformed input.

Each call runs with a small --max-seconds and must either print a shape that passes its
own checks (exit 0) or stop with exactly one line on stderr (exit 1 or 2), within its
budget (tests/cli/fuzzing.py says what exactly).  The fast profile (default run) is
biased to input that fails validation at once; the slow profile (``-m slow``) tries
more valid but hard states.  Run with ``-s`` to see the tallies.
"""
from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.cli.fuzzing import WALL_MARGIN, Tally, one_error_line, shape_problems, strict_json
from tests.cli.helpers import run, run_piped
from vesfem.core.defaults import DEFAULT_TOL
from vesfem.core.units import from_chapter3

FAST_BUDGET, SLOW_BUDGET = 2.0, 3.0   # the slow profile must stay within a CI run
SHAPE_COMMANDS = ("solve", "render", "export")
BRANCH_NAMES = ("prolate", "oblate", "pear", "stomatocyte", "sphere", "necked")

# strings that are not numbers, or are numbers no solve can use
NOT_NUMBERS = ["nan", "NaN", "inf", "-inf", "abc", "", " ", "1,5", "0x1p3", "1e", "--", "½",
               "None", "true"]
EXTREME = ["1e308", "-1e308", "1e999", "-1e999", "1e-308", "-1e-308", "5e-324", "0", "-0",
           "1e30", "-1e30", "1e6", "-1e6", "-1"]


def _float_text(x: float) -> str:
    return repr(float(x))


def anything():
    """A value for a float option: usually bad, sometimes any float at all."""
    return st.one_of(st.sampled_from(NOT_NUMBERS + EXTREME),
                     st.floats(allow_nan=True, allow_infinity=True).map(_float_text),
                     st.integers(-10**40, 10**40).map(str))


def maybe(valid, ok: bool):
    """A valid value when ``ok``; otherwise None (left out), a valid value, or anything."""
    return valid if ok else st.one_of(st.none(), valid, anything())


def floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False).map(_float_text)


def well_formed(draw, hard: bool) -> bool:
    """Whether this call gets only valid values: rarely in the fast profile (whose calls
    mostly fail validation at once), mostly in the slow one (valid but hard states)."""
    return draw(st.integers(0, 9)) < (7 if hard else 1)


@st.composite
def shape_args(draw, hard: bool):
    """The options of solve/render/export: models sc, da, ade and bogus ones, branches
    known and unknown, both unit systems, conflicting options."""
    ok = well_formed(draw, hard)
    models = ["sc", "sc", "da", "ade"] if ok else ["sc", "sc", "sc", "da", "ade", "nosuch", "SC"]
    model = draw(st.sampled_from(models))
    branches = [*BRANCH_NAMES, "prolate", "oblate"] if model == "sc" else \
        ["prolate", "oblate", "pear", "stomatocyte"]
    branch = draw(st.sampled_from(branches if ok else [*branches, "nosuch", None]))
    units = draw(st.sampled_from(["v", "v", "chapter3"] if ok and model == "sc" else ["v"] if ok
                                 else ["v", "v", "chapter3", "both", "volume only", "none"]))
    opts = {"--model": model}
    if branch is not None:
        opts["--branch"] = branch
    if units in ("v", "both"):
        if branch == "sphere" and ok:
            opts["--v"] = "1"
        else:
            v = floats(0.05, 0.99) if hard else floats(0.55, 0.99)
            opts["--v"] = draw(v if ok else st.one_of(v, anything()))
        if model != "da":
            opts["--c0"] = draw(maybe(floats(-20, 20) if hard else floats(-1.5, 1.5), ok))
    if units in ("chapter3", "both", "volume only"):
        opts["--volume"] = draw(maybe(floats(1, 1e5) if hard else floats(30, 3000), ok))
        if units != "volume only":
            opts["--excess-area"] = draw(maybe(floats(0, 6) if hard else floats(0, 0.3), ok))
    if model == "da" or (not ok and draw(st.integers(0, 9)) == 0):
        key = draw(st.sampled_from(["--delta-a", "--m"] if ok else
                                   ["--delta-a", "--delta-a", "--m", "both"]))
        if key in ("--delta-a", "both"):
            opts["--delta-a"] = draw(maybe(floats(1.0, 1.15), ok))
        if key in ("--m", "both"):
            opts["--m"] = draw(maybe(floats(12.6, 14.5), ok))
    if model == "ade" or (not ok and draw(st.integers(0, 9)) == 0):
        opts["--m0"] = draw(maybe(floats(12, 16), ok))
        opts["--alpha"] = draw(maybe(floats(0.05, 10), ok))
    if draw(st.integers(0, 5)) == 0:
        opts["--tol"] = draw(floats(1e-9, 1e-3) if ok else st.one_of(floats(1e-9, 1e-3),
                                                                    anything()))
    if branch == "necked" and draw(st.booleans()):
        opts["--neck-guess"] = draw(floats(1e-3, 0.5) if ok else anything())
    return {k: v for k, v in opts.items() if v is not None}, ok


def _number(text):
    try:
        x = float(text)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def expected_state(opts: dict) -> tuple[float, dict]:
    """(tol, the state a solved shape must sit at) from the options given."""
    tol = _number(opts.get("--tol")) or DEFAULT_TOL
    if opts.get("--branch") == "necked":
        tol = max(tol, 1e-6)
    want = {}
    if "--volume" in opts and "--excess-area" in opts:
        vol, delta = _number(opts["--volume"]), _number(opts["--excess-area"])
        if vol and delta is not None and vol > 0 and delta >= 0:
            want["v"], want["c0"] = from_chapter3(vol, delta)
    elif "--v" in opts:
        want["v"] = _number(opts["--v"])
        want["c0"] = _number(opts.get("--c0", "0"))
    if "--delta-a" in opts:
        want["reduced_area_difference"] = _number(opts["--delta-a"])
    elif "--m" in opts and _number(opts["--m"]) is not None:
        want["reduced_area_difference"] = _number(opts["--m"]) / (4 * math.pi)
    for key in ("m0", "alpha"):
        if f"--{key}" in opts:
            want[key] = _number(opts[f"--{key}"])
    return tol, want


@st.composite
def command_call(draw, hard: bool):
    """(command, args, what the JSON holds) for any of the seven commands."""
    command = draw(st.sampled_from(["solve", "solve", "render", "export", "gallery", "branch",
                                    "phases", "phase-diagram"]))
    out = Path("OUT")   # replaced by a fresh folder per call
    if command in SHAPE_COMMANDS:
        opts, ok = draw(shape_args(hard))
        extra = []
        if command == "render":
            names, sizes = (["s.png"], ["64", "96"]) if ok else \
                (["s.png", "s.png", "s.txt"], ["64", "96", "10", "99999", "x"])
            extra = ["--output", str(out / draw(st.sampled_from(names))),
                     "--size", draw(st.sampled_from(sizes))]
        elif command == "export":
            names = ["s.vtu", "s.ply"] if ok else ["s.vtu", "s.ply", "s.png"]
            extra = ["--output", str(out / draw(st.sampled_from(names)))]
            extra += draw(st.sampled_from([[], [], ["--contour"]] if ok else
                                          [[], [], ["--contour"], ["--refine", "0"],
                                           ["--max-angle", "nan"]]))
        elif not ok and draw(st.integers(0, 3)) == 0:
            extra = draw(st.sampled_from([["--seed", str(out / "none.vtu")],
                                          ["--seed", str(out / "garbage.vtu")],
                                          ["--seed", str(out)],
                                          ["--picture", str(out / "p.txt")]]))
        args = [a for k, v in opts.items() for a in (k, v)] + extra
        return command, args, ("shape", *expected_state(opts))
    ok = well_formed(draw, hard)
    if command == "gallery":
        good = st.tuples(st.sampled_from(["prolate", "oblate", "stomatocyte", "pear"]),
                         floats(0.05, 0.99) if hard else floats(0.6, 0.95),
                         st.one_of(st.just(""), floats(-1, 1).map(lambda c: ":" + c)))
        good = good.map(lambda t: f"{t[0]}:{t[1]}{t[2]}")
        bad = st.sampled_from(["prolate", "prolate:nan", "prolate:0.8:inf", ":", "x:0.8",
                               "oblate:0.8:1:2", "sphere:1", "prolate:abc", "prolate:1.5"])
        specs = draw(st.lists(good if ok else st.one_of(good, bad), min_size=1, max_size=3))
        args = [a for s in specs for a in ("--shape", s)]
        args += ["--output", str(out / draw(st.sampled_from(["g.png"] if ok else
                                                            ["g.png", "g.png", "g.html"]))),
                 "--height", draw(st.sampled_from(["96"] if ok else ["96", "96", "10", "abc"]))]
        return command, args, ("gallery", DEFAULT_TOL, {})
    if command == "branch":
        names = ["prolate", "oblate"] if ok else ["prolate", "oblate", "sphere", "necked",
                                                   "nosuch", "stomatocyte"]
        lo = 0.3 if hard else 0.6
        opts = {"--branch": draw(st.sampled_from(names)),
                "--c0": draw(maybe(floats(-1, 1), ok)),
                "--v-from": draw(maybe(floats(lo, 0.99), ok)),
                "--v-to": draw(maybe(floats(lo, 0.99), ok)),
                "--step": draw(floats(0.01, 0.2) if ok else st.one_of(floats(0.01, 0.2),
                                                                       anything()))}
        if draw(st.booleans()):
            opts["--output"] = str(out / "b.jsonl")
        args = [a for k, v in opts.items() if v is not None for a in (k, v)]
        return command, args, ("branch", DEFAULT_TOL, {})
    if command == "phases":
        lo, hi = draw(floats(0, 0.1)), draw(floats(0.15, 0.4))
        if not ok:
            lo = draw(st.one_of(floats(0, 0.2), anything()))
            hi = draw(st.one_of(floats(0, 0.4), anything()))
        opts = {"--volume": draw(floats(50, 3000) if ok else st.one_of(floats(50, 3000),
                                                                        anything())),
                "--excess-area": draw(st.sampled_from([f"{lo}:{hi}"] if ok else
                                                      [f"{lo}:{hi}", lo, f"{lo}:{hi}:1"])),
                "--step": draw(maybe(floats(0.005, 0.05), ok)),
                "--necks": draw(st.integers(4, 20).map(str) if ok else
                                st.one_of(st.none(), st.integers(-5, 200).map(str))),
                "--model": draw(st.sampled_from(["sc"] if ok else [None, "sc", "da", "x"]))}
        if draw(st.booleans()):
            opts["--db"] = str(out / "c.sqlite")
        args = [a for k, v in opts.items() if v is not None for a in (k, v)]
        return command, args, ("phases", DEFAULT_TOL, {})
    # the boundaries alone take seconds (they do not check the budget: the watchdog
    # stops them); the fast profile draws small diagrams.  --model ade and --plane
    # (v,c0, v,delta-a, v,m0, with --alpha, --v, --workers, --neck-end, --pear) are not
    # drawn: a valid call follows branches for minutes; their bad input is tested in
    # tests/cli/test_budding.py, test_phases.py and test_ade_plane.py
    radius = st.tuples(floats(1, 5), floats(5.5, 20)) if hard else \
        st.tuples(floats(2.5, 2.6), floats(2.7, 3))
    radius = radius.map(lambda t: f"{t[0]}:{t[1]}")
    opts = {"--radius-v": draw(radius if ok else st.one_of(
                radius, st.tuples(anything(), anything()).map(lambda t: f"{t[0]}:{t[1]}"),
                anything())),
            "--delta-max": draw(maybe(floats(0.05, 1), ok)),
            "--n-max": draw(st.integers(1, 6 if hard else 1).map(str) if ok else
                            st.one_of(st.none(), st.integers(-2, 9).map(str)))}
    args = [a for k, v in opts.items() if v is not None for a in (k, v)]
    if draw(st.integers(0, 3)) == 0:
        args += ["--volume", draw(floats(50, 3000) if ok else st.one_of(floats(50, 3000),
                                                                         anything()))]
    return command, args, ("diagram", DEFAULT_TOL, {})


def check_call(tally: Tally, command, args, expect, budget: float, invoke):
    """Run one call in a fresh folder and record (and assert) what it did."""
    kind, tol, want = expect
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "garbage.vtu").write_bytes(b"\x00\x01 not a mesh \xff" * 40)
        args = [a.replace("OUT", tmp) if isinstance(a, str) else a for a in args]
        full = [command, *args, "--json", "--max-seconds", f"{budget:g}"]
        if command == "gallery":   # the budget is per shape
            budget *= max(1, args.count("--shape"))
        t0 = time.monotonic()
        code, stdout, stderr = invoke(full)
        wall = time.monotonic() - t0
    tally.add("cases")
    tally.add(f"exit {code}")
    problems = []
    if wall > budget + WALL_MARGIN:
        tally.add("hangs")
        problems.append(f"took {wall:.1f} s on a {budget:g} s budget")
    if "Traceback" in stderr or "Traceback" in stdout:
        tally.add("tracebacks")
        problems.append("traceback")
    if code == 3:
        tally.add("internal errors (exit 3)")
        problems.append("internal error")
    if code != 0 and not one_error_line(stderr):
        tally.add("not one stderr line")
        problems.append("not exactly one stderr line")
    data = None
    if stdout.strip():
        try:
            data = strict_json(stdout)
        except ValueError as e:
            tally.add("NaN in JSON")
            problems.append(f"stdout is not strict JSON: {e}")
    if code == 0 and data is not None:
        rows = {"shape": lambda: [data], "gallery": lambda: data["shapes"],
                "branch": lambda: data}.get(kind, lambda: [])()
        for row in rows:
            bad = shape_problems(row, tol, want)
            if bad:
                tally.add("shapes failing their own checks")
                problems.append(f"shape fails its checks: {bad}")
        tally.add("shapes", len(rows))
    elif code == 0:
        problems.append("exit 0 without JSON")
    assert not problems, (full, code, wall, stderr[-2000:], problems)


def _in_process(full):
    r = run(*full)
    return r.exit_code, r.stdout, r.stderr


def _fuzz(tally, hard: bool, budget: float, examples: int):
    # the fast profile is the same 30 calls every run (a stable time in the default
    # run); the slow one draws new calls each time
    @settings(max_examples=examples, deadline=None, database=None, derandomize=not hard,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                     HealthCheck.filter_too_much])
    @given(command_call(hard))
    def case(call):
        check_call(tally, *call, budget, _in_process)

    case()
    tally.assert_clean()


def test_fuzz_every_command_fast():
    """Fast profile: 30 calls, mostly input that fails validation at once."""
    _fuzz(Tally("CLI fast"), hard=False, budget=FAST_BUDGET, examples=30)


@pytest.mark.slow
def test_fuzz_every_command_slow(fuzz_examples):
    """Slow profile: ``--fuzz-examples`` new calls each run, more valid but hard states
    (low v, large c0, pears)."""
    _fuzz(Tally("CLI slow"), hard=True, budget=SLOW_BUDGET, examples=fuzz_examples)


def test_fuzz_installed_script():
    """A few calls of the installed ``vesfem`` script, stdout and stderr piped."""
    tally = Tally("CLI subprocess")

    def piped(full):
        p = run_piped(*full, timeout=FAST_BUDGET + 60)
        return p.returncode, p.stdout, p.stderr

    @settings(max_examples=5, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(command_call(hard=False))
    def case(call):
        check_call(tally, *call, FAST_BUDGET, piped)

    case()
    tally.assert_clean()
