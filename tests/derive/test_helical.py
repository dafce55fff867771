"""Helical branch: Lancret helices, the force, the circular helix and x(0)."""
from sympy import Derivative, Matrix, Rational, Symbol, atan, sin

from derive.helical import lancret_frame
from derive.model import B, M3, alpha, beta, f1, f2, f3, kF, kappa0, s, tau, tau0, theta
from derive.registry import result
from tests.identities import assert_identity, assert_not_identity


def _lancret(expr):
    law = result("lan2")
    return expr.subs(law.lhs, law.rhs)


def test_eq_B1_is_dif_1_over_beta_on_lancret_helices():
    assert_identity(_lancret(result("dif_1")).doit() / beta - result("eq_B1"))


def test_f3_2_solves_dif_2_on_lancret_helices():
    law = result("f3_2")
    assert_identity(_lancret(result("dif_2")).subs(law.lhs, law.rhs).doit())


def test_eq_B2_is_dif_3_minus_eq_B1():
    law = result("f3_2")
    dif_3 = _lancret(result("dif_3")).subs(law.lhs, law.rhs).doit()
    assert_identity(dif_3 - result("eq_B1") - result("eq_B2"))


def test_constant_B_tau_solves_eq_B2_and_reduces_eq_B1_to_aux5():
    assert result("sol1") == Derivative(B(s) * tau(s), s)
    on_branch = {tau(s): Symbol("m") / B(s)}
    assert_identity(result("eq_B2").subs(on_branch).doit())
    assert_identity((result("eq_B1") - result("aux5")).subs(on_branch).doit())


def test_generalized_helix_solves_aux5_with_zero_tension_and_lancret_curvature():
    torsion, curvature = result("tf_1"), result("kf_1")
    assert torsion.rhs == M3 / B(s) and curvature.rhs == beta * M3 / B(s)
    assert_identity(result("aux5").subs(torsion.lhs, torsion.rhs).doit())
    assert result("f3Zero").rhs == 0


def test_force_change_of_basis_preserves_its_length():
    force = result("F_frenet")
    assert_identity(force.dot(force) - (f1(s) ** 2 + f2(s) ** 2 + f3(s) ** 2))


def test_force_on_the_generalized_helix_vanishes():
    assert result("F2_on_helix") == Matrix([0, 0, 0])
    assert_identity(result("F2")[0] + Derivative(B(s) * kF(s), s))


def test_circular_helix_residual_vanishes_only_for_constant_stiffness():
    residual = result("Blinha")
    assert_identity(residual + 2 * kappa0 * tau0 * Derivative(B(s), s))
    assert_identity(residual.subs(B(s), Rational(3, 2)).doit())
    assert_not_identity(residual.subs(B(s), 1 + s / 7).doit())


def test_lancret_frame_satisfies_frenet_serret_at_the_axis_angle():
    tangent, normal, binormal = (lancret_frame()[:, i] for i in range(3))
    turning = {Derivative(theta(s), s): kF(s) / sin(alpha)}
    angle = result("helix_axis_angle")
    assert angle.rhs == atan(beta)
    helix = {alpha: atan(kF(s) / tau(s))}
    assert_identity((tangent.diff(s).subs(turning) - kF(s) * normal).subs(helix))
    assert_identity((normal.diff(s).subs(turning) + kF(s) * tangent - tau(s) * binormal).subs(helix))
    assert_identity((binormal.diff(s).subs(turning) + tau(s) * normal).subs(helix))


def _x0(curvature, moment, stiffness):
    value = result("X0").rhs.subs({kF(0): curvature, M3: moment, B(0): stiffness})
    return float(value)


def test_initial_radius_reproduces_the_papers_values():
    assert abs(_x0(Rational(24, 100), Rational(5, 100), 1) - 4) < 0.01  # Fig. 2a, 2b: x(0) ~ 4
    b0 = 1 + sin(Rational(2)) / 10
    assert abs(_x0(Rational(22, 100), Rational(5, 100), b0) - 4.36) < 0.005  # Fig. 2c


def test_initial_radius_is_the_circular_helix_radius_for_constant_stiffness():
    curvature, torsion = Rational(3, 10), Rational(1, 10)
    assert abs(_x0(curvature, torsion, 1) - float(curvature / (curvature**2 + torsion**2))) < 1e-14
