"""Limits of the generalized helix: beta -> 0 (straight), beta -> infinity (planar), M3 -> 0 at fixed beta M3."""
import math

import mpmath
import numpy
import pytest

from generated import mpmath_kernels, numpy_kernels

from .cases import scene

ROD = {"length": 130, "bending": "1 + 0.1*sin(0.04*s + 2)"}
WANT = {"want": ["centerline"], "samples": 1301, "tolerance": 1e-10}


def _centerline(folder, name, rod, solution):
    from simulate.run import run

    loaded = scene(folder, name, rod, solution, WANT)
    status, summary = run(loaded, folder / "out")
    assert status == 0 and summary["warnings"] == []
    return numpy.loadtxt(folder / "out" / name / "centerline.csv", delimiter=",", skiprows=1)[:, 1:]


def _orders(gaps, ratio):
    """Observed orders of convergence log(gap_k / gap_k+1) / log(ratio)."""
    return [math.log(a / b) / math.log(ratio) for a, b in zip(gaps, gaps[1:])]


def test_as_beta_goes_to_zero_the_helix_tends_to_the_straight_axis(tmp_path, achieved):
    s = numpy.linspace(0, ROD["length"], WANT["samples"])
    axis = numpy.column_stack([numpy.zeros_like(s), numpy.zeros_like(s), s])
    betas = [1e-2, 1e-3, 1e-4]
    gaps = [float(numpy.max(numpy.abs(_centerline(tmp_path, f"beta_{k}", {**ROD, "torsional_moment": 0.05},
                                                  {"family": "generalized-helix", "lancret_ratio": beta}) - axis)))
            for k, beta in enumerate(betas)]
    assert all(abs(order - 1) < 0.05 for order in _orders(gaps, 10)), gaps  # the distance shrinks like beta
    achieved("distance to the axis at beta = 1e-4", gaps[-1], 1e-2)


def test_as_m3_goes_to_zero_with_beta_m3_fixed_the_helix_tends_to_the_planar_solution(tmp_path, achieved):
    constant = 0.22  # k_F = beta M3 / B = c / B for every M3: the planar (kF = c/B) solution's curvature
    planar = _centerline(tmp_path, "planar_limit", {**ROD, "torsional_moment": 0},
                         {"family": "planar", "moment_constant": constant})
    moments = [1e-2, 1e-3, 1e-4]
    helices = [_centerline(tmp_path, f"m3_{k}", {**ROD, "torsional_moment": m3},
                           {"family": "generalized-helix", "lancret_ratio": constant / m3}) for k, m3 in enumerate(moments)]
    # tau = M3 / B -> 0: the rise along the axis, L cos(alpha) ~ L / beta, closes like M3; in the
    # plane, theta' = k_F / sin(alpha) = (c / B)(1 + 1/(2 beta^2) + ...) closes like M3^2
    rise = [float(numpy.max(numpy.abs(h[:, 2] - planar[:, 2]))) for h in helices]
    in_plane = [float(numpy.max(numpy.abs(h[:, :2] - planar[:, :2]))) for h in helices]
    assert all(abs(order - 1) < 0.05 for order in _orders(rise, 10)), rise
    assert all(abs(order - 2) < 0.1 for order in _orders(in_plane, 10)), in_plane
    achieved("axial rise at M3 = 1e-4, against L M3 / c", rise[-1], 1.001 * ROD["length"] * moments[-1] / constant)
    achieved("in-plane distance to the planar centerline at M3 = 1e-4, against (L M3)^2 / c", in_plane[-1],
             (ROD["length"] * moments[-1]) ** 2 / constant)


@pytest.mark.parametrize("beta", [1e3, 1e8, 1e16, 1e150, 1e200])
def test_as_beta_goes_to_infinity_the_geometry_kernels_stay_exact(beta, achieved):
    bending, moment = 1.3, 0.05
    curvature = float(numpy_kernels.generalized_helix_curvature(bending, moment, beta))
    with mpmath.workdps(50):
        exact_angle = mpmath_kernels.axis_angle(beta)
        exact_radius = mpmath_kernels.initial_radius(bending, mpmath_kernels.generalized_helix_curvature(bending, moment, beta), moment)
    angle, radius = float(numpy_kernels.axis_angle(beta)), float(numpy_kernels.initial_radius(bending, curvature, moment))
    assert math.isfinite(radius) and radius > 0
    achieved(f"axis angle, beta = {beta:g} (relative)", abs(angle - float(exact_angle)) / float(exact_angle), 2e-16)
    achieved(f"x(0), beta = {beta:g} (relative)", abs(radius - float(exact_radius)) / float(exact_radius), 8e-16)
    # nearly planar: the rise per unit length cos(alpha) = 1 / sqrt(1 + beta^2) goes to zero like
    # 1 / beta, down to cos(fl(pi / 2)) = 6.1e-17, the float64 representation limit of alpha itself
    achieved(f"cos(alpha), beta = {beta:g} (absolute)", abs(math.cos(angle) - 1 / math.hypot(1, beta)), 1.2e-16)
