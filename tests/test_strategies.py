"""The strategies keep their promise: every drawn profile is at least 0.2 on [0, LENGTH], proved."""
from hypothesis import given

from simulate.scene.formula import from_sympy
from simulate.scene.intervals import compile_interval, prove
from tests.strategies import LENGTH, s, stiffness_profiles


@given(stiffness_profiles)
def test_every_drawn_profile_is_at_least_a_fifth_on_the_rod(profile):
    outcome = prove(compile_interval(from_sympy(profile - 0.1999)), LENGTH, positive=True)  # >= 0.2, to rounding
    assert outcome.proved, (profile, outcome)


def test_the_soft_spot_that_once_broke_the_promise_is_caught_by_the_proof():
    from sympy import Rational, exp

    deep = 1 - Rational(4, 10) * exp(-((s - 10) / Rational(3, 10)) ** 2) * 3
    assert not prove(compile_interval(from_sympy(deep - 0.2)), LENGTH, positive=True).proved
