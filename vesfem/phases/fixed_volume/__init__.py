"""Phases of the SC model at fixed volume and the phase diagram (thesis Secs. 3.4, 3.5).

* :mod:`~vesfem.phases.fixed_volume.candidates`: the candidate phases S, E, N, S+ns,
  E+ns, S+d2;
* :mod:`~vesfem.phases.fixed_volume.necked`: the necked phase N and its family;
* :mod:`~vesfem.phases.fixed_volume.kissing`: necked ellipse + sphere shapes near
  kissing (C.52);
* :mod:`~vesfem.phases.fixed_volume.crossings`: first-order transitions on solved shapes;
* :mod:`~vesfem.phases.fixed_volume.sequence`: the lowest-energy sequence and its
  transitions;
* :mod:`~vesfem.phases.fixed_volume.verdicts`: the m ≥ 1 verdicts of its phases;
* :mod:`~vesfem.phases.fixed_volume.store`: the candidates in the results database
  (:mod:`vesfem.io.database`), committed as each is done;
* :mod:`~vesfem.phases.fixed_volume.quasi_analytic`: the boundaries and special points
  of Fig. 3.11;
* :mod:`~vesfem.phases.fixed_volume.numeric`: numerical sweeps as dots of the diagram;
* :mod:`~vesfem.phases.fixed_volume.diagram`: the phase diagram of Fig. 3.11.

C0 = 1 units (``docs/CONVENTIONS.md``).
"""
