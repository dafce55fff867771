"""Explicit lab-frame fields of a candidate solution, for the vector form of the statics.

The Frenet frame is written in closed form in a turning angle theta(s) (planar curves and Lancret
helices), the directors follow from (def_xi) with xi(s); theta' and xi' are known functions, so
every derivative can be evaluated symbolically, independently of the director-basis projection.
"""
from sympy import Derivative, Matrix, atan, cos, sin

from derive.model import C, M3, s, theta, xi

LAB_Z = Matrix([0, 0, 1])


def planar_frame():
    """t, n, b of a curve in the xy-plane whose tangent has turned by theta(s)."""
    tangent = Matrix([cos(theta(s)), sin(theta(s)), 0])
    normal = Matrix([-sin(theta(s)), cos(theta(s)), 0])
    return tangent, normal, LAB_Z


def helix_frame(lancret_ratio):
    """t, n, b of a Lancret helix about z, built here from the tangent alone (not the derivation's frame).

    The tangent keeps the angle alpha = atan(beta) with z and has turned by theta about it; the
    normal is the Frenet construction n = t' / k_F = (dt/dtheta) / sin(alpha), since the turning
    rate is theta' = k_F / sin(alpha) (see `rates`), and b = t x n.
    """
    angle = atan(lancret_ratio)
    tangent = Matrix([-sin(angle) * sin(theta(s)), sin(angle) * cos(theta(s)), cos(angle)])
    normal = tangent.diff(theta(s)) / sin(angle)
    return tangent, normal, tangent.cross(normal)


def rates(curvature, torsion, kind, lancret_ratio=None):
    """theta' and xi' of the solution (xi' = M3 / C - tau_F, from C (xi' + tau_F) = M3)."""
    if kind == "helix":
        turning = curvature / sin(atan(lancret_ratio))
    elif kind == "planar":
        turning = curvature
    else:  # straight: theta is the rotation of the directors about the axis
        turning = M3 / C(s)
    return {theta: turning, xi: M3 / C(s) - torsion}


def apply_rates(expr, angle_rates, highest=3):
    """Replace theta^(n), xi^(n) by the derivatives of the known rates."""
    for angle, rate in angle_rates.items():
        for order in range(highest, 0, -1):
            expr = expr.subs(Derivative(angle(s), (s, order)), rate.diff(s, order - 1))
    return expr
