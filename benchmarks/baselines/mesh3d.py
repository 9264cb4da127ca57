"""3D triangulated-surface baseline: pymem3dg (Mem3DG 0.0.7) relaxing a closed vesicle.

Run with the python of the venv that /work/shared/tools/build_pymem3dg.sh makes (it
holds pymem3dg; vesfem is not needed here):

    $W/venv_m3dg/bin/python benchmarks/baselines/mesh3d.py sphere 2 3 4 5
    $W/venv_m3dg/bin/python benchmarks/baselines/mesh3d.py inscribed CONTOUR.npz 2 3 4
    $W/venv_m3dg/bin/python benchmarks/baselines/mesh3d.py relax SUBDIV MAX_WALL_S

``sphere``: the bending energy of icospheres, the energy convention check: Mem3DG's
spontaneous-curvature energy with H0 = 0 is Kb ∫ 2H² dA = (Kb/2) ∮(C1 + C2)² dA, so a
sphere has 8π Kb, vesfem's convention.

``inscribed``: icospheres mapped onto a given contour (the collocation shape), not
relaxed: the discretisation error of the energy at the exact shape.

``relax``: an icosphere of subdivision SUBDIV mapped onto the prolate spheroid of
reduced volume v = 0.8 (unit R_A; or onto the contour in ``$M3DG_START``) and relaxed
by Mem3DG's conjugate gradient (``M3DG_INTEG=cg``, backtracking line search; ``euler``
for its gradient flow) under
Helfrich bending (Kb = 1, H0 = 0), a harmonic area penalty and a harmonic volume
penalty toward the v = 0.8 targets, with Mem3DG's spring regularisation of the mesh
(``M3DG_KST``, ``M3DG_KSL``, ``M3DG_KSE``).  A penalty minimum is a stationary point
of the bending energy at the area and volume it reaches, so the caller compares the
energy with the collocation energy at the reduced volume actually reached.

Each mode prints one line ``M3DG_JSON {...}`` (and writes it to ``$M3DG_JSON`` when
set); ``relax`` reports the history (wall s, steps, E, A, V, v) and the final state.
"""
from __future__ import annotations

import json
import math
import os
import sys
import time
from functools import partial

import numpy as np


def spheroid_aspect(v: float) -> float:
    """Prolate spheroid (polar/equatorial semi-axis k > 1) of reduced volume v."""
    from scipy.optimize import brentq

    def reduced_volume(k):
        e = math.sqrt(1.0 - 1.0 / k**2)
        area = 2 * math.pi * (1 + k * math.asin(e) / e)
        return k / math.sqrt(area / (4 * math.pi)) ** 3

    return brentq(lambda k: reduced_volume(k) - v, 1.0 + 1e-9, 50.0)


def reduced_volume(area: float, volume: float) -> float:
    return volume / (4.0 / 3.0 * math.pi * (area / (4.0 * math.pi)) ** 1.5)


def sphere_check(subdivs) -> dict:
    import pymem3dg as dg

    p = dg.Parameters()
    p.bending.Kbc = 1.0
    rows = []
    for n in subdivs:
        face, vert = dg.getIcosphere(1, n)
        geo = dg.Geometry(np.array(face), np.array(vert))  # keep a reference (see example)
        system = dg.System(geometry=geo, parameters=p)
        system.initialize()
        system.computeTotalEnergy()
        e = system.getEnergy().spontaneousCurvatureEnergy
        rows.append({"subdiv": n, "vertices": len(vert), "energy_over_8pi": e / (8 * math.pi)})
    return {"sphere": rows, "version": dg.__version__}


def on_contour(vert: np.ndarray, c) -> np.ndarray:
    """Unit-sphere vertices moved to the contour point of equal area fraction."""
    theta = np.arccos(np.clip(vert[:, 2] / np.linalg.norm(vert, axis=1), -1.0, 1.0))
    phi = np.arctan2(vert[:, 1], vert[:, 0])
    frac = 0.5 * (1.0 - np.cos(theta))
    r, z = np.interp(frac, c["frac"], c["r"]), np.interp(frac, c["frac"], c["z"])
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def inscribed(subdivs, contour_path: str) -> dict:
    """Discrete energy of icospheres mapped onto a given axisymmetric contour.

    ``contour_path``: an .npz with the contour's r, z and the area fraction ``frac``
    (0 at the north pole, 1 at the south pole).  A vertex at polar angle θ goes to the
    contour point with the same area fraction (1 − cos θ)/2, so the triangles have about
    equal areas.  This is the mesh's discretisation error at the exact shape, before
    any relaxation.
    """
    import pymem3dg as dg

    c = np.load(contour_path)
    p = dg.Parameters()
    p.bending.Kbc = 1.0
    rows = []
    for n in subdivs:
        face, vert = dg.getIcosphere(1, n)
        vert = np.array(vert, dtype=float)
        geo = dg.Geometry(np.array(face), on_contour(vert, c))
        system = dg.System(geometry=geo, parameters=p)
        system.initialize()
        system.computeTotalEnergy()
        rows.append({"subdiv": n, "vertices": len(vert),
                     "E": system.getEnergy().spontaneousCurvatureEnergy,
                     "A": geo.getSurfaceArea(), "V": geo.getVolume()})
    return {"inscribed": rows}


def relax(subdiv: int, max_wall: float, v_target: float = 0.8) -> dict:
    import pymem3dg as dg
    import pymem3dg.boilerplate as dgb

    face, vert = dg.getIcosphere(1, subdiv)
    vert = np.array(vert, dtype=float)
    start = os.environ.get("M3DG_START")        # a contour .npz: start on that shape
    if start:
        vert = on_contour(vert, np.load(start))
    else:
        vert[:, 2] *= spheroid_aspect(v_target)
    geo = dg.Geometry(np.array(face), vert)
    scale = math.sqrt(4 * math.pi / geo.getSurfaceArea())      # to unit R_A
    geo = dg.Geometry(np.array(face), vert * scale)
    a0 = 4.0 * math.pi
    v0 = v_target * 4.0 / 3.0 * math.pi

    kb = 1.0
    area_modulus = float(os.environ.get("M3DG_KA", "1e4"))      # tension = K (A − A0)/A0
    volume_strength = float(os.environ.get("M3DG_KV", "1e4"))   # pressure = −K (V − V0)/V0²
    dt = float(os.environ.get("M3DG_DT", "0.01"))
    p = dg.Parameters()
    p.bending.Kbc = kb
    p.tension.form = partial(dgb.preferredAreaSurfaceTensionModel, modulus=area_modulus,
                             preferredArea=a0)
    p.osmotic.form = partial(dgb.preferredVolumeOsmoticPressureModel, preferredVolume=v0,
                             reservoirVolume=0, strength=volume_strength)
    p.spring.Kst = float(os.environ.get("M3DG_KST", "0"))
    p.spring.Ksl = float(os.environ.get("M3DG_KSL", "0"))
    p.spring.Kse = float(os.environ.get("M3DG_KSE", "0"))

    system = dg.System(geometry=geo, parameters=p)
    system.initialize()
    method = os.environ.get("M3DG_INTEG", "cg")
    if method == "cg":
        integ = dg.ConjugateGradient(system, dt, 1e12, 1e12, 0.0, "/tmp")
        integ.isBacktrack = True
    else:
        integ = dg.Euler(system, dt, 1e12, 1e12, 0.0, "/tmp")
    integ.ifPrintToConsole = False
    integ.ifOutputTrajFile = False
    integ.ifOutputMeshFile = False

    def record(steps, wall):
        g = system.getGeometry()
        area, volume = g.getSurfaceArea(), g.getVolume()
        system.computeTotalEnergy()
        e = system.getEnergy().spontaneousCurvatureEnergy / kb
        return {"wall": wall, "steps": steps, "E": e, "A": area, "V": volume,
                "v": reduced_volume(area, volume)}

    history = [record(0, 0.0)]
    t0 = time.perf_counter()
    steps, chunk = 0, int(os.environ.get("M3DG_CHUNK", "20"))
    while time.perf_counter() - t0 < max_wall:
        integ.step(chunk)
        steps += chunk
        history.append(record(steps, time.perf_counter() - t0))
        last = history[-1]
        if not math.isfinite(last["E"]) or getattr(integ, "EXIT", False):
            break
        if len(history) > 10:
            old = history[-11]
            if abs(last["E"] - old["E"]) < 1e-10 * last["E"] and abs(last["v"] - old["v"]) < 1e-10:
                break    # stationary to round-off
        chunk = min(chunk * 2, int(os.environ.get("M3DG_MAXCHUNK", "2000")))
    x = np.array(system.getGeometry().getVertexMatrix())
    x = x - x.mean(0)
    eig = np.sort(np.linalg.eigvalsh(np.cov(x.T)))[::-1]
    return {"subdiv": subdiv, "vertices": len(vert), "faces": len(face), "history": history,
            "wall": time.perf_counter() - t0, "inertia": list(eig / eig.max()),
            "params": {"integrator": method, "KA": area_modulus, "KV": volume_strength, "dt": dt,
                       "Kst": p.spring.Kst, "Ksl": p.spring.Ksl, "Kse": p.spring.Kse}}


def main(argv):
    if argv[0] == "sphere":
        out = sphere_check([int(a) for a in argv[1:]])
    elif argv[0] == "inscribed":
        out = inscribed([int(a) for a in argv[2:]], argv[1])
    elif argv[0] == "relax":
        out = relax(int(argv[1]), float(argv[2]))
    else:
        raise SystemExit(__doc__)
    path = os.environ.get("M3DG_JSON")
    if path:
        with open(path, "w") as f:
            json.dump(out, f)
    print("M3DG_JSON " + json.dumps(out), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
