"""Files and the results database: meshes of solved shapes, measured outlines and images.

* :mod:`vesfem.io.surface`: the revolved triangle surface (``Surface``, ``revolve``,
  ``resample_contour``, the mesh-quality defaults).
* :mod:`vesfem.io.contour_mesh`: the 1D arclength mesh of the contour.
* :mod:`vesfem.io.files`: reading and writing contour and surface files with meshio.
* :mod:`vesfem.io.outlines`: outline files (one closed outline per frame).
* :mod:`vesfem.io.images`: microscope images (TIFF stacks, PNG/TIFF files) and the
  membrane outline found in each frame.
* :mod:`vesfem.io.database`: the SQLite results database that sweeps (``points``), phase
  sequences (``candidates``), branches and diagrams share, its schema and the code
  identity of each row.
* :mod:`vesfem.io.shape_codec`: solved shapes to bytes and back, exactly.
* :mod:`vesfem.io.diagram_store`: computed diagrams (the documents the commands print).
* :mod:`vesfem.io.plain`: plain JSON values, as the database stores and the CLI prints.

Nothing here imports pyvista or vtk.
"""
