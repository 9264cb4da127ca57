"""The traced SC sections: the kissing spheres L^pear and L^sto against the kissing
condition, D^ob and D^pear as solved energy crossings, every row a solved shape, the
budded and pear rows the pears of an independent route, M^pro where the prolates lose
stability (FEM)."""
import math

import pytest

from tests.conftest import SC_BUDDING
from vesfem.core.model import Model
from vesfem.fem.onsets import verdict, verdict_fields
from vesfem.fem.stability import lowest_eigenvalue
from vesfem.phases.plane.section import traced_section
from vesfem.solver.area_difference import pears
from vesfem.solver.branches import solve_shape
from vesfem.theory.vesiculation import limit_multiplier, limit_volume, sc_limit_state

EIGHT_PI = 8.0 * math.pi


@pytest.mark.parametrize("c0", [-0.5, -1.0, -2.0, 2.9, 4.0, 8.0])
def test_limit_shapes_are_kissing_spheres(c0):
    """L^pear (c0 > 0) and L^sto (c0 < 0): r1² + r2² = 1, 1/r1 ± 1/r2 = c0 (the inner
    sphere's curvature is negative on the outward normal), v = r1³ ± r2³, E the sum of
    (1/2)∮(2H − c0)² over both spheres."""
    sign = -1.0 if c0 < 0 else 1.0
    v, delta_a, energy = sc_limit_state(c0, inner=c0 < 0)
    # r1 ± r2 = Δa with r1² + r2² = 1
    r1 = 0.5 * (delta_a + math.sqrt(2.0 - delta_a**2))
    r2 = sign * (delta_a - r1)
    assert 0 < r2 <= r1
    assert r1**2 + r2**2 == pytest.approx(1.0, abs=1e-14)
    assert 1 / r1 + sign / r2 == pytest.approx(c0, rel=1e-12)
    assert v == pytest.approx(r1**3 + sign * r2**3, rel=1e-12)
    spheres = sum(0.5 * 4 * math.pi * r * r * (2 * s / r - c0) ** 2
                  for r, s in ((r1, 1), (r2, sign)))
    assert energy == pytest.approx(spheres / EIGHT_PI, rel=1e-12)


@pytest.mark.parametrize("c0, inner", [(0.0, False), (0.0, True), (1.0, True),
                                       (-1.0, False), (2.8, False)])
def test_no_limit_shape_outside_its_c0_range(c0, inner):
    """L^sto needs c0 < 0, L^pear c0 >= 2√2 (Δa <= √2: r2 <= r1)."""
    assert sc_limit_state(c0, inner=inner) is None


@pytest.fixture(scope="module")
def symmetric_section():
    return traced_section(0.0, [0.6, 0.65, 0.7], branches=("prolate", "oblate"))


def test_prolate_oblate_transition_is_where_fresh_solves_cross(symmetric_section):
    """D^ob at c0 = 0 is a root of E_prolate − E_oblate: the two shapes solved afresh
    from their guesses at its v have equal energies, the prolate lower above it."""
    (t,) = [t for t in symmetric_section["transitions"] if t["name"] == "D^ob"]
    assert 0.6 < t["v"] < 0.7 and (t["from"], t["to"]) == ("prolate", "oblate")
    assert {"stable_all_m_from", "stable_all_m_to"} <= set(t)

    def energies(v):
        return [solve_shape(Model("sc", v=v, c0=0.0), b).energy / EIGHT_PI
                for b in ("prolate", "oblate")]
    prolate, oblate = energies(t["v"])
    assert abs(prolate - oblate) < 1e-7
    assert prolate == pytest.approx(t["energy_over_8pi"], abs=1e-7)
    above, below = energies(t["v"] + 0.01), energies(t["v"] - 0.01)
    assert above[0] < above[1] and below[0] > below[1]


def test_rows_are_solved_shapes_with_their_verdicts(symmetric_section):
    """Every row entry is the energy of the shape solved afresh at its v, and its verdict
    against m >= 1 that of the fresh shape."""
    for row in symmetric_section["rows"]:
        for branch in ("prolate", "oblate"):
            fresh = solve_shape(Model("sc", v=row["v"], c0=0.0), branch)
            assert row[branch] == pytest.approx(fresh.energy / EIGHT_PI, abs=1e-8)
            mine, theirs = row["verdicts"][branch], verdict_fields(verdict(fresh))
            assert mine["stable_all_m"] == theirs["stable_all_m"]
            assert mine["lowest_nonaxisymmetric"]["m"] == theirs["lowest_nonaxisymmetric"]["m"]
            assert mine["lowest_nonaxisymmetric"]["eigenvalue"] == pytest.approx(
                theirs["lowest_nonaxisymmetric"]["eigenvalue"], rel=1e-6)
    assert symmetric_section["missing"] == {}
    assert {e["kind"] for ends in symmetric_section["branch_ends"].values()
            for e in ends} == {"range"}


def test_a_section_from_its_traced_branches_is_the_section(symmetric_section):
    """traced_section(traced=) from the pair trace_branches gives is the section it traces
    itself (the same JSON document); a trace of another c0 or of other branches is
    refused, naming ``traced``."""
    import json

    from vesfem.phases.plane.section import trace_branches

    traced = trace_branches(0.0, 0.6, 0.7, branches=("prolate", "oblate"))
    again = traced_section(0.0, [0.6, 0.65, 0.7], branches=("prolate", "oblate"),
                           traced=traced)
    assert json.dumps(again, sort_keys=True) == json.dumps(symmetric_section, sort_keys=True)
    with pytest.raises(ValueError, match=r"traced\['prolate'\] is not the prolate branch "
                                         r"traced at c0 = 0.5"):
        traced_section(0.5, [0.6, 0.7], branches=("prolate", "oblate"), traced=traced)
    with pytest.raises(ValueError, match="traced covers branches"):
        traced_section(0.0, [0.6, 0.7], branches=("prolate",), traced=traced)
    with pytest.raises(ValueError, match="traced must be the"):
        traced_section(0.0, [0.6, 0.7], branches=("prolate",), traced=traced[0]["prolate"])


# --- c0 = 3: the classic SC budding section ----------------------------------------
C0, VOLUMES, BRANCHES = SC_BUDDING


@pytest.fixture(scope="module")
def budding_section(sc_budding_traced):
    """The section from the run's trace of its branches (tests/conftest.py: the trace
    ``traced_section`` would make itself, shared with test_traced.py)."""
    return traced_section(C0, VOLUMES, branches=BRANCHES, traced=sc_budding_traced)


def _named(items, name):
    found = [x for x in items if x["name"] == name]
    assert len(found) == 1, items
    return found[0]


def _rows(section):
    return {r["v"]: r for r in section["rows"]}


def test_budding_is_first_order_where_the_energies_swap(budding_section):
    """D^pear: above it the prolate is the lowest shape, below it the budded one (the SC
    budding point of the α → 0 limit at v = 0.8 is c̄0_D = 2.78 < 3); at its v the
    lowest pear of an independent route (:func:`pears`, from the atlas of the ΔA pear
    branch) has the transition's energy."""
    d = _named(budding_section["transitions"], "D^pear")
    assert 0.80 < d["v"] < 0.86 and d["order"] == 1
    assert (d["from"], d["to"]) == ("prolate", "budded")
    rows = _rows(budding_section)
    assert rows[0.86]["budded"] > rows[0.86]["prolate"]
    assert rows[0.80]["budded"] < rows[0.80]["prolate"]
    lowest = pears(Model("sc", v=d["v"], c0=C0))[0]
    assert lowest.energy / EIGHT_PI == pytest.approx(d["energy_over_8pi"], abs=1e-8)


@pytest.mark.parametrize("v", [0.80, 0.86])
def test_budded_and_pear_rows_are_the_pears_of_a_direct_solve(budding_section, v):
    """Each row's budded and pear (saddle) energies are the two pears that :func:`pears`
    finds at (v, c0) along its own path, to 1e-8."""
    row = _rows(budding_section)[v]
    direct = sorted(p.energy / EIGHT_PI for p in pears(Model("sc", v=v, c0=C0)))
    assert [row["budded"], row["pear"]] == pytest.approx(direct, rel=1e-8)


def test_vesiculation_where_the_kissing_multiplier_is_c0(budding_section):
    """L^pear at c̄0_L(v) = c0 (4.26), (E.4): below it no budded shape is left (v = 0.74),
    and the budded branch ends with its neck closing above it."""
    ell = _named(budding_section["transitions"], "L^pear")
    delta_a = (1 + math.sqrt(1 + C0**2)) / C0
    assert float(limit_multiplier(delta_a)) == pytest.approx(C0, rel=1e-12)
    assert ell["v"] == pytest.approx(float(limit_volume(delta_a)), rel=1e-12)
    assert 0.74 < ell["v"] < 0.80
    assert _rows(budding_section)[0.74]["budded"] is None
    (neck,) = [e for e in budding_section["branch_ends"]["pear"] if e["kind"] == "neck"]
    assert ell["v"] < neck["v"] < 0.80


def test_the_prolates_lose_stability_where_the_pear_branch_leaves_them(budding_section,
                                                                      sc_budding_traced):
    """M^pro, where the traced pear path meets the prolates in a pitchfork, is where the
    prolate's lowest up/down-antisymmetric m = 0 eigenvalue (FEM) changes sign: negative
    on the traced prolate just below it, positive just above."""
    m = _named(budding_section["branch_points"], "M^pro")
    assert m["kind"] == "bifurcation" and m["branch"] == "prolate" and 0.74 < m["v"] < 0.80
    prolate = sc_budding_traced[0]["prolate"]   # the section's traced prolates
    below = max((s for s in prolate.shapes if s.v < m["v"]), key=lambda s: s.v)
    above = min((s for s in prolate.shapes if s.v > m["v"]), key=lambda s: s.v)
    assert lowest_eigenvalue(below, -1) < 0.0 < lowest_eigenvalue(above, -1)


def test_the_sections_tend_to_the_c0_0_section(symmetric_section):
    """c0 → 0: the sections at c0 = ±ε over the same volumes have D^ob on either side of
    the c0 = 0 one, their mean within O(ε²) of it (D^ob(c0) is smooth through c0 = 0),
    and each row's energies change at the rate dE/dc0 = −∮(2H − c0) dA = −2M + c0 A
    (the c0-derivative of (3.1) at fixed A and V), so d(E/8π)/dc0 = −Δa of the c0 = 0
    shape (R_A = 1), to O(ε²)."""
    eps = 1e-3
    sections = {c0: traced_section(c0, [0.6, 0.65, 0.7], branches=("prolate", "oblate"))
                for c0 in (-eps, eps)}

    def d_ob(section):
        (t,) = [t for t in section["transitions"] if t["name"] == "D^ob"]
        return t["v"]
    at_0, plus, minus = d_ob(symmetric_section), d_ob(sections[eps]), d_ob(sections[-eps])
    assert (plus - at_0) * (minus - at_0) < 0.0
    assert abs(0.5 * (plus + minus) - at_0) < 1e-3 * abs(plus - at_0)
    rows = zip(sections[-eps]["rows"], symmetric_section["rows"], sections[eps]["rows"],
               strict=True)
    for below, zero, above in rows:
        for branch in ("prolate", "oblate"):
            delta_a = solve_shape(Model("sc", v=zero["v"], c0=0.0), branch).m / (4 * math.pi)
            slope = (above[branch] - below[branch]) / (2 * eps)
            assert slope == pytest.approx(-delta_a, rel=1e-6)
