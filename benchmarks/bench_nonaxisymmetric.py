"""Issue 21 item 7 (second half): the m ≥ 1 scan of a whole diagram costs no more than
1.5× the diagram itself.

Times each diagram twice in one process, one core (workers=1): with the m ≥ 1 verdicts
and onsets of :mod:`vesfem.phases.verdicts`, and with them switched off (the attaching
functions replaced by no-ops), and prints both times and their ratio:

* ``sequence``: ``vesfem phases --volume V`` (fixed_volume_sequence, V = 272, Δ ≤ DMAX);
* ``budding``: one row of ``vesfem budding`` (budding_row, α = 4, c0 = 0, v = 0.85);
* ``section``: ``vesfem phases --c0 3 --v 0.85,0.86`` (the traced section);
* ``da``: one volume of each line of Fig. 4.1 (da_diagram: C^pear and C^sto at v = 0.8).

Run:  python benchmarks/bench_nonaxisymmetric.py [sequence|budding|section|da ...] [DMAX]
"""
import sys
import time
import warnings
from contextlib import contextmanager

from vesfem.phases.budding import ade_diagram
from vesfem.phases.budding import verdicts as budding_verdicts
from vesfem.phases.fixed_volume import sequence, verdicts
from vesfem.phases.plane import section


@contextmanager
def scan_off():
    """Every verdict hook a no-op: the diagram as it was before the m ≥ 1 scan."""
    from vesfem.fem import onsets

    saved = (verdicts.with_verdict, verdicts.sequence_onsets, verdicts.phase_at,
             ade_diagram.budding_verdicts, section.verdict, section.verdict_fields,
             budding_verdicts.oblate_verdicts, onsets.verdict_fields, onsets.verdict)
    budding_verdicts.oblate_verdicts = lambda onset: {}
    onsets.verdict_fields = lambda v: {}          # the verdict at C of tricritical.bifurcation
    onsets.verdict = lambda shape, *a, **kw: None
    verdicts.with_verdict = lambda q: q
    verdicts.sequence_onsets = lambda volume, candidates, **kw: []
    verdicts.phase_at = lambda *a, **kw: None
    ade_diagram.budding_verdicts = lambda row, *a, **kw: row
    section.verdict = lambda shape, *a, **kw: None
    section.verdict_fields = lambda v: {}
    try:
        yield
    finally:
        (verdicts.with_verdict, verdicts.sequence_onsets, verdicts.phase_at,
         ade_diagram.budding_verdicts, section.verdict, section.verdict_fields,
         budding_verdicts.oblate_verdicts, onsets.verdict_fields, onsets.verdict) = saved


def run(name: str, dmax: float):
    if name == "sequence":
        return sequence.fixed_volume_sequence(272.0, dmax, step=0.01, workers=1)
    if name == "budding":
        return ade_diagram.budding_row(0.85, 4.0, 0.0, {})
    if name == "da":
        from vesfem.phases.budding.da_diagram import da_diagram

        return da_diagram([0.8], [0.8], workers=1)
    return section.traced_section(3.0, [0.85, 0.86])


def main(argv):
    warnings.simplefilter("ignore")
    names = [a for a in argv if not a[0].isdigit() and a[0] != "."] or ["sequence"]
    dmax = float(next((a for a in argv if a[0].isdigit() or a[0] == "."), 0.1))
    for name in names:
        t0 = time.perf_counter()
        with scan_off():
            run(name, dmax)
        plain = time.perf_counter() - t0
        t0 = time.perf_counter()
        run(name, dmax)
        full = time.perf_counter() - t0
        print(f"{name:9} without the m >= 1 scan {plain:7.1f} s, with it {full:7.1f} s: "
              f"ratio {full / plain:.2f} (scan alone {full - plain:.1f} s)", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
