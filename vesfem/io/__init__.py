"""Meshes of solved shapes, and their files.

* :mod:`vesfem.io.surface`: the revolved triangle surface (``Surface``, ``revolve``,
  ``resample_contour``, the mesh-quality defaults).
* :mod:`vesfem.io.contour_mesh`: the 1D arclength mesh of the contour.
* :mod:`vesfem.io.files`: reading and writing contour and surface files with meshio.

Nothing here imports pyvista or vtk.
"""
