"""The integrators under test: each takes a problem and one setting, returns (x(L), evaluations).

Ours: the spectral quadrature on a fixed mesh, end point only (setting: panels of 32 points), the adaptive
spectral quadrature the scenes use (setting: tolerance) and the Magnus integrator (setting:
steps). The baselines: SciPy's solve_ivp on the same turning-angle system with the generated
kernels in the right-hand side (setting: rtol), DOP853 also with a hand-written scalar right-hand
side (math on floats: what a user would write, and faster) and on the 12 Frenet-Serret equations,
and composite Gauss-Legendre in mpmath (setting: digits).
"""
import math

import mpmath
import numpy

from simulate.solvers import magnus
from simulate.solvers.centerline import canonical_frame, fixed_end_point, spectral_curve

from .reference import graded_edges, end_point


def spectral(problem, panels):
    return fixed_end_point(problem.turning_rate, problem.axis_angle, problem.initial_radius, problem.length, int(panels))


def spectral_adaptive(problem, tolerance):
    shape = spectral_curve(problem.turning_rate, problem.axis_angle, problem.initial_radius, problem.length, tolerance,
                           breaks=problem.breaks)
    return shape.position_at(shape.samples)[:, -1], shape.evaluations


def initial_frame(alpha):
    """Columns t, n, b of the canonical frame at s = 0."""
    return numpy.column_stack([v[:, 0] for v in canonical_frame(numpy.zeros(1), alpha)])


def geometric(problem, steps):
    path = magnus.integrate(problem.curvature, problem.torsion, problem.length, int(steps),
                            initial_frame(problem.axis_angle), [problem.initial_radius, 0.0, 0.0], keep=False)
    return path.positions[-1], path.evaluations


def _turning_angle_system(problem):
    sa, ca = math.sin(problem.axis_angle), math.cos(problem.axis_angle)
    rate = problem.turning_rate

    def rhs(s, y):
        return [float(rate(numpy.array([s]))[0]), -sa * math.sin(y[0]), sa * math.cos(y[0]), ca]
    return rhs, [0.0, problem.initial_radius, 0.0, 0.0]


def _scalar_system(problem):
    """The turning-angle system as a user would write it by hand: math on floats, theta' = strength / B."""
    from sympy import lambdify

    from simulate.scene.expressions import S

    bending = lambdify(S, problem.bending.expr, "math")
    strength = float(problem.turning_rate(numpy.array([0.0]))[0]) * bending(0.0)
    sa, ca = math.sin(problem.axis_angle), math.cos(problem.axis_angle)
    sin, cos = math.sin, math.cos

    def rhs(s, y):
        return [strength / bending(s), -sa * sin(y[0]), sa * cos(y[0]), ca]
    return rhs, [0.0, problem.initial_radius, 0.0, 0.0]


def _frenet_serret_system(problem):
    curvature, torsion = problem.curvature, problem.torsion

    def rhs(s, y):
        k, tau = float(curvature(numpy.array([s]))[0]), float(torsion(numpy.array([s]))[0])
        t, n, b = y[3:6], y[6:9], y[9:12]
        return numpy.concatenate([t, k * n, -k * t + tau * b, -tau * n])
    frame = initial_frame(problem.axis_angle)
    return rhs, numpy.concatenate([[problem.initial_radius, 0.0, 0.0], frame[:, 0], frame[:, 1], frame[:, 2]])


def scipy_solver(method, system=_turning_angle_system):
    def solve(problem, rtol):
        from scipy.integrate import solve_ivp

        rhs, start = system(problem)
        start = numpy.asarray(start, dtype=float)
        # atol in the problem's units: radians for the angle, the helix radius for positions
        scale = numpy.full(start.shape, max(problem.initial_radius, 1e-300))
        if system is not _frenet_serret_system:
            scale[0] = 1.0
        solution = solve_ivp(rhs, (0.0, problem.length), start, method=method, rtol=rtol, atol=rtol * scale)
        if solution.status != 0:
            raise ArithmeticError(f"solve_ivp({method}) failed: {solution.message}")
        position = solution.y[0:3, -1] if system is _frenet_serret_system else solution.y[1:4, -1]
        return position, int(solution.nfev)
    return solve


def gauss_legendre_points(digits):
    """Points per panel for composite Gauss-Legendre at `digits` digits on the graded mesh."""
    return int(math.ceil(0.8 * digits)) + 6


def multiprecision(problem, digits):
    digits = int(digits)
    edges = graded_edges(problem)
    points = gauss_legendre_points(digits)
    with mpmath.workdps(digits):
        x, _ = end_point(problem, edges, points)
    return x, (len(edges) - 1) * points


METHODS = {
    "spectral": spectral,
    "spectral-adaptive": spectral_adaptive,
    "magnus": geometric,
    "DOP853": scipy_solver("DOP853"),
    "RK45": scipy_solver("RK45"),
    "Radau": scipy_solver("Radau"),
    "DOP853-scalar-rhs": scipy_solver("DOP853", _scalar_system),
    "DOP853-frenet-serret": scipy_solver("DOP853", _frenet_serret_system),
    "mpmath": multiprecision,
}
