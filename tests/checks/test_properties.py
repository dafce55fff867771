"""Properties over random stiffness profiles (tests/strategies.py), checked at 30 digits."""
import mpmath
from hypothesis import example, given
from sympy import Derivative, Rational, S, exp, lambdify, sin

from checks.solutions import Solution, component_residuals, numeric_residuals, paper_solutions
from checks.zero import all_zero
from derive.model import A0, B, B0, C0, K, M3, beta, c, kappa0, kF, s, tau, tau0
from derive.registry import result
from tests.strategies import LENGTH, _rationals, nonconstant_profiles, stiffness_profiles

SOLUTIONS = {solution.name: solution for solution in paper_solutions()}
HELIX_CONSTANTS = {kappa0: Rational(6, 25), tau0: Rational(1, 20), M3: Rational(1, 20)}
TINY = mpmath.mpf(10) ** -25


def circular_helix():
    tension = tau0 * (M3 - B(s) * tau0) + Derivative(B(s), (s, 2))  # (dif_2) solved for f3
    return Solution("circular helix", "", "helix", kappa0, tau0, tension, M3, lancret_ratio=kappa0 / tau0)


def _steepest_points(bending, count=3):
    """The sample points of [0, LENGTH] where |B'| is largest: where a residual proportional to B' shows."""
    slope = lambdify(s, bending.diff(s), "mpmath")
    grid = [mpmath.mpf(k) * LENGTH / 400 for k in range(1, 400)]
    return tuple(float(p) for p in sorted(grid, key=lambda p: -abs(slope(p)))[:count])


@given(nonconstant_profiles)
@example(1 + s / 10)
@example(1 + sin(s / 25 + 2) / 10)
@example(1 - Rational(4, 10) * exp(-((s - 10) / Rational(3, 10)) ** 2))  # B' negligible away from s = 10
def test_circular_helix_fails_on_every_nonconstant_profile_with_residual_of_Blinha(bending):
    residual = result("dif_1").subs({kF(s): kappa0, tau(s): tau0}).subs(B(s), bending).doit().subs(HELIX_CONSTANTS)
    predicted = (-2 * kappa0 * tau0 * bending.diff(s)).subs(HELIX_CONSTANTS)
    points = _steepest_points(bending)
    with mpmath.workdps(30):
        difference, size = lambdify(s, residual - predicted, "mpmath"), lambdify(s, predicted, "mpmath")
        grid = [mpmath.mpf(k) / 3 for k in range(1, 30)] + [mpmath.mpf(p) for p in points]
        assert max(abs(difference(p)) for p in grid) < TINY
        assert max(abs(size(p)) for p in grid) > mpmath.mpf(10) ** -12
    worst = numeric_residuals(circular_helix(), bending, constants=HELIX_CONSTANTS, points=points)
    assert worst > mpmath.mpf(10) ** -12


@given(_rationals(0.2, 3), stiffness_profiles)
def test_circular_helix_holds_on_every_constant_profile(bending, twisting):
    assert numeric_residuals(circular_helix(), bending, twisting, constants=HELIX_CONSTANTS) < TINY


def test_circular_helix_symbolically_on_a_linear_and_a_periodic_profile():
    for bending in (1 + s / 10, 1 + sin(s / 25 + 2) / 10):
        solution = Solution("circular helix", "", "helix", kappa0, tau0, circular_helix().tension, M3, bending, kappa0 / tau0)
        assert all_zero(component_residuals(solution)).zero is False


@given(stiffness_profiles, stiffness_profiles, _rationals(0.01, 0.2), _rationals(0.5, 8))
def test_generalized_helix_satisfies_every_component_equation(bending, twisting, moment, ratio):
    worst = numeric_residuals(SOLUTIONS["generalized helix"], bending, twisting, {M3: moment, beta: ratio})
    assert worst < TINY


@given(_rationals(0.2, 2), _rationals(-0.3, 0.3), _rationals(-0.3, 0.3), _rationals(-0.3, 0.3), stiffness_profiles)
def test_ring_parameters_give_an_equilibrium(curvature, a0, b0, offset, twisting):
    constants = {K: curvature, A0: a0, B0: b0, C0: curvature**2 * (1 + abs(a0) + abs(b0) + abs(offset)), M3: Rational(1, 20)}
    ring = SOLUTIONS["twisted ring"]
    assert numeric_residuals(ring, ring.stiffness.subs(constants), twisting, constants) < TINY


@given(nonconstant_profiles, _rationals(0.2, 2))
def test_profiles_off_the_ring_family_do_not_hold_a_ring(bending, curvature):
    # B''' + K^2 B' = 0 holds for at most one K when B' != 0: of K and K + 1/2 one is off the family
    def off_family(value):
        condition = bending.diff(s, 3) + value**2 * bending.diff(s)
        with mpmath.workdps(30):
            evaluate = lambdify(s, condition, "mpmath")
            return max(abs(evaluate(mpmath.mpf(p))) for p in _steepest_points(bending)) > mpmath.mpf(10) ** -12

    if not off_family(curvature):
        curvature = curvature + Rational(1, 2)
    assert off_family(curvature)
    ring = Solution("ring on an arbitrary B", "", "planar", K, S.Zero, Derivative(B(s), (s, 2)), M3)
    worst = numeric_residuals(ring, bending, constants={K: curvature, M3: Rational(1, 20)}, points=_steepest_points(bending))
    assert worst > mpmath.mpf(10) ** -12


@given(stiffness_profiles, stiffness_profiles, _rationals(0.05, 1))
def test_curvature_inverse_to_stiffness_is_an_equilibrium_without_torsional_moment(bending, twisting, constant):
    assert numeric_residuals(SOLUTIONS["non-twisted planar k_F = c/B"], bending, twisting, {c: constant}) < TINY


@given(nonconstant_profiles, _rationals(0.05, 1), _rationals(0.01, 0.2))
def test_curvature_inverse_to_stiffness_fails_with_a_torsional_moment(bending, constant, moment):
    twisted = Solution("k_F = c/B with M3 != 0", "", "planar", c / B(s), S.Zero, S.Zero, M3)
    worst = numeric_residuals(twisted, bending, constants={c: constant, M3: moment}, points=(1.1, 3.9, 6.2, 8.8))
    assert worst > mpmath.mpf(10) ** -12


def test_curvature_inverse_to_stiffness_with_a_torsional_moment_holds_on_constant_B():
    twisted = Solution("k_F = c/B with M3 != 0", "", "planar", c / B(s), S.Zero, S.Zero, M3)
    worst = numeric_residuals(twisted, Rational(3, 2), constants={c: Rational(1, 2), M3: Rational(1, 20)})
    assert worst < TINY
