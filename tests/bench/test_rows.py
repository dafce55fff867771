"""The bench's rows computed from known inputs: ratios, estimate factors, goals, the fewest-points
searches, the closed-form script and the hand-written Jacobi system (no timing is asserted)."""
import math
import re
import statistics

import numpy
import pytest

import rods
from bench import design as design_bench
from bench import sweep as sweep_bench
from bench.problems import problem
from bench.run import goal_rows
from bench.user_path import (RATIOS, best_fixed, check_points, closed_form_theta, estimate_factors, fewest,
                             fewest_script_points, fixed_sampled, gauss_legendre_script, ratios, round_ratio,
                             samples_for, scene_text, variant)


@pytest.mark.parametrize("threshold", [1, 2, 3, 5, 8, 9, 37, 63, 64, 65, 100])
def test_fewest_finds_the_first_n_that_meets_not_one_more_or_less(threshold):
    asked = []

    def meets(n):
        asked.append(n)
        return n >= threshold
    assert fewest(meets, 128) == threshold
    assert len(asked) <= 2 * math.ceil(math.log2(threshold + 1)) + 2  # doubling, then bisection


def test_fewest_says_none_when_even_the_most_fails_and_tries_the_most_itself():
    assert fewest(lambda n: n >= 100, 99) is None
    assert fewest(lambda n: n >= 100, 100) == 100  # 100 is not a power of two: the cap is tried
    assert fewest(lambda n: False, 16) is None


def test_a_ratio_is_the_median_of_slower_over_faster_round_by_round():
    rounds = {"dop853": [2.0, 4.0, 6.0], "new": [1.0, 1.0, 2.0], "script": [4.0, 1.0, 1.0]}
    assert round_ratio(rounds, "dop853", "new") == 3.0  # medians of 2, 4, 3
    assert round_ratio(rounds, "new", "dop853") == pytest.approx(1 / 3)
    # not the ratio of the medians (4 / 1): each round's pair ran back to back
    found = ratios(rounds, [("ratio", "dop853", "new"), ("over_script", "new", "script"), ("missing", "new", "fixed")])
    assert found == {"ratio": 3.0, "over_script": statistics.median([0.25, 1.0, 2.0]), "missing": None}


def test_each_reported_ratio_is_named_for_what_it_divides():
    rounds = {"new": [1.0], "repeated": [0.01], "dop853": [30.0], "script": [0.5], "fixed": [0.25]}
    assert ratios(rounds, RATIOS) == {"ratio": 30.0, "repeated_ratio": 3000.0, "over_script": 2.0, "over_fixed": 4.0,
                                      "repeated_over_fixed": pytest.approx(0.04)}


def test_the_stability_and_design_rows_divide_the_baseline_by_the_new_scene(monkeypatch):
    from bench import stability as stability_bench

    known = {"new": [0.02, 0.03, 0.01], "repeated": [0.02, 0.02, 0.02], "jacobi": [0.1, 0.6, 0.2]}
    monkeypatch.setattr(stability_bench, "side_by_side", lambda calls, repeats: (
        {k: statistics.median(v) for k, v in known.items()}, known))
    monkeypatch.setattr(stability_bench, "jacobi_to", lambda scene, reference: {
        "rtol": 1e-10, "solve": None, "once": 0.2, "critical_length": 30.0, "error": 1e-9, "met": True})
    summary = rods.compute(rods.load(stability_bench.SCENES / "fig2b.toml"), want=["stability"]).summary
    found = stability_bench.new_scene_row(summary["critical_length"], quick=True)
    assert found["ratio"] == 20.0 and found["repeated_ratio"] == 10.0 and found["goal_met"]  # medians of 5, 20, 20 and 5, 30, 10
    known["jacobi"] = [0.1, 0.2, 0.05]
    assert stability_bench.new_scene_row(summary["critical_length"], quick=True)["goal_met"] is False  # 5, 6.7, 5: 5x
    rounds = {"design": [0.3, 0.1, 0.2], "forward": [0.1, 0.1, 0.1], "with_figure": [1.0, 1.0, 1.0]}
    monkeypatch.setattr(design_bench, "new_scene", lambda text, key: lambda: None)
    monkeypatch.setattr(design_bench, "side_by_side", lambda calls, repeats: (
        {k: statistics.median(v) for k, v in rounds.items()}, rounds))
    found = design_bench.measure(quick=True)
    assert found["ratio"] == pytest.approx(2.0) and found["figure_over_design"] == pytest.approx(5.0) and found["goal_met"]


def test_estimate_factors_divide_the_estimate_by_the_true_error():
    rows = [{"ours_estimate": 6e-13, "ours_error": 3e-13}, {"ours_estimate": 1e-12, "ours_error": 4e-12},
            {"ours_estimate": 1e-12, "ours_error": 0.0}]
    assert estimate_factors(rows) == [pytest.approx(2.0), pytest.approx(0.25), math.inf]  # 0.25: not a bound


def _row(length, ratio, over_script, goal=20.0):
    return {"length": length, "samples": 1301, "ratio": ratio, "goal": goal, "over_script": over_script, "script_goal": 2.0}


def test_goals_are_met_only_on_the_right_side_of_their_target():
    jacobi = {"ratio": 12.0, "goal": 10.0, "ours_error": 1e-14, "ours_critical_length": 30.0}
    design = {"ratio": 25.0, "goal": 20.0}
    sweep = {"study": "s", "sweep_over_direct": 1.1, "goal": 1.2}
    found = goal_rows([_row(130.0, 25.0, 1.5), _row(1e4, 150.0, 2.5, goal=200.0)], jacobi, design, sweep)
    assert [g["met"] for g in found] == [True, False, True, False, True, False, True]
    assert [g["measured"] for g in found] == [25.0, 150.0, 1.5, 2.5, 12.0, 25.0, 1.1]
    assert [g["kind"] for g in found] == ["at least"] * 2 + ["at most"] * 2 + ["at least", "at most", "at most"]
    # a critical length off by more than 1e-10 relative does not meet its goal however fast it is
    wrong = goal_rows([], dict(jacobi, ours_error=1e-8), None, None)
    assert [g["met"] for g in wrong] == [False]
    assert goal_rows([dict(_row(1e3, 5.0, None), goal=None, script_goal=None)], None, None, None) == []


def test_the_variants_are_new_scenes_an_irrelevant_digit_apart():
    text = scene_text("fig2c", 130.0, None, samples_for(130.0))
    moments = [float(re.search(r"(?m)^torsional_moment = (.*)$", variant(text, k)).group(1)) for k in range(4)]
    assert moments[0] == 0.05 and len(set(moments)) == 4
    assert max(abs(m - 0.05) for m in moments) <= 1e-13
    assert variant(text, 3).replace(repr(moments[3]), "0.05") == text
    assert samples_for(130.0) == 1301 and samples_for(1e4) == 100001 and samples_for(1e5) == 1000001
    assert check_points(1301)[-1] == 1300 and check_points(1301)[1] == 13 and check_points(1000001).size <= 1002


def test_the_closed_form_theta_is_the_integral_of_the_turning_rate():
    from scipy.integrate import quad

    theta = closed_form_theta(0.3)
    for s in (1.0, 77.7, 130.0, 2345.6):
        rate = lambda t: 0.3 / (1 + 0.1 * math.sin(0.04 * t + 2))
        exact = quad(rate, 0.0, s, limit=2000, epsabs=1e-12, epsrel=1e-13)[0]
        assert abs(theta(s) - exact) <= 1e-12 * max(1.0, exact)


@pytest.fixture(scope="module")
def long_rod():
    """fig2c at L = 1000 (a sample every 0.1), with rods.compute's centerline as the error's yardstick."""
    scene = rods.loads(scene_text("fig2c", 1000.0, None, samples_for(1000.0)), "fig2c.toml")
    result = rods.compute(scene)
    check = check_points(result.s.size)
    error_of = lambda rows: float(numpy.abs(numpy.asarray(rows)[:, check].T - result["centerline"][check]).max())
    return problem(scene), result.s, error_of


def test_the_script_matches_rods_compute_and_stops_at_the_fewest_points_that_meet(long_rod):
    rod, samples, error_of = long_rod
    errors = {q: error_of(gauss_legendre_script(rod, samples, q)()) for q in range(1, 7)}
    assert errors[6] <= 1e-11  # the same curve as rods.compute, to rounding
    assert errors[1] > 1e-6 > errors[2]  # the points' error falls fast
    for tolerance in (1e-3, 1e-8, 1e-11):
        points, _, error = fewest_script_points(rod, samples, tolerance, error_of)
        assert error <= tolerance and error == errors[points]
        assert points == 1 or errors[points - 1] > tolerance


def test_the_best_fixed_mesh_is_the_fewest_panels_within_the_target(long_rod):
    rod, samples, error_of = long_rod
    for target in (1e-2, 1e-8):
        panels, solve, error = best_fixed(rod, samples, target, error_of)
        assert error <= target and error == error_of(solve())
        assert panels > 1 and error_of(fixed_sampled(rod, panels - 1, samples)()) > target


def test_the_hand_written_jacobi_system_finds_the_critical_length_of_fig2b():
    from bench import stability as stability_bench

    scene = rods.load(stability_bench.SCENES / "fig2b.toml")
    ours = rods.compute(scene, want=["stability"]).summary["critical_length"]
    found = stability_bench.hand_jacobi(scene, 1e-9)()
    assert abs(found - ours) <= 1e-7 * ours  # the linearisation by hand agrees with the derived one


def test_the_forward_centerline_is_the_same_curve_as_the_design():
    design, shipped, forward = design_bench.texts()
    assert '"figure"' in shipped and '"figure"' not in design
    designed = rods.compute(rods.loads(design, "inverse-nucleosome.toml"))
    computed = rods.compute(rods.loads(forward, "forward.toml"))
    assert numpy.abs(designed["centerline"] - computed["centerline"]).max() <= 1e-10


def test_the_sweep_bench_times_the_points_without_the_figure():
    quick = sweep_bench.critical_length_study(True)
    assert "figure" not in quick.want and [len(a.values) for a in quick.axes] == [2, 13]
    full = sweep_bench.critical_length_study(False)
    assert [len(a.values) for a in full.axes] == [11, 13]
    grid = sweep_bench.map_study()
    assert [len(a.values) for a in grid.axes] == [100, 100] and grid.want == ("stability",)
    assert max(grid.axes[1].values) < 1  # the soft spot never reaches B = 0


def test_closed_ring_goals_are_at_most_their_seconds_and_only_where_set():
    closed = {"michell": {"seconds": 0.04, "goal": 0.05}, "dna-168bp": {"seconds": 0.2, "goal": None},
              "dna_ring": {"seconds": 0.5, "goal": 0.05}}
    found = goal_rows([], None, None, None, closed)
    assert [(g["measured"], g["met"], g["kind"]) for g in found] == [(0.04, True, "at most"), (0.5, False, "at most")]
    assert "michell" in found[0]["goal"] and "dna_ring" in found[1]["goal"]


def test_a_quantity_with_units_is_varied_by_its_number():
    text = 'twisting = "86 kT nm"\n'
    changed = [variant(text, k, key="twisting") for k in range(1, 4)]
    numbers = [float(re.search(r'"([^ ]+) kT nm"', t).group(1)) for t in changed]
    assert len(set(numbers)) == 3 and all(abs(n / 86 - 1) < 1e-13 and n != 86 for n in numbers)
