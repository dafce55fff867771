"""Planar branch: (p1)-(p3), the ring and the non-twisted solutions."""

from derive.model import A0, B, B0, C0, K, c, kF, s, tau
from derive.registry import result
from tests.identities import assert_identity, assert_not_identity


def test_planar_equations_are_the_curvature_torsion_equations_at_zero_torsion():
    for planar, general in (("p1", "dif_1"), ("p2", "dif_2"), ("p3", "dif_3")):
        assert_identity(result(general).subs(tau(s), 0).doit() - result(planar))


def test_twisted_planar_curvature_is_constant():
    law = result("ring_curvature")
    assert law.lhs == kF(s) and law.rhs == K
    assert_identity(result("p1").subs(law.lhs, law.rhs).doit())


def test_ring_stiffness_solves_eqB_and_eqBaux():
    stiffness = result("ring").rhs
    assert stiffness.has(A0) and stiffness.has(B0) and stiffness.has(C0)
    assert_identity(result("eqB").lhs.subs(B(s), stiffness).doit() - C0)
    assert_identity(result("eqBaux").subs(B(s), stiffness).doit())
    assert_identity(result("eqB2").subs(B(s), stiffness).doit())


def test_ring_condition_fails_off_the_ring_family():
    assert_not_identity(result("eqBaux").subs(B(s), 1 + s**2).doit())


def test_tension_f3_solves_p2():
    law = result("f3")
    assert_identity(result("p2").subs(law.lhs, law.rhs))


def test_NLeq_is_p3_with_the_tension_times_k_F_squared():
    law = result("f3")
    assert_identity(result("p3").subs(law.lhs, law.rhs).doit() * kF(s) ** 2 - result("NLeq"))


def test_non_twisted_ring_tension_is_B_second_derivative():
    stiffness = result("ring").rhs
    assert_identity(result("f3per").rhs - stiffness.diff(s, 2))


def test_curvature_inverse_to_stiffness_solves_NLeq_with_zero_tension():
    law = result("solk_F")
    assert law.rhs == c / B(s)
    assert_identity(result("NLeq").subs(law.lhs, law.rhs).doit())
    assert result("solk_F_tension").rhs == 0


def test_constant_curvature_on_varying_stiffness_does_not_solve_NLeq():
    assert_not_identity(result("NLeq").subs({kF(s): K, B(s): 1 + s / 3}).doit())
