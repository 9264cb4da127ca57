"""vesfem.phases.numeric through the pool: volumes in parallel, the serial results (C0 = 1)."""
from __future__ import annotations

import numpy as np
import pytest

from vesfem.phases.numeric import numeric_volumes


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
