"""vesfem.phases.fixed_volume.numeric through the pool: volumes in parallel, the serial results
(C0 = 1)."""
from __future__ import annotations

import numpy as np
import pytest

from vesfem.phases.fixed_volume.numeric import numeric_volumes


@pytest.mark.slow
def test_volumes_in_parallel_give_the_serial_results():
    # small sweeps (under a second each): at V = 40 and 60 the candidates S, S+s and E
    # are computed and the N family does not converge (partial); V = -1 fails at once
    volumes = [40.0, 60.0, -1.0]
    options = {"step": 0.05, "necks": np.geomspace(0.3, 1e-3, 4)}
    serial_lines, parallel_lines = [], []
    serial = numeric_volumes(volumes, 0.1, options, serial_lines.append, workers=1)
    parallel = numeric_volumes(volumes, 0.1, options, parallel_lines.append, workers=3)

    def same(nv):
        return {k: x for k, x in nv.summary().items() if k != "seconds"}

    assert [nv.status for nv in serial] == ["partial", "partial", "failed"]
    assert [same(nv) for nv in parallel] == [same(nv) for nv in serial]
    assert all(nv.warnings for nv in serial[:2])
    strip = [line.rsplit(",", 1)[0] if " done, " in line else line
             for line in serial_lines]
    assert sorted(line.rsplit(",", 1)[0] if " done, " in line else line
                  for line in parallel_lines) == sorted(strip)


def _square(x):
    return x * x


@pytest.mark.parametrize("workers", [1, 2])
def test_each_result_reaches_the_parent_as_its_task_ends(workers):
    """run_tasks(on_result=...) hands every result over once, in this process, before
    run_tasks returns: what a caller saves at once (to a results database) is there."""
    import os

    from vesfem.sweeps.pool import run_tasks

    seen = []
    out = run_tasks(_square, [(k,) for k in range(5)], workers=workers,
                    on_result=lambda i, r: seen.append((i, r, os.getpid())))
    assert out == [k * k for k in range(5)]
    assert sorted((i, r) for i, r, _ in seen) == [(k, k * k) for k in range(5)]
    assert {pid for *_, pid in seen} == {os.getpid()}


@pytest.mark.slow
def test_candidates_in_parallel_give_the_serial_ones():
    """The Euler candidates of one volume on two processes: the same samples as one
    after the other, and a failing candidate recorded the same way."""
    from vesfem.phases.fixed_volume.sequence import fixed_volume_candidates

    kw = {"step": 0.01, "necks": np.geomspace(0.3, 1e-3, 6)}
    serial_failures, parallel_failures = {}, {}
    serial = fixed_volume_candidates(2723.0, 0.03, failures=serial_failures, workers=1, **kw)
    parallel = fixed_volume_candidates(2723.0, 0.03, failures=parallel_failures, workers=2,
                                       **kw)
    assert list(parallel) == list(serial) and {"E", "N", "S+d2"} <= set(serial)
    assert parallel_failures == serial_failures
    def numbers(points):
        return np.array([[q.excess_area, q.energy, q.sigma, q.pressure, q.neck_radius or 0.0]
                         for q in points])

    for label in serial:
        np.testing.assert_allclose(numbers(parallel[label]), numbers(serial[label]),
                                   rtol=1e-9, atol=1e-12, err_msg=label)
