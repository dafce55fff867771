"""The judges of the derivations beyond the paper verify the derivation and fail on planted wrong expressions.

Each counterexample is a derived result with one plausible mistake (a sign, a factor, a term
left out, the wrong root, the moment balance with d3 held fixed); the step of the row that
covers it must say NO and the row must read failed.
"""
import pytest
from sympy import Derivative, Eq, Integral, Matrix, Rational, eye, sqrt

from checks import beyond
from checks.solutions import FAILED, VERIFIED
from derive import jacobi
from derive.model import D, M3, beta, kF, lam, s, tau, theta, w
from derive.registry import result as derived
from tests.checks.test_judges_fail import planted, step


@pytest.fixture(scope="module")
def rows():
    return {row["name"]: row for row in beyond.check_beyond()}


def test_every_derivation_beyond_the_paper_is_verified_step_by_step(rows):
    assert len(rows) == len(beyond.JUDGES)
    for row in rows.values():
        assert row["status"] == VERIFIED, row
        assert "[NO]" not in row["detail"] and "[?]" not in row["detail"]


def test_the_numeric_rows_state_residuals_far_below_their_thresholds(rows):
    for row in rows.values():
        if row["max_residual"] is not None:
            assert row["max_residual"] < 1e-5 * float(row["threshold"]), row


def _tangent_fixed_system():
    """jac_system rederived with the moment balance perturbed on the unperturbed d3 (a real slip)."""
    balance = jacobi.jac_moment_balance(derived("kir1_c"), derived("F"), derived("dis"), eye(3))
    return jacobi.jac_system(derived("jac_moment"), derived("jac_force"), balance, derived("jac_position"))


def test_the_jacobi_row_fails_when_d3_is_held_fixed_in_the_moment_balance():
    wrong = _tangent_fixed_system()
    row = beyond.check_jacobi(planted("jac_system", lambda a: wrong))
    assert row["status"] == FAILED and step(row, "(jac_system)") == "NO" and step(row, "(jac_frenet)") == "ok"


@pytest.mark.parametrize("change", [
    lambda a: a + Matrix(12, 12, lambda i, j: tau(s) if (i, j) == (0, 1) else 0),  # a wrong turning of the frame
    lambda a: a.subs(M3, 2 * M3),
    lambda a: Matrix.vstack(a[:9, :], -a[9:, :]),  # delta M' with the wrong sign
])
def test_the_jacobi_row_fails_on_a_wrong_frenet_system(change):
    row = beyond.check_jacobi(planted("jac_frenet", change))
    assert row["status"] == FAILED and step(row, "(jac_frenet)") == "NO" and step(row, "(jac_system)") == "ok"
    assert step(row, "(jac_straight)") == "ok"


@pytest.mark.parametrize("change", [
    lambda a: a + Matrix(10, 10, lambda i, j: tau(s) if (i, j) == (0, 1) else 0),
    lambda a: Matrix.vstack(a[:7, :], -a[7:, :]),
])
def test_the_jacobi_row_fails_on_a_wrong_straight_system(change):
    row = beyond.check_jacobi(planted("jac_straight", change))
    assert row["status"] == FAILED and step(row, "(jac_straight)") == "NO" and step(row, "(jac_frenet)") == "ok"


@pytest.mark.parametrize("change", [
    lambda e: Eq(e.lhs, 2 * e.rhs),
    lambda e: Eq(e.lhs, e.rhs ** 2),  # the square root left out
    lambda e: Eq(e.lhs, e.rhs * (1 + Rational(1, 10) ** 12)),  # wrong at the 12th digit
])
def test_the_half_width_row_fails_on_a_wrong_half_width(change):
    row = beyond.check_lancret_half_width(planted("lancret_admissible", change))
    assert row["status"] == FAILED and step(row, "is M3^2 at s0 -+ h") == "NO"


def test_the_half_width_row_fails_when_b_stays_positive_beyond_the_edges():
    square = planted("lancret_B_of_w", lambda e: Eq(e.lhs, lam * (M3 - w(s)) ** 2 * w(s) ** 2))  # never negative
    row = beyond.check_lancret_half_width(square)
    assert row["status"] == FAILED and step(row, "B < 0 at s0 -+ 11h/10") == "NO"
    assert step(row, "is M3^2 at s0 -+ h") == "ok" and step(row, "> 0 at s0") == "ok"


def test_the_quadrature_row_fails_on_the_other_turning_point_or_a_wrong_integrand():
    other = planted("lancret_quadrature", lambda e: Eq(e.lhs, Integral(e.rhs.function,
                                                                       (e.rhs.limits[0][0], derived("lancret_turning_point")[1], w(s)))))
    assert step(beyond.check_lancret_quadrature(other), "lower limit is the turning point") == "NO"
    doubled = planted("lancret_quadrature", lambda e: Eq(e.lhs, Integral(2 * e.rhs.function, e.rhs.limits[0])))
    row = beyond.check_lancret_quadrature(doubled)
    assert row["status"] == FAILED and step(row, "s - s0 equals the integral") == "NO"


@pytest.mark.parametrize("change", [
    lambda e: Eq(e.lhs, e.rhs + lam**2 * D**2 / 4),  # the D term doubled: only D != 0 shows it
    lambda e: Eq(e.lhs, e.rhs.subs(beta, 2 * beta)),
])
def test_the_force_magnitude_row_fails_on_a_wrong_constant(change):
    row = beyond.check_lancret_force(planted("lancret_force_magnitude", change))
    assert row["status"] == FAILED and step(row, "is the constant of (lancret_force_magnitude)") == "NO"


@pytest.mark.parametrize("label, change, words", [
    ("elastica_angle", lambda e: Eq(e.lhs, -e.rhs), "(elastica_angle)"),
    ("elastica_force", lambda e: Matrix([-e[0], e[1], e[2]]), "(elastica_force)"),
    ("elastica_force", lambda e: Matrix([e[0], e[1], e[2] * kF(s) ** 2]), "(elastica_force)"),
    ("elastica_first_integral", lambda e: Eq(e.lhs, e.rhs.args[0] + e.rhs.args[1] * kF(s) ** 2), "(elastica_first_integral)"),
    ("elastica_tension", lambda e: Eq(e.lhs, e.rhs.subs(theta(s), -theta(s))), "(elastica_tension)"),
    ("elastica_energy", lambda e: Eq(e.lhs, e.rhs - 2 * e.rhs.args[-1]), "(elastica_energy)"),
])
def test_the_elastica_row_fails_on_each_wrong_identity(label, change, words):
    row = beyond.check_elastica(planted(label, change))
    assert row["status"] == FAILED and step(row, words) == "NO"


@pytest.mark.parametrize("label, change", [
    ("inverse_force_x", lambda e: Eq(e.lhs, e.rhs * kF(0) ** 2)),
    ("inverse_force_y", lambda e: Eq(e.lhs, -e.rhs)),
])
def test_the_starting_force_row_fails_on_a_wrong_force(label, change):
    row = beyond.check_inverse_force(planted(label, change))
    assert row["status"] == FAILED and step(row, f"({label})") == "NO"


def test_the_helix_stiffness_row_fails_on_a_wrong_stiffness_or_energy_relation():
    from derive.inverse import q

    # (a factor on q^3 would only rescale lambda, E and D: still a member of the family)
    extra = planted("inverse_helix_stiffness", lambda e: Eq(e.lhs, e.rhs + q(s)))
    row = beyond.check_inverse_helix(extra)
    assert row["status"] == FAILED and step(row, "(eq_B1) holds") == "NO"
    # (nor is the outer branch w = -q / sqrt(lambda) a counterexample: it is the family with D of the other sign)
    outer = planted("inverse_helix_stiffness", lambda e: Eq(e.lhs, M3 * q(s) ** 2 + q(s) ** 3 / sqrt(lam)))
    assert beyond.check_inverse_helix(outer)["status"] == VERIFIED
    # (doubling D or E is no counterexample either: both are free constants of the family)
    energy = planted("inverse_helix_energy", lambda e: Eq(e.lhs, e.rhs.subs(beta, 2 * beta)))
    row = beyond.check_inverse_helix(energy)
    assert row["status"] == FAILED and step(row, "(eq_B2) holds") == "NO" and step(row, "(eq_B1) holds") == "ok"
    free = planted("inverse_helix_free", lambda e: Eq(e.lhs, e.rhs * 2))
    assert step(beyond.check_inverse_helix(free), "(tf_1) holds") == "NO"


def test_a_derivative_in_a_planted_result_is_refused_not_evaluated_wrongly():
    with pytest.raises(ValueError, match="holds more than"):
        beyond._evaluator(Derivative(w(s), s) + w(s), [w(s)])
