"""Helpers for tests that assert a symbolic identity."""

from checks.zero import all_zero, components


def assert_identity(expression, seed=0):
    """The expression (or every component) is identically zero."""
    verdict = all_zero(components(expression) if not isinstance(expression, list) else expression, seed)
    assert verdict.zero is True, f"not an identity ({verdict.method}, residual {verdict.residual:.3g}): {expression}"


def assert_not_identity(expression, seed=0):
    verdict = all_zero(components(expression) if not isinstance(expression, list) else expression, seed)
    assert verdict.zero is False, f"unexpectedly zero ({verdict.method}): {expression}"
