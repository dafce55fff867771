"""The second-variation branch: each step's result, computed by derive/jacobi.py, checked on its own terms."""
from sympy import Derivative, Function, Matrix, diag, expand, simplify, symbols, zeros

from derive import jacobi
from derive.model import B, C, M3, kF, k1, k2, k3, s, tau, xi
from derive.registry import derivation, lineage, result


def test_the_variation_of_the_twist_vector_is_the_derivative_of_the_rotation():
    assert result("jac_twist") == Matrix([Derivative(w, s) for w in jacobi.ROTATION])


def test_the_strain_variation_vanishes_for_a_rotation_fixed_in_space():
    """w = a fixed in space has director components a . d_i, whose derivative is (w x k)_i."""
    strain = result("jac_strain")
    twist = Matrix([k1(s), k2(s), k3(s)])
    rigid = {Derivative(w, s): value for w, value in zip(jacobi.ROTATION, Matrix(jacobi.ROTATION).cross(twist))}
    assert expand(strain.subs(rigid).doit()) == zeros(3, 1)


def test_the_legendre_matrix_is_the_stiffness_and_is_positive_exactly_for_positive_b_and_c():
    legendre = result("jac_legendre")
    assert legendre == diag(B(s), B(s), C(s))
    b, c = symbols("b c", positive=True)
    assert legendre.subs({B(s): b, C(s): c}).is_positive_definite


def test_the_system_is_linear_with_the_kinematic_half_first():
    system = result("jac_system")
    assert system.shape == (12, 12)
    assert result("jac_clamped") == Matrix.vstack(zeros(6, 6), Matrix.eye(6))
    # delta F and delta M never feed w' through anything but K^{-1} delta M
    assert system[0:3, 6:9] == zeros(3, 3) and system[0:3, 9:12] == diag(1 / B(s), 1 / B(s), 1 / C(s))


def test_the_frenet_matrix_is_free_of_the_twist_angle_and_agrees_with_the_director_matrix_at_xi_zero():
    frenet = result("jac_frenet")
    assert not frenet.has(xi(s))
    Fn, Fb = jacobi.Fn(s), jacobi.Fb(s)
    from derive.model import f1, f2
    director = result("jac_system").subs({k1(s): 0, k2(s): kF(s), k3(s): M3 / C(s), f1(s): Fn, f2(s): Fb})
    turning = (M3 / C(s) - tau(s)) * Matrix([[0, -1, 0], [1, 0, 0], [0, 0, 0]])
    assert (frenet - director - diag(*([turning] * 4))).applyfunc(simplify) == zeros(12, 12)


def test_the_straight_matrix_drops_exactly_the_axial_pair():
    straight = result("jac_straight")
    assert straight.shape == (10, 10)
    kept = [i for i in range(12) if i not in jacobi.AXIAL]
    assert straight == result("jac_frenet").subs(kF(s), 0).extract(kept, kept)


def test_the_straight_step_refuses_a_system_where_the_axial_pair_is_coupled():
    coupled = result("jac_frenet").copy()
    coupled[5, 0] = 1
    try:
        jacobi.jac_straight(coupled)
    except ValueError as error:
        assert "not constant" in str(error)
    else:
        raise AssertionError("a coupled axial unknown was dropped")


def test_the_branch_starts_from_the_papers_statics():
    labels = [step.label for step in lineage("jac_frenet")]
    for needed in ("F", "kir1_c", "dis", "def_xi", "hel_k1", "hel_k2", "k3", "twist_rate", "F_frenet"):
        assert needed in labels
    from derive.registry import parts
    owner = parts()
    jacobi_part = [label for label in derivation() if owner[label] == owner["jac_frenet"]]
    assert jacobi_part[-1] == "jac_clamped"
