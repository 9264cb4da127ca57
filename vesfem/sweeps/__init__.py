"""Sweeps at scale: many state points, chains of continuation in parallel, a results database.

* :mod:`~vesfem.sweeps.grid`: value specs, grids and point lists, their chains;
* :mod:`~vesfem.sweeps.pool`: tasks on a local process pool or dask.distributed;
* :mod:`~vesfem.sweeps.results`: the SQLite results database and ``load_results``;
* :mod:`~vesfem.sweeps.runner`: ``sweep``, the runner.

The package sits above :mod:`vesfem.phases` (whose numeric sweeps use the pool) and below
io, viz and cli.  Nothing is imported here: ``vesfem.sweep`` and ``vesfem.load_results``
load the modules on first use.
"""
