"""The closed-ring counts pinned by behaviour where they are large (issue 32): the constrained index of
rings of one, two and three turns against Michell's per-mode criterion, the monodromy count against
it with its contour around the whole spectrum, the mode doubling's stop where the rounding floor and
the target compete, and the critical M3's error estimate where each of its terms dominates."""
import dataclasses
import math

import numpy
import pytest

import rods
from simulate import compute
from simulate.solvers import closed_stability as closed
from tests.simulate.test_closed_stability import planar, ring
from tests.simulate.test_closed_studies import _michell

FACTOR = 1e3  # an estimate may exceed the true error by at most this (a bound 1e6 too loose fails)


def turned(moment, turns):
    """Michell's ring (B = 1, K = 1, C = 1.4) traversed `turns` times: L = 2 pi turns."""
    return dataclasses.replace(ring(moment, curvature=1.0, c0=1.0, twisting=lambda x: 1.4 + 0 * x),
                               length=2 * math.pi * turns)


def michell_index(moment, turns):
    """Michell's per-mode count: u ~ exp(i k s / R) with k = j / turns (j >= 1) is unstable, twice (cos, sin),
    where det H_k < 0, i.e. k^2 < 1 + (M3 R / B)^2; k = 1 (j = turns) meets the closure and the zero modes."""
    assert all(abs((j / turns) ** 2 - 1 - moment ** 2) > 1e-3 for j in range(1, 200 * turns))  # off a threshold
    return 2 * sum(1 for j in range(1, 200 * turns) if j != turns and (j / turns) ** 2 < 1 + moment ** 2)


@pytest.mark.parametrize("turns, moment", [(1, 12.0), (1, 31.5), (2, 6.0), (3, 10.0)])
def test_a_large_index_is_michells_per_mode_count(turns, moment):
    """22 to 60 unstable modes: every one counted (not only the six eigenvalues reported), and settled."""
    found = closed.spectral(turned(moment, turns))
    expected = michell_index(moment, turns)
    assert 20 <= expected <= 60
    assert found.index == expected and found.index_settled and found.stable is False
    assert int(numpy.sum(numpy.asarray(found.spectrum) < -found.error)) == expected


@pytest.mark.parametrize("turns, moment", [(1, 6.0), (2, 3.0)])
def test_the_monodromy_count_of_a_large_index_is_michells_and_its_contour_holds_the_whole_spectrum(turns, moment):
    """The argument principle counts 10 eigenvalues with Rayleigh-Ritz, on a contour from below the lower
    bound: the spectrum reaches within 3 % of that bound here, so a contour started inside it (at 0.95 of
    it) would miss the lowest and the methods would disagree."""
    rod = turned(moment, turns)
    found = closed.spectral(rod)
    count, low, distance, gap = compute.monodromy_check(rod, found)
    expected = michell_index(moment, turns)
    assert expected >= 10 and count == found.index == expected and distance <= 1e-3
    assert found.stable is False and "disagree" not in found.note
    bound, lowest = closed.lower_bound(closed.sample(rod, 512)), min(found.spectrum)
    assert bound <= lowest <= 0.97 * bound  # the bound holds, and the spectrum nearly reaches it
    assert low < bound - gap / 2  # the contour starts outside the spectrum, past its bound


def test_michells_ring_far_past_its_threshold_reports_the_index_by_both_methods():
    """The scene at M3 = 6: index 10 (modes k = 2..6, twice), settled, and the monodromy count agrees."""
    summary = rods.compute(_michell(6.0), want=["stability"]).summary
    assert summary["closed_stable"] is False
    assert summary["constrained_index"] == summary["constrained_index_at_least"] == michell_index(6.0, 1) == 10
    assert summary["constrained_index_by_monodromy"] == 10
    assert not any("disagree" in w or "not settled" in w for w in summary["warnings"])


def test_the_modes_stop_doubling_where_the_next_doublings_rounding_floor_would_pass_the_target():
    """dna_ring's profile with C = 15: the rounding floor 2 eps |A|_2 grows like modes^2 (x4 per doubling)
    and meets the target 1e-10 before the lowest eigenvalues settle. The doubling stops at the first mode
    count whose next doubling's floor (4 x its own) would pass the target: 128 here, not 256, which costs
    five times as much and cannot meet the target either."""
    rod = planar(0.5, twisting=15.0)
    found = closed.spectral(rod)
    floors, modes = {}, closed.START_MODES
    while modes <= found.modes:
        values, _ = closed.constrained_spectrum(closed.sample(rod, closed.points_for(modes)), modes)
        floors[modes], wanted = closed.rounding_floor(values), closed.RELATIVE_TARGET * max(1.0, abs(values[0]))
        modes *= 2
    growth = [floors[2 * m] / floors[m] for m in list(floors)[:-1]]
    assert all(3.5 <= g <= 4.5 for g in growth)  # modes^2
    stop = min(m for m in floors if 4 * floors[m] > wanted)
    assert found.modes == stop == 128 and found.error > wanted  # the floor, not the target, stopped it
    assert "moved by" in found.note and found.stable is True


@pytest.mark.parametrize("curvature, c0", [(1.0, 1.0), (2.0, 12.0)])
def test_the_critical_moments_rounding_term_bounds_its_error_on_michells_ring(curvature, c0):
    """Where the modes settle at once (Michell's ring: the mode k = 2 is in every Fourier space) rounding is
    the whole error: the estimate is at least |M3c - sqrt(3) B K| and within FACTOR of it (or of one ulp)."""
    bending = c0 / curvature ** 2
    value, error, _ = closed.critical_torsional_moment(lambda m: ring(m, curvature, c0=c0), bound=100 * bending * curvature)
    exact = math.sqrt(3) * bending * curvature
    true = abs(value - exact)
    assert true <= error <= FACTOR * max(true, math.ulp(exact))


def test_the_critical_moments_mode_change_term_bounds_its_error_where_the_modes_are_capped(monkeypatch):
    """B = 1 + 0.9 cos s: its soft side needs many modes. Capped at 16 (8 then 16), the critical M3's error is
    the change between the two counts, which the estimate must hold (rounding alone is 1e-14) and not
    exceed a thousandfold; the reference is 64 modes (32 then 64), settled to 1e-4 of that error (and better: spectrally)."""
    rod_at = lambda m: ring(m, curvature=1.0, c0=1.0, a0=0.9)
    monkeypatch.setattr(closed, "MAX_MODES", 64)
    reference, reference_error, _ = closed.critical_torsional_moment(rod_at, 100.0, modes=32)
    monkeypatch.setattr(closed, "MAX_MODES", 16)
    value, error, modes = closed.critical_torsional_moment(rod_at, 100.0, modes=8)
    true = abs(value - reference)
    assert modes == 16 and reference_error <= 1e-4 * true
    assert true <= error <= FACTOR * true
