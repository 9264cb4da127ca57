"""Meshes of solved shapes, and their files.

* :mod:`vesfem.io.surface`: the revolved triangle surface (``Surface``, ``revolve``,
  ``resample_contour``, the mesh-quality defaults).
* :mod:`vesfem.io.contour_mesh`: the 1D arclength mesh of the contour.
* :mod:`vesfem.io.files`: reading and writing contour and surface files with meshio.
* :mod:`vesfem.io.database`: the SQLite results database that sweeps (``points``) and
  phase sequences (``candidates``) share, its schema and the code identity of each row.

Nothing here imports pyvista or vtk.
"""
