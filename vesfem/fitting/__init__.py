"""Fitting measured vesicle outlines (microscope) to a model state (``vesfem fit``).

* :mod:`~vesfem.fitting.geometry`: outline validation, the pose map between the image
  plane and a meridian section, point-to-outline distances;
* :mod:`~vesfem.fitting.family`: the stored solved sections of every branch a fit uses
  (``vesfem/data/fit_family.npz``, ``python -m vesfem.fitting.family`` rebuilds it) and
  their interpolation;
* :mod:`~vesfem.fitting.frame`: the least-squares fit of one outline and its covariance;
* :mod:`~vesfem.fitting.ensemble`: a series of frames, its rejections, the fit of the
  pooled outlines and the reported state (``fit_outlines``);
* :mod:`~vesfem.fitting.solved`: the solved shape at a fitted state, in the chosen model;
* :mod:`~vesfem.fitting.placement`: m0 (4.13), the stability verdict, the distance to the
  budding lines of Fig. 4.2;
* :mod:`~vesfem.fitting.synthetic`: synthetic outlines and images of solved shapes.

The files (outlines, images) are read by :mod:`vesfem.io.outlines` and
:mod:`vesfem.io.images`; the picture is :mod:`vesfem.viz.fit_plots`.
"""
