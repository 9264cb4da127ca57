"""Phases and phase diagrams: which shape has the lowest energy where, and where the
branches cross, fold and end.  One subpackage per kind of diagram:

* :mod:`vesfem.phases.fixed_volume`: the SC model at fixed volume V in C0 = 1 units
  (chapter 3, Secs. 3.4 and 3.5): the candidate phases, the lowest-energy sequence and
  its transitions, necks near kissing, and the large-volume phase diagram of Fig. 3.11;
* :mod:`vesfem.phases.budding`: the budding diagrams of chapter 4 at fixed v from the
  ΔA energy branches: the ADE budding point and diagram (Fig. 4.2), the ΔA diagram
  (Fig. 4.1), the tricritical points, the (α, c0, m0) sheets (Fig. 4.5) and the SC
  fixed-c0 sections, with the branches stored once in the results database;
* :mod:`vesfem.phases.verdicts`: the m ≥ 1 verdict keys that every diagram attaches.

Units, signs and reduced variables: ``docs/CONVENTIONS.md``.
"""
