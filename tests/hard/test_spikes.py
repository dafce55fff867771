"""A stiffness that nearly vanishes, and one that oscillates fast: resolved, or said to be unresolved."""
import math

import mpmath
import numpy
import pytest

from generated import mpmath_kernels
from simulate.solvers.centerline import curve
from simulate.families import fields
from simulate.scene.features import dips

from .cases import SOFT, end_point, reference_point, scene

SOLUTIONS = {  # both give k_F = 1 / B: the curvature peaks at 2^20, about 1e6, where B = 2^-20
    "planar": ({"family": "planar", "moment_constant": 1}, 0.0),
    "generalized-helix": ({"family": "generalized-helix", "lancret_ratio": 20}, 0.05),
}


def _soft_theta(length, constant):
    """theta(L) in closed form for B = m + (1 - m) tanh^2((s - 4) / w) and theta' = constant / B."""
    with mpmath.workdps(40):
        m, w = (mpmath.mpf(SOFT["parameters"][k]) for k in ("m", "w"))
        q = mpmath.sqrt((1 - m) / m)
        primitive = lambda x: x + q * mpmath.atan(q * mpmath.tanh(x))
        return float(constant * w * (primitive((length - 4) / w) - primitive(-4 / w)))


@pytest.mark.parametrize("family", sorted(SOLUTIONS))
def test_a_near_zero_stiffness_keeps_curvature_torsion_and_centerline_finite_and_accurate(tmp_path, family, achieved):
    solution, moment = SOLUTIONS[family]
    loaded = scene(tmp_path, f"soft_{family}", {"length": 8, "bending": SOFT["bending"], "torsional_moment": moment},
                   solution, {"want": ["curvature", "torsion", "centerline"], "samples": 2001, "tolerance": 1e-8},
                   SOFT["parameters"])
    status, summary, ours = end_point(tmp_path, loaded)
    assert status == 0 and summary["warnings"] == []
    family_fields = fields(loaded)
    (spot, _), = dips(loaded.bending, loaded.length)
    assert spot == pytest.approx(4.0, abs=1e-12)
    with mpmath.workdps(40):
        B = loaded.bending.high_precision(mpmath.mpf(spot))
        if family == "planar":
            exact_curvature, exact_torsion = mpmath_kernels.planar_curvature(B, 1), mpmath.mpf(0)
        else:
            exact_curvature = mpmath_kernels.generalized_helix_curvature(B, mpmath.mpf(moment), 20)
            exact_torsion = mpmath_kernels.generalized_helix_torsion(B, mpmath.mpf(moment))
    curvature, torsion = float(family_fields.curvature(spot)), float(family_fields.torsion(spot))
    assert curvature > 1e6
    achieved("peak curvature, relative", abs(curvature - float(exact_curvature)) / float(exact_curvature), 4e-15)
    achieved("peak torsion, relative" if exact_torsion else "peak torsion (zero)",
             abs(torsion - float(exact_torsion)) / float(max(exact_torsion, 1)), 4e-15)
    rate = family_fields.turning_rate(numpy.array([0.0]))[0] * float(loaded.bending(0.0))
    achieved("turning angle theta(L) vs closed form", abs(curve(loaded, family_fields).angle(8.0) - _soft_theta(8.0, rate)), 1e-9)
    exact, reference_error = reference_point(loaded, digits=30, points=32, max_log_change=0.25)
    error = float(numpy.max(numpy.abs(ours - exact)))
    assert reference_error < 1e-3 * loaded.tolerance
    achieved("centerline end point vs 30-digit reference", error, loaded.tolerance)
    assert error <= summary["computed"]["centerline"]["error_estimate"]  # the estimate does not flatter


OSCILLATORY = {"length": 130, "bending": "1 + 0.1*sin(50*s)", "torsional_moment": 0.05}


def test_a_fast_oscillating_stiffness_is_resolved_to_tolerance(tmp_path, achieved):
    loaded = scene(tmp_path, "oscillatory", OSCILLATORY, {"family": "generalized-helix", "initial_curvature": 0.24},
                   {"want": ["centerline"], "samples": 2, "tolerance": 1e-9})
    status, summary, ours = end_point(tmp_path, loaded)
    assert status == 0 and summary["warnings"] == []
    exact, reference_error = reference_point(loaded, digits=30, points=32)
    assert reference_error < 1e-2 * loaded.tolerance
    achieved("centerline end point vs 30-digit reference", float(numpy.max(numpy.abs(ours - exact))), loaded.tolerance)


def test_a_node_budget_too_small_for_the_oscillation_is_said_not_hidden(tmp_path):
    loaded = scene(tmp_path, "oscillatory_budget", OSCILLATORY, {"family": "generalized-helix", "initial_curvature": 0.24},
                   {"want": ["centerline"], "samples": 2, "tolerance": 1e-9, "max_nodes": 4096})
    status, summary = end_point(tmp_path, loaded)[:2]
    assert status == 0 and len(summary["warnings"]) == 1
    assert "node budget 4096" in summary["warnings"][0] and "not met" in summary["warnings"][0]
    from simulate.run import run

    strict_status, _ = run(loaded, tmp_path / "strict", strict=True)
    assert strict_status == 1
    assert not math.isnan(summary["computed"]["centerline"]["error_estimate"])
