"""The Lancret branch off (sol1): each step says what the branch is, checked here by other means."""
from sympy import Derivative, Rational, Symbol, expand, simplify, sqrt

from derive.model import B, D, M3, beta, energy, lam, s, s0, tau, u, w
from derive.registry import lineage, result
from rods.cli import main


def test_the_separated_eq_b1_integrates_to_b_lambda_u_m3_minus_u_squared():
    stiffness = result("lancret_B").rhs
    assert expand(stiffness - lam * u(s) * (M3 - u(s)) ** 2) == 0
    # B'/B of that B, with tau_F = u / B, makes (eq_B1) vanish for every u
    eq_B1 = result("eq_B1").subs(tau(s), u(s) / B(s)).subs(B(s), stiffness).doit()
    assert simplify(eq_B1) == 0


def test_the_torsion_and_stiffness_in_w():
    assert expand(result("lancret_B_of_w").rhs - lam * (M3 - w(s)) * w(s) ** 2) == 0
    assert expand(result("lancret_torsion_of_w").rhs * lam * w(s) ** 2) == 1


def test_the_w_equation_is_lambda2_w3_w_w3_plus_2_w1_w2_plus_1_plus_beta2_w1():
    w1, w2, w3 = (Derivative(w(s), (s, k)) for k in (1, 2, 3))
    stated = lam**2 * w(s) ** 3 * (w(s) * w3 + 2 * w1 * w2) + (1 + beta**2) * w1
    assert expand(result("lancret_w_ode") - stated) == 0


def test_both_first_integrals_differentiate_back_to_the_equation():
    first, energy_law = result("lancret_first_integral"), result("lancret_energy")
    w1 = Derivative(w(s), s)
    assert expand(first.lhs.diff(s) * lam**2 * w(s) ** 2 - result("lancret_w_ode")) == 0
    assert expand(energy_law.rhs - (2 * energy + D / w(s) - (1 + beta**2) / (lam**2 * w(s) ** 2))) == 0
    # along any w with w'^2 = rhs, differentiating gives 2 w' w'' = rhs', i.e. the first integral
    second = expand(energy_law.rhs.diff(s) / (2 * w1))
    assert simplify(w(s) ** 2 * second - (1 + beta**2) / (lam**2 * w(s)) + D / 2) == 0


def test_the_closed_form_solves_the_energy_relation_at_d_zero():
    square = result("lancret_closed_form").rhs
    assert expand(square - ((1 + beta**2) / (2 * energy * lam**2) + 2 * energy * (s - s0) ** 2)) == 0
    root = sqrt(square)
    relation = root.diff(s) ** 2 - result("lancret_energy").rhs.subs(D, 0).subs(w(s), root)
    assert simplify(relation) == 0


def test_the_quadrature_inverts_w_prime_and_starts_at_a_turning_point():
    quadrature, turning = result("lancret_quadrature"), result("lancret_turning_point")
    integral = quadrature.rhs
    (variable, lower, upper) = integral.limits[0]
    assert upper == w(s) and lower == turning[0]
    assert simplify(result("lancret_energy").rhs.subs(w(s), lower)) == 0  # w' = 0 there
    dsdw = integral.function.subs(variable, w(s))
    assert simplify(dsdw**2 * result("lancret_energy").rhs - 1) == 0


def test_the_force_is_beta_w_prime_n_plus_k_f_w_b_and_has_a_constant_size():
    force = result("lancret_force")
    assert expand(force[0] - beta * Derivative(w(s), s)) == 0
    assert simplify(force[1] - beta / (lam * w(s) ** 2) * w(s)) == 0  # k_F w
    # f3 from (f3_2): (B tau_F)''/tau_F + tau_F (M3 - B tau_F), with B tau_F = u = M3 - w
    torsion = 1 / (lam * w(s) ** 2)
    assert simplify(force[2] - (-Derivative(w(s), (s, 2)) / torsion + torsion * w(s))) == 0
    assert expand(result("lancret_force_magnitude").rhs - (2 * energy * beta**2 + lam**2 * D**2 / 4)) == 0


def test_without_torsional_moment_tau_is_proportional_to_b_to_minus_two_thirds():
    positive = Symbol("U", positive=True)  # u > 0 wherever B = lambda u^3 > 0
    stiffness = result("lancret_untwisted").rhs.subs(u(s), positive)
    ratio = simplify(positive / stiffness / stiffness ** Rational(-2, 3))
    assert not ratio.has(positive) and ratio == lam ** Rational(-1, 3)


def test_the_admissible_half_width_is_where_w_reaches_m3():
    half = result("lancret_admissible").rhs
    square = result("lancret_closed_form").rhs
    assert simplify(square.subs(s, s0 + half) - M3**2) == 0


def test_explain_walks_the_branch_back_to_the_statics(capsys):
    assert main(["derive", "--explain", "lancret_energy"]) == 0
    out = capsys.readouterr().out
    for label in ("(lancret_first_integral)", "(lancret_w_ode)", "(lancret_B)", "(eq_B2)", "(eq_B1)", "(kir1_b)"):
        assert label in out
    assert [step.label for step in lineage("lancret_closed_form")][-1] == "lancret_closed_form"



def test_on_the_closed_form_the_tangent_turns_by_exactly_pi_about_the_axis():
    from sympy import atan, integrate, oo, pi, sin, symbols

    E_, lam_, beta_ = symbols("E lambda beta", positive=True)
    positive = {energy: E_, lam: lam_, beta: beta_}
    square = result("lancret_closed_form").rhs.subs(positive)
    turning = beta_ / (lam_ * square) / sin(atan(beta_))  # theta' = k_F / sin(alpha), k_F = beta / (lambda w^2)
    assert simplify(integrate(turning.subs(s0, 0), (s, -oo, oo)) - pi) == 0
