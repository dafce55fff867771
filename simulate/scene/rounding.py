"""A bound on the rounding error of a scene expression evaluated in float64 (running error analysis).

`bounded_function(node)` gives s -> (value, bound): the value computed in the order numpy_function
computes it, and an upper bound on |value - exact value at s| (s itself taken as exact). Each
operation adds the rounding of its own result (UNIT relative for + - * /, FUNCTION_ULPS ulp for the
elementary functions) to what its inputs' errors can move it by over the whole interval they allow
(exp(a) expm1(e), not exp(a) e), so the bound holds to every order, not only to the first. It is
what an equilibrium verdict compares a residual with: a residual inside the bound is zero to rounding.
"""
import math
from fractions import Fraction

import numpy

UNIT = 2.0 ** -53  # unit roundoff of float64
FUNCTION_ULPS = 4  # numpy's sin, cos, exp, log, ... (SIMD paths included) err by at most 4 ulp


def _rounded(value, ulps=0.5):
    """The rounding of one operation's result: `ulps` units in the last place (2 UNIT |value| per ulp)."""
    return 2 * ulps * UNIT * numpy.abs(value)


def _constant(node):
    kind = node[0]
    if kind == "number":
        value = float(node[1])
        return value, 0.0 if Fraction(value) == node[1] else _rounded(value)
    if kind == "float":
        return node[1], 0.0
    value = math.pi if kind == "pi" else math.e
    return value, _rounded(value)


def _power(base, error, exponent):
    """(base ** exponent, bound) for an integer or constant exponent, as numpy_function computes it."""
    size = numpy.abs(base)
    if exponent == Fraction(1, 2):
        value = numpy.sqrt(base)
        moved = numpy.minimum(numpy.sqrt(error), error / numpy.maximum(numpy.sqrt(size), 1e-300))
        return value, moved + _rounded(value)
    if exponent.denominator == 1 and exponent >= 0:
        n = int(exponent)
        value = base ** n
        return value, (size + error) ** n - size ** n + _rounded(value, FUNCTION_ULPS)
    if exponent.denominator == 1:  # 1 / base ** n
        n = -int(exponent)
        denominator = base ** n
        low = numpy.maximum(size - error, 0.0) ** n
        value = 1.0 / denominator
        # |1/(b + d)^n - 1/b^n| <= 1/(|b| - e)^n - 1/|b|^n, and the rounding of b^n and of the quotient
        with numpy.errstate(divide="ignore"):
            moved = numpy.where(low > 0, 1.0 / low - 1.0 / size ** n, numpy.inf)
        return value, moved + _rounded(value, FUNCTION_ULPS + 1)
    p = float(exponent)
    value = base ** p
    low, high = numpy.maximum(size - error, 0.0), size + error
    slope = numpy.abs(p) * numpy.maximum(low ** (p - 1), high ** (p - 1)) if p != 1 else 1.0
    moved = numpy.where((low > 0) | (p >= 1), slope * error, numpy.inf)
    return value, moved + _rounded(value, FUNCTION_ULPS + 1)  # and p's own rounding, about |log b| UNIT |value|


def _applied(name, inner, error):
    """(f(inner), bound) for the functions of simulate.scene.formula.FUNCTIONS."""
    if name in ("sin", "cos", "tanh", "abs"):  # 1-Lipschitz
        value = {"sin": numpy.sin, "cos": numpy.cos, "tanh": numpy.tanh, "abs": numpy.abs}[name](inner)
        return value, numpy.minimum(error, 2.0) + _rounded(value, FUNCTION_ULPS)
    if name == "exp":
        value = numpy.exp(inner)
        return value, value * numpy.expm1(error) + _rounded(value, FUNCTION_ULPS)
    if name in ("sinh", "cosh"):
        value = numpy.sinh(inner) if name == "sinh" else numpy.cosh(inner)
        return value, numpy.cosh(numpy.abs(inner) + error) * error + _rounded(value, FUNCTION_ULPS)
    if name == "log":
        value = numpy.log(inner)
        ratio = error / numpy.abs(inner)
        with numpy.errstate(divide="ignore", invalid="ignore"):
            moved = numpy.where(ratio < 1, -numpy.log1p(-ratio), numpy.inf)
        return value, moved + _rounded(value, FUNCTION_ULPS)
    if name == "tan":
        value = numpy.tan(inner)
        room = numpy.cos(inner) ** 2 - 2 * error - 4 * UNIT  # cos^2 on [a - e, a + e] stays above this
        with numpy.errstate(divide="ignore", invalid="ignore"):
            moved = numpy.where(room > 0, error / room, numpy.inf)
        return value, moved + _rounded(value, FUNCTION_ULPS)
    if name in ("sign", "heaviside"):  # from derivatives of abs: exact away from the jump, unbounded across it
        value = numpy.sign(inner) if name == "sign" else numpy.heaviside(inner, 0.5)
        return value, numpy.where(numpy.abs(inner) > error, 0.0, numpy.inf)
    raise ValueError(f"no rounding bound for {name}")


def bounded_function(node):
    """s -> (value, bound) for a formula node, in float64 (see the module docstring)."""
    kind = node[0]
    if kind in ("number", "float", "pi", "E"):
        value, error = _constant(node)
        return lambda s: (value, error)
    if kind == "s":
        return lambda s: (s, 0.0)
    if kind in ("add", "mul"):
        parts = [bounded_function(n) for n in node[1]]

        def combined(s):
            value, error = parts[0](s)
            for part in parts[1:]:
                other, other_error = part(s)
                if kind == "add":
                    value, error = value + other, error + other_error
                else:
                    error = numpy.abs(value) * other_error + numpy.abs(other) * error + error * other_error
                    value = value * other
                error = error + _rounded(value)
            return value, error
        return combined
    if kind == "pow":
        base, exponent = bounded_function(node[1]), node[2]
        if exponent[0] != "number":  # a constant such as pi: as numpy_function takes it, a float
            from .formula import numeric_constant

            exponent = ("number", Fraction(numeric_constant(exponent)))
        return lambda s: _power(*base(s), exponent[1])
    if kind == "apply":
        inner = bounded_function(node[2])
        return lambda s: _applied(node[1], *inner(s))
    inner = bounded_function(node[1])  # delta: 0 away from the kink
    return lambda s: (0.0 * inner(s)[0], 0.0)
