"""``verdicts=True`` of the ΔA and ADE planes (vesfem.phases.ade_plane): the m ≥ 1
verdicts of the transition shapes (vesfem.phases.verdicts.transition_fields) are those of
the shapes solved afresh at the transition, and, as the m ≥ 1 second variation depends
only on the contour and the multipliers (vesfem.fem.onsets), those of the ΔA shape at
the same m.

v = 0.64 with the families' necks closed to 0.05 R_A (the settings of
tests/phases/ade_plane/test_ade_plane.py): the families are read from the run's database.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vesfem.core.model import Model
from vesfem.core.units import FOUR_PI
from vesfem.fem.onsets import verdict, verdict_fields
from vesfem.phases.ade_plane.ade_plane import ade_plane
from vesfem.phases.ade_plane.da_plane import da_plane, families_at
from vesfem.solver.collocation import solve

V = 0.64
KW = {"family_kwargs": {"neck_end": 0.05}}
ALPHAS = (1.4, 4.0)


@pytest.fixture(scope="module")
def families(branch_db):
    fams, missing = families_at(V, db=branch_db, **KW)
    assert not missing
    return fams


def _nearest(branch, coordinate, value, m=None):
    """The branch shape nearest ``value`` of ``coordinate`` (m0 or m of its shapes) and,
    given, to ``m`` (the sheet of a branch folded in that coordinate)."""
    far = np.abs(np.asarray(coordinate) - value)
    if m is not None:
        far = far + np.abs(branch.m - m)
    return branch.shapes[int(np.argmin(far))]


def _fresh(model, near):
    return solve(model, near.state.warm, branch=near.branch, junction=near.state.junction)


def _assert_verdict(fields: dict, fresh, where) -> None:
    """The stored ``fields`` (stable_all_m, lowest_nonaxisymmetric) are the verdict of
    the ``fresh`` shape: the same m, λ to 1e-6."""
    theirs = verdict_fields(verdict(fresh))
    assert fields["stable_all_m"] is theirs["stable_all_m"], (where, fields, theirs)
    mine, want = fields["lowest_nonaxisymmetric"], theirs["lowest_nonaxisymmetric"]
    assert mine["m"] == want["m"], (where, mine, want)
    assert mine["eigenvalue"] == pytest.approx(want["eigenvalue"], rel=1e-6), where


@pytest.fixture(scope="module")
def ade_docs(branch_db):
    """The ADE plane at v = 0.64 with verdicts, per α of :data:`ALPHAS`."""
    return {alpha: ade_plane([V], alpha, db=branch_db, workers=1, verdicts=True, **KW)
            for alpha in ALPHAS}


def _sides(t: dict, side: str) -> dict:
    return {"stable_all_m": t[f"stable_all_m_{side}"],
            "lowest_nonaxisymmetric": t[f"lowest_nonaxisymmetric_{side}"]}


def test_ade_transition_verdicts_are_those_of_fresh_shapes(families, ade_docs):
    """Each first-order transition (D_ob at α = 1.4 and 4, and any other): the verdict
    of each side is that of the ADE shape solved afresh at the located m0 from the
    family's nearest shape, and of the ΔA shape solved at that shape's m;
    ``stable_all_m`` is both."""
    count = 0
    for alpha, doc in ade_docs.items():
        row, = doc["rows"]
        first = [t for t in row["transitions"] if t["order"] == "first"]
        assert "D_ob" in [t["name"] for t in first]
        for t in first:
            assert t["m0"] is not None, t
            for k, side in enumerate(("from", "to")):
                b = families[t[side]]
                m0, _ = b.mapped(alpha)
                ade = _fresh(Model("ade", v=V, c0=0.0, m0=t["m0"], alpha=alpha),
                             _nearest(b, m0, t["m0"], t["m"][k]))
                assert math.isclose(ade.m, t["m"][k], rel_tol=1e-7), (alpha, side)
                assert math.isclose(ade.energy / (8 * math.pi), t["W_over_8pi"][k],
                                    rel_tol=1e-8)
                fields = _sides(t, side)
                _assert_verdict(fields, ade, (alpha, side, "ade"))
                da = _fresh(Model("da", v=V, m=t["m"][k]), ade)
                _assert_verdict(fields, da, (alpha, side, "da"))
            assert t["stable_all_m"] is (t["stable_all_m_from"] and t["stable_all_m_to"])
            count += 1
    assert count >= len(ALPHAS)


def test_ade_c_sto_verdict_is_that_of_the_end_shape(families, ade_docs):
    """C^sto of the ADE plane, continuous at α = 1.4 and 4 (both above α_T of the
    stomatocytes at v = 0.64): the verdict on both sides is that of the ADE shape solved
    afresh at m0_C from the family's end shape (its m and W those of the entry), and of
    the ΔA shape solved at m_C from that one; ``stable_all_m`` is both."""
    sto = families["stomatocyte"]
    for alpha, doc in ade_docs.items():
        row, = doc["rows"]
        end, = (e for e in row["bifurcations"] if e["branch"] == "stomatocyte")
        assert end["order"] == "continuous" and end["alpha_T"] < alpha, (alpha, end)
        c, = (t for t in row["transitions"] if t["name"] == "C_sto")
        assert c["m0"] == end["m0_C"] and c["m"] == [end["m_C"]] * 2
        k, = (k for k in (0, -1) if sto.m[k] == end["m_C"])
        ade = _fresh(Model("ade", v=V, c0=0.0, m0=c["m0"], alpha=alpha), sto.shapes[k])
        assert math.isclose(ade.m, end["m_C"], rel_tol=1e-7), (alpha, ade.m, end["m_C"])
        assert math.isclose(ade.energy / (8 * math.pi), c["W_over_8pi"][0], rel_tol=1e-8)
        da = _fresh(Model("da", v=V, m=end["m_C"]), ade)
        for side in ("from", "to"):
            _assert_verdict(_sides(c, side), ade, (alpha, side, "ade"))
            _assert_verdict(_sides(c, side), da, (alpha, side, "da"))
        assert c["stable_all_m"] is c["stable_all_m_from"]


def test_da_c_sto_verdict_is_that_of_the_fresh_shape(families, branch_db):
    """C^sto of the ΔA plane with verdicts: the verdict of the stomatocyte's end is that
    of the ΔA shape solved afresh at its Δa from the family's end shape; the document is
    the one without verdicts plus the verdict keys."""
    with_v = da_plane([V], db=branch_db, workers=1, verdicts=True, **KW)
    without = da_plane([V], db=branch_db, workers=1, **KW)
    c, = (r["C_sto"] for r in with_v["rows"])
    plain_c = without["rows"][0]["C_sto"]
    assert {k: c[k] for k in plain_c} == plain_c
    assert set(c) - set(plain_c) == {"stable_all_m", "lowest_nonaxisymmetric"}
    sto = families["stomatocyte"]
    fresh = _fresh(Model("da", v=V, m=FOUR_PI * c["delta_a"]),
                   _nearest(sto, sto.m, FOUR_PI * c["delta_a"]))
    assert math.isclose(fresh.c0_bar, c["c0_bar"], rel_tol=1e-6, abs_tol=1e-8)
    _assert_verdict(c, fresh, "C_sto")
    assert with_v["rows"][0]["transitions"] == without["rows"][0]["transitions"] == []
