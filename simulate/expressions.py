"""Stiffness profiles from scene text: a whitelisting parser (Python's ast) into SymPy.

Allowed: numbers, `s`, declared parameters, + - * / **, unary minus and the functions of FUNCTIONS.
Anything else (names, attributes, calls of other functions, subscripts, lambdas, ...) raises the
scene error; the text is never executed.
"""
import ast
import math

import numpy
from sympy import Abs, Float, Integer, Rational, Symbol, cos, cosh, count_ops, exp, lambdify, log, pi, sin, sinh, sqrt, tan, tanh

from .errors import SceneError
from .intervals import NotEnclosable, compile_interval, pieces_for, prove

S = Symbol("s", real=True)
FUNCTIONS = {"sin": sin, "cos": cos, "tan": tan, "exp": exp, "log": log, "sqrt": sqrt,
             "sinh": sinh, "cosh": cosh, "tanh": tanh, "abs": Abs}
CONSTANTS = {"pi": pi}
MAX_LENGTH = 2000
MAX_EXPONENT = 64
MAX_DEPTH = 60  # nesting of the expression's syntax tree
MAX_MAGNITUDE_DIGITS = 400  # a constant above 10^400 is refused before it is computed
MAX_OPERATIONS = 5000  # size of a derivative's expression (sympy count_ops)

_BINARY = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
           ast.Div: lambda a, b: a / b, ast.Pow: lambda a, b: a**b}


def exact_number(value, where):
    """An exact SymPy number for a TOML number (decimal floats become their exact decimal)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(where, f"{value!r} is not a number")
    if isinstance(value, float) and not math.isfinite(value):
        raise SceneError(where, f"{value!r} is not a finite number")
    return Integer(value) if isinstance(value, int) else Rational(repr(value)) if abs(value) < 1e300 else Float(value)


def _convert(node, parameters, where):
    if isinstance(node, ast.Expression):
        return _convert(node.body, parameters, where)
    if isinstance(node, ast.Constant):
        return exact_number(node.value, where)
    if isinstance(node, ast.Name):
        if node.id == "s":
            return S
        if node.id in parameters:
            return parameters[node.id]
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        raise SceneError(where, f"unknown name {node.id!r} (use s, pi, a declared parameter or one of {', '.join(FUNCTIONS)})")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        operand = _convert(node.operand, parameters, where)
        return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left, right = _convert(node.left, parameters, where), _convert(node.right, parameters, where)
        if isinstance(node.op, ast.Pow) and not (right.is_number and abs(right) <= MAX_EXPONENT):
            raise SceneError(where, f"exponent {right} is not a number of size at most {MAX_EXPONENT}")
        if isinstance(node.op, ast.Pow) and left.is_number and left != 0 and \
                abs(float(right)) * abs(_log10(left)) > MAX_MAGNITUDE_DIGITS:
            raise SceneError(where, f"a constant overflows: a power beyond 10^{MAX_MAGNITUDE_DIGITS}")
        if isinstance(node.op, ast.Div) and right == 0:
            raise SceneError(where, "division by zero")
        return _bounded(_BINARY[type(node.op)](left, right), where)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
        if node.keywords or len(node.args) != 1:
            raise SceneError(where, f"{node.func.id}() takes exactly one argument")
        return _bounded(FUNCTIONS[node.func.id](_convert(node.args[0], parameters, where)), where)
    text = type(node).__name__
    raise SceneError(where, f"{text} is not allowed in a stiffness expression")


def _bounded(value, where):
    """The value, unless it is a constant beyond 10^MAX_MAGNITUDE_DIGITS in magnitude."""
    if value.is_number and value.is_finite and value != 0 and abs(_log10(value)) > MAX_MAGNITUDE_DIGITS:
        raise SceneError(where, f"a constant overflows: beyond 10^{MAX_MAGNITUDE_DIGITS} in magnitude")
    return value


def _log10(number):
    """log10 |number| of a SymPy number without evaluating a huge power."""
    if number.is_Rational:
        numerator, denominator = abs(int(number.p)), int(number.q)
        return (numerator.bit_length() - denominator.bit_length()) * math.log10(2)
    try:
        magnitude = abs(complex(number))
    except (TypeError, OverflowError):
        return float("inf")
    return math.log10(magnitude) if magnitude else 0.0


def _depth(tree):
    deepest, stack = 0, [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        if depth > MAX_DEPTH:
            break
        stack += [(child, depth + 1) for child in ast.iter_child_nodes(node)]
    return deepest


def parse(text, parameters, where):
    """SymPy expression in s for `text`; `parameters` maps names to SymPy numbers."""
    if not isinstance(text, (str, int, float)) or isinstance(text, bool):
        raise SceneError(where, f"expected an expression in s (a string or a number), got {type(text).__name__}")
    if not isinstance(text, str):
        return exact_number(text, where)
    if len(text) > MAX_LENGTH:
        raise SceneError(where, f"expression longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, ValueError) as error:
        raise SceneError(where, f"{text!r} is not an expression ({error.msg if hasattr(error, 'msg') else error})")
    except (RecursionError, MemoryError):
        raise SceneError(where, "expression nested too deeply") from None
    if _depth(tree) > MAX_DEPTH:
        raise SceneError(where, f"expression nested more than {MAX_DEPTH} levels deep")
    try:
        expr = _convert(tree, parameters, where)
    except (RecursionError, OverflowError, MemoryError) as error:
        raise SceneError(where, f"{text!r} cannot be evaluated ({type(error).__name__})") from None
    if expr.free_symbols - {S}:
        raise SceneError(where, f"{text!r} has free symbols {sorted(map(str, expr.free_symbols - {S}))}")
    return expr


# derivatives of abs: defined except at the kink (NaN there, so that no kernel uses them unnoticed)
NONSMOOTH = {"DiracDelta": lambda x, order=0: numpy.where(numpy.asarray(x) == 0, numpy.nan, 0.0 * numpy.asarray(x)),
             "Heaviside": lambda x, at_zero=0.5: numpy.heaviside(x, at_zero)}


class Profile:
    """A stiffness profile and its first derivatives, evaluated with numpy at any points."""

    def __init__(self, expr, text, where, orders=3, symbol="B"):
        self.expr, self.text, self.where, self.symbol, self.orders = expr, text, where, symbol, orders
        self._derivatives, self._functions, self._mpmath = {0: expr}, {}, {}
        self._enclosures, self._proved = {}, set()

    def derivative(self, order):
        """The order-th derivative as a SymPy expression (computed once, refused when it grows too large)."""
        if order not in self._derivatives:
            if order > self.orders:
                raise ValueError(f"{self.symbol} has derivatives up to order {self.orders} only")
            value = self.derivative(order - 1).diff(S)
            if count_ops(value) > MAX_OPERATIONS:
                raise SceneError(self.where, f"{self.text!r}: {self.derivative_name(order)} grows to more than "
                                             f"{MAX_OPERATIONS} operations; write the profile more simply")
            self._derivatives[order] = value
        return self._derivatives[order]

    def _numeric(self, order):
        if order not in self._functions:
            self._functions[order] = lambdify(S, self.derivative(order), [NONSMOOTH, "numpy"])
        return self._functions[order]

    def __call__(self, points, order=0):
        """Values at `points` (float64; extended precision kept when the points are numpy.longdouble)."""
        dtype = numpy.longdouble if getattr(points, "dtype", None) == numpy.longdouble else float
        points = numpy.asarray(points, dtype=dtype)
        with numpy.errstate(all="ignore"):
            values = numpy.asarray(self._numeric(order)(points), dtype=dtype)
        if values.shape == points.shape and values is not points:
            return values
        return numpy.broadcast_to(values, points.shape).copy()

    def high_precision(self, point, order=0):
        """Value at one point in the current mpmath precision."""
        if order not in self._mpmath:
            self._mpmath[order] = lambdify(S, self.derivative(order), "mpmath")
        return self._mpmath[order](point)

    def derivative_name(self, order):
        return self.symbol + "'" * order

    def _enclosure(self, order):
        if order not in self._enclosures:
            try:
                self._enclosures[order] = compile_interval(self.derivative(order), S)
            except NotEnclosable as error:
                raise SceneError(self.where, f"{self.text!r}: {self.derivative_name(order)} holds {error}, "
                                             "which cannot be bounded on [0, L]") from None
        return self._enclosures[order]

    def check_positive(self, length):
        """Prove the profile finite and positive on [0, length] (interval arithmetic), or raise the scene error."""
        self._prove(0, length, positive=True, purpose="")

    def check_finite(self, length, order, purpose=""):
        """Prove the order-th derivative finite (below 1e300) on [0, length], or raise the scene error."""
        self._prove(order, length, positive=False, purpose=purpose)

    def _prove(self, order, length, positive, purpose):
        key = (order, float(length), positive)
        if key in self._proved:
            return
        outcome = prove(self._enclosure(order), length, positive, pieces_for(count_ops(self.derivative(order))))
        if not outcome.proved:
            name = self.derivative_name(order)
            claim = "positive" if positive else "finite"
            needed = f"; {name} is needed for {purpose}" if purpose else ""
            if outcome.decided:
                problem = f"{name} is not {claim} on [0, {length:g}] (first at s = {outcome.point:.9g}, where it is {outcome.value}{needed})"
            else:
                problem = (f"{name} could not be proved {claim} on [0, {length:g}] (near s = {outcome.point:.9g} it is "
                           f"{outcome.value}{needed})")
            raise SceneError(self.where, f"{self.text!r}: {problem}")
        self._proved.add(key)


def linear_coefficients(profile):
    """(B(0), B') when the profile is constant or linear in s, else None (closed-form centerlines)."""
    expr = profile.expr
    if not expr.is_polynomial(S):
        return None
    polynomial = expr.as_poly(S)
    if polynomial is None or polynomial.degree() > 1:
        return None
    return float(expr.subs(S, 0)), float(expr.diff(S))
