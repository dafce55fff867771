"""`want = ["stability"]` on closed scenes: Michell's ring, an inhomogeneous ring, dna_ring, and bad input."""
import math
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


def test_a_soft_twisting_stiffness_ends_the_monodromy_count_at_its_budget_with_a_warning():
    """C = 1e-6 makes the Jacobi system stiff: the second method stops at its budget (named), the
    Rayleigh-Ritz verdict stands (Michell's threshold does not depend on C), no MemoryError."""
    text = (SCENES / "michell.toml").read_text().replace('twisting = "1.4"', 'twisting = "1e-6"')
    summary = rods.compute(rods.loads(text, "soft.toml")).summary
    assert summary["closed_stable"] is True and summary["constrained_index"] == 0
    assert summary["constrained_index_by_monodromy"] is None
    assert any("over its budget of 4194304 steps times points" in warning for warning in summary["warnings"])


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
