"""The elastica branch: (NLeq) read in v = B k_F, its force and first integral, and the inverse family
put back into the full component equations (a)-(f)."""
from sympy import Derivative, Function, cos, expand, sin, simplify, symbols

from derive import elastica
from derive.model import B, f1, f2, f3, k1, k2, k3, kF, s, theta
from derive.registry import result

GEOMETRY = {Derivative(elastica.X(s), s): cos(theta(s)), Derivative(elastica.Y(s), s): sin(theta(s)),
            Derivative(theta(s), s): kF(s)}


def _on_curve(expr, rounds=4):
    """Evaluate derivatives, replacing X', Y', theta' by cos(theta), sin(theta), k_F, until none is left."""
    for _ in range(rounds):
        expr = expr.doit().subs(GEOMETRY)
    return expand(expr)


def test_nleq_divided_by_the_square_of_the_curvature_is_the_conservation_form():
    form = result("elastica_nleq")
    assert simplify((result("NLeq") / kF(s) ** 2 - form).doit()) == 0


def test_the_planar_force_and_its_constant_size():
    force = result("elastica_force")
    v = B(s) * kF(s)
    assert simplify((force[0] + Derivative(v, s)).doit()) == 0 and force[1] == 0
    assert simplify((force[2] - Derivative(v, (s, 2)) / kF(s)).doit()) == 0
    assert result("elastica_first_integral").lhs == elastica.force_size


def test_the_energy_of_eulers_elastica_is_constant_on_the_pendulum():
    energy = result("elastica_energy").rhs
    B0 = symbols("B_0", positive=True)
    rate = energy.diff(s).subs(Derivative(theta(s), (s, 2)), (elastica.Fx * sin(theta(s)) - elastica.Fy * cos(theta(s))) / B0)
    assert simplify(rate) == 0


def test_the_inverse_family_solves_the_full_equations_a_to_f_for_any_target():
    """B = (v0 + F_x Y - F_y X)/k_F with directors = Frenet frame (xi = 0), k = (0, k_F, 0) and
    f = (F . n, 0, F . t): every one of (a)-(f) vanishes along the target curve."""
    stiffness = result("inverse_stiffness").rhs
    moment = _on_curve(stiffness * kF(s))
    normal = -_on_curve(moment.diff(s))  # F . n = -v'
    tangent = _on_curve(_on_curve(moment.diff(s)).diff(s) / kF(s))  # F . t = v'' / k_F
    state = {k1(s): 0, k2(s): kF(s), k3(s): 0, f1(s): normal, f2(s): 0, f3(s): tangent, B(s): stiffness}
    for label in "abcdef":
        value = _on_curve(result(label).subs(state))
        assert simplify(value) == 0, (label, value)


def test_the_start_force_recovers_the_family_constants():
    stiffness = result("inverse_stiffness").rhs
    v = _on_curve(stiffness * kF(s))
    at_start = {elastica.X(s): 0, elastica.Y(s): 0, theta(s): 0}
    first = _on_curve(v.diff(s)).subs(at_start)
    second = _on_curve(_on_curve(v.diff(s)).diff(s)).subs(at_start).subs(kF(s), kF(0))
    fx = result("inverse_force_x").rhs.subs(elastica.START_RATES[1], second)
    fy = result("inverse_force_y").rhs.subs(elastica.START_RATES[0], first)
    assert simplify(fx - elastica.Fx) == 0 and simplify(fy - elastica.Fy) == 0


def test_a_wrong_solution_of_the_y_equation_is_refused():
    y = Function("y", real=True)
    wrong = Derivative(Derivative(y(s), s) / kF(s), s) + 2 * kF(s) * y(s)
    try:
        elastica.inverse_y_solution(wrong)
    except ValueError as error:
        assert "does not solve" in str(error)
    else:
        raise AssertionError("a wrong equation was accepted")


def test_the_helix_design_energy_vanishes_on_the_lancret_closed_form():
    from sympy import sqrt

    from derive.inverse import q
    from derive.model import D, lam

    square = result("lancret_closed_form").rhs  # w^2 on the D = 0 closed form
    torsion = 1 / (lam * square)  # (lancret_torsion_of_w)
    relation = result("inverse_helix_energy")
    value = (relation.lhs - relation.rhs).subs(q(s), 1 / sqrt(torsion)).subs(D, 0).doit()
    assert simplify(value) == 0


def test_the_free_standing_design_is_tf_1_read_backwards():
    from derive.model import M3, tau

    assert result("inverse_helix_free").rhs == M3 / tau(s)
