"""The independent finite-element cross-check of the collocation solver (scikit-fem).

:mod:`~vesfem.fem.weak_form` is the discrete Lagrangian of the variational problem
(P2 ψ and r, a DG-P1 multiplier for r_s = cos ψ); :mod:`~vesfem.fem.mesh` makes its
pole-graded and curvature-graded meshes; :mod:`~vesfem.fem.newton` solves its KKT
conditions (``fem_solve``, ``FEMResult``: a Shape plus the FEM information) and
:mod:`~vesfem.fem.mirror` keeps up/down-symmetric solutions exactly symmetric;
:mod:`~vesfem.fem.guesses` has analytic sphere and spheroid guesses;
:mod:`~vesfem.fem.second_variation` is the constrained second variation (mode
eigenvalues, the sphere spectrum (3.37)); :mod:`~vesfem.fem.azimuthal` is the second
variation for normal perturbations u(s) cos mφ of every azimuthal number m (cubic
Hermite elements, ``docs/second_variation.md``; its banded eigensolver is
:mod:`~vesfem.fem.banded_eigen`), :mod:`~vesfem.fem.spectrum` the verdict over all m of
one shape, :mod:`~vesfem.fem.onsets` where branches lose it and
:mod:`~vesfem.fem.fluctuations` the thermal spectra that follow;
:mod:`~vesfem.fem.stability` classifies branch points and locates the loss of stability
of symmetric branches; and
:mod:`~vesfem.fem.cross_check` formats the ``--check-fem`` and ``--stability`` reports.
Units and signs: ``docs/CONVENTIONS.md``.
"""
