"""Cancellation: float64 kernels where the exact value is zero or tiny, against mpmath on the same inputs.

The stated bound: |float64 - exact| <= 2 eps (|f| + sum |terms| + sum_i |x_i df/dx_i|), the
rounding of every term plus the condition number of the inputs (see tests/generated/test_kernels.py,
which uses 64 on random inputs); the exact value is the kernel's expression at 40 digits on the
very float64 inputs.
"""
import itertools

import mpmath
import numpy
import pytest

from derive.kernels import kernels
from generated import mpmath_kernels, numpy_kernels
from tests.generated.test_kernels import _reference

EPS = numpy.finfo(float).eps
MULTIPLE = 2
KERNELS = {k.name: k for k in kernels()}
POINTS = numpy.linspace(0.0, 30.0, 25)


def _fig1_profile(order):
    w = 0.3141592653589793 * 2
    return [1 + 0.4 * numpy.sin(w * POINTS), 0.4 * w * numpy.cos(w * POINTS), -0.4 * w * w * numpy.sin(w * POINTS)][order]


def _worst_multiple(name, columns):
    """max over the points of |float64 - exact| / (eps * scale), and max |float64| / (eps * scale)."""
    kernel = KERNELS[name]
    low = getattr(numpy_kernels, name)(**columns)
    worst_difference, worst_size = 0.0, 0.0
    for i in range(len(POINTS)):
        values = {k: float(numpy.broadcast_to(v, POINTS.shape)[i]) for k, v in columns.items()}
        exact, scale = _reference(kernel.expr, kernel.arguments, values)
        unit = EPS * float(abs(exact) + scale)
        worst_difference = max(worst_difference, abs(float(low[i]) - float(exact)) / unit)
        worst_size = max(worst_size, abs(float(low[i])) / unit)
    return worst_difference, worst_size


def test_f3_from_b_kf_second_derivative_over_kf_cancels_to_rounding_on_the_planar_equilibrium(achieved):
    c = 0.15
    B, dB, ddB = (_fig1_profile(k) for k in range(3))
    columns = {"bending": B, "bending_d1": dB, "bending_d2": ddB,
               "curvature": numpy_kernels.planar_curvature(B, c), "curvature_d1": numpy_kernels.planar_curvature_d1(B, dB, c),
               "curvature_d2": numpy_kernels.planar_curvature_d2(B, dB, ddB, c)}
    difference, size = _worst_multiple("planar_tension", columns)
    achieved("planar f3 = (B kF)''/kF vs exact, in eps x condition", difference, MULTIPLE)
    achieved("planar f3 (exactly 0) in eps x condition", size, MULTIPLE)


def _helix_columns(names, M3=0.05, beta=4.8):
    B, dB, ddB = (_fig1_profile(k) for k in range(3))
    everything = {
        "bending": B, "bending_d1": dB, "bending_d2": ddB, "torsional_moment": M3,
        "curvature": numpy_kernels.generalized_helix_curvature(B, M3, beta),
        "curvature_d1": numpy_kernels.generalized_helix_curvature_d1(B, dB, M3, beta),
        "curvature_d2": numpy_kernels.generalized_helix_curvature_d2(B, dB, ddB, M3, beta),
        "torsion": numpy_kernels.generalized_helix_torsion(B, M3),
        "torsion_d1": numpy_kernels.generalized_helix_torsion_d1(B, dB, M3),
        "tension": numpy.zeros_like(B), "tension_d1": numpy.zeros_like(B),
    }
    return {name: everything[name] for name in names}


@pytest.mark.parametrize("name", ["residual_dif_1", "residual_dif_2", "residual_dif_3"])
def test_the_residuals_of_an_exact_equilibrium_vanish_to_rounding(name, achieved):
    columns = _helix_columns([str(a) for a in KERNELS[name].arguments])
    difference, size = _worst_multiple(name, columns)
    achieved(f"{name} vs exact, in eps x condition", difference, MULTIPLE)
    achieved(f"{name} (exactly 0) in eps x condition", size, MULTIPLE)


TINY = [1e-8, 1e-100, 1e-160, 1e-300]


@pytest.mark.parametrize("curvature, moment", list(itertools.product(TINY, TINY)))
def test_the_initial_radius_for_tiny_m3_and_kf_is_exact_to_rounding(curvature, moment, achieved):
    value = float(numpy_kernels.initial_radius(1.0, curvature, moment))
    with mpmath.workdps(40):
        exact = mpmath_kernels.initial_radius(1, mpmath.mpf(curvature), mpmath.mpf(moment))
    # the relative condition number of k B^2 / (M3^2 + k^2 B^2) in its inputs is at most 5
    relative = abs(value - float(exact)) / float(exact) if float(exact) != 0 else abs(value)
    achieved(f"x(0), kF = {curvature:g}, M3 = {moment:g} (relative, in eps)", relative / EPS, 5)
