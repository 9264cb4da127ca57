"""Budding diagrams at fixed v from the ΔA energy branches (thesis chapter 4).

* :mod:`~vesfem.phases.budding.point`: the ΔA pear and symmetric energy branches of
  one v and the ADE budding point D^pear, M^pear, L^pear (Secs. 4.2, 4.3);
* :mod:`~vesfem.phases.budding.branch_store`: those branches in the results database,
  computed once;
* :mod:`~vesfem.phases.budding.ade_diagram`: the fixed-α ADE budding diagram (Fig. 4.2);
* :mod:`~vesfem.phases.budding.da_diagram`: the ΔA diagram in (v, Δa) (Fig. 4.1);
* :mod:`~vesfem.phases.budding.tricritical`: the bifurcation C and the tricritical
  points (4.25), (4.42);
* :mod:`~vesfem.phases.budding.ade_sheets`: the (α, c0, m0) sheets (Fig. 4.5);
* :mod:`~vesfem.phases.budding.verdicts`: the m ≥ 1 verdicts of these diagrams.

R_A = 1 units (``docs/CONVENTIONS.md``).
"""
