"""Appendix A: from the Frenet-substituted system (ar)-(fr) to the curvature-torsion equations."""
from sympy import Derivative, Eq, cos, sin

from .law import PAPER_ROD
from .model import B, M3, f1, f2, kF, s, tau, xi
from .rewrite import abbreviate, collect_angle, pythagoras, solve_linear
from .statics import torsional_moment

BENDING_MOMENT = B(s) * kF(s)  # B k_F, the magnitude of the bending moment
BINORMAL_FORCE = M3 * kF(s) - B(s) * kF(s) * tau(s)  # [M3 k_F - B k_F tau_F], F . b by (F2)
UNITS = (BINORMAL_FORCE, BENDING_MOMENT)


def units(law):
    """The sums kept whole: (F2)'s binormal force and B k_F on the paper's rod, B1 k_F and B2 k_F on another."""
    return UNITS if law == PAPER_ROD else law.bending_moments()


def _frenet_twist(*hel_k):
    return {law.lhs: law.rhs for law in hel_k}


def ar(component_a, *hel_k):
    """(a) with k1, k2, k3 from (hel_k1)-(hel_k3) (ar)."""
    return component_a.subs(_frenet_twist(*hel_k))


br = cr = dr = er = fr = ar  # each of (b)-(f) is substituted the same way


def twist_rate(component_fr):
    """xi' = M3 / C - tau_F, from the first integral C (xi' + tau_F) = M3 of (fr)."""
    law = torsional_moment(component_fr)
    return Eq(Derivative(xi(s), s), solve_linear(law.lhs - law.rhs, Derivative(xi(s), s)))


def _force_component(equation, unknown, component_fr, law):
    value, restore = abbreviate(solve_linear(equation, unknown(s)), law.bending_moments())
    rate = twist_rate(component_fr)
    value = restore(value.doit()).subs(rate.lhs, rate.rhs)
    return Eq(unknown(s), collect_angle(value, xi(s)))


def f1r(component_er, component_fr, law=PAPER_ROD):
    """f1 from (er), using C (xi' + tau_F) = M3 (f1r); on a general law C (xi' + tau_F - kh3) = M3(s) (f1r_gen)."""
    return _force_component(component_er, f1, component_fr, law)


def f2r(component_dr, component_fr, law=PAPER_ROD):
    """f2 from (dr), using C (xi' + tau_F) = M3 (f2r); on a general law C (xi' + tau_F - kh3) = M3(s) (f2r_gen)."""
    return _force_component(component_dr, f2, component_fr, law)


def _eliminate_forces(equation, f1_law, f2_law, law, rates=()):
    substituted = equation.subs({f1_law.lhs: f1_law.rhs, f2_law.lhs: f2_law.rhs})
    abbreviated, restore = abbreviate(substituted, units(law))
    value = abbreviated.doit()
    for rate in rates:  # xi', then M3(s)': on the paper's rod xi' cancels and M3 is constant
        value = value.subs(rate.lhs, rate.rhs)
    return value, restore


def eq_A(component_ar, f1_law, f2_law, law=PAPER_ROD, *rates):
    """(ar) with f1, f2 from (f1r), (f2r) and their derivatives (eq_A); on a general law with xi', M3' from `rates` (eq_A_gen)."""
    value, restore = _eliminate_forces(component_ar, f1_law, f2_law, law, rates)
    return restore(collect_angle(value, xi(s)))


def eq_B(component_br, f1_law, f2_law, law=PAPER_ROD, *rates):
    """(br) with f1, f2 from (f1r), (f2r) and their derivatives (eq_B); on a general law with xi', M3' from `rates` (eq_B_gen)."""
    value, restore = _eliminate_forces(component_br, f1_law, f2_law, law, rates)
    return restore(collect_angle(value, xi(s)))


def _combine(first, first_weight, second, second_weight, law):
    sums = [unit for unit in units(law) if unit.is_Add]  # expand opens sums, not products: only those kept whole
    abbreviated, restore = abbreviate(first * first_weight + second * second_weight, sums)
    return restore(pythagoras(abbreviated, xi(s)))


def dif1r(combination_A, combination_B, law=PAPER_ROD):
    """sin xi (eq_A) + cos xi (eq_B) (dif1r): the binormal force balance; xi stays on a general law (dif1r_gen)."""
    return _combine(combination_A, sin(xi(s)), combination_B, cos(xi(s)), law)


def dif2r(combination_A, combination_B, law=PAPER_ROD):
    """-cos xi (eq_A) + sin xi (eq_B) (dif2r): the normal force balance; xi stays on a general law (dif2r_gen)."""
    return _combine(combination_A, -cos(xi(s)), combination_B, sin(xi(s)), law)


def dif3r(component_cr, f1_law, f2_law, law=PAPER_ROD):
    """(cr) with f1, f2 from (f1r), (f2r) (dif3r); on a general law (dif3r_gen)."""
    value, restore = _eliminate_forces(component_cr, f1_law, f2_law, law)
    return restore(pythagoras(value, xi(s)))


def restate(equation):
    """The appendix result, as the main text states it (dif_1 = dif1r, ...)."""
    return equation
