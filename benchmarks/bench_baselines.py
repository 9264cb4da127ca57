"""Baselines side by side (issue "Sweeps at scale and speed", item 4).

1. The thesis's own method (Appendix B; benchmarks/baselines/shooting.py): Runge–Kutta
   shooting from the pole, against the collocation of vesfem on
   (a) the prolate at v = 0.8, c0 = 0: error in E against time, for both methods;
   (b) the σ = 1/2 necked family at p = 0.3 (C0 = 1 units): the smallest neck radius;
   (c) a chapter-3 E (prolate) shape at Δ = 0.01 and growing R_V: the largest R_V.
2. A 3D triangulated-surface bending solver (pymem3dg, benchmarks/baselines/mesh3d.py,
   run with the python of the venv made by /work/shared/tools/build_pymem3dg.sh) on the
   same prolate: energy error against wall time for a few mesh resolutions.

Run:  python benchmarks/bench_baselines.py
      [--m3dg-python /tmp/m3dg/venv_m3dg/bin/python] [--mesh-wall 60,240,600]
      [--exact-wall 60,300] [--repeat 3] [--delta 0.01] [--skip shooting,necks,rv,mesh]

The figures in BENCHMARKS.md come from ``--repeat 5 --mesh-wall 60,240,600
--exact-wall 60,300`` (about 30 minutes on two shared cores, 17 of them in the mesh
relaxations).

Timings are best (and median) of ``--repeat`` runs; the configurations of the two
methods alternate inside each repeat, so ratios are measured in one run.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import warnings
from itertools import zip_longest
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from baselines.shooting import (  # noqa: E402
    Integrator,
    ShootingError,
    follow_symmetric,
    log_search,
    neck_unknowns,
    shoot_neck,
    shoot_symmetric,
    symmetric_unknowns,
)

from vesfem.core.model import SC_C0_UNITS, Model  # noqa: E402
from vesfem.core.state import Ensemble  # noqa: E402
from vesfem.solver.branches import solve_shape
from vesfem.solver.collocation import solve  # noqa: E402
from vesfem.solver.sc_shapes import initial_guess  # noqa: E402

HERE = Path(__file__).resolve().parent
V, C0 = 0.8, 0.0
COLLOCATION_TOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
SHOOTING = [("RK45", t) for t in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)] + [
    ("DOP853", t) for t in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-12)]
COLD_PATH = (0.95, 0.90, 0.85, 0.80)   # shooting from the spheroid guess: continuation in v
GOALS = (1e-6, 1e-8)


def integrator(method: str, rtol: float) -> Integrator:
    return Integrator(method=method, rtol=rtol, atol=rtol * 1e-2)


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def fmt_t(seconds: float | None) -> str:
    if seconds is None or not math.isfinite(seconds):
        return "—"
    return f"{seconds * 1e3:.1f} ms" if seconds < 1 else f"{seconds:.2f} s"


# --- 1a: the prolate, error against time ------------------------------------------------

def shooting_cold(method, rtol):
    """Shooting from the spheroid guess: it does not converge from the v = 0.8 guess, so
    it starts where the guess is close (v = 0.95) and follows v down (secant predictor)."""
    g = initial_guess("prolate", COLD_PATH[0], C0)
    return follow_symmetric(COLD_PATH, symmetric_unknowns(g), C0,
                            integ=integrator(method, rtol), xtol=rtol)[-1]


def prolate_comparison(repeat: int) -> dict:
    print("\n## 1a. Prolate v = 0.8, c0 = 0 (R_A = 1): relative error in E against time")
    ref_shape = solve_shape(Model("sc", v=V, c0=C0), "prolate", tol=1e-10)
    e_ref = ref_shape.energy
    x_ref = symmetric_unknowns(ref_shape.state.warm)
    tight = shoot_symmetric(V, C0, x_ref, integ=integrator("DOP853", 1e-13), xtol=1e-13)
    print(f"reference: collocation tol 1e-10, E = {e_ref:.12f} ({ref_shape.nodes} nodes); "
          f"shooting DOP853 rtol 1e-13: E = {tight.energy:.12f}, "
          f"|ΔE|/E = {abs(tight.energy - e_ref) / e_ref:.1e}")
    try:
        direct = shoot_symmetric(V, C0, symmetric_unknowns(initial_guess("prolate", V, C0)),
                                 integ=integrator("DOP853", 1e-8), xtol=1e-8)
        print(f"shooting straight from the v = 0.8 spheroid guess: converged, E = "
              f"{direct.energy:.8f}")
    except ShootingError as err:
        print(f"shooting straight from the v = 0.8 spheroid guess: fails ({err})".splitlines()[0])

    # warm starts: both methods from the same converged v = 0.81 solution (default tol,
    # whose mesh the collocation starts from)
    near = solve_shape(Model("sc", v=0.81, c0=C0), "prolate")
    warm_guess, warm_x = near.state.warm, symmetric_unknowns(near.state.warm)
    model = Model("sc", v=V, c0=C0)

    cases = []
    for tol in COLLOCATION_TOLS:
        cases.append(("collocation", "cold", f"tol {tol:.0e}",
                      lambda tol=tol: solve_shape(model, "prolate", tol=tol).energy))
        cases.append(("collocation", "warm", f"tol {tol:.0e}",
                      lambda tol=tol: solve(model, warm_guess, branch="prolate", tol=tol).energy))
    for method, rtol in SHOOTING:
        cases.append(("shooting", "cold", f"{method} rtol {rtol:.0e}",
                      lambda m=method, r=rtol: shooting_cold(m, r).energy))
        cases.append(("shooting", "warm", f"{method} rtol {rtol:.0e}",
                      lambda m=method, r=rtol: shoot_symmetric(
                          V, C0, warm_x, integ=integrator(m, r), xtol=r).energy))
    # warm-up (imports, first calls), then alternate the two methods inside each repeat
    solve_shape(model, "prolate")
    shoot_symmetric(V, C0, warm_x, integ=integrator("RK45", 1e-6), xtol=1e-6)
    colloc_idx = [i for i, c in enumerate(cases) if c[0] == "collocation"]
    shoot_idx = [i for i, c in enumerate(cases) if c[0] == "shooting"]
    order = [i for pair in zip_longest(colloc_idx, shoot_idx) for i in pair if i is not None]
    times = {i: [] for i in range(len(cases))}
    energies = {}
    for _ in range(repeat):
        for i in order:
            try:
                dt, e = timed(cases[i][3])
            except Exception as err:  # a failed configuration is reported, not fatal
                dt, e = math.nan, None
                energies[i] = f"fails: {str(err).splitlines()[0][:50]}"
                continue
            times[i].append(dt)
            energies[i] = e
    rows = []
    print("\n| method | start | setting | |E − E_ref|/E_ref | best | median |")
    print("|---|---|---|---|---|---|")
    for i, (method, start, setting, _) in enumerate(cases):
        e = energies.get(i)
        err = abs(e - e_ref) / e_ref if isinstance(e, float) else None
        best = min(times[i]) if times[i] else None
        med = float(np.median(times[i])) if times[i] else None
        rows.append({"method": method, "start": start, "setting": setting, "error": err,
                     "best": best, "median": med, "note": e if isinstance(e, str) else ""})
    for start in ("cold", "warm"):
        for r in rows:
            if r["start"] == start:
                err = f"{r['error']:.1e}" if r["error"] is not None else r["note"]
                print(f"| {r['method']} | {start} | {r['setting']} | {err} | {fmt_t(r['best'])} "
                      f"| {fmt_t(r['median'])} |")
    print("\nTime to reach a relative error in E (cheapest setting that reaches it, best time):")
    print("| start | goal | collocation | shooting | shooting / collocation |")
    print("|---|---|---|---|---|")
    summary = {}
    for start in ("cold", "warm"):
        for goal in GOALS:
            best = {}
            for method in ("collocation", "shooting"):
                ok = [r for r in rows if r["method"] == method and r["start"] == start
                      and r["error"] is not None and r["error"] <= goal and r["best"]]
                best[method] = min(ok, key=lambda r: r["best"]) if ok else None
            c, s = best["collocation"], best["shooting"]
            ratio = s["best"] / c["best"] if c and s else None
            summary[(start, goal)] = (c, s, ratio)
            cs = f"{fmt_t(c['best'])} ({c['setting']})" if c else "not reached"
            ss = f"{fmt_t(s['best'])} ({s['setting']})" if s else "not reached"
            rs = f"{ratio:.1f}×" if ratio else "—"
            print(f"| {start} | {goal:.0e} | {cs} | {ss} | {rs} |")
    return {"rows": rows, "E_ref": e_ref, "E_shoot_tight": tight.energy}


# --- 1b: necks ----------------------------------------------------------------------------

P_NECK = 0.3
NECKS = (3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5)


def neck_reference(shape):
    """Collocation at tol 1e-7 (1e-6 where 1e-7 does not converge) in the neck ensemble."""
    from vesfem.solver.necks import prepared

    a = shape.neck_radius_c0
    for tol in (1e-7, 1e-6):
        try:
            return solve(SC_C0_UNITS, prepared(shape.state.warm), junction="neck",
                         ensemble=Ensemble("neck", p=P_NECK, neck_radius=a), tol=tol,
                         max_nodes=100000), tol
        except Exception:  # try the looser tolerance
            continue
    return shape, 1e-6


def neck_comparison() -> dict:
    from vesfem.solver.necks import kissing_family
    from vesfem.theory.spheres import sphere_radii

    print(f"\n## 1b. Necked shapes, σ = 1/2 kissing family at p = {P_NECK} (C0 = 1 units)")
    radii = sphere_radii(0.6, P_NECK)
    t_family, family = timed(lambda: list(kissing_family(P_NECK, radii, NECKS)))
    print(f"collocation: family a = 3e-2 … 1e-5 (every intermediate step, tol 1e-6) "
          f"in {t_family:.1f} s; bodies R ≈ {radii[0]:.2f} and {radii[1]:.2f}")
    refs = [neck_reference(s) for s in family]

    # (i) shooting on its own: polish the a = 3e-2 collocation solution, then follow ln a
    start_shape = refs[0][0]
    integ = integrator("DOP853", 1e-13)
    first = shoot_neck(P_NECK, start_shape.neck_radius_c0, neck_unknowns(start_shape.state.warm),
                       integ=integ, xtol=1e-13)

    def solve_at(a, guess):
        r = shoot_neck(P_NECK, a, guess, integ=integ, xtol=1e-13)
        return r.x, r

    t_search, (accepted, failed) = timed(lambda: log_search(
        start_shape.neck_radius_c0, first.x, solve_at, up=False, limit=1e-6))
    smallest = accepted[-1][0]
    print(f"shooting alone (DOP853 rtol 1e-13, hybr; from the polished a = 3e-2 solution, "
          f"steps in ln a from ×1.3, halved on failure down to ×1.02): smallest a = "
          f"{smallest:.3g} after {len(accepted) - 1} steps, {len(failed)} failed tries, "
          f"{t_search:.1f} s")
    for value, why in failed[:6]:
        print(f"    failed at a = {value:.4g}: {why}")

    # (ii) shooting started from the collocation solution at each a (a polish)
    print("\nshooting started from the collocation solution at each a (C0 = 1 units):")
    print("| a | collocation E (tol) | σ | shooting rtol 1e-12 | shooting rtol 1e-13 |")
    print("|---|---|---|---|---|")
    rows = []
    for shape, tol in refs:
        a = shape.neck_radius_c0
        cells = []
        for rtol in (1e-12, 1e-13):
            try:
                r = shoot_neck(P_NECK, a, neck_unknowns(shape.state.warm),
                               integ=integrator("DOP853", rtol), xtol=rtol)
                err = abs(r.energy - shape.energy) / shape.energy
                cells.append(f"|ΔE|/E {err:.1e}, {r.seconds:.1f} s")
            except ShootingError as e:
                cells.append("fails (" + str(e).splitlines()[0][:40] + ")")
        rows.append((a, shape.energy, tol, shape.sigma_c0, cells))
        print(f"| {a:.0e} | {shape.energy:.9f} ({tol:.0e}) | {shape.sigma_c0:.8f} | "
              f"{cells[0]} | {cells[1]} |")
    return {"smallest_alone": smallest, "failed": failed, "rows": rows, "t_family": t_family}


# --- 1c: large R_V ------------------------------------------------------------------------

DELTA = 0.01


def rv_comparison(delta: float = DELTA, scaled: bool = False) -> dict:
    """E shape at excess area Δ for growing R_V: in R_A = 1 units v = (1+Δ)^(-3/2) and
    c0 = R_V (1+Δ)^½ (docs/CONVENTIONS.md).  ``scaled``: Δ = delta (4.02/R_V)², which
    keeps Δ R_V² (and so the distance to the branch's fold, Δ R_V² ≈ 13) fixed."""
    label = (f"Δ = {delta} (4.02/R_V)²" if scaled else f"Δ = {delta}")
    print(f"\n## 1c. Chapter-3 prolate (E) at {label}, growing R_V (C0 = 1 units)")

    def state(rv):
        d = delta * (4.02 / rv) ** 2 if scaled else delta
        return (1 + d) ** -1.5, rv * (1 + d) ** 0.5

    start_rv = 4.02
    v0, c00 = state(start_rv)
    shape = solve_shape(Model("sc", v=v0, c0=c00), "prolate", tol=1e-8)
    colloc = {start_rv: shape}
    integ = integrator("DOP853", 1e-12)

    def collocation_at(rv):
        near = min(colloc, key=lambda k: abs(math.log(k / rv)))
        v, c0 = state(rv)
        # tol 1e-6: at large c0 the states are large and solve_bvp cannot meet 1e-8
        s = solve(Model("sc", v=v, c0=c0), colloc[near].state.warm, branch="prolate",
                  tol=1e-6, max_nodes=50000)
        colloc[rv] = s
        return s

    def solve_at(rv, guess):
        v, c0 = state(rv)
        r = shoot_symmetric(v, c0, guess, integ=integ, xtol=1e-12)
        try:
            ref = collocation_at(rv)
        except Exception:
            ref = None
        if ref is not None:
            err = abs(r.energy - ref.energy) / abs(ref.energy)
            if err > 1e-6:
                raise ShootingError(f"converged to another shape (|ΔE|/E = {err:.1e} against "
                                    "the collocation)")
        else:
            # no collocation here: accept only a solution close to the secant prediction
            err = None
            change = np.max(np.abs(r.x - guess) / np.abs(guess))
            if change > 0.02:
                raise ShootingError(f"no collocation check, and x moved {change:.1e} from "
                                    "the prediction")
        return r.x, (r, ref, err)

    first = shoot_symmetric(v0, c00, symmetric_unknowns(shape.state.warm), integ=integ,
                            xtol=1e-12)
    t_search, (accepted, failed) = timed(lambda: log_search(start_rv, first.x, solve_at, up=True,
                                                            limit=1e4))
    largest = accepted[-1][0]
    print("shooting alone (DOP853 rtol 1e-12, secant predictor in ln R_V from ×1.3, halved on "
          "failure down to ×1.02; a step counts only if its E matches the collocation at the "
          f"same R_V to 1e-6): largest R_V = {largest:.1f} after {len(accepted) - 1} steps, "
          f"{len(failed)} failed tries, {t_search:.1f} s")
    print("| R_V | Δ | c0 = R_A C0 | σ̂ (R_A = 1) | E | |ΔE|/E shooting vs collocation |")
    print("|---|---|---|---|---|---|")
    for rv, _x, info in accepted[1:]:
        r, ref, err = info
        v, c0 = state(rv)
        check = f"{err:.1e}" if err is not None else "no collocation (continuity check only)"
        print(f"| {rv:.1f} | {v ** (-2 / 3) - 1:.2e} | {c0:.1f} | {r.sigma_hat:.1f} | "
              f"{r.energy:.6g} | {check} |")
    for value, why in failed[-4:]:
        print(f"    failed at R_V = {value:.1f}: {why}")
    # does the collocation go on?
    beyond = []
    rv = largest
    for factor in (1.5, 2.0, 3.0, 5.0):
        target = largest * factor
        try:
            s = None
            while rv < target:       # warm-started steps of ×1.2 at most
                rv = min(rv * 1.2, target)
                s = collocation_at(rv)
            beyond.append((target, s.energy, s.nodes, "ok"))
        except Exception as err:
            beyond.append((target, None, None, str(err).splitlines()[0][:60]))
            break
    for target, e, nodes, status in beyond:
        print(f"    collocation at R_V = {target:.0f}: " + (
            f"converged, E = {e:.6g}, {nodes} nodes" if status == "ok" else f"fails: {status}"))
    fold = None
    if not scaled:
        fold = branch_fold(state)
    return {"largest": largest, "failed": failed, "beyond": beyond, "fold": fold}


def branch_fold(state):
    """Where the collocation stops at fixed Δ: pseudo-arclength continuation in c0
    (vesfem.solver.arclength) from the collocation shape at R_V = 30."""
    from vesfem.solver.arclength import arclength_path

    rv = 30.0
    v, c0 = state(rv)
    start = solve_shape(Model("sc", v=v, c0=c0), "prolate", tol=1e-6)
    values, folds = [], []
    try:
        for point in arclength_path(start, Model("sc", v=v, c0=c0), "c0", ds=1.0,
                                    max_points=40, on_failure="stop",
                                    solve_kwargs={"tol": 1e-6}):
            values.append(point.value)
            if point.fold is not None:
                folds.append(point.fold.value)
    except Exception as err:
        print(f"    arclength continuation in c0 stopped: {str(err).splitlines()[0][:60]}")
    if values:
        top = max(values)
        turned = values[-1] < top
        print(f"    pseudo-arclength continuation in c0 from R_V = {rv:.1f} "
              f"({len(values)} points): largest c0 = {top:.4f} (R_V = {top / c0 * rv:.2f}); "
              + ("the branch turns back there (a fold" + (
                  f", located at c0 = {folds[0]:.5f}" if folds else "") + "): the prolate "
                 "branch at this Δ ends, for both methods" if turned else "no turn found"))
        return top
    return None


# --- 2: 3D mesh ---------------------------------------------------------------------------

def run_mesh(python: str, args, env_extra=None, timeout=None) -> dict:
    env = dict(os.environ, **(env_extra or {}))
    out = subprocess.run([python, str(HERE / "baselines" / "mesh3d.py"), *map(str, args)],
                         capture_output=True, text=True, env=env, timeout=timeout, check=True)
    for line in out.stdout.splitlines():
        if line.startswith("M3DG_JSON "):
            return json.loads(line[len("M3DG_JSON "):])
    raise RuntimeError("mesh3d.py printed no result:\n" + out.stdout[-500:] + out.stderr[-500:])


def energy_of_v(values) -> dict:
    """Collocation E (tol 1e-10) at each reduced volume needed (E depends on v only)."""
    out = {}
    warm = None
    for v in sorted(set(round(x, 7) for x in values)):
        model = Model("sc", v=v, c0=C0)
        s = solve(model, warm, branch="prolate", tol=1e-10) if warm is not None else solve_shape(
            model, "prolate", tol=1e-10)
        warm = s.state.warm
        out[v] = s.energy
    return out


# subdivision → (Mem3DG integrator, characteristic time step).  Conjugate gradient
# degenerates the 162-vertex mesh within seconds (the energy falls far below the
# continuum value, then blows up), so that mesh uses the gradient flow.
MESH_RUNS = {2: ("euler", 0.01), 3: ("cg", 0.0025), 4: ("cg", 0.000625)}
EXACT_START_SUBDIVS = (3, 4)      # relaxations started on the collocation shape
SPRINGS = {"M3DG_KST": "1.2e-3", "M3DG_KSL": "0.12", "M3DG_KSE": "1.2e-3"}


def mesh_comparison(python: str, walls, exact_walls, colloc_time_1e3: float | None) -> dict:
    print("\n## 2. 3D triangulated surface (pymem3dg 0.0.7), prolate v = 0.8, c0 = 0")
    sphere = run_mesh(python, ["sphere", 2, 3, 4, 5, 6])
    print(f"energy convention (pymem3dg {sphere['version']}): icosphere E/(8π κ) = " + ", ".join(
        f"{r['energy_over_8pi']:.6f} ({r['vertices']} vertices)" for r in sphere["sphere"])
        + " → 1: the same ½∮(C1+C2)² convention as vesfem")
    ref = solve_shape(Model("sc", v=V, c0=C0), "prolate", tol=1e-10)
    from scipy.integrate import cumulative_trapezoid

    frac = cumulative_trapezoid(2 * np.pi * ref.r, ref.s, initial=0.0)
    tmp = tempfile.TemporaryDirectory()
    path = os.path.join(tmp.name, "prolate.npz")
    np.savez(path, r=ref.r, z=ref.z, frac=frac / frac[-1])
    ins = run_mesh(python, ["inscribed", path, 2, 3, 4, 5, 6])["inscribed"]
    print("\ncollocation shape inscribed in the mesh (vertices on the exact surface, not "
          "relaxed): E_mesh/E_ref − 1 = " + ", ".join(
              f"{r['E'] / ref.energy - 1:+.1e} ({r['vertices']})" for r in ins))

    runs, labels = [], []
    for (subdiv, (method, dt)), wall in zip(MESH_RUNS.items(), walls, strict=False):
        res = run_mesh(python, ["relax", subdiv, wall],
                       dict(SPRINGS, M3DG_INTEG=method, M3DG_DT=str(dt)), timeout=wall + 300)
        runs.append(res)
        labels.append(("spheroid", wall))
    # the same relaxation started on the collocation shape: the relaxed mesh's own error
    for subdiv, wall in zip(EXACT_START_SUBDIVS, exact_walls, strict=False):
        method, dt = MESH_RUNS[subdiv]
        res = run_mesh(python, ["relax", subdiv, wall],
                       dict(SPRINGS, M3DG_INTEG=method, M3DG_DT=str(dt), M3DG_START=path),
                       timeout=wall + 300)
        runs.append(res)
        labels.append(("collocation shape", wall))
    tmp.cleanup()
    e_of_v = energy_of_v([h["v"] for r in runs for h in r["history"]])

    def err(h):
        e = e_of_v[round(h["v"], 7)]
        return (h["E"] - e) / e

    print("\nrelaxation (162 vertices: gradient flow, others: CG, both with backtracking; "
          "error = (E_mesh − E_col(v))/E_col(v), E_col at the v the mesh reached):")
    print("| vertices | start | wall limit | steps | final v | final error | "
          "time to |err| < 1e-2 | time to |err| < 1e-3 | error at 1 s / 10 s / 100 s |")
    print("|---|---|---|---|---|---|---|---|---|")
    out = []
    for (start, wall), r in zip(labels, runs, strict=True):
        hist = r["history"]
        errs = [err(h) for h in hist]

        def first_staying(level, hist=hist, errs=errs):
            for i in range(len(hist)):
                if all(abs(e) < level for e in errs[i:]):
                    return hist[i]["wall"]
            return None

        def at(t, hist=hist, errs=errs):
            i = max((k for k, h in enumerate(hist) if h["wall"] <= t), default=0)
            return f"{errs[i]:+.1e}" if hist[-1]["wall"] >= t else "—"

        t2, t3 = first_staying(1e-2), first_staying(1e-3)
        out.append({"vertices": r["vertices"], "final_error": errs[-1], "t_1e-3": t3,
                    "t_1e-2": t2, "wall": r["wall"], "v": hist[-1]["v"], "start": start})
        print(f"| {r['vertices']} | {start} | {wall:g} s | {hist[-1]['steps']} | "
              f"{hist[-1]['v']:.5f} | "
              f"{errs[-1]:+.2e} | {fmt_t(t2)} | {fmt_t(t3)} | {at(1)} / {at(10)} / {at(100)} |")
    reached = [o for o in out if o["t_1e-3"] is not None and o["start"] == "spheroid"]
    if reached and colloc_time_1e3:
        best = min(reached, key=lambda o: o["t_1e-3"])
        print(f"\nmesh to 1e-3: {fmt_t(best['t_1e-3'])} ({best['vertices']} vertices); "
              f"collocation to 1e-3 (cold): {fmt_t(colloc_time_1e3)}; ratio "
              f"{best['t_1e-3'] / colloc_time_1e3:.0f}×")
    else:
        print("\nno mesh run stayed within 1e-3 of the collocation energy")
    return {"sphere": sphere, "inscribed": ins, "runs": out}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--m3dg-python", default=os.environ.get(
        "M3DG_PYTHON", "/tmp/m3dg/venv_m3dg/bin/python"))
    parser.add_argument("--mesh-wall", default="60,240,600",
                        help="wall-clock limits (s) of the 162/642/2562-vertex relaxations")
    parser.add_argument("--exact-wall", default="60,300",
                        help="wall limits (s) of the 642/2562-vertex relaxations started on "
                             "the collocation shape")
    parser.add_argument("--delta", type=float, default=DELTA,
                        help="excess area of the large-R_V prolate (1c)")
    parser.add_argument("--skip", default="", help="comma list of shooting,necks,rv,mesh")
    args = parser.parse_args(argv)
    skip = set(filter(None, args.skip.split(",")))
    warnings.simplefilter("ignore")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"{os.cpu_count()} cores (shared; timings noisy)")
    colloc_1e3 = None
    if "shooting" not in skip:
        res = prolate_comparison(args.repeat)
        cold = [r for r in res["rows"] if r["method"] == "collocation" and r["start"] == "cold"
                and r["error"] is not None and r["error"] < 1e-3 and r["best"]]
        colloc_1e3 = min(r["best"] for r in cold) if cold else None
    if "necks" not in skip:
        neck_comparison()
    if "rv" not in skip:
        rv_comparison(args.delta)
        rv_comparison(args.delta, scaled=True)
    if "mesh" not in skip:
        python = args.m3dg_python
        probe = subprocess.run([python, "-c", "import pymem3dg"], capture_output=True) if (
            os.path.exists(python)) else None
        if probe is None or probe.returncode != 0:
            print(f"\n## 2. 3D mesh: skipped, pymem3dg is not importable from {python} "
                  "(build it with W=/tmp/m3dg bash /work/shared/tools/build_pymem3dg.sh)")
        else:
            if colloc_1e3 is None:
                t, _ = timed(lambda: solve_shape(Model("sc", v=V, c0=C0), "prolate", tol=1e-3))
                colloc_1e3 = t
            walls = [float(w) for w in args.mesh_wall.split(",")]
            exact_walls = [float(w) for w in args.exact_wall.split(",")]
            mesh_comparison(python, walls, exact_walls, colloc_1e3)


if __name__ == "__main__":
    main()
