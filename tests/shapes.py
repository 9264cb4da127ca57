"""Analytic test shapes with exact area and volume, shared by the mesh, render and FEM tests.

A sphere, a prolate spheroid and two spheres joined by a toroidal neck, built from
closed-form contours so that nothing depends on the solver.  R_A = 1 units.
"""
from __future__ import annotations

import itertools

import numpy as np

from vesfem.core.contour import Contour
from vesfem.core.model import Model
from vesfem.core.shape import Shape


def analytic_shape(s, r, z, psi, cm, cp, area, volume, c0=0.0, branch="test"):
    v = volume / (4 * np.pi / 3 * (area / (4 * np.pi)) ** 1.5)
    r = np.asarray(r, float).copy()
    r[[0, -1]] = 0.0
    contour = Contour(np.asarray(s, float), r, np.asarray(z, float), np.asarray(psi, float),
                      np.asarray(cm, float), np.asarray(cp, float))
    return Shape(model=Model("sc", v=min(float(v), 1.0), c0=c0), branch=branch, contour=contour,
                 sigma=0.25, pressure=-0.5, q=0.0, energy=8 * np.pi, bending_energy=8 * np.pi,
                 area=float(area), volume=float(volume), mean_curvature_integral=4 * np.pi,
                 nodes=len(s), residual=0.0, hamiltonian_max=0.0)


def _scaled(s, r, z, psi, cm, cp, area, volume, **kw):
    """Rescale lengths so that A = 4π (R_A = 1)."""
    k = np.sqrt(4 * np.pi / area)
    return analytic_shape(k * s, k * r, k * z, psi, cm / k, cp / k, area * k * k, volume * k**3,
                          **kw)


def sphere_shape(n=21, c0=0.0):
    t = np.linspace(0.0, np.pi, n)
    one = np.ones(n)
    return analytic_shape(t, np.sin(t), np.cos(t), t, one, one, 4 * np.pi, 4 * np.pi / 3, c0=c0,
                          branch="S")


def prolate_shape(n=41, a=0.8, c=1.5):
    """Prolate spheroid r = a sin t, z = c cos t (c > a); arclength by Gauss-Legendre."""
    t = np.linspace(0.0, np.pi, n)
    speed = lambda u: np.sqrt(a * a * np.cos(u) ** 2 + c * c * np.sin(u) ** 2)  # noqa: E731
    x, w = np.polynomial.legendre.leggauss(40)
    seg = [0.5 * (t1 - t0) * np.sum(w * speed(0.5 * (t1 - t0) * x + 0.5 * (t1 + t0)))
           for t0, t1 in itertools.pairwise(t)]
    s = np.concatenate([[0.0], np.cumsum(seg)])
    e = np.sqrt(1 - a * a / (c * c))
    area = 2 * np.pi * a * a * (1 + c / (a * e) * np.arcsin(e))
    volume = 4 * np.pi * a * a * c / 3
    psi = np.arctan2(c * np.sin(t), a * np.cos(t))
    return _scaled(s, a * np.sin(t), c * np.cos(t), psi, a * c / speed(t) ** 3,
                   c / (a * speed(t)), area, volume, branch="E")


def neck_geometry(a, R1=1.0, R2=0.6, rho=None):
    """Two spheres (radii R1 north, R2 south) joined by a toroidal arc of radius rho.

    The neck radius (waist) is a.  Returns (evaluate(s) -> r, z, psi, C_m, C_p;
    length; arclength of the waist; exact area; exact volume).
    """
    rho = a if rho is None else rho
    cn = a + rho                                   # distance of the torus centre from the axis
    z1 = np.sqrt((R1 + rho) ** 2 - cn ** 2)        # sphere centres on the axis
    z2 = -np.sqrt((R2 + rho) ** 2 - cn ** 2)
    th1 = np.arctan2(cn, -z1)                      # ψ where sphere 1 meets the neck arc
    th2 = np.arctan2(cn, -z2)                      # ψ where the neck arc meets sphere 2
    L1, Ln, L2 = R1 * th1, rho * (th1 - th2), R2 * (np.pi - th2)

    def evaluate(s):
        s = np.asarray(s, float)
        r, z, psi, cm, cp = (np.empty_like(s) for _ in range(5))
        m1, m3 = s <= L1, s >= L1 + Ln
        m2 = ~(m1 | m3)
        t = s[m1] / R1
        r[m1], z[m1], psi[m1] = R1 * np.sin(t), z1 + R1 * np.cos(t), t
        cm[m1], cp[m1] = 1 / R1, 1 / R1
        p = th1 - (s[m2] - L1) / rho               # ψ decreases along the neck: C_m = −1/ρ
        r[m2], z[m2], psi[m2], cm[m2] = cn - rho * np.sin(p), -rho * np.cos(p), p, -1 / rho
        cp[m2] = np.sin(p) / r[m2]
        p = th2 + (s[m3] - L1 - Ln) / R2
        r[m3], z[m3], psi[m3] = R2 * np.sin(p), z2 + R2 * np.cos(p), p
        cm[m3], cp[m3] = 1 / R2, 1 / R2
        return r, z, psi, cm, cp

    F3 = lambda u: -np.cos(u) + np.cos(u) ** 3 / 3       # ∫ sin³  # noqa: E731
    F2 = lambda u: u / 2 - np.sin(2 * u) / 4             # ∫ sin²  # noqa: E731
    area = (2 * np.pi * R1 ** 2 * (1 - np.cos(th1))
            + 2 * np.pi * rho * (cn * (th1 - th2) + rho * (np.cos(th1) - np.cos(th2)))
            + 2 * np.pi * R2 ** 2 * (1 + np.cos(th2)))
    volume = (np.pi * R1 ** 3 * (F3(th1) - F3(0.0))
              + np.pi * rho * (cn ** 2 * (np.cos(th2) - np.cos(th1))
                               - 2 * cn * rho * (F2(th1) - F2(th2))
                               + rho ** 2 * (F3(th1) - F3(th2)))
              + np.pi * R2 ** 3 * (F3(np.pi) - F3(th2)))
    return evaluate, L1 + Ln + L2, L1 + rho * (th1 - np.pi / 2), area, volume


def neck_shape(a=1e-4, R1=1.0, R2=0.6, growth=0.08, h_max=0.08):
    """The neck contour sampled with nodes graded towards the waist (spacing a/20 there)."""
    evaluate, L, s_waist, area, volume = neck_geometry(a, R1, R2)

    def side(length):
        x = [0.0]
        while x[-1] < length:
            x.append(x[-1] + min(h_max, 0.05 * a + growth * x[-1]))
        x = np.array(x)
        return x * length / x[-1]

    s = np.concatenate([s_waist - side(s_waist)[::-1], s_waist + side(L - s_waist)[1:]])
    s[0], s[-1] = 0.0, L
    return _scaled(s, *evaluate(s), area, volume, branch="N")


SHAPES = {
    "sphere": sphere_shape,
    "prolate": prolate_shape,
    "neck1e-3": lambda: neck_shape(1e-3),
    "neck1e-4": lambda: neck_shape(1e-4),
}


def necked_kissing_shape(neck_c0=1e-2):
    """A solved necked SC shape near the σ = 1/2 kissing boundary.

    The fixed-p family of vesfem.solver.necks (p = 0.3 in C0 = 1 units, the family
    of tests/solver/test_necks.py) at neck radius ``neck_c0`` (C0 = 1 units),
    returned in R_A = 1 units.
    """
    from vesfem.solver.necks import kissing_family
    from vesfem.theory.spheres import sphere_radii

    p = 0.3
    return list(kissing_family(p, sphere_radii(0.6, p), [neck_c0]))[-1]
