"""Is an expression identically zero?  Decided in layers, each verdict naming the layer.

structural -> expand -> cancel (common denominator) -> trig (sin^2 = 1 - cos^2) -> numeric: seeded
random smooth functions for every undefined function, random rationals for every symbol,
evaluated with mpmath at 50 digits at several points.  A numeric 'zero' is strong evidence, a
numeric 'nonzero' is a proof; in between the answer is None (undecided).
"""
import random
from dataclasses import dataclass

import mpmath
from sympy import Add, Derivative, Dummy, Lambda, MatrixBase, Rational, cos, exp, expand, fraction, lambdify, sin, together
from sympy.core.function import AppliedUndef
from sympy.functions.elementary.trigonometric import TrigonometricFunction

from derive.model import s

DIGITS = 50
POINTS = 5


@dataclass(frozen=True)
class ZeroTest:
    zero: object  # True, False or None (undecided)
    method: str
    residual: float = 0.0  # largest |value| seen by the numeric layer


def _pythagoras_all(expr):
    """Every sin(x)^n with n >= 2 rewritten through sin^2 = 1 - cos^2, then expanded."""
    def lower(power):
        angle, exponent = power.base.args[0], int(power.exp)
        return (1 - cos(angle) ** 2) ** (exponent // 2) * sin(angle) ** (exponent % 2)

    is_sine_power = lambda e: e.is_Pow and isinstance(e.base, sin) and e.exp.is_Integer and e.exp >= 2
    return expand(expr.replace(is_sine_power, lower))


def _symbolic_layers(expr):
    if expr == 0:
        return "structural"
    expanded = expand(expr.doit())
    if expanded == 0:
        return "expand"
    numerator = expand(fraction(together(expanded))[0])
    if numerator == 0:
        return "cancel"
    if numerator.has(TrigonometricFunction) and _pythagoras_all(numerator) == 0:
        return "trig"
    return None


def concrete_functions(expr, rng):
    """A smooth, positive stand-in (seeded rationals) for each undefined function in expr."""
    stand_ins = {}
    for applied in sorted(expr.atoms(AppliedUndef), key=str):
        function = applied.func
        if function in stand_ins:
            continue
        a, b, w, p, q = (Rational(rng.randint(1, 60), 20) for _ in range(5))
        stand_ins[function] = Lambda(s, 2 + a + b / 3 * sin(w * s + p) + q / 5 * exp(-((s - a) ** 2)))
    return stand_ins


def concrete_symbols(expr, rng):
    return {symbol: Rational(rng.randint(7, 90), 37) for symbol in sorted(expr.free_symbols - {s}, key=str)}


def _value_of(key, stand_ins):
    """A function evaluating the stand-in of f(a) or of d^n f/ds^n at s."""
    if isinstance(key, Derivative):
        function, order = stand_ins[key.expr.func], key.derivative_count
        return lambdify(s, function(s).diff(s, order), "mpmath")
    value = stand_ins[key.func](*key.args)
    return lambdify(s, value, "mpmath")


def numeric_values(expr, seed=0, points=POINTS, digits=DIGITS):
    """(values, scales) of expr at random points, with seeded stand-ins for functions and symbols.

    The expression's terms are evaluated with every f(s), f(0) and f^(n)(s) as a number, so the
    stand-ins are never expanded into the expression.
    """
    rng = random.Random(seed)
    expanded = expand(expr.doit())
    stand_ins = concrete_functions(expanded, rng)
    constants = concrete_symbols(expanded, rng)
    keys = sorted(expanded.atoms(Derivative) | expanded.atoms(AppliedUndef), key=str)
    placeholders = {key: Dummy(f"v{i}") for i, key in enumerate(keys)}
    plain = expanded.xreplace(placeholders).subs(constants)
    terms = list(Add.make_args(plain))
    evaluate_terms = lambdify([s] + list(placeholders.values()), terms, "mpmath")
    values, scales = [], []
    with mpmath.workdps(digits):
        evaluators = [_value_of(key, stand_ins) for key in keys]
        for _ in range(points):
            point = mpmath.mpf(rng.randint(5, 95)) / 40
            parts = evaluate_terms(point, *(evaluate(point) for evaluate in evaluators))
            values.append(abs(mpmath.fsum(parts)))
            scales.append(mpmath.fsum(abs(part) for part in parts))
    return values, scales


def numeric_layer(expr, seed=0, points=POINTS, digits=DIGITS):
    values, scales = numeric_values(expr, seed, points, digits)
    method = f"numeric ({digits} digits, {points} points)"
    worst = max(values)
    # relative to the sum of the terms' magnitudes only: an absolute floor would call small terms zero
    if all(v <= mpmath.mpf(10) ** (10 - digits) * sc for v, sc in zip(values, scales)):
        return ZeroTest(True, method, float(worst))
    if any(v > mpmath.mpf(10) ** (-digits // 3) * sc for v, sc in zip(values, scales)):
        return ZeroTest(False, method, float(worst))
    return ZeroTest(None, method, float(worst))


def is_zero(expr, seed=0):
    """Layered zero test of a scalar expression."""
    layer = _symbolic_layers(expr)
    if layer:
        return ZeroTest(True, layer)
    return numeric_layer(expr, seed)


LAYERS = ("structural", "expand", "cancel", "trig")


def all_zero(components, seed=0):
    """Layered zero test of every component; the verdict is the deepest layer needed."""
    results = [is_zero(component, seed) for component in components]
    if any(r.zero is False for r in results):
        bad = [r for r in results if r.zero is False]
        return ZeroTest(False, bad[0].method, max(r.residual for r in bad))
    if any(r.zero is None for r in results):
        return ZeroTest(None, next(r.method for r in results if r.zero is None), max(r.residual for r in results))
    deepest = max(results, key=lambda r: LAYERS.index(r.method) if r.method in LAYERS else len(LAYERS))
    return ZeroTest(True, deepest.method, max(r.residual for r in results))


def components(obj):
    """A printed or derived result as a list of expressions that vanish (Eq -> lhs - rhs)."""
    if isinstance(obj, MatrixBase):
        return list(obj)
    if hasattr(obj, "lhs") and hasattr(obj, "rhs"):
        return [obj.lhs - obj.rhs]
    return [obj]
