"""The scene-expression tree (simulate.scene.formula) agrees with SymPy, and keeps SymPy off the start-up path."""
import subprocess
import sys
from pathlib import Path

import mpmath
import numpy
from hypothesis import given, settings
from sympy import lambdify

from derive.model import s
from simulate.scene.expressions import Profile
from simulate.scene.formula import (degree, derivative, from_sympy, mpmath_function, numpy_function, parse, symbol,
                                    to_sympy, to_text)
from tests.strategies import LENGTH, stiffness_profiles

ROOT = Path(__file__).resolve().parents[2]
POINTS = numpy.linspace(0.0, LENGTH, 101)


@settings(max_examples=150, deadline=None)
@given(stiffness_profiles)
def test_the_tree_evaluates_a_profile_and_its_derivatives_as_sympy_does(expr):
    profile = Profile(expr, str(expr), "test")
    for order in range(3):
        exact = lambdify(s, expr.diff(s, order), "numpy")(POINTS) * numpy.ones_like(POINTS)
        scale = max(1.0, float(numpy.max(numpy.abs(exact))))
        assert numpy.max(numpy.abs(profile(POINTS, order) - exact)) <= 1e-12 * scale, order


@settings(max_examples=60, deadline=None)
@given(stiffness_profiles)
def test_the_tree_round_trips_through_sympy_and_evaluates_at_thirty_digits(expr):
    tree = from_sympy(expr)
    assert (to_sympy(tree) - expr).simplify() == 0
    with mpmath.workdps(30):
        ours = mpmath_function(tree)(mpmath.mpf(3) / 7)
        theirs = expr.subs(s, mpmath.mpf(3) / 7).evalf(30)
        assert abs(ours - mpmath.mpf(str(theirs))) <= mpmath.mpf(10) ** -26 * max(1, abs(ours))


def test_extended_precision_is_kept_and_constants_are_exact():
    tree = parse("1 + 0.1*sin(0.04*s + 2)", {}, "test")
    assert tree == parse("1 + sin(s/25 + 2)/10", {}, "test")  # decimals are read as exact rationals
    values = numpy_function(tree)(numpy.linspace(0, 10, 5, dtype=numpy.longdouble))
    assert values.dtype == numpy.longdouble
    assert degree(parse("3 - 2*s/7", {}, "test")) == 1 and degree(parse("s*s", {}, "test")) == 2
    assert degree(parse("sin(s)", {}, "test")) is None and degree(parse("exp(2)*pi", {}, "test")) == 0


def _modules_after(want):
    code = ("import sys, rods; scene = rods.load('scenes/fig2c.toml'); "
            f"rods.compute(scene, want={want!r}); print('sympy' in sys.modules)")
    found = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    return found.stdout.strip()


def test_neither_a_centerline_nor_a_derivative_of_b_imports_sympy():
    assert _modules_after(["centerline"]) == "False"  # parse, prove B > 0, integrate: no SymPy
    assert _modules_after(["force"]) == "False"  # B' and B'' are taken on the tree (formula.derivative)


def _agree_with_sympy(tree, expr, points, orders=3):
    """The tree's derivatives against SymPy's, relative to the size of SymPy's values."""
    node = tree
    for order in range(1, orders + 1):
        node = derivative(node)
        theirs = numpy_function(from_sympy(expr.diff(symbol(), order)))(points)
        mine = numpy_function(node)(points)
        scale = max(float(numpy.max(numpy.abs(theirs))), 1e-300)
        assert float(numpy.max(numpy.abs(mine - theirs))) <= 1e-12 * scale, (to_text(node), order)


@settings(max_examples=150, deadline=None)
@given(stiffness_profiles)
def test_derivatives_on_the_tree_are_sympys(profile):
    tree = from_sympy(profile.subs(s, symbol()))
    _agree_with_sympy(tree, to_sympy(tree), POINTS)


def test_every_function_has_its_chain_rule():
    points = numpy.linspace(0.05, 2.95, 59) + 0.013  # away from the kink of abs at s = 1.5
    for text in ("2 + tan(0.3*s)*log(1 + s)", "sqrt(1 + s**2)*cosh(0.1*s) + tanh(s) + sinh(s/3)",
                 "1 + abs(s - 1.5)**3 + abs(s - 1.5)", "(1 + s)**(-2.5)*exp(-s/10) + s**pi", "1/(3 + cos(2*pi*s)*sin(s))"):
        tree = parse(text, {}, "test")
        _agree_with_sympy(tree, to_sympy(tree), points)
    assert derivative(parse("7 + 0*s", {}, "test")) == ("number", 0)
    assert derivative(parse("s*s*s", {}, "test")) == parse("3*s**2", {}, "test")  # like terms and powers gathered
