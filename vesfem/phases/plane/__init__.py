"""The (v, c0) plane of the SC model (Seifert, Berndl and Lipowsky 1991): every
axisymmetric branch at fixed c0, traced in v through its folds
(:mod:`vesfem.phases.plane.traced`), and the transitions between them located on
solved shapes (:mod:`vesfem.phases.plane.section`)."""
