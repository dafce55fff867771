"""(a)-(f) and (k3): checked against an independent lab-frame computation."""
from sympy import Function, Matrix, cos, sin

from derive.model import B, C, M3, f1, f2, f3, k1, k2, k3, s
from derive.registry import result
from tests.identities import assert_identity

# A director frame given in the lab by three Euler angles (z-x-z), unknown functions of s.
phi, theta, psi = (Function(name, real=True)(s) for name in ("phi", "theta_e", "psi"))


def _rotation(axis, angle):
    c, sn = cos(angle), sin(angle)
    if axis == "z":
        return Matrix([[c, -sn, 0], [sn, c, 0], [0, 0, 1]])
    return Matrix([[1, 0, 0], [0, c, -sn], [0, sn, c]])


FRAME = _rotation("z", phi) * _rotation("x", theta) * _rotation("z", psi)  # columns d1, d2, d3
D = [FRAME[:, i] for i in range(3)]
DD = [di.diff(s) for di in D]
TWIST = {k1(s): DD[1].dot(D[2]), k2(s): DD[2].dot(D[0]), k3(s): DD[0].dot(D[1])}


def _lab(components):
    return sum((components[i] * D[i] for i in range(3)), Matrix([0, 0, 0]))


def test_director_derivatives_are_k_cross_d_in_the_lab():
    twist = _lab([TWIST[k1(s)], TWIST[k2(s)], TWIST[k3(s)]])
    for di, ddi in zip(D, DD):
        assert_identity(ddi - twist.cross(di))


def test_force_balance_components_are_projections_of_the_lab_derivative():
    force_rate = _lab([f1(s), f2(s), f3(s)]).diff(s)
    for label, director in zip("abc", D):
        assert_identity(force_rate.dot(director) - result(label).subs(TWIST))


def test_moment_balance_components_are_projections_of_the_lab_equation():
    moment = _lab([B(s) * TWIST[k1(s)], B(s) * TWIST[k2(s)], C(s) * TWIST[k3(s)]])
    residual = moment.diff(s) - _lab([f1(s), f2(s), f3(s)]).cross(D[2])
    for label, director in zip("def", D):
        assert_identity(residual.dot(director) - result(label).subs(TWIST).doit())


def test_vector_equations_have_three_components_each():
    for label in ("kir1_a", "kir1_b", "kir1_c", "F", "dis"):
        assert result(label).shape == (3, 1)


def test_constitutive_law_uses_bending_for_d1_d2_and_twisting_for_d3():
    moment = result("kir1_c")
    assert moment[0] == B(s) * k1(s) and moment[1] == B(s) * k2(s) and moment[2] == C(s) * k3(s)


def test_twist_density_makes_the_torsional_moment_constant():
    law = result("k3")
    assert_identity(C(s) * law.rhs - M3)
    assert_identity(result("f").subs(law.lhs, law.rhs).doit())
