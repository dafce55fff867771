"""Helical branch: Lancret helices (lan2)-(kf_1), the force (F_frenet), (F2), (Blinha), (X0)."""
from sympy import Derivative, Eq, Matrix, Symbol, atan, collect, cos, expand, factor, sin, sqrt

from .appendix import UNITS
from .model import B, alpha, beta, f3, kF, kappa0, s, tau, tau0, theta, x0, xi, vector
from .rewrite import abbreviate, differentiate_keeping, pythagoras, solve_linear

BENDING_TORSION = B(s) * tau(s)  # B tau_F, kept whole as the paper does


def lan2():
    """Lancret helices: k_F = beta tau_F with beta a nonzero constant (lan2, assumed)."""
    return Eq(kF(s), beta * tau(s))


def _collected(expr, *around):
    """expr with B tau_F abbreviated, expanded, collected on `around` and restored."""
    value, restore = abbreviate(expr, [BENDING_TORSION])
    value = expand(value.doit())
    slopes = [dv for dv in value.atoms(Derivative) if dv.derivative_count == 1]
    return restore(collect(value, list(around) + slopes))


def eq_B1(dif_1, lancret):
    """(lan2) in (dif_1), divided by beta (eq_B1)."""
    return _collected(dif_1.subs(lancret.lhs, lancret.rhs) / beta, Derivative(tau(s), s))


def f3_2(dif_2, lancret):
    """(lan2) in (dif_2), solved for f3 (f3_2)."""
    value, restore = abbreviate(dif_2.subs(lancret.lhs, lancret.rhs), [BENDING_TORSION])
    return Eq(f3(s), restore(expand(solve_linear(expand(value.doit()), f3(s)))))


def eq_B2(dif_3, lancret, tension, lancret_1):
    """(lan2) and (f3_2) in (dif_3), then (eq_B1) subtracted (eq_B2)."""
    substituted = dif_3.subs(lancret.lhs, lancret.rhs).subs(tension.lhs, tension.rhs)
    differentiated = differentiate_keeping(substituted, [BENDING_TORSION])
    return _collected(differentiated - lancret_1)


def sol1(curvature_torsion):
    """(B tau_F)' = 0 solves (eq_B2): every term holds a derivative of B tau_F (sol1)."""
    value, restore = abbreviate(curvature_torsion, [BENDING_TORSION])
    (placeholder,) = restore.placeholders
    if expand(value.subs(placeholder, Symbol("constant")).doit()) != 0:
        raise ValueError("(B tau_F)' = 0 does not solve (eq_B2)")
    return Derivative(BENDING_TORSION, s)


def aux5(lancret_1, branch):
    """(sol1) in (eq_B1) (aux5)."""
    return expand(lancret_1.subs(branch, 0)).collect(Derivative(tau(s), s))


def tf_1(reduced):
    """For non-constant tau_F, (aux5) leaves M3 - B tau_F = 0 (tf_1)."""
    factors = [f for f in factor(reduced).as_ordered_factors() if f.has(tau(s)) and f != Derivative(tau(s), s)]
    (remaining,) = factors
    return Eq(tau(s), solve_linear(remaining, tau(s)))


def f3Zero(tension, branch, torsion):
    """(sol1) and (tf_1) in (f3_2) (f3Zero)."""
    return Eq(f3(s), expand(tension.rhs.subs(torsion.lhs, torsion.rhs).doit()))


def kf_1(lancret, torsion):
    """(tf_1) in (lan2): k_F = beta M3 / B (kf_1)."""
    return Eq(kF(s), lancret.rhs.subs(torsion.lhs, torsion.rhs))


def F_frenet(force, directors):
    """Force components on (n, b, t), from (def_xi) in (F) (F_frenet)."""
    return directors * force


def F2(frenet_force, f1_law, f2_law):
    """(f1r), (f2r) in (F_frenet) (F2)."""
    substituted = frenet_force.subs({f1_law.lhs: f1_law.rhs, f2_law.lhs: f2_law.rhs})
    return substituted.applyfunc(lambda component: _pythagoras_keeping(component))


def _pythagoras_keeping(component):
    value, restore = abbreviate(component, UNITS)
    return restore(pythagoras(value, xi(s)))


def F2_on_helix(force, torsion, curvature, tension):
    """(F2) on the helices (tf_1), (kf_1), (f3Zero): the force vanishes (free standing)."""
    helix = {curvature.lhs: curvature.rhs, torsion.lhs: torsion.rhs, tension.lhs: tension.rhs}
    substituted = force.subs(helix)
    return substituted.doit().applyfunc(expand)


def Blinha(dif_1):
    """(dif_1) on a circular helix, k_F and tau_F constant (Blinha)."""
    return expand(dif_1.subs({kF(s): kappa0, tau(s): tau0}).doit())


def helix_axis_angle(lancret, sf2_components):
    """Angle alpha between tangent and axis of a Lancret helix: tan alpha = beta.

    The tangent t = (-sin a sin theta, sin a cos theta, cos a) with n = t'/k_F turns about z at
    theta' = k_F / sin a; the axial component of n' = -k_F t + tau_F b then requires
    k_F cos a = tau_F sin a.
    """
    frame = lancret_frame()
    tangent, normal, binormal = frame[:, 0], frame[:, 1], frame[:, 2]
    normal_rate = normal.diff(s).subs(Derivative(theta(s), s), kF(s) / sin(alpha))
    frenet_rate = sf2_components[2] * tangent + sf2_components[1] * binormal  # -k_F t + tau_F b
    axial = pythagoras((normal_rate - frenet_rate)[2], theta(s)).subs(lancret.lhs, lancret.rhs)
    tan_alpha = Symbol("tan_alpha")
    condition = expand((axial / (tau(s) * cos(alpha))).subs(sin(alpha), tan_alpha * cos(alpha)))
    return Eq(alpha, atan(solve_linear(condition, tan_alpha)))


def lancret_frame():
    """Columns t, n, b of a Lancret helix with axis z, turning angle theta(s) and axis angle alpha."""
    tangent = vector(-sin(alpha) * sin(theta(s)), sin(alpha) * cos(theta(s)), cos(alpha))
    normal = vector(-cos(theta(s)), -sin(theta(s)), 0)
    binormal = tangent.cross(normal)
    return Matrix.hstack(tangent, normal, binormal)


def X0(axis_angle, lancret, torsion):
    """x(0) = 1 / curvature of the centerline's projection on the plane normal to the axis (X0)."""
    tangent = lancret_frame()[:, 0]
    axis = vector(0, 0, 1)
    projected_velocity = tangent - tangent.dot(axis) * axis
    projected_acceleration = projected_velocity.diff(s).subs(Derivative(theta(s), s), kF(s) / sin(alpha))
    speed_squared = pythagoras(projected_velocity.dot(projected_velocity), theta(s))
    area_rate = pythagoras(projected_velocity.cross(projected_acceleration)[2], theta(s))
    sin_alpha = Symbol("sin_alpha", positive=True)  # 0 < alpha < pi for a helix
    projected_curvature = (area_rate / sqrt(speed_squared) ** 3).subs(sin(alpha), sin_alpha)
    # tan alpha = beta = k_F / tau_F, so sin^2 alpha = beta^2 / (1 + beta^2)
    tan_alpha = axis_angle.rhs.args[0].subs(beta, solve_linear(lancret.lhs - lancret.rhs, beta))
    tan_alpha = tan_alpha.subs(torsion.lhs, torsion.rhs)
    radius = (1 / projected_curvature).subs(sin_alpha, sqrt(tan_alpha**2 / (1 + tan_alpha**2)))
    return Eq(x0, factor(radius.subs(s, 0)))
