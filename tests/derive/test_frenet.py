"""(def_xi), (sf1)-(sf3), (hel_k1)-(hel_k3)."""
from sympy import Matrix, eye

from derive.model import cross, k1, k2, k3, moving_derivative, s
from derive.registry import result
from tests.identities import assert_identity


def test_directors_are_an_orthonormal_right_handed_frame():
    R = result("def_xi")
    assert_identity(R.T * R - eye(3))
    assert_identity(R.det() - 1)


def test_frenet_serret_keep_the_frame_orthonormal():
    t_rate, n_rate, b_rate = result("sf1"), result("sf2"), result("sf3")
    # skew-symmetry of the rate matrix: t'.t = n'.n = b'.b = 0, t'.n + n'.t = 0, ...
    rates = Matrix.hstack(n_rate, b_rate, t_rate)  # columns n', b', t' on (n, b, t)
    assert_identity(rates + rates.T)


def test_twist_components_reproduce_every_director_derivative():
    R, rotation = result("def_xi"), result("frenet_rotation")
    twist = R * Matrix([result(f"hel_k{i}").rhs for i in (1, 2, 3)])  # k on (n, b, t)
    for i in range(3):
        director = R[:, i]
        assert_identity(moving_derivative(director, rotation).doit() - cross(twist, director))


def test_twist_laws_are_for_k1_k2_k3():
    assert [result(f"hel_k{i}").lhs for i in (1, 2, 3)] == [k1(s), k2(s), k3(s)]
