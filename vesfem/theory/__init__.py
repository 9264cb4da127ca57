"""Closed-form results of the thesis for the SC model (chapter 3, C0 = 1 units).

Lengths in units of 1/C0 (the Helfrich sphere has radius 2 and zero energy),
energies in κ, σ = Σ/(κC0²), p = P/(κC0³); a state is (V, Δ) or (R_V, Δ) with
V = 4π R_V³/3 and A = 4π R_V²(1 + Δ) (``docs/CONVENTIONS.md``).  Only
:mod:`vesfem.core` is imported: no solver is needed.

* :mod:`~vesfem.theory.spheres`: single spheres, the sphere line (3.28)–(3.33);
* :mod:`~vesfem.theory.multiplets`: sphere multiplets S+ns, coexistence (3.34),
  their kissing points (Fig. 3.4, 3.5);
* :mod:`~vesfem.theory.kissing`: the kissing condition and narrow necks
  (C.1), (C.13)–(C.19), (C.39), (C.52), (C.53);
* :mod:`~vesfem.theory.perturbation`: perturbations about spheres, the
  bifurcation lines and the quasi-spherical ellipse (3.35)–(3.40), Appendix D;
* :mod:`~vesfem.theory.boundaries`: the large-volume phase boundaries of
  Sec. 3.5 and the points H_n of Table 3.1.

Volume radii convert with :func:`vesfem.core.units.radius_of_volume` and
:func:`vesfem.core.units.volume_of_radius`.
"""
