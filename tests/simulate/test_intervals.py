"""The positivity proofs decide by behaviour: exact wording and point of each refutation, interior minima, ends.

A profile whose minimum lies inside a piece (cosh, cos, sin, powers, abs, exp of a dip) must be
refuted at its first zero, never proved positive from the values at the ends; a profile that
vanishes exactly at s = L or exactly at a bisection point is refuted there (a zero is not
positive), not left undecided; a root a relative 1e-12 inside or outside [0, L] is told apart.
"""
import math

import pytest

from simulate.scene import formula
from simulate.scene.errors import SceneError
from simulate.scene.expressions import Profile
from simulate.scene.intervals import compile_interval, prove

WHERE = "scene test.toml: [rod] bending"


def _profile(text):
    return Profile(formula.parse(text, {}, WHERE), text, WHERE)


def _refusal(text, length):
    with pytest.raises(SceneError) as refused:
        _profile(text).check_positive(length)
    return str(refused.value)


def _outcome(text, length):
    return prove(compile_interval(formula.parse(text, {}, WHERE)), length, True)


@pytest.mark.parametrize("text, length, expected", [
    ("130 - s", 130, "B is not positive on [0, 130] (first at s = 130, where it is 0)"),  # B(L) = 0 exactly
    ("(s - 130)**2", 130, "B is not positive on [0, 130] (first at s = 130, where it is 0)"),  # touching zero at L
    ("(s - 65)**2 + 0*s", 130, "B is not positive on [0, 130] (first at s = 65, where it is 0)"),  # a bisection point
    ("1 - s", 1, "B is not positive on [0, 1] (first at s = 1, where it is 0)"),
])
def test_an_exact_zero_is_a_decided_refutation_with_its_point(text, length, expected):
    assert _refusal(text, length) == f"{WHERE}: '{text}': {expected}"


def test_a_zero_between_bisection_points_is_located_to_the_resolution():
    message = _refusal("1 - s", 130)  # the point is within 1e-12 L past the root, where B < 0
    assert message.startswith(f"{WHERE}: '1 - s': B is not positive on [0, 130] (first at s = 1, where it is -")
    assert 1 <= _outcome("1 - s", 130).point <= 1 + 130e-12


# (text, length, first zero): each minimum inside [0, L], both ends positive
INTERIOR = [
    ("cosh(s - 2) - 1.1", 4, 2 - math.acosh(1.1)),
    ("cos(s) + 0.9", 4, math.acos(-0.9)),
    ("sin(s) + 0.9", 6, math.pi + math.asin(0.9)),
    ("(s - 2)**2 - 0.01", 4, 1.9),
    ("((s - 2)**2 + 0.01)**0.5 - 0.2", 4, 2 - math.sqrt(0.03)),
    ("0.5 - 1/((s - 2)**2 + 0.5)", 4, 2 - math.sqrt(1.5)),
    ("abs(s - 2) - 0.1", 4, 1.9),
    ("1 - 1.5*exp(-(s - 2)**2)", 4, 2 - math.sqrt(math.log(1.5))),
    ("1 - 1.5*exp(-((s - 50.0005)/1e-4)**2)", 130, 50.0005 - 1e-4 * math.sqrt(math.log(1.5))),
]


@pytest.mark.parametrize("text, length, root", INTERIOR)
def test_a_minimum_inside_a_piece_is_refuted_at_the_first_zero(text, length, root):
    head, point = _refusal(text, length).split(" (first at s = ")
    assert head == f"{WHERE}: '{text}': B is not positive on [0, {length}]"
    assert abs(float(point.split(",")[0]) - root) <= 1e-8 * max(1, root)  # printed to 9 digits
    outcome = _outcome(text, length)
    assert outcome.decided and not outcome.proved
    assert root - 1e-9 * max(1, root) <= outcome.point <= root + 1e-9 * max(1, length)


@pytest.mark.parametrize("text, length, root", INTERIOR)
def test_the_same_minimum_lifted_above_zero_is_proved(text, length, root):
    lifted = f"({text}) + 2"  # every minimum above is at most 1.5 below zero
    assert _outcome(lifted, length).proved
    _profile(lifted).check_positive(length)


@pytest.mark.parametrize("text, length, root", INTERIOR)
def test_both_ends_are_positive_so_only_the_inside_can_refute(text, length, root):
    values = [_outcome(text, 0.0).proved]  # [0, 0]: the left end alone
    expression = formula.to_sympy(formula.parse(text, {}, WHERE))
    values.append(float(expression.subs(formula.symbol(), length)) > 0)
    assert values == [True, True]


def test_a_root_a_relative_1e_12_beyond_the_right_end_is_no_refutation():
    assert _outcome("1 - s", 1 - 1e-12).proved
    assert _outcome("130*(1 + 1e-12) - s", 130).proved
    _profile("1 - s").check_positive(1 - 1e-12)


def test_a_root_a_relative_1e_12_inside_the_right_end_is_refuted_there():
    outcome = _outcome("1 - s", 1 + 1e-12)
    assert outcome.decided and 1 <= outcome.point <= 1 + 2e-12
    outcome = _outcome("130*(1 - 1e-12) - s", 130)
    root = 130 * (1 - 1e-12)
    assert outcome.decided and not outcome.proved and root <= outcome.point <= root + 2 * 130e-12
    assert "B is not positive on [0, 130] (first at s = 130, where it is " in _refusal("130*(1 - 1e-12) - s", 130)


def test_a_root_at_the_left_end_is_refuted_at_zero():
    assert _refusal("s", 130) == f"{WHERE}: 's': B is not positive on [0, 130] (first at s = 0, where it is 0)"
    assert _outcome("s + 1e-12", 130).proved
