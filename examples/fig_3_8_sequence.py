"""Thesis Fig. 3.8 (the part current code supports): shapes along the Δ sequence at V = 272.

SC model at R_V = 4.02 (V = 272, C0 = 1 units), rendered with pyvista at one common
scale, lengths in units of the vesicle's R_A: the sphere S (Δ = 0), the prolate
ellipse E (solved by collocation; the thesis's (E) lasts until Δ = 0.07), then
the two-sphere multiplet S+s of the thesis's (S+s) phase (Δ = 0.086 … 0.260 in
Sec. 3.4), drawn as its two kissing spheres R1, R2 of (3.27) (vesfem.analytic.
two_sphere_partition) -- one panel just after vesiculation, one near the end
point Δ = 2^(1/3) − 1 where the spheres become equal.  The necked phase (N) between
E and S+s and the later (E+s), (S+d2), (S+2s) phases are not drawn.
Colour: mean curvature H = (C_m + C_p)/2 in units of 1/R_A; the Helfrich sphere
R = 2/C0 has H = C0 (in 1/R_A units, c0 = C0 R_A).

    python examples/fig_3_8_sequence.py
    python examples/fig_3_8_sequence.py --quick
"""
from __future__ import annotations

import math

import numpy as np

from _common import parse_args, wrote
from vesfem import analytic
from vesfem.branches import solve_shape
from vesfem.mesh import Surface, revolve
from vesfem.models import Model, from_chapter3
from vesfem.render import check_gl, render_gallery

VOLUME = 272.0
SEQUENCE = [("S", 0.0), ("E", 0.05), ("S+s", 0.1), ("S+s", 0.25)]


def sphere_surface(unit: Surface, radius: float, z_centre: float, c0: float) -> Surface:
    """The unit-sphere surface scaled to ``radius`` and moved to z = z_centre (fields rescaled)."""
    pts = unit.points * radius
    pts[:, 2] += z_centre - radius * 0.5 * (unit.points[:, 2].max() + unit.points[:, 2].min())
    cm = np.full(len(pts), 1.0 / radius)
    return Surface(pts, unit.triangles.copy(), {
        "mean_curvature": cm, "c_meridional": cm, "c_parallel": cm,
        "bending_energy_density": 0.5 * (2.0 / radius - c0) ** 2,
        "s": unit.point_data["s"] * radius,
    })


def merge(surfaces) -> Surface:
    pts, tris, offset = [], [], 0
    for s in surfaces:
        pts.append(s.points)
        tris.append(s.triangles + offset)
        offset += s.n_points
    data = {k: np.concatenate([np.broadcast_to(s.point_data[k], (s.n_points,)) for s in surfaces])
            for k in surfaces[0].point_data}
    return Surface(np.concatenate(pts), np.concatenate(tris), data)


def multiplet_surface(unit: Surface, delta: float) -> tuple[Surface, str]:
    """S+s at (V, Δ) in R_A = 1 units of the whole vesicle (R_A = R_V (1 + Δ)^½ = c0)."""
    r1, r2 = analytic.two_sphere_partition(VOLUME, delta)
    _, c0 = from_chapter3(VOLUME, delta)
    a, b = r1 / c0, r2 / c0
    big = sphere_surface(unit, a, 0.0, c0)
    small = sphere_surface(unit, b, -(a + b), c0)
    energy = analytic.multiplet(VOLUME, delta, 1).energy
    return merge([big, small]), f"R1 = {r1:.2f}, R2 = {r2:.2f}\nE/8pi = {energy / (8 * math.pi):.3f}"


def main(argv=None):
    args = parse_args(__doc__, argv)
    check_gl()
    max_angle = 0.08 if args.quick else 0.02
    unit_sphere = solve_shape(Model("sc", v=1.0), "sphere")
    unit = revolve(unit_sphere, max_angle=max_angle)
    panels, labels = [], []
    for phase, delta in SEQUENCE:
        if phase == "S+s":
            surf, text = multiplet_surface(unit, delta)
        else:
            v, c0 = from_chapter3(VOLUME, delta)
            s = solve_shape(Model("sc", v=v, c0=c0), "sphere" if phase == "S" else "prolate")
            surf = revolve(s, max_angle=max_angle)
            text = f"v = {s.v:.3f}\nE/8pi = {s.energy / (8 * math.pi):.3f}"
        panels.append(surf)
        labels.append(f"({phase})  Δ = {delta:g}\n{text}")
    out = args.out / "fig_3_8_sequence.png"
    render_gallery(panels, labels, out, "mean_curvature", title=f"V = {VOLUME:g}, R_V = 4.02",
                   panel_size=(220, 330) if args.quick else (360, 540))
    wrote(out)


if __name__ == "__main__":
    main()
