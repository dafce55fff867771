"""The closed-rod studies of issue #24: the eigenvalue curves of the michell figure, the verdict near a
threshold, and a stiff twisting stiffness (the figure and the two [sweep] studies as `rods reproduce`
wrote them: tests/test_reproduce.py)."""
import math
from pathlib import Path

import numpy
import pytest

import rods
from simulate import compute, sweep
from simulate.output.figures import _plotted
from simulate.solvers import closed_stability as closed
from tests.simulate.test_closed_stability import ring

SCENES = Path(__file__).resolve().parents[2] / "scenes"
CRITICAL = math.sqrt(3) * 0.5  # ring(): B = 1, K = 0.5


def _michell(moment, **replace):
    text = (SCENES / "michell.toml").read_text().replace("torsional_moment = 1.5", f"torsional_moment = {moment!r}")
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return rods.loads(text, "michell.toml")


def _checked(moment):
    """Rayleigh-Ritz and the monodromy check on ring(moment), as compute runs them."""
    found = closed.spectral(ring(moment))
    count, _, _, gap = compute.monodromy_check(ring(moment), found)
    return found, count, gap



def test_the_eigenvalue_curves_are_the_spectrum_and_cross_zero_at_the_critical_moment():
    pencil = {}
    critical, _, _ = closed.critical_torsional_moment(ring, bound=100.0, pencil=pencil)
    at_critical, at_one = closed.eigenvalue_curves(pencil, [critical, 0.5])
    assert abs(at_critical[0]) <= 1e-9 and at_critical[2] > 0.1  # the mode k = 2 pair reaches 0, nothing else
    assert numpy.allclose(at_one, closed.spectral(ring(0.5)).eigenvalues, rtol=0, atol=1e-9)


def test_the_unstable_mode_drawn_on_the_ring_is_michells_k_2_mode():
    """Past sqrt(3) the lowest mode of the homogeneous ring is u ~ exp(2 i s / R): the centerline's
    out-of-plane displacement (dx_z = -int u1) has wave number 2 only."""
    s, points, displacement = closed.lowest_mode(ring(1.0), 16)
    radius = 2.0
    assert numpy.allclose(numpy.linalg.norm(points[:, :2], axis=1), radius, rtol=0, atol=1e-12)
    assert numpy.max(displacement) == 1.0  # scaled, sign fixed
    power = numpy.abs(numpy.fft.rfft(displacement[:, 2])) ** 2
    assert power[2] >= (1 - 1e-12) * power.sum()


def test_just_past_the_threshold_the_verdict_is_unstable_and_names_the_margin():
    """M3 = sqrt(3)(1 + 1e-8): both lowest eigenvalues are -3e-8, far beyond their error but inside the
    resolution of the monodromy count: Rayleigh-Ritz decides, the methods do not disagree, a warning says so."""
    found, count, gap = _checked(CRITICAL * (1 + 1e-8))
    assert found.stable is False and found.index == 2 and count == 0
    assert all(-gap < value < -1e3 * found.error for value in found.eigenvalues[:2])
    assert "disagree" not in found.note and "closer to 0 than the monodromy count resolves" in found.note
    below, count, _ = _checked(CRITICAL * (1 - 1e-8))
    assert below.stable is True and below.index == 0 and count == 0 and below.note == ""


def test_clearly_past_the_threshold_both_methods_count_the_same_modes():
    for excess in (1e-6, 1e-3):  # eigenvalues near -3e-6 (three times the count's gap) and -3e-3
        found, count, gap = _checked(CRITICAL * (1 + excess))
        assert found.stable is False and found.index == 2 and count == 2 and found.note == ""
        assert max(found.eigenvalues[:2]) < -gap


def test_at_the_threshold_the_error_estimate_decides_undecided():
    found, _, _ = _checked(CRITICAL * (1 + 1e-14))
    assert found.stable is None and abs(found.eigenvalues[0]) <= found.error
    assert "lies within its error estimate" in found.note and "disagree" not in found.note


def test_the_count_contour_keeps_off_the_spectrum():
    assert closed.contour_gap([-5.0, 2.0]) == closed.COUNT_RESOLUTION
    gap = closed.contour_gap([-1.1e-6, -1e-6, 3.0])
    assert gap > closed.COUNT_RESOLUTION and min(abs(v + gap) for v in (-1.1e-6, -1e-6)) >= gap / 2


def test_a_very_stiff_twist_is_decided_within_its_rounding_floor():
    """C = 1e11 B: rounding of the second variation (2 eps |A|, |A| ~ C modes^2) bounds the accuracy; the
    modes stop doubling there (more made a spurious negative eigenvalue), and the error includes it. At
    C = 1e12 B the floor (0.46) passes the lowest eigenvalue (0.40): undecided, not a guess."""
    summary = rods.compute(_michell(1.5, **{'twisting = "1.4"': 'twisting = "1e11"'}), want=["stability"]).summary
    soft = rods.compute(_michell(1.5, **{'twisting = "1.4"': 'twisting = "1e6"'}), want=["stability"]).summary
    assert summary["closed_stable"] is True and summary["constrained_index"] == 0
    lowest, error = summary["lowest_eigenvalues"][0], summary["lowest_eigenvalues_error"]
    assert 0 < error < lowest and abs(lowest - soft["lowest_eigenvalues"][0]) <= error
    stiffer = rods.compute(_michell(1.5, **{'twisting = "1.4"': 'twisting = "1e12"'}), want=["stability"]).summary
    assert stiffer["closed_stable"] in (True, None) and stiffer["lowest_eigenvalues_error"] > error
    assert any("rounding floor" in warning for warning in summary["warnings"])





def test_sweep_rows_carry_the_lowest_eigenvalue_and_plot_the_closed_columns_first():
    flat = sweep._scalars({"lowest_eigenvalues": [-0.5, 2.0], "zero_modes": ["spin"], "empty": [], "a": {"b": 1}})
    assert flat == {"lowest_eigenvalues[0]": -0.5, "a.b": 1}
    axes = [sweep.Axis("x", (0.0, 1.0))]
    table = [{"x": x, "aaa": x, "critical_torsional_moment": 1 + x, "lowest_eigenvalues[0]": -x, "constrained_index": int(x),
              "closure_gap_relative": x, "critical_torsional_moment_bound": 100 + x * 1e-14} for x in (0.0, 1.0)]
    assert _plotted(axes, table) == ["critical_torsional_moment", "lowest_eigenvalues[0]", "constrained_index", "aaa"]


@pytest.mark.parametrize("name", ["ring_inhomogeneity_sweep", "soft_spot_depth_sweep"])
def test_the_studies_are_small(name):
    the_study = sweep.study(SCENES / f"{name}.toml")
    assert len(sweep.grid(the_study.document, the_study.axes, name)) <= 12 and "figure" in the_study.want


def test_a_closed_planar_rod_of_constant_stiffness_is_a_ring_and_reports_michells_critical_moment():
    """B = 2 on a circle of radius 3: k_F = c/B is the ring for every M3, so its critical M3 is
    sqrt(3) B / R, as for the (ring) family; the same rod of varying B (no equilibrium at M3 != 0) has none."""
    text = (f"[rod]\nlength = {2 * math.pi * 3!r}\nbending = \"2\"\ntwisting = \"1.4\"\ntorsional_moment = 0.5\n"
            "[solution]\nfamily = \"planar\"\nclosed = true\n[output]\nwant = [\"stability\"]\nsamples = 51\n")
    summary = rods.compute(rods.loads(text, "planar-ring.toml")).summary
    ring_text = text.replace('family = "planar"\nclosed = true', "family = \"ring\"\ncurvature = 0.3333333333333333")
    as_ring = rods.compute(rods.loads(ring_text, "ring.toml")).summary
    expected = math.sqrt(3) * 2 / 3
    assert abs(summary["critical_torsional_moment"] - expected) <= summary["critical_torsional_moment_error"] + 1e-12 * expected
    assert summary["critical_torsional_moment"] == pytest.approx(as_ring["critical_torsional_moment"], rel=1e-12)
    assert summary["closed_stable"] is True and summary["excess_twist_turns"] == pytest.approx(0.5 * 3 / 1.4)
    written = rods.compute(rods.loads(text.replace('bending = "2"', 'bending = "2*(sin(s)**2 + cos(s)**2)"'), "p.toml")).summary
    assert "critical_torsional_moment" not in written and any("no critical_torsional_moment" in w for w in written["warnings"])
    untwisted = text.replace('bending = "2"', 'bending = "2 + 0.1*cos(s/3)"').replace("torsional_moment = 0.5", "torsional_moment = 0")
    with pytest.raises(rods.SceneError, match="needs a closed equilibrium"):  # k_F = c/B closes its angle, not its curve
        rods.compute(rods.loads(untwisted, "planar.toml"))


@pytest.mark.parametrize("moment", [30.0, 400.0])
def test_a_strongly_twisted_ring_never_reports_an_index_it_has_not_settled(moment):
    """Michell: mode k of the homogeneous ring (B = 1, R = 1) is lost at M3 = sqrt(k^2 - 1), a pair each, so the
    index is 2 #{k >= 2: sqrt(k^2 - 1) < M3}. Ritz values bound the eigenvalues from above: on too few modes the
    count below 0 is a lower bound, reported as such (constrained_index null), never as the index."""
    summary = rods.compute(_michell(moment), want=["stability"]).summary
    true = 2 * sum(1 for k in range(2, 10 * int(moment)) if math.sqrt(k * k - 1) < moment)
    assert summary["closed_stable"] is False and summary["constrained_index_at_least"] <= true
    if summary["constrained_index"] is None:
        assert summary["constrained_index_at_least"] < true and any("not settled" in w for w in summary["warnings"])
    else:
        assert summary["constrained_index"] == true
