"""The fixed-volume phase sequence of section 3.4 (V = 272, C0 = 1 units).

Targets from the thesis (section 3.4, Figs. 3.7–3.9): budding E → N at
Δ ≈ 0.07 with neck radius ≈ 0.03, vesiculation N → S+s at Δ ≈ 0.086 on the
σ = 1/2 line, S+s → E+s at Δ = 2^(1/3) − 1 where the spheres are equal,
E+s → S+d2 at Δ ≈ 0.2857 and S+d2 → S+2s on the σ = p line.  The analytic
values are computed here, not typed in; the numerical ones are checked
against the thesis within the precision it prints and against physics
relations that hold on every branch: the Legendre relation ∂E/∂A = −σ at
fixed V (3.22), and the stability of small necks on the near side of a
kissing line (C.14)–(C.19).  The sweep (tests/conftest.py, about 30 s) is
shared with test_store.py; the tests that use it are marked slow.
"""
from __future__ import annotations

import numpy as np
import pytest

from vesfem.core.units import area_of, excess_area_of
from vesfem.phases.fixed_volume import candidates as landscape
from vesfem.phases.fixed_volume import necked
from vesfem.phases.fixed_volume import sequence as phase
from vesfem.theory.multiplets import multiplet, multiplet_special_points

VOLUME = 272.0
SEQUENCE = ["S", "E", "N", "S+s", "E+s", "S+d2", "S+2s"]


@pytest.mark.slow
def test_sequence_and_orders(sweep272):
    result, _ = sweep272
    tr = result["transitions"]
    for t in tr:
        print(f"Δ = {t.delta:.6f}  {t.before:>5} → {t.after:<5} order {t.order}  "
              f"σ {t.sigma_before:+.4f} → {t.sigma_after:+.4f}")
    assert [tr[0].before] + [t.after for t in tr] == SEQUENCE
    # second order where a neck closes on a kissing line or the ellipse leaves the sphere
    assert [t.order for t in tr] == [2, 1, 2, 1, 1, 2]
    deltas = [t.delta for t in tr]
    assert np.all(np.diff(deltas) > 0)


@pytest.mark.slow
def test_budding_transition_matches_thesis(sweep272):
    result, _ = sweep272
    t = result["transitions"][1]
    assert (t.before, t.after) == ("E", "N")
    assert t.delta == pytest.approx(0.07, abs=0.002)          # thesis: Δ = 0.07
    assert t.neck_after == pytest.approx(0.03, abs=0.005)     # thesis: a = 0.03
    assert t.sigma_after - t.sigma_before > 0.5               # a first-order jump


@pytest.mark.slow
def test_vesiculations_on_the_kissing_lines(sweep272):
    result, _ = sweep272
    by_pair = {(t.before, t.after): t for t in result["transitions"]}
    half = multiplet_special_points(VOLUME, 1)["sigma_half"][0]
    eqp = multiplet_special_points(VOLUME, 2)["sigma_eq_p"][0]
    ves = by_pair[("N", "S+s")]
    assert ves.delta == pytest.approx(half.excess_area, abs=1e-9)
    assert half.excess_area == pytest.approx(0.086, abs=5e-4)  # thesis: Δ = 0.086
    assert (half.R1, half.R2) == pytest.approx((3.97, 1.34), abs=5e-3)
    assert ves.sigma_before == pytest.approx(0.5, abs=1e-6)
    dumbbell = by_pair[("S+d2", "S+2s")]
    assert dumbbell.delta == pytest.approx(eqp.excess_area, abs=1e-9)
    assert dumbbell.sigma_after == pytest.approx(eqp.p, abs=1e-5)   # σ = p
    equal = by_pair[("S+s", "E+s")]
    assert equal.delta == pytest.approx(2 ** (1 / 3) - 1, abs=1e-9)


@pytest.mark.slow
def test_ellipse_plus_sphere_to_dumbbell(sweep272):
    result, _ = sweep272
    t = {(t.before, t.after): t for t in result["transitions"]}[("E+s", "S+d2")]
    assert t.delta == pytest.approx(0.2857, abs=0.001)        # thesis: 0.2857
    assert t.order == 1
    # the E+s curve crosses S+2s just above: S+d2 lies below S+2s (thesis: 0.2866)
    es = phase._pieces(result["candidates"]["E+s"])[0]
    s2s = phase.energy_references(VOLUME)["S+2s"]
    crossing = phase.brentq(lambda d: es(d)[0] - s2s(d), 0.28, 0.30)
    print(f"E+s meets S+2s at Δ = {crossing:.5f}, E+s → S+d2 at {t.delta:.5f}")
    assert t.delta < crossing < t.delta + 0.003


@pytest.mark.slow
def test_small_necks_lie_below_their_multiplet(sweep272):
    """Near σ = 1/2 (N) and σ = p (S+d2), on the side where the bracket of
    (C.13) is negative, the necked shape has lower energy than the multiplet
    it closes onto, and the gap shrinks with the neck."""
    result, _ = sweep272
    refs = phase.energy_references(VOLUME)
    for label, closes_onto in (("N", "S+s"), ("S+d2", "S+2s")):
        pts = [q for q in result["candidates"][label] if q.neck_radius and q.neck_radius < 0.02]
        gaps = np.array([q.energy - refs[closes_onto](q.excess_area) for q in pts])
        necks = np.array([q.neck_radius for q in pts])
        print(label, list(zip(necks.round(5), gaps, strict=True)))
        assert np.all(gaps < 0)
        assert np.all(np.diff(np.abs(gaps)[np.argsort(necks)]) > 0)


@pytest.mark.slow
@pytest.mark.parametrize("label", ["E", "N", "E+s", "S+d2"])
def test_legendre_relation_at_fixed_volume(sweep272, label):
    """dE/dA = −σ (3.22) along each numerical branch, total energy of all
    components (the companion spheres included) against the shared σ."""
    result, _ = sweep272
    # necked families: the budded part, away from the fold in Δ at wide necks,
    # where the trapezoidal rule in A is not a good quadrature of σ dA
    pts = [q for q in result["candidates"][label]
           if q.shape is not None and (q.neck_radius is None or q.neck_radius < 0.15)]
    area = np.array([area_of(VOLUME, q.excess_area) for q in pts])
    energy = np.array([q.energy for q in pts])
    sigma = np.array([q.sigma for q in pts])
    slope = np.diff(energy) / np.diff(area)
    mid = 0.5 * (sigma[1:] + sigma[:-1])
    # trapezoidal: the error is O(ΔA²) σ''; bounded by the change of σ between samples
    bound = 0.2 * np.abs(np.diff(sigma)) + 1e-6
    print(label, np.max(np.abs(slope + mid)))
    assert np.all(np.abs(slope + mid) <= bound)


@pytest.mark.slow
def test_ellipse_plus_sphere_starts_at_equal_spheres(sweep272):
    """E+s leaves S+s continuously in energy at Δ = 2^(1/3) − 1 (Fig. 3.9)."""
    result, _ = sweep272
    pts = result["candidates"]["E+s"]
    onset, first = pts[0], pts[1]
    m = multiplet(VOLUME, onset.excess_area, 1)
    assert onset.energy == pytest.approx(m.energy, rel=1e-12)
    # the first numerical sample continues from the onset with the slope −σ 4π R_V²
    slope = (first.energy - onset.energy) / (
        area_of(VOLUME, first.excess_area) - area_of(VOLUME, onset.excess_area))
    assert slope == pytest.approx(-0.5 * (onset.sigma + first.sigma), abs=0.05)


def test_bad_volume_is_refused():
    with pytest.raises(ValueError, match="volume"):
        landscape.sphere_point(-1.0)


@pytest.mark.slow
def test_necked_shape_at_a_state(sweep272):
    """--branch necked: the N shape at exactly (V, Δ), between its family neighbours."""
    result, _ = sweep272
    family = result["candidates"]["N"]
    shape = necked.necked_shape(VOLUME, 0.08, family=family)
    assert excess_area_of(VOLUME, 4 * np.pi * shape.c0**2) == pytest.approx(0.08, abs=1e-9)
    assert shape.volume_c0 == pytest.approx(VOLUME, rel=1e-9)
    below = [q for q in family if q.neck_radius and q.excess_area < 0.08]
    above = [q for q in family if q.neck_radius and q.excess_area > 0.08]
    assert above[0].neck_radius < shape.neck_radius_c0 < below[-1].neck_radius
    assert shape.sigma_c0 > 0.5          # the near side of the σ = 1/2 kissing line
    with pytest.raises(landscape.ConvergenceError, match="spans"):
        necked.necked_shape(VOLUME, 0.2, family=family)


@pytest.mark.slow
def test_near_kissing_solve_is_the_family_member(sweep272):
    """The direct solve from the asymptotics of Appendix C and Brent's method along the
    continued family give the same N shape at a Δ between the family's narrowest necks."""
    result, _ = sweep272
    family = sorted((q for q in result["candidates"]["N"] if q.neck_radius),
                    key=lambda q: q.neck_radius)
    delta = 0.5 * (family[0].excess_area + family[1].excess_area)
    via_family = necked.necked_shape(VOLUME, delta, family=family)
    direct = necked.necked_near_kissing(VOLUME, delta)
    assert direct.energy == pytest.approx(via_family.energy, rel=1e-9)
    assert direct.neck_radius == pytest.approx(via_family.neck_radius_c0, rel=1e-5)
    assert direct.sigma == pytest.approx(via_family.sigma_c0, rel=1e-7)


@pytest.mark.slow
def test_first_order_transitions_are_solved(sweep272):
    """E → N, E+s → S+d2 (and every other first-order crossing of Euler shapes) are
    located on solved shapes: both phases have a solved state there, of equal energy,
    and the energy difference changes sign across it on the solved samples."""
    result, _ = sweep272
    candidates = result["candidates"]
    first_order = [t for t in result["transitions"]
                   if t.order == 1 and t.located != "end point"]
    assert {(t.before, t.after) for t in first_order} == {("E", "N"), ("E+s", "S+d2")}
    for t in first_order:
        assert t.located == "solved"
        at = {label: [q for q in candidates[label] if abs(q.excess_area - t.delta) < 1e-7]
              for label in (t.before, t.after)}
        (a,), (b,) = at[t.before], at[t.after]
        assert a.shape is not None and b.shape is not None
        assert a.energy == pytest.approx(b.energy, rel=1e-10)
        # the samples either side: the phase before is the lower one below the crossing
        refs = phase.energy_references(VOLUME)
        for side in (-1, 1):
            d = t.delta + side * 0.005
            pieces = {label: [p for p in phase._pieces(candidates[label], refs.get(label))
                              if p.covers(d)] for label in (t.before, t.after)}
            ea, eb = (min(p(d)[0] for p in pieces[label]) for label in (t.before, t.after))
            assert side * (ea - eb) > 0


@pytest.mark.slow
def test_v2723_sequence_from_solved_shapes():
    """V = 2723 (R_V = 8.66) from scratch: E → N is a solved crossing next to the
    quasi-analytic necking boundary Δ = 0.014874 (Fig. 3.11), N closes onto S+s on the
    σ = ½ line, and S+s → S+d2 is solved too."""
    volume = 2723.0
    result = phase.fixed_volume_sequence(volume, 0.1, workers=2)
    by_pair = {(t.before, t.after): t for t in result["transitions"]}
    budding = by_pair[("E", "N")]
    assert budding.located == "solved"
    assert budding.delta == pytest.approx(0.014874, abs=2e-5)
    assert budding.neck_after < 0.01
    half = multiplet_special_points(volume, 1)["sigma_half"][0]
    assert by_pair[("N", "S+s")].delta == pytest.approx(half.excess_area, abs=1e-12)
    assert by_pair[("S+s", "S+d2")].located == "solved"
    necks = [q.neck_radius for q in result["candidates"]["N"] if q.neck_radius]
    assert min(necks) < 1e-4            # the family reaches the kissing point
