"""Pictures of solved shapes.

* :mod:`vesfem.viz.opengl`: ``check_gl``, whether off-screen OpenGL works (no vtk import).
* :mod:`vesfem.viz.scene`: pyvista renderings of the revolved surface (imports pyvista
  lazily).
* :mod:`vesfem.viz.plots`: matplotlib plots of contours, curves and phase sequences.
* :mod:`vesfem.viz.ade_plots`: the ΔA (v, Δa) and ADE (v, m0) diagrams beyond budding,
  one panel each.
"""
