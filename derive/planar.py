"""Planar branch, tau_F = 0 (p1)-(p3); twisted ring (eqBaux)-(ring); non-twisted (f3)-(solk_F)."""
from sympy import Derivative, Eq, Symbol, cos, dsolve, expand, factor_terms, sin

from .appendix import BENDING_MOMENT
from .model import A0, B, B0, C0, K, M3, c, d, f3, kF, s, tau
from .rewrite import abbreviate, differentiate_keeping, first_integral, solve_linear


def _planar(equation):
    return differentiate_keeping(equation.subs(tau(s), 0), [BENDING_MOMENT])


def p1(dif_1):
    """(dif_1) at tau_F = 0 (p1)."""
    return _planar(dif_1)


def p2(dif_2):
    """(dif_2) at tau_F = 0 (p2)."""
    return _planar(dif_2)


def p3(dif_3):
    """(dif_3) at tau_F = 0 (p3)."""
    return _planar(dif_3)


def ring_curvature(planar_1):
    """k_F = K: (p1) with M3 != 0 leaves k_F' = 0 (twisted ring)."""
    solution = dsolve(expand(planar_1 / M3), kF(s))
    (constant,) = solution.rhs.free_symbols
    return Eq(kF(s), solution.rhs.subs(constant, K))


def _ring_stiffness_condition(combined):
    """d/ds[B'' + K^2 B] from a multiple of B''' + K^2 B' (eqBaux, eqB2)."""
    combined = expand(combined)
    leading = combined.coeff(Derivative(B(s), (s, 3)))
    return Derivative(first_integral(expand(combined / leading)), s)


def eqBaux(planar_2, planar_3, curvature):
    """f3 from (p2) into (p3) at k_F = K (eqBaux)."""
    ring_2 = planar_2.subs(curvature.lhs, curvature.rhs).doit()
    ring_3 = planar_3.subs(curvature.lhs, curvature.rhs).doit()
    tension = solve_linear(ring_2, f3(s))
    return _ring_stiffness_condition(ring_3.subs(f3(s), tension).doit())


def eqB(condition):
    """First integral of (eqBaux): B'' + K^2 B = C0 (eqB)."""
    return Eq(condition.expr, C0)


def ring(stiffness_equation):
    """General solution of (eqB) by dsolve, with the paper's constants A0, B0 (ring)."""
    solution = dsolve(stiffness_equation, B(s)).rhs
    constants = solution.free_symbols - stiffness_equation.free_symbols
    renaming = {}
    for constant in constants:
        if solution.coeff(constant) == cos(K * s):
            renaming[constant] = A0
        elif solution.coeff(constant) == sin(K * s):
            renaming[constant] = B0
    if len(renaming) != 2:
        raise ValueError(f"unexpected form of the ring stiffness: {solution}")
    return Eq(B(s), solution.subs(renaming))


def f3_planar(planar_2):
    """Tangential force f3 = (B k_F)'' / k_F from (p2) (f3)."""
    return Eq(f3(s), solve_linear(planar_2, f3(s)))


def NLeq(tension, planar_3):
    """(f3) differentiated and put into (p3), times k_F^2 (NLeq)."""
    substituted = planar_3.subs(tension.lhs, tension.rhs)
    value, restore = abbreviate(substituted, [BENDING_MOMENT])
    return restore(expand(value.doit() * kF(s) ** 2))


def eqB2(curvature_equation, curvature):
    """(NLeq) at k_F = K, divided by K^2 (eqB2)."""
    return _ring_stiffness_condition(curvature_equation.subs(curvature.lhs, curvature.rhs).doit())


def f3per(tension, curvature, stiffness):
    """f3 of the non-twisted ring: (f3) with k_F = K and B from (ring) (f3per)."""
    value = tension.rhs.subs({curvature.lhs: curvature.rhs, stiffness.lhs: stiffness.rhs}).doit()
    return Eq(f3(s), factor_terms(expand(value)))


def solk_F(curvature_equation):
    """(B k_F)' = 0 solves (NLeq): k_F = c / B (solk_F)."""
    value, restore = abbreviate(curvature_equation, [BENDING_MOMENT])
    (placeholder,) = restore.placeholders
    if expand(value.subs(placeholder, Symbol("moment_constant")).doit()) != 0:
        raise ValueError("(B k_F)' = 0 does not solve (NLeq)")
    solution = dsolve(Eq(d(BENDING_MOMENT), 0), kF(s)).rhs
    (constant,) = solution.free_symbols - {s}
    return Eq(kF(s), solution.subs(constant, c))


def solk_F_tension(tension, curvature):
    """f3 on k_F = c / B: zero by (f3)."""
    return Eq(f3(s), tension.rhs.subs(curvature.lhs, curvature.rhs).doit())
