"""`want = ["stability"]` on closed scenes: Michell's ring, an inhomogeneous ring, dna_ring, and bad input."""
import math
import re
import time
from pathlib import Path

import numpy
import pytest

import rods
from simulate.scene.errors import SceneError

SCENES = Path(__file__).resolve().parents[2] / "scenes"


def _scene(name, **replace):
    text = (SCENES / f"{name}.toml").read_text()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return rods.loads(text, name)


def test_michell_scene_is_stable_below_sqrt_3_and_unstable_above():
    stable = rods.compute(rods.load(SCENES / "michell.toml")).summary
    assert stable["closed_stable"] is True and stable["constrained_index"] == 0
    assert abs(stable["critical_torsional_moment"] - math.sqrt(3)) <= 1e-10  # B = 1, R = 1
    assert stable["critical_torsional_moment_error"] <= 1e-10
    unstable = rods.compute(_scene("michell", **{"torsional_moment = 1.5": "torsional_moment = 2.0"})).summary
    assert unstable["closed_stable"] is False and unstable["constrained_index"] == 2
    assert unstable["constrained_index_by_monodromy"] == 2 and unstable["lowest_eigenvalues"][0] < 0
    assert unstable["critical_torsional_moment"] == pytest.approx(stable["critical_torsional_moment"], rel=1e-12)


def test_a_mirror_image_and_a_change_of_units_leave_the_verdict():
    """M3 -> -M3 is the mirror ring; lengths x 10 with stiffnesses fixed scale M3 / 10 and eigenvalues stay."""
    base = rods.compute(rods.load(SCENES / "michell.toml")).summary
    mirror = rods.compute(_scene("michell", **{"torsional_moment = 1.5": "torsional_moment = -1.5"})).summary
    assert mirror["lowest_eigenvalues"] == pytest.approx(base["lowest_eigenvalues"], rel=1e-9)
    scaled = rods.compute(_scene("michell", **{"length = 6.283185307179586": "length = 62.83185307179586",
                                               "torsional_moment = 1.5": "torsional_moment = 0.15",
                                               "curvature = 1.0": "curvature = 0.1", "c0 = 1.0": "c0 = 0.01"})).summary
    assert scaled["closed_stable"] is True and scaled["lowest_eigenvalues"] == pytest.approx(base["lowest_eigenvalues"], rel=1e-9)
    assert scaled["critical_torsional_moment"] == pytest.approx(base["critical_torsional_moment"] / 10, rel=1e-10)


def test_the_inhomogeneous_ring_loses_stability_below_michell():
    summary = rods.compute(rods.load(SCENES / "twisted_ring.toml"), want=["stability"]).summary
    assert summary["closed_stable"] is True and summary["constrained_index"] == 0
    critical = summary["critical_torsional_moment"]
    assert 0.1 < critical < math.sqrt(3) * 0.25  # <B> = 1, K = 0.25
    above = rods.compute(_scene("twisted_ring", **{"torsional_moment = 0.1": f"torsional_moment = {critical * 1.01!r}"}),
                         want=["stability"])
    below = rods.compute(_scene("twisted_ring", **{"torsional_moment = 0.1": f"torsional_moment = {critical * 0.99!r}"}),
                         want=["stability"])
    assert above.summary["closed_stable"] is False and below.summary["closed_stable"] is True


def test_dna_ring_is_stable_against_closed_perturbations():
    summary = rods.compute(rods.load(SCENES / "dna_ring.toml"), want=["stability"]).summary
    assert summary["closed_stable"] is True and summary["constrained_index"] == summary["constrained_index_by_monodromy"] == 0
    assert summary["zero_mode_residual"] <= 1e-9 and "critical_torsional_moment" not in summary


def test_a_closed_scene_that_is_not_a_closed_equilibrium_is_refused_with_its_residual():
    one_spot = {"depth*(exp(-((s - first)/width)**2) + exp(-((s - first - third)/width)**2) + exp(-((s - first - 2*third)/width)**2))":
                "depth*exp(-((s - first)/width)**2)"}
    with pytest.raises(SceneError, match=r"closed equilibrium: the closure gap \|int t ds\| / L is 0\.0339"):
        rods.compute(_scene("dna_ring", **one_spot), want=["stability"])


def test_an_open_rod_keeps_the_clamped_test():
    summary = rods.compute(rods.load(SCENES / "fig2b.toml"), want=["stability"]).summary
    assert "closed_stable" not in summary and "clamped_stable" in summary


@pytest.mark.parametrize("twisting", ["1e-3", "1e-6"])
def test_a_soft_twisting_stiffness_ends_the_monodromy_count_at_its_budget_with_a_warning(twisting):
    """C = 1e-3, 1e-6 make the Jacobi system stiff: the second method stops at its budget (named, with numbers
    that add up: steps x points, above the budget), the Rayleigh-Ritz verdict stands (Michell's threshold does
    not depend on C), no MemoryError. The message read "47502 steps on more than 0 contour points"."""
    text = (SCENES / "michell.toml").read_text().replace('twisting = "1.4"', f'twisting = "{twisting}"')
    summary = rods.compute(rods.loads(text, "soft.toml"), want=["stability"]).summary
    assert summary["closed_stable"] is True and summary["constrained_index"] == 0
    assert summary["constrained_index_by_monodromy"] is None
    found = [re.search(r"needs (\d+) RK4 steps on each of at least (\d+) contour points, (\d+) steps x points, "
                       r"over its budget of (\d+)", warning) for warning in summary["warnings"]]
    steps, points, product, budget = [int(n) for n in next(m for m in found if m).groups()]
    assert steps * points == product > budget == 4194304 and points >= 128 and steps > budget // points


def test_a_closed_rods_stability_is_reachable_from_the_result():
    result = rods.compute(rods.load(SCENES / "michell.toml"))
    found = result["stability"]
    assert found is result.stability and "stability" in result
    assert found.stable is result.summary["closed_stable"] and found.index == result.summary["constrained_index"]


def test_a_closed_design_gets_the_closed_test_and_agrees_with_its_planar_twin():
    """inverse-ring-defects designs B = c / k_target on a closed curve: the closed planar k_F = c / B rod
    with that B is the same rod, so the two spectra agree up to the design's fitted force (|F| ~ 1e-6 against
    B K^2 ~ 1e-2: its terms in H move the eigenvalues by ~1e-4 relative)."""
    text = (SCENES / "inverse-ring-defects.toml").read_text().replace("[rod]\n", '[rod]\ntwisting = "1.5"\n', 1)
    design = rods.compute(rods.loads(text, "design.toml"), want=["stability"]).summary
    assert design["closed_stable"] is True and design["constrained_index"] == design["constrained_index_by_monodromy"] == 0
    c = design["constants"]["moment_at_0"]
    target = "K*(1 + 0.5*(exp(4*(cos(3*0.1*s) - 1)) - mean_bump))"
    twin = (f'[rod]\nlength = 62.83185307179586\nbending = "{c!r}/({target})"\ntwisting = "1.5"\ntorsional_moment = 0\n'
            '[parameters]\nK = 0.1\nmean_bump = 0.2070019212239867\n[solution]\nfamily = "planar"\nclosed = true\n'
            '[output]\nwant = ["stability"]\n')
    planar = rods.compute(rods.loads(twin, "twin.toml")).summary
    assert planar["closed_stable"] is True
    force = design["constants"]["force_magnitude"] / (c * 0.1)  # relative to B K^2
    assert numpy.allclose(design["lowest_eigenvalues"], planar["lowest_eigenvalues"], rtol=max(1e-12, 10 * force), atol=0)


def _michell(**values):
    """michell.toml with its numbers replaced, stability only."""
    text = (SCENES / "michell.toml").read_text().replace('want = ["stability", "figure"]', 'want = ["stability"]')
    for old, new in values.items():
        assert old in text, old
        text = text.replace(old, new)
    return rods.compute(rods.loads(text, "michell.toml")).summary


@pytest.mark.parametrize("sign", [1, -1])
def test_clearly_negative_eigenvalues_decide_even_with_a_mode_at_its_threshold(sign):
    """M3 = sqrt(8) is mode 3's threshold (two eigenvalues at 0) and past mode 2's (two at -1.98): unstable."""
    summary = _michell(**{"torsional_moment = 1.5": f"torsional_moment = {sign * math.sqrt(8)!r}"})
    assert summary["closed_stable"] is False and summary["constrained_index_at_least"] == 2
    assert summary["constrained_index"] is None  # two eigenvalues within their error of 0: 2 or more
    assert not any("may be up to" in warning for warning in summary["warnings"]), summary["warnings"]


def test_eigenvalues_within_the_error_of_0_leave_the_index_open_with_no_false_upper_bound():
    """c0 = 1e300, M3 = 2e300 (C / B = 1.4e-300): a near-zero twist mode at every Fourier mode, kept or not.
    The summary said index 2 while the warning said "may be up to 66" (the modes kept, not a bound)."""
    summary = _michell(**{"c0 = 1.0": "c0 = 1e300", "torsional_moment = 1.5": "torsional_moment = 2e300"})
    assert summary["closed_stable"] is False and summary["constrained_index"] is None
    assert summary["constrained_index_at_least"] >= 2
    assert not any("may be up to" in warning for warning in summary["warnings"]), summary["warnings"]
    assert any("no upper bound" in warning for warning in summary["warnings"]), summary["warnings"]


@pytest.mark.parametrize("energy", [1e-100, 1e48, 1e100])
def test_the_critical_moment_scales_with_the_energy_unit(energy):
    """B, C and M3 times a factor: the critical M3 times the same factor (the pencil is sampled at <B> K,
    not at M3 = 1, which is lost in the rounding of A0 when B is 1e48)."""
    summary = _michell(**{'twisting = "1.4"': f'twisting = "{1.4 * energy!r}"', "c0 = 1.0": f"c0 = {energy!r}",
                          "torsional_moment = 1.5": f"torsional_moment = {1.5 * energy!r}"})
    assert summary["closed_stable"] is True
    assert abs(summary["critical_torsional_moment"] / energy - math.sqrt(3)) <= 1e-10
    assert summary["critical_torsional_moment_error"] / energy <= 1e-10


def test_the_critical_moments_error_bounds_the_spread_over_rotations_of_one_ring():
    """B = 1 + 0.45 cos s, 1 - 0.45 cos s, 1 + 0.45 sin s are one ring turned: their critical M3 agree within
    the errors (which include the rounding of the pencil, not only the change from the last mode doubling)."""
    found = []
    for a0, b0 in ((0.45, 0.0), (-0.45, 0.0), (0.0, 0.45), (0.45 / math.sqrt(2), 0.45 / math.sqrt(2))):
        text = (SCENES / "ring_inhomogeneity_sweep.toml").read_text()
        text = text.split("[sweep]")[0].replace("\na0 = 0.0", f"\na0 = {a0!r}\nb0 = {b0!r}")
        summary = rods.compute(rods.loads(text, "turned.toml")).summary
        found.append((summary["critical_torsional_moment"], summary["critical_torsional_moment_error"]))
    for value, error in found:
        assert all(abs(value - other) <= error + other_error for other, other_error in found)
        assert error <= 1e-12 * value  # and tight: rounding-level


def test_a_ring_already_unstable_without_torsion_has_no_critical_moment():
    """Two turns (K = 2 on the same length): unstable at M3 = 0, so no threshold; null with a warning, not 0."""
    summary = _michell(**{"curvature = 1.0": "curvature = 2.0", "c0 = 1.0": "c0 = 4.0"})
    assert summary["closed_stable"] is False and summary["critical_torsional_moment"] is None
    assert any("unstable (or neutral) already at M3 = 0" in warning for warning in summary["warnings"])


def test_a_ring_nearly_of_whole_turns_is_told_it_gets_the_open_test():
    summary = _michell(**{"length = 6.283185307179586": "length = 6.2832"})
    assert "clamped_stable" in summary and "closed_stable" not in summary
    assert any("not whole turns to 1e-9" in warning for warning in summary["warnings"])


def test_the_excess_twist_numbers_are_plain_floats():
    summary = rods.compute(rods.load(SCENES / "michell.toml"), want=["stability"]).summary
    for key in ("excess_twist_turns", "critical_excess_twist_turns", "critical_excess_twist_turns_error"):
        assert type(summary[key]) is float, (key, type(summary[key]))


def test_a_summary_number_asked_of_the_result_points_to_the_summary():
    result = rods.compute(rods.load(SCENES / "michell.toml"), want=["stability"])
    with pytest.raises(KeyError, match=r"a number of the summary, not a table: result.summary\['critical_torsional_moment'\]"):
        result["critical_torsional_moment"]


def test_a_ring_at_float64s_edges_is_answered_where_it_can_be():
    """c0 = 1e300 with C = 1.4e300 and M3 = 1.5e300 is Michell's ring in other units: stable, critical M3 =
    sqrt(3) 1e300 (the second variation overflowed: NaN in the solver). With C left at 1.4 (C / B = 1.4e-300)
    the twist modes' eigenvalues (about 2 C / B) lie within rounding of 0: undecided, and said so, never NaN."""
    started = time.perf_counter()
    big = {"c0 = 1.0": "c0 = 1e300", 'twisting = "1.4"': 'twisting = "1.4e300"', "torsional_moment = 1.5": "torsional_moment = 1.5e300"}
    summary = rods.compute(_scene("michell", **big), want=["stability"]).summary
    assert summary["closed_stable"] is True and summary["constrained_index"] == 0
    assert abs(summary["critical_torsional_moment"] / 1e300 - math.sqrt(3)) <= 1e-10
    soft = rods.compute(_scene("michell", **{"c0 = 1.0": "c0 = 1e300"}), want=["stability"]).summary
    assert soft["closed_stable"] is None and all(numpy.isfinite(soft["lowest_eigenvalues"]))
    assert any("lies within its error estimate" in warning and "stability undecided" in warning for warning in soft["warnings"])
    assert time.perf_counter() - started < 60


@pytest.mark.parametrize("factor", [1e-310, 1e307])
def test_michells_ring_in_units_at_float64s_very_edges_keeps_its_numbers(factor):
    """B, C and M3 times 1e-310 (subnormal) or 1e307 ("the linear algebra failed" before natural units; then
    the excess twist integrated 1 / C, inf at 1e-308, and <B> summed 1024 B, inf at 1e307); the critical M3 is
    sqrt(3) B K within its error (which holds the conversion's rounding: subnormal numbers carry fewer digits)."""
    scaled = {"c0 = 1.0": f"c0 = {factor!r}", 'twisting = "1.4"': f'twisting = "{1.4 * factor!r}"',
              "torsional_moment = 1.5": f"torsional_moment = {1.5 * factor!r}"}
    summary = rods.compute(_scene("michell", **scaled), want=["stability"]).summary
    assert summary["closed_stable"] is True and summary["constrained_index"] == 0 and not summary["warnings"]
    critical, error = summary["critical_torsional_moment"], summary["critical_torsional_moment_error"]
    assert abs(critical - math.sqrt(3) * factor) <= error + float(numpy.spacing(critical)) and error <= 1e-10 * critical
    assert summary["excess_twist_turns"] == pytest.approx(1.5 / 1.4 / 1.0, rel=1e-12)  # M3 L / C / 2 pi, L = 2 pi
    assert summary["critical_excess_twist_turns"] == pytest.approx(math.sqrt(3) / 1.4, rel=1e-12)
