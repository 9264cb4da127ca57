"""A gallery of solved shapes, revolved and rendered with pyvista (SC model, R_A = 1).

Prolate ellipse and prolate dumbbell, oblate ellipse and discocyte, stomatocyte
(the shape families of the thesis's Sections 1 and 5, cf. the catalogue of its
Fig. 1.1 and the shape sketches of Fig. 3.8), side by side at one scale and one
colour range of the mean curvature H = (C_m + C_p)/2, each cut open along the
meridian plane (the far half of the surface, seen from the cut, so that the
dimple of the discocyte and the invagination of the stomatocyte show), and a pear
when the pear
branch (vesfem.solver.branches) delivers an up/down-asymmetric shape at the requested
state (the script checks ψ(s) against π − ψ(L − s) and leaves it out, saying so,
when the solve returns a symmetric shape).

    python examples/fig_gallery.py
    python examples/fig_gallery.py --quick

Needs an OpenGL stack (apt-get install libgl1 libegl1).  Writes
examples/figures/fig_gallery.png and, per shape, the contour mesh
meshes/gallery_<branch>_v<v>.vtu (it seeds ``vesfem solve --seed``) and a coarse
closed revolved surface meshes/gallery_<branch>_v<v>.ply (max_angle 0.3, max_edge
0.2; point data mean_curvature, c_meridional, c_parallel, bending_energy_density, s).
"""
from __future__ import annotations

import math

import numpy as np
from _common import parse_args, progress, wrote

from vesfem.core.model import Model
from vesfem.io.files import write_contour, write_surface
from vesfem.io.surface import Surface, revolve
from vesfem.solver.branches import solve_shape
from vesfem.viz.opengl import check_gl
from vesfem.viz.scene import render_gallery

FULL = [("prolate", 0.9, 0.0), ("prolate", 0.65, 0.0), ("oblate", 0.8, 0.0),
        ("oblate", 0.6, 0.0), ("stomatocyte", 0.5, 0.0), ("pear", 0.8, 3.0)]
QUICK = [("prolate", 0.8, 0.0), ("oblate", 0.7, 0.0), ("pear", 0.85, 3.0)]


def up_down_asymmetry(shape) -> float:
    """max |ψ(s) − (π − ψ(L − s))|: zero for an up/down-symmetric contour."""
    s, psi = np.asarray(shape.s), np.asarray(shape.psi)
    return float(np.max(np.abs(psi - np.interp(s, s[-1] - s[::-1], np.pi - psi[::-1]))))


def label(s) -> str:
    text = f"{s.branch}\nv = {s.v:.3g}"
    if s.c0:
        text += f", c0 = {s.c0:.3g}"
    return text + f"\nE/8pi = {s.energy / (8 * math.pi):.3f}"   # vtk's font has no Greek


def cut_open(surf: Surface) -> Surface:
    """The far half (y > 0) of a revolved surface: seen from −y it shows the meridian profile."""
    centroid_y = surf.points[surf.triangles].mean(axis=1)[:, 1]
    tris = surf.triangles[centroid_y > 0.0]
    used = np.unique(tris)
    index = np.full(surf.n_points, -1, dtype=np.int64)
    index[used] = np.arange(len(used))
    return Surface(surf.points[used], index[tris],
                   {k: np.asarray(v)[used] for k, v in surf.point_data.items()})


def main(argv=None):
    args = parse_args(__doc__, argv)
    check_gl()
    plan = QUICK if args.quick else FULL
    shapes = []
    for branch, v, c0 in progress(plan, desc="gallery"):
        s = solve_shape(Model("sc", v=v, c0=c0), branch)
        if branch == "pear" and up_down_asymmetry(s) < 1e-6:
            print(f"pear branch at v = {v}, c0 = {c0} returned an up/down-symmetric shape "
                  f"(E/8π = {s.energy / (8 * math.pi):.6f}, the prolate's): "
                  "left out of the gallery")
            continue
        shapes.append(s)
    max_angle = 0.06 if args.quick else 0.02
    surfaces = [cut_open(revolve(s, max_angle=max_angle)) for s in shapes]
    out = args.out / "fig_gallery.png"
    render_gallery(surfaces, [label(s) for s in shapes], out, "mean_curvature",
                   panel_size=(200, 300) if args.quick else (330, 500))
    wrote(out)
    for s in shapes:
        name = f"gallery_{s.branch}_v{s.v:.2f}" + (f"_c0_{s.c0:g}" if s.c0 else "")
        stem = args.meshes / name
        write_contour(s, f"{stem}.vtu")
        write_surface(revolve(s, max_angle=0.3, max_edge=0.2), f"{stem}.ply")
        wrote(f"{stem}.vtu")
        wrote(f"{stem}.ply")


if __name__ == "__main__":
    main()
