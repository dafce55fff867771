"""Appendix A, each step checked as a consequence by plain expansion (not the step's own route)."""
import pytest
from sympy import Derivative, cos, sin

from derive.model import C, M3, k1, k2, k3, s, tau, xi
from derive.registry import result
from tests.identities import assert_identity

TWIST_RATE = {Derivative(xi(s), s): M3 / C(s) - tau(s)}


def _forces():
    return {result("f1r").lhs: result("f1r").rhs, result("f2r").lhs: result("f2r").rhs}


@pytest.mark.parametrize("label", ["ar", "br", "cr", "dr", "er", "fr"])
def test_frenet_substitution_leaves_no_director_twist(label):
    derived = result(label)
    assert not derived.has(k1(s)) and not derived.has(k2(s)) and not derived.has(k3(s))
    original = result(label[0])
    substitution = {result(f"hel_k{i}").lhs: result(f"hel_k{i}").rhs for i in (1, 2, 3)}
    assert_identity(original.subs(substitution) - derived)


@pytest.mark.parametrize("label, component", [("f1r", "er"), ("f2r", "dr")])
def test_force_laws_solve_the_moment_components(label, component):
    assert_identity(result(component).subs(_forces()).doit().subs(TWIST_RATE))


@pytest.mark.parametrize("label, component", [("eq_A", "ar"), ("eq_B", "br")])
def test_combinations_are_the_force_components_with_f1_f2_eliminated(label, component):
    assert_identity(result(component).subs(_forces()).doit() - result(label))


def test_dif1r_and_dif2r_are_rotations_of_eq_A_eq_B():
    A, B_ = result("eq_A"), result("eq_B")
    assert_identity(sin(xi(s)) * A + cos(xi(s)) * B_ - result("dif1r"))
    assert_identity(-cos(xi(s)) * A + sin(xi(s)) * B_ - result("dif2r"))
    # and the rotation is invertible: eq_A, eq_B vanish when dif1r, dif2r do
    assert_identity(sin(xi(s)) * result("dif1r") - cos(xi(s)) * result("dif2r") - A)


def test_dif3r_is_cr_with_f1_f2_eliminated():
    assert_identity(result("cr").subs(_forces()).doit() - result("dif3r"))


def test_curvature_torsion_equations_do_not_involve_twisting_stiffness_or_xi():
    for label in ("dif_1", "dif_2", "dif_3"):
        assert not result(label).has(C(s)) and not result(label).has(xi(s))
        assert result(label) == result(label.replace("_", "") + "r")
