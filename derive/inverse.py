"""The stiffness that makes a given generalized helix an equilibrium (not in the paper).

Free standing, (tf_1) read backwards: B = M3 / tau_F for any tau_F > 0. Off that branch the
Lancret family has tau_F = 1 / (lambda w^2) (lancret_torsion_of_w); with q = tau_F^(-1/2) the
inner branch has w = q / sqrt(lambda), and the energy relation (lancret_energy) becomes
q^2 q'^2 = 2 E lambda q^2 + D lambda^(3/2) q - (1 + beta^2): linear in 2 E lambda and D lambda^(3/2),
so whether a target torsion lies on the family is a linear least-squares question.
"""
from sympy import Derivative, Eq, Function, expand, solve, sqrt

from .model import B, lam, s, w

q = Function("q", positive=True)  # tau_F^(-1/2)


def inverse_helix_free(torsion):
    """(tf_1) solved for B: B = M3 / tau_F (inverse_helix_free)."""
    (stiffness,) = solve(torsion.lhs - torsion.rhs, B(s))
    return Eq(B(s), stiffness)


def _inner_w(torsion_of_w):
    """w = q / sqrt(lambda) on the inner branch (w > 0), checked against (lancret_torsion_of_w)."""
    value = q(s) / sqrt(lam)
    if expand(torsion_of_w.rhs.subs(w(s), value) - 1 / q(s) ** 2) != 0:
        raise ValueError("w = q / sqrt(lambda) does not give tau_F = q^(-2)")
    return value


def inverse_helix_energy(energy_relation, torsion_of_w):
    """(lancret_energy) in q = tau_F^(-1/2), times lambda q^2 (inverse_helix_energy)."""
    value = _inner_w(torsion_of_w)
    rate = Derivative(w(s), s)
    substituted = (energy_relation.lhs - energy_relation.rhs).subs(rate, value.diff(s)).subs(w(s), value)
    scaled = expand(substituted * lam * q(s) ** 2)
    square = Derivative(q(s), s) ** 2 * q(s) ** 2
    if scaled.coeff(Derivative(q(s), s), 2) != q(s) ** 2:
        raise ValueError("the energy relation is not quadratic in q'")
    return Eq(square, expand(square - scaled))


def inverse_helix_stiffness(stiffness_of_w, torsion_of_w):
    """(lancret_B_of_w) with w = q / sqrt(lambda): B = (M3 - q / sqrt(lambda)) q^2 (inverse_helix_stiffness)."""
    return Eq(B(s), expand(stiffness_of_w.rhs.subs(w(s), _inner_w(torsion_of_w))))


