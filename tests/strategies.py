"""Hypothesis strategies: positive stiffness profiles built directly as SymPy expressions.

Every parameter is a bounded rational (integers over 100), so there are no NaNs, infinities or
subnormals, and each family is bounded below by 0.2 on [0, LENGTH] (tests/test_strategies.py proves
it for every draw by interval arithmetic).
"""
import math

from hypothesis import strategies as st
from sympy import Rational, cos, exp, sin

from derive.model import s

LENGTH = 10


def _rationals(low, high, denominator=100):
    return st.integers(int(low * denominator), int(high * denominator)).map(lambda n: Rational(n, denominator))


def _bounded_coefficients(count, budget=Rational(8, 10)):
    """`count` rationals whose absolute values add up to at most `budget`."""
    return st.lists(_rationals(-1, 1), min_size=count, max_size=count).map(
        lambda xs: [x * budget / max(1, sum(abs(y) for y in xs)) for x in xs])


polynomials = st.integers(1, 4).flatmap(_bounded_coefficients).map(
    lambda coefficients: 1 + sum(a * (s / LENGTH) ** (k + 1) for k, a in enumerate(coefficients)))

fourier_series = st.tuples(st.integers(1, 3).flatmap(lambda n: _bounded_coefficients(2 * n)), _rationals(0.1, 1.5)).map(
    lambda args: 1 + sum(args[0][2 * k] * cos((k + 1) * args[1] * s) + args[0][2 * k + 1] * sin((k + 1) * args[1] * s)
                         for k in range(len(args[0]) // 2)))

# the depths add up to at most 0.8, so B >= 0.2 even where spots overlap
soft_spots = st.lists(st.tuples(_rationals(0.05, 0.4), _rationals(0, LENGTH), _rationals(0.3, 2)), min_size=1, max_size=3).map(
    lambda spots: 1 - sum(depth * Rational(8, 10) / max(Rational(8, 10), sum(d for d, _, _ in spots))
                          * exp(-((s - centre) / width) ** 2) for depth, centre, width in spots))

# a e^(b s / L) >= a / e on [0, L]: a >= 0.55 keeps it above 0.2
exponentials = st.tuples(_rationals(0.55, 2), _rationals(-1, 1)).map(lambda ab: ab[0] * exp(ab[1] * s / LENGTH))

rationals = st.tuples(_rationals(0, 2), _rationals(0, 2)).map(lambda ab: (1 + ab[0] * s / LENGTH) / (1 + ab[1] * s / LENGTH))

stiffness_profiles = st.one_of(polynomials, fourier_series, soft_spots, exponentials, rationals)


def nonconstant(profile):
    return profile.diff(s) != 0


nonconstant_profiles = stiffness_profiles.filter(nonconstant)


# Changes of units for the metamorphic tests: lengths multiplied by lambda, forces by phi (so moments by
# phi lambda, stiffnesses by phi lambda^2); decades drawn uniformly, the 0.002 among them.
unit_changes = st.tuples(st.floats(-1.5, 1.5), st.floats(-3.0, 3.0)).map(lambda exponents: (10.0 ** exponents[0], 10.0 ** exponents[1]))

# k_F(0) of an elastica on its way to the straight rod (either sign)
small_curvatures = st.tuples(st.floats(-6.0, -2.0), st.sampled_from([1.0, -1.0])).map(lambda e: e[1] * 10.0 ** e[0])

# amplitude of a stiffness 1 + a sin(omega s) whose homogenised value is sqrt(1 - a^2) (harmonic mean)
oscillation_amplitudes = _rationals(0.1, 0.5).map(float)
# a change of units: a factor m 10^e with 1 <= m < 10, from 10^-30 to 10^30 (tests/simulate/units.py)
def unit_factors(low=-30, high=30):
    return st.tuples(st.integers(low, high - 1), st.floats(1, 10, exclude_max=True)).map(lambda em: em[1] * 10.0 ** em[0])

# an isolated Gaussian bump or dip that is not deep, B = 1 + a exp(-((s - c) / w)^2) on a rod of length L, as
# (L, c / L, u, a): the test takes w between one fine spacing of the feature scan and min(1, L / 100), log-uniform in u
narrow_gaussians = st.tuples(st.sampled_from([10.0, 130.0, 1e3, 1e4]), st.floats(0.05, 0.95), st.floats(0.0, 1.0),
                             st.floats(-0.45, 2.0).filter(lambda a: abs(a) >= 1e-3))

# a bump or a dip narrower than any sampling, on the fig2c helix (L = 130): (width, height, sign, place), the width
# log-uniform from 1e-4 to 0.05 length units, the height log-uniform from 1e-7 to 90 % of B (a low bump hides
# where a high one cannot), the place a fraction of [60, 70] (the test moves it off every dyadic grid by an
# irrational fraction of the width)
sub_sampling_features = st.tuples(st.floats(-4.0, -1.3).map(lambda e: 10.0 ** e), st.floats(-7.0, math.log10(0.9)).map(lambda e: 10.0 ** e),
                                  st.sampled_from([1, -1]), st.floats(0.0, 1.0))
