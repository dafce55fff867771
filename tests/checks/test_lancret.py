"""The branch off (sol1) in the full equations: random parameters, |F| constant, and T6 on planted faults."""
import mpmath
from hypothesis import assume, given, settings
from sympy import Derivative, Rational, lambdify, sqrt

from checks.solutions import (FAILED, VERIFIED, check_solution, component_residuals, lancret_nonfree, numeric_residuals,
                             verdict)
from checks.theorems import t6_lancret_branches
from derive.model import D, M3, beta, energy, lam, s, s0, u, w
from derive.registry import result as derived
from derive.rewrite import solve_linear
from tests.checks.test_judges_fail import planted, step
from tests.strategies import _rationals

TINY = mpmath.mpf(10) ** -24
SOLUTION = lancret_nonfree()


def _half_width(values):
    """h of (lancret_admissible), or None when there is no inner branch."""
    square = 2 * values[energy] * values[lam] ** 2 * values[M3] ** 2 - 1 - values[beta] ** 2
    return None if square <= 0 else sqrt(square) / (2 * values[energy] * values[lam])


@given(_rationals(1, 40), _rationals(0.01, 2), _rationals(-3, 3), _rationals(0.2, 4), _rationals(0.5, 3))
def test_the_branch_holds_in_a_to_f_wherever_b_is_positive(lambda_, E, centre, ratio, moment):
    values = {lam: lambda_, energy: E, s0: centre, beta: ratio, M3: moment}
    half = _half_width(values)
    assume(half is not None and half > Rational(1, 2))
    points = [float(centre + half * k / 5) for k in (-4, -1, 0, 2, 4)]  # inside the admissible interval
    bending = SOLUTION.stiffness.subs(values)
    assert all(bending.subs(s, p) > 0 for p in points)
    assert numeric_residuals(SOLUTION, bending, constants=values, points=points) < TINY


def _force_on(values, state):
    """|F|^2 from (lancret_force) at a point of a trajectory (w, w'), with w'' from (lancret_first_integral)."""
    first = derived("lancret_first_integral")
    second = solve_linear(first.lhs - first.rhs, Derivative(w(s), (s, 2)))
    squared = sum(c**2 for c in derived("lancret_force")).subs(Derivative(w(s), (s, 2)), second)
    plain = squared.subs(Derivative(w(s), s), "slope").subs(w(s), "value").subs(values)
    return lambdify(("value", "slope"), plain, "mpmath")(*state)


@settings(max_examples=max(4, settings.default.max_examples // 3))  # each draw integrates w at 30 digits
@given(_rationals(1, 20), _rationals(0.05, 1), _rationals(-0.5, 0.5), _rationals(0.5, 3))
def test_the_force_has_one_size_along_any_integrated_branch_for_any_d(lambda_, E, D_value, ratio):
    values = {lam: lambda_, energy: E, D: D_value, beta: ratio, M3: 0}
    a = (1 + ratio**2) / lambda_**2
    with mpmath.workdps(30):
        E_, D_, a_ = (mpmath.mpf(x.p) / x.q for x in (E, D_value, a))
        start = (-D_ - mpmath.sqrt(D_**2 + 8 * E_ * a_)) / (4 * E_)  # the turning point of the branch w < 0
        trajectory = mpmath.odefun(lambda t, y: [y[1], (a_ / y[0] - D_ / 2) / y[0] ** 2], 0, [start, mpmath.mpf(0)])
        sizes = [_force_on(values, trajectory(t)) for t in (0, 1, 2.5, 4)]
        energy_drift = max(abs(trajectory(t)[1] ** 2 - (2 * E_ + D_ / trajectory(t)[0] - a_ / trajectory(t)[0] ** 2))
                           for t in (1, 4))
        ratio_, lambda__ = (mpmath.mpf(x.p) / x.q for x in (ratio, lambda_))
        expected = 2 * E_ * ratio_**2 + lambda__**2 * D_**2 / 4  # (lancret_force_magnitude)
        assert energy_drift < mpmath.mpf(10) ** -25  # the trajectory is a solution of (lancret_energy)
        assert max(abs(size - expected) for size in sizes) < mpmath.mpf(10) ** -24


def test_the_branch_is_verified_and_a_wrong_member_fails():
    assert all(row["status"] == VERIFIED for row in check_solution(SOLUTION))
    from checks.solutions import Solution

    off = Solution("B = lambda u (M3 - u)^3", "", "helix", SOLUTION.curvature, SOLUTION.torsion, SOLUTION.tension, M3,
                   SOLUTION.stiffness * (M3 - sqrt(derived("lancret_closed_form").rhs)), beta)
    assert verdict("off the branch", component_residuals(off))["status"] == FAILED


def test_t6_steps_fail_on_planted_faults():
    assert t6_lancret_branches()["status"] == VERIFIED
    row = t6_lancret_branches(planted("lancret_separation", lambda e: e.func(e.lhs, e.rhs * 2)))
    assert step(row, "holds for every u on B = lambda u") == "NO"
    row = t6_lancret_branches(planted("lancret_B_of_w", lambda e: e.func(e.lhs, e.rhs * w(s))))
    assert step(row, "times a factor free of derivatives") == "NO"
    row = t6_lancret_branches(planted("lancret_first_integral", lambda e: e.func(e.lhs + w(s), e.rhs)))
    assert step(row, "differentiates back to (lancret_w_ode)") == "NO"
    row = t6_lancret_branches(planted("lancret_energy", lambda e: e.func(e.lhs, e.rhs + 1 / w(s) ** 3)))
    assert step(row, "(lancret_energy) differentiates back") == "NO"
    row = t6_lancret_branches(planted("eq_B1", lambda e: e + u(s)))
    assert step(row, "linear in B'") == "NO"
