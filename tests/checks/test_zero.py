"""The layered zero test: each layer decides what it can, and says so."""
from sympy import Derivative, Rational, cos, exp, sin

from checks.zero import all_zero, is_zero
from derive.model import B, kF, s, xi


def test_structural_layer_decides_identical_forms():
    assert is_zero(B(s) - B(s)).method == "structural"


def test_expand_layer_decides_the_product_rule():
    verdict = is_zero(Derivative(B(s) * kF(s), s) - Derivative(B(s), s) * kF(s) - B(s) * Derivative(kF(s), s))
    assert verdict.zero is True and verdict.method == "expand"


def test_trig_layer_uses_pythagoras():
    verdict = is_zero(sin(xi(s)) ** 2 * B(s) + cos(xi(s)) ** 2 * B(s) - B(s))
    assert verdict.zero is True and verdict.method == "trig"


def test_numeric_layer_decides_identities_the_rewrites_miss():
    verdict = is_zero(sin(2 * xi(s)) - 2 * sin(xi(s)) * cos(xi(s)))
    assert verdict.zero is True and verdict.method.startswith("numeric (50 digits")


def test_numeric_layer_proves_a_difference():
    verdict = is_zero(sin(2 * xi(s)) - sin(xi(s)) * cos(xi(s)))
    assert verdict.zero is False and verdict.residual > 1e-3


def test_a_residual_far_below_its_terms_is_undecided_not_zero():
    tiny = Rational(1, 10**30)  # survives only as a 1e-30 remainder of O(1) terms
    verdict = is_zero(sin(2 * xi(s)) - 2 * sin(xi(s)) * cos(xi(s)) + tiny * B(s))
    assert verdict.zero is None


def test_a_small_term_that_survives_the_rewrites_is_nonzero():
    tiny = Rational(1, 10**30)
    assert is_zero((1 + tiny) * exp(B(s)) - exp(B(s))).zero is False


def test_one_nonzero_component_makes_the_vector_nonzero():
    assert all_zero([B(s) - B(s), B(s) * kF(s)]).zero is False


def test_the_numeric_layer_has_no_absolute_floor():
    """Small terms that do not cancel are not zero, whatever their size: the test is relative to their magnitudes."""
    from checks.zero import numeric_layer

    assert numeric_layer(Rational(1, 10 ** 45) * (1 + s ** 2)).zero is False
    assert numeric_layer(Rational(1, 10 ** 45) * B(s) * (1 + s ** 2)).zero is False
