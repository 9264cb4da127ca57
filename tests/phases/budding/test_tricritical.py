"""Tricritical points of ADE budding (vesfem.phases.budding.tricritical, (4.25), (4.42))."""
from __future__ import annotations

import math

import pytest

from vesfem.phases.budding.tricritical import (
    alpha_2,
    bifurcation,
    bifurcation_or_end,
    lower_end,
    scenario,
    special_trajectories,
    trajectory_m0,
    tricritical_point,
)
from vesfem.theory.vesiculation import end_point


@pytest.fixture(scope="module")
def bifurcation_at(branch_db):
    """:func:`bifurcation` at v, once per v for the run (v = 0.87 is on two lines below):
    read through the run's results database (``bifurcation_or_end`` with ``db``, which
    the budding diagrams of test_ade_diagram.py and test_branch_store.py and
    examples/fig_4_4_tricritical.py --quick store: the document of :func:`bifurcation`
    at v for this code); computed here by :func:`bifurcation` itself where the stored
    document is not one of branch switching (``c0_bar_C_branch`` missing)."""
    solved = {}

    def at(v):
        if v not in solved:
            doc = bifurcation_or_end(v, db=branch_db)
            solved[v] = doc if "c0_bar_C_branch" in doc else bifurcation(v)
        return solved[v]

    return at


def test_tricritical_point_interpolates_alpha_t_in_v():
    line = [{"v": 0.8, "alpha_T": 2.0, "m_C": 14.0, "c0_bar_C": 4.0},
            {"v": 0.9, "alpha_T": 6.0, "m_C": 13.0, "c0_bar_C": 6.0},
            {"v": 0.95, "alpha_T": None, "m_C": 12.9, "c0_bar_C": 9.0}]
    v, m0 = tricritical_point(4.0, line)
    assert v == pytest.approx(0.85) and m0 == pytest.approx(13.5 + 2 * 5.0 / 4.0)
    assert tricritical_point(7.0, line) is None and tricritical_point(1.0, line) is None


@pytest.mark.slow
def test_branch_switching_finds_the_end_of_the_vesiculating_pear_branch(bifurcation_at):
    # two independent routes to C at v = 0.82: the pear branch of the vesiculation limit
    # followed down to its (up/down-symmetric) end, and the FEM loss of stability of the
    # symmetric branch with a pear seeded past it
    end, switched = lower_end(0.82), bifurcation_at(0.82)
    assert end["kind"] == "bifurcation"
    assert switched["m_C"] == pytest.approx(end["m_C"], rel=1e-6)
    assert switched["c0_bar_C"] == pytest.approx(end["c0_bar_C"], rel=1e-5)
    assert switched["g2_C"] == pytest.approx(end["g2_C"], rel=2e-2)


@pytest.mark.slow
def test_alpha_t_grows_with_v_beyond_the_thesis_range(bifurcation_at):
    # property (iii) of Sec. 4.2.1: |G_a''(m_C)| grows with v; the pear found by branch
    # switching bifurcates at the FEM instability (same c̄0 to 1e-5)
    line = [bifurcation_at(v) for v in (0.8, 0.87, 0.93)]
    for r in line:
        assert r["c0_bar_C_branch"] == pytest.approx(r["c0_bar_C"], rel=1e-5)
    alphas = [r["alpha_T"] for r in line]
    assert alphas == sorted(alphas) and alphas[-1] > 6.5   # past where the thesis stopped


def _line(points):
    return [{"v": v, "alpha_T": a, "m_C": m, "c0_bar_C": c, "m0_T": m + 2 * c / a}
            for v, a, m, c in points]


def test_the_e_trajectory_runs_through_the_end_point():
    # (4.48)-(4.49): m̂0_E/v at v = √2/2 is the m0 of E
    for alpha in (1.0, 4.0, 50.0):
        v_e, m0_e = end_point(alpha)
        m_hat = special_trajectories(alpha, [])["E"]
        assert trajectory_m0(m_hat, v_e) == pytest.approx(m0_e, rel=1e-14)


def test_scenarios_follow_the_order_of_the_t_and_e_trajectories():
    # regime (A) m̂0_T < m̂0_E and (B) m̂0_T > m̂0_E of Sec. 4.4.1, on a made-up line
    line = _line([(0.80, 2.0, 14.0, 4.0), (0.90, 8.0, 13.0, 7.0)])
    for alpha in (3.0, 7.5):
        t, e = (special_trajectories(alpha, line)[k] for k in ("T", "E"))
        above = max(t, e) + 0.1
        assert scenario(above, alpha, line) == "discontinuous budding with vesiculation"
        between = scenario(0.5 * (t + e), alpha, line)
        assert between == ("discontinuous budding without vesiculation" if t < e
                           else "continuous budding with vesiculation")
        assert scenario(min(t, e) - 0.1, alpha, line) == "continuous budding without vesiculation"
    gaps = [special_trajectories(a, line)["T"] - special_trajectories(a, line)["E"]
            for a in (2.0, 8.0)]
    a2 = alpha_2(line)
    assert (gaps[0] < 0 < gaps[1]) == (a2 is not None)
    if a2 is not None:   # at α2 the two trajectories meet, up to the linear interpolation
        assert 2.0 < a2 < 8.0


@pytest.mark.slow
def test_alpha_2_lies_beyond_the_thesis_bound(bifurcation_at):
    # the thesis could follow T only to α = 6.5 and concluded 6.5 < α2 < ∞ (Fig. 4.7)
    line = [bifurcation_at(v) for v in (0.85, 0.87, 0.9)]
    a2 = alpha_2(line)
    assert a2 is not None and 6.5 < a2 < line[-1]["alpha_T"]
    t, e = (special_trajectories(a2, line)[k] for k in ("T", "E"))
    assert math.isclose(t, e, rel_tol=2e-3)


def test_the_bifurcation_is_read_back_from_the_database(tmp_path, monkeypatch):
    """bifurcation_or_end with a results database stores C at v and a second call reads
    it without branch switching: the same document as computing it."""
    from vesfem.phases.budding import tricritical

    db = tmp_path / "r.sqlite"
    computed = tricritical.bifurcation_or_end(0.85, db=db)

    def no_switching(*args, **kwargs):
        raise AssertionError("the stored bifurcation was computed again")
    monkeypatch.setattr(tricritical, "bifurcation", no_switching)
    assert tricritical.bifurcation_or_end(0.85, db=db) == computed
    assert computed["kind"] == "bifurcation" and computed["v"] == 0.85
