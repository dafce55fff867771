"""The bench's parts: references, methods, the headline rule and the outputs (no timing is asserted)."""
import csv
import json
import math
import statistics

import mpmath
import numpy
import pytest

from bench.methods import METHODS
from bench.problems import shipped
from bench.reference import end_point, graded_edges, reference
from bench.work_precision import Record, cases, cheapest, headline, unvouched


@pytest.fixture(scope="module")
def fig2c():
    return shipped("fig2c"), reference(shipped("fig2c"))


def test_the_quadrature_reference_reproduces_the_closed_form_for_b_linear():
    problem = shipped("fig2b")
    exact = reference(problem)
    assert exact.method.startswith("closed form") and exact.check < 1e-45


def test_the_quadrature_reference_estimates_its_own_error(fig2c):
    problem, exact = fig2c
    assert exact.error < 1e-50
    with mpmath.workdps(40):
        coarse, _ = end_point(problem, graded_edges(problem), 8)
    assert 1e-50 < max(abs(a - b) for a, b in zip(coarse, exact.point)) < 1e-3  # fewer points: visibly worse


@pytest.mark.parametrize("method, setting, bound", [
    ("spectral", 2, 1e-12), ("spectral-adaptive", 1e-10, 1e-10), ("magnus", 4000, 1e-10), ("DOP853", 1e-9, 1e-8),
    ("DOP853-scalar-rhs", 1e-9, 1e-8),
    ("RK45", 1e-6, 1e-4), ("DOP853-frenet-serret", 1e-8, 1e-5)])
def test_each_float64_method_reaches_the_error_its_setting_promises(fig2c, method, setting, bound):
    problem, exact = fig2c
    point, evaluations = METHODS[method](problem, setting)
    assert evaluations > 0
    assert numpy.max(numpy.abs(point - numpy.array([float(v) for v in exact.point]))) < bound


def test_the_mpmath_method_gains_digits_with_precision():
    problem = shipped("fig1")
    exact = reference(problem)
    errors = []
    for digits in (15, 30):
        point, _ = METHODS["mpmath"](problem, digits)
        with mpmath.workdps(70):
            errors.append(max(abs(mpmath.mpf(a) - b) for a, b in zip(point, exact.point)))
    assert errors[0] < 1e-13 and errors[1] < 1e-27


def _record(scene, method, error, seconds):
    return Record(scene, method, 1.0, error, seconds, 10, 5)


def test_the_headline_divides_the_cheapest_runs_that_reach_each_error_and_keeps_the_worse_scene():
    dop = "DOP853-scalar-rhs"
    records = [_record("fig2b", "spectral", 1e-13, 0.002), _record("fig2b", "spectral", 1e-9, 0.001),
               _record("fig2b", dop, 1e-11, 0.4), _record("fig2b", dop, 1e-9, 0.1), _record("fig2b", "DOP853", 1e-11, 0.8),
               _record("fig2c", "spectral", 1e-14, 0.001), _record("fig2c", dop, 5e-11, 0.3), _record("fig2c", "DOP853", 5e-11, 0.9)]
    worse, rows = headline(records)
    assert [row["ratio"] for row in rows] == pytest.approx([200.0, 300.0])
    assert worse["scene"] == "fig2b" and worse["ratio"] == pytest.approx(200.0)
    assert headline(records, baseline="DOP853")[0]["ratio"] == pytest.approx(400.0)
    assert cheapest(records, "fig2b", dop, 1e-12) is None


def test_a_headline_that_cannot_be_measured_says_so():
    worse, _ = headline([_record("fig2b", "spectral", 1e-13, 0.002), _record("fig2c", "spectral", 1e-13, 0.002)])
    assert worse["ratio"] is None


def test_an_adaptive_run_above_its_tolerance_is_flagged():
    records = [Record("x", "spectral-adaptive", 1e-10, 3e-10, 0.1, 10, 5), Record("x", "spectral-adaptive", 1e-6, 1e-12, 0.1, 10, 5)]
    assert [r.setting for r in unvouched(records)] == [1e-10]


def test_quick_and_full_sweeps_can_measure_the_headline():
    for quick in (True, False):
        chosen = {case.name: case for case in cases(quick)}
        for scene in ("fig2b", "fig2c"):
            sweeps = chosen[scene].sweeps
            assert min(sweeps["DOP853-scalar-rhs"]) <= 1e-10 and min(sweeps["DOP853"]) <= 1e-10 and "spectral" in sweeps


def test_the_outputs_are_written_whole(tmp_path, monkeypatch):
    from bench import run as bench_run

    tiny = [c for c in cases(True) if c.name == "fig1"]
    for case in tiny:
        case.sweeps = {"spectral": [4, 8], "DOP853-scalar-rhs": [1e-8]}
    monkeypatch.setattr(bench_run, "cases", lambda quick: tiny)
    monkeypatch.setattr(bench_run, "BUDGET", {True: math.inf, False: math.inf})  # a loaded machine skips nothing
    monkeypatch.setattr(bench_run.costs, "phase_seconds", lambda: {"derive": 1.0, "check": 2.0, "emit": 0.5})
    monkeypatch.setattr(bench_run.costs, "throughput", lambda **_: [])
    rounds = {"new": [0.01, 0.012, 0.011], "repeated": [1e-4] * 3, "dop853": [0.3, 0.24, 0.33], "script": [0.004] * 3}
    path_row = {"scene": "fig2c", "length": 130.0, "samples": 1301, "tolerance": 1e-10, "new_seconds": 0.011,
                "repeated_seconds": 1e-4, "ours_error": 3e-13, "ours_estimate": 6e-13, "ours_method": "spectral",
                "fixed_panels": None, "fixed_seconds": None, "fixed_error": None, "fixed_end_point_seconds": None,
                "script_points": 3, "script_seconds": 0.004, "script_error": 1e-14, "dop853_seconds": 0.3,
                "dop853_error": 7e-11, "dop853_rtol": 3e-11, "dop853_met": True, "ratio": 25.0, "repeated_ratio": 3000.0,
                "over_script": 2.75, "over_fixed": None, "repeated_over_fixed": None, "rounds": rounds, "goal": 20.0,
                "goal_met": True, "script_goal": 2.0, "script_goal_met": False, "quad_seconds": None, "quad_error": None,
                "quad_epsabs": None}
    monkeypatch.setattr(bench_run, "user_path", lambda quick, log: ([path_row], []))
    fake = [{"method": "rods.compute", "setting": 1e-10, "seconds": 0.01, "critical_length": 30.0, "estimate": 1e-13, "error": 1e-14},
            {"method": "DOP853 shooting (finite differences)", "setting": 1e-8, "seconds": 0.5, "critical_length": 30.1,
             "estimate": None, "error": 0.1}]
    monkeypatch.setattr(bench_run.stability_bench, "rows", lambda quick: (30.0, fake))
    monkeypatch.setattr(bench_run.stability_bench, "new_scene_row", lambda reference, quick: {
        "new_seconds": 0.02, "repeated_seconds": 0.02, "jacobi_seconds": 0.1, "jacobi_rtol": 1e-10,
        "jacobi_critical_length": 30.0, "jacobi_error": 2e-9, "jacobi_met": True, "ours_critical_length": 30.0,
        "ours_error": 1e-14, "ours_estimate": 1e-13, "ratio": 5.0, "repeated_ratio": 5.0, "goal": 10.0, "goal_met": False,
        "rounds": {}})
    monkeypatch.setattr(bench_run.design_bench, "measure", lambda quick: {
        "design_seconds": 0.05, "forward_seconds": 0.1, "with_figure_seconds": 0.8, "ratio": 0.5,
        "figure_over_design": 16.0, "goal": 20.0, "goal_met": True, "rounds": {}})
    monkeypatch.setattr(bench_run, "startup", lambda repeats: {"rods_scene_seconds": 0.7, "scipy_script_seconds": 0.6,
                                                              "ratio": 0.7 / 0.6, "samples_agree_to": 1e-11})
    monkeypatch.setattr(bench_run.sweep_bench, "measure", lambda quick: {
        "study": "critical_length_sweep", "points": 4, "direct_seconds": 1.0, "in_process_seconds": 1.04,
        "two_workers_seconds": 0.6, "direct_ms_per_point": 250.0, "sweep_ms_per_point": 260.0, "sweep_over_direct": 1.04,
        "goal": 1.2, "goal_met": True, "speedup_two_workers": 1.67, "figure_seconds": 0.4, "failed_points": 0})
    monkeypatch.setattr(bench_run.closed_ring_bench, "measure", lambda quick: {
        "michell": {"seconds": 0.03, "rounds": [0.03], "closed_stable": True, "constrained_index": 0, "goal": 0.05,
                    "goal_met": True},
        "dna-168bp": {"seconds": 0.06, "rounds": [0.06], "closed_stable": True, "constrained_index": 0, "goal": None,
                      "goal_met": None},
        "dna_ring": {"seconds": 2.0, "rounds": [2.0], "closed_stable": True, "constrained_index": 0, "goal": 0.05,
                     "goal_met": False}})
    status = bench_run.bench(tmp_path, quick=True, log=lambda *_: None)
    assert status == 0
    rows = list(csv.reader((tmp_path / "work_precision.csv").open()))
    assert rows[0] == ["scene", "method", "setting", "error", "seconds", "evaluations", "runs"] and len(rows) == 4
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary["headline"]) >= {"scene", "ours_seconds", "dop853_seconds", "ratio"}
    assert summary["headline"]["ratio"] is None and summary["warnings"]  # fig2b and fig2c were not run
    assert summary["stability"]["goal"]["goal_met"] is True and summary["stability"]["goal"]["ratio"] == 50.0
    goals = [(g["measured"], g["met"]) for g in summary["goals"]]
    assert goals == [(25.0, True), (2.75, False), (5.0, False), (0.5, True), (1.04, True), (0.03, True), (2.0, False)]
    assert not summary["goals_met"]  # the closed rings' goal is per scene: dna-168bp has none
    assert summary["machine"]["load_average_start"] and "blas_threads" in summary["machine"]
    results = (tmp_path / "RESULTS.md").read_text()
    assert "critical length of fig2b" in results and "## rods sweep" in results and "## Goals" in results
    assert "| 130 | 1301 | 1e-10 | 0.011 | 25 | 20x met |" in results  # the new scene is the row's head
    assert summary["stability_map"] is None and "full run only" in results
    assert (tmp_path / "work_precision.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert bench_run.bench(tmp_path / "strict", quick=True, strict=True, log=lambda *_: None) == 1


def test_the_user_path_times_a_new_scene_against_dop853_and_the_script_with_the_same_samples():
    from bench.user_path import dop853_sampled, fixed_sampled, row

    found = row("fig2c", 130.0)
    assert found["samples"] == 1301 and found["ours_error"] <= found["tolerance"] <= 1e-10
    assert found["dop853_met"] and found["dop853_error"] <= found["tolerance"]
    assert found["script_error"] <= found["tolerance"] and found["script_points"] >= 1
    rounds = found["rounds"]  # timed in turns: each ratio is the median over rounds of back-to-back loops
    assert len(rounds["new"]) == len(rounds["repeated"]) == len(rounds["dop853"]) == len(rounds["script"]) >= 3
    assert found["ratio"] == statistics.median(d / o for d, o in zip(rounds["dop853"], rounds["new"]))
    assert found["repeated_ratio"] == statistics.median(d / o for d, o in zip(rounds["dop853"], rounds["repeated"]))
    assert found["over_script"] == statistics.median(o / g for o, g in zip(rounds["new"], rounds["script"]))
    assert found["new_seconds"] == statistics.median(rounds["new"])
    assert found["ours_error"] <= found["ours_estimate"]  # tightness is tested in tests/hard/test_estimates.py
    assert found["fixed_error"] <= found["ours_estimate"] and found["fixed_panels"] >= 1
    assert found["goal"] == 20.0 and found["goal_met"] == (found["ratio"] >= 20.0)
    assert found["quad_error"] <= found["tolerance"] and found["quad_seconds"] > 0
    solution = dop853_sampled(shipped("fig2c"), numpy.linspace(0, 130, 7), 1e-8)()
    assert solution.shape == (4, 7)
    fixed = fixed_sampled(shipped("fig2c"), 8, numpy.linspace(0, 130, 7))()
    assert fixed.shape == (3, 7) and numpy.abs(fixed[:, -1] - solution[1:4, -1]).max() < 1e-6


def test_a_dop853_that_cannot_meet_the_tolerance_is_reported_as_missing_it():
    from bench.user_path import dop853_to

    rod = shipped("fig2c")
    found = dop853_to(rod, numpy.linspace(0, 130, 5), 1e-30, lambda point: 1e-12, start=1e-12)
    assert found["met"] is False and found["rtol"] <= 1e-12 and found["error"] == 1e-12


def test_the_stability_row_puts_the_user_path_beside_a_brute_force_that_converges_to_it():
    from bench import stability as stability_bench

    reference, rows = stability_bench.rows(quick=True)
    ours, *theirs = rows
    assert ours["method"] == "rods.compute" and ours["error"] <= ours["estimate"] <= 1e-10 * reference
    errors = [r["error"] for r in theirs]
    assert errors == sorted(errors, reverse=True) and errors[-1] < 1e-3 * reference  # tighter rtol, closer to ours
    goal = stability_bench.goal(rows)
    assert goal["ratio"] == theirs[-1]["seconds"] / ours["seconds"]


def test_the_sweep_costs_compare_the_same_points_run_three_ways(monkeypatch):
    from bench import sweep as sweep_bench

    small = sweep_bench.critical_length_study(True)
    small.axes[1] = type(small.axes[1])(small.axes[1].name, small.axes[1].values[:2])
    monkeypatch.setattr(sweep_bench, "critical_length_study", lambda quick: small)
    found = sweep_bench.measure(quick=True)
    assert found["points"] == 4 and found["failed_points"] == 0 and found["figure_seconds"] > 0
    assert found["direct_ms_per_point"] == 1e3 * found["direct_seconds"] / 4
    assert found["goal_met"] == (found["sweep_over_direct"] <= 1.2)


def test_start_up_runs_both_processes_and_they_write_the_same_samples():
    from bench.user_path import startup

    found = startup(repeats=1)
    assert found["ratio"] == found["rods_scene_seconds"] / found["scipy_script_seconds"]
    assert found["samples_agree_to"] < 1e-8  # the two processes wrote the same centerline
