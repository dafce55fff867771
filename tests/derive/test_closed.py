"""The closed-rod branch (derive/closed.py): each step checked on its own terms, and planted faults refused."""
import pytest
from sympy import Matrix, Rational, Symbol, expand, simplify, sqrt, zeros

from derive import closed
from derive.jacobi import ROTATION, Fb, Fn
from derive.model import B, K, M3, cross, f3, kF, s, xi
from derive.registry import lineage, result


def test_the_second_order_strain_is_minus_w_cross_w_prime():
    """exp(eps W): Q^T Q' = eps w' - eps^2/2 w x w' + ..., w' the space derivative of w = (jac_strain)."""
    from derive.jacobi import eps
    strain = result("closed_strain")
    second = strain.applyfunc(lambda e: expand(e.diff(eps, 2).subs(eps, 0)))
    assert expand(second + cross(ROTATION, result("jac_strain"))) == zeros(3, 1)


def test_the_stationarity_of_the_lagrangian_is_the_moment_balance():
    assert expand(result("closed_stationarity") + result("kir1_b").doit()) == zeros(3, 1)


@pytest.mark.parametrize("change", [lambda force: 0 * force, lambda force: 2 * force, lambda force: -force])
def test_a_missing_or_wrong_multiplier_is_refused(change):
    lagrangian = closed.closed_lagrangian(result("kir1_c"), result("closed_strain"), result("closed_directors"),
                                          change(result("F")))
    with pytest.raises(ValueError, match="moment balance"):
        closed.closed_stationarity(lagrangian, result("kir1_c"), result("kir1_b"))


def test_the_density_matrix_is_symmetric_free_of_xi_with_the_legendre_block():
    density = result("closed_density_matrix")
    assert density.shape == (6, 6) and density == density.T and not density.has(xi(s))
    assert density[3:, 3:] == result("jac_legendre")


def test_the_homogeneous_ring_density_has_the_force_m3_over_r_along_the_axis():
    """On the ring F = Fb b with Fb = K M3 (F2): the u2 u3 coupling M3 K - Fb cancels."""
    ring = result("closed_ring_density")
    assert ring[1, 2] == 0 and ring[0, 2] == 0
    assert not ring.has(s)


def test_the_constraint_is_u_cross_t():
    u = closed.u
    assert result("closed_constraint") == Matrix([u[1], -u[0], 0])


def test_the_spin_is_a_zero_mode_and_a_rigid_rotation_meets_only_the_multiplier():
    assert result("closed_spin_mode") == zeros(3, 1)
    u = closed.u
    assert expand(result("closed_rigid_modes") - cross(Matrix([0, 0, 1]), cross(u, Matrix([Fn(s), Fb(s), f3(s)])))) == zeros(3, 1)


def test_a_wrong_multiplier_in_the_density_breaks_the_rigid_zero_mode():
    wrong = result("closed_density_matrix").subs(f3(s), 2 * f3(s))
    operator = closed.closed_jacobi_operator(wrong)
    with pytest.raises(ValueError, match="rigid rotation"):
        closed.closed_rigid_modes(operator, result("closed_constraint"), result("frenet_rotation"))


def test_a_wrong_moment_coupling_breaks_the_spin_zero_mode():
    wrong = result("closed_density_matrix").copy()
    wrong[2, 3] = wrong[3, 2] = B(s) * kF(s)  # B k_F / 2 derived
    with pytest.raises(ValueError, match="spin"):
        closed.closed_spin_mode(closed.closed_jacobi_operator(wrong), result("closed_constraint"), wrong,
                                result("frenet_rotation"))


def test_only_modes_0_and_1_meet_the_closure_constraint_on_the_ring():
    constraint = result("closed_ring_constraint")
    for k in (2, 3, -2, 7):
        assert constraint.subs(closed.mode, k) == zeros(3, 3)
    for k in (0, 1, -1):
        assert constraint.subs(closed.mode, k) != zeros(3, 3)


def test_each_mode_threshold_is_where_the_mode_matrix_turns_singular_and_indefinite():
    modes = result("closed_ring_modes")
    thresholds = result("closed_ring_thresholds").rhs
    assert thresholds == sqrt(closed.mode ** 2 - 1)
    any_c = Symbol("c", positive=True)
    for k in (2, 3, 5):
        m = thresholds.subs(closed.mode, k)
        at = modes.subs({K: 1, closed.Bh: 1, closed.mode: k})
        assert simplify(at.subs({closed.Ch: any_c, M3: m}).det()) == 0
        for c in (Rational(3, 10), Rational(13, 10), 7):
            assert at.subs({closed.Ch: c, M3: m * Rational(999, 1000)}).is_positive_definite
            assert not at.subs({closed.Ch: c, M3: m * Rational(1001, 1000)}).is_positive_definite


def test_michell_is_sqrt_3_whatever_c():
    assert result("closed_michell").rhs == sqrt(3)
    assert not result("closed_ring_thresholds").has(closed.Ch)


def test_michell_rests_on_the_ring_and_the_strains():
    labels = [step.label for step in lineage("closed_michell")]
    for needed in ("ring", "f3per", "F2", "jac_strain", "kir1_c", "def_xi", "closed_frenet"):
        assert needed in labels
