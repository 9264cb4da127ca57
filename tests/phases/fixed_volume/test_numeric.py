"""The numerical dots of the phase diagram, vesfem.phases.fixed_volume.numeric (C0 = 1 units).

The V = 272 sweep through :func:`vesfem.phases.fixed_volume.diagram.phase_diagram` is checked in
test_diagram.py; here the records and the failure handling, without a sweep.
"""
from __future__ import annotations

import json
import math

from vesfem.phases.fixed_volume.candidates import PhasePoint
from vesfem.phases.fixed_volume.numeric import closure_warnings, numeric_volumes
from vesfem.theory.multiplets import multiplet

V272 = 272.0


def test_closure_warning_flags_a_necked_family_that_misses_its_multiplet():
    V, d = V272, 0.32
    m = multiplet(V, d, 2)
    good = PhasePoint("S+d2", V, d, m.energy + 1e-4, m.sigma + 1e-3, m.p, (m.R1,), 1e-3)
    bad = PhasePoint("S+d2", V, d, m.energy + 0.8, m.sigma + 0.17, m.p, (m.R1,), 1e-3)
    assert closure_warnings({"S+d2": [good]}) == []
    (w,) = closure_warnings({"S+d2": [bad]})
    assert w.startswith("S+d2") and "S+2s" in w


def test_a_failing_volume_is_recorded_with_its_error():
    lines = []
    (bad,) = numeric_volumes([-1.0], 0.1, {}, progress=lines.append)
    assert bad.status == "failed" and bad.transitions == [] and bad.dropped == []
    assert "volume" in bad.message and bad.message.startswith("ParameterError")
    assert math.isnan(bad.radius_v)
    summary = json.loads(json.dumps(bad.summary()))
    assert summary["radius_v"] is None and summary["status"] == "failed"
    assert lines and "failed" in lines[-1]
