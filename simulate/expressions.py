"""Stiffness profiles from scene text: a whitelisting parser (Python's ast) into SymPy.

Allowed: numbers, `s`, declared parameters, + - * / **, unary minus and the functions of FUNCTIONS.
Anything else (names, attributes, calls of other functions, subscripts, lambdas, ...) raises the
scene error; the text is never executed.
"""
import ast
import math

import numpy
from sympy import Abs, Float, Integer, Rational, Symbol, cos, cosh, exp, lambdify, log, sin, sinh, sqrt, tan, tanh

from .errors import SceneError

S = Symbol("s", real=True)
FUNCTIONS = {"sin": sin, "cos": cos, "tan": tan, "exp": exp, "log": log, "sqrt": sqrt,
             "sinh": sinh, "cosh": cosh, "tanh": tanh, "abs": Abs}
MAX_LENGTH = 2000
MAX_EXPONENT = 64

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
        raise SceneError(where, f"unknown name {node.id!r} (use s, a declared parameter or one of {', '.join(FUNCTIONS)})")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        operand = _convert(node.operand, parameters, where)
        return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left, right = _convert(node.left, parameters, where), _convert(node.right, parameters, where)
        if isinstance(node.op, ast.Pow) and not (right.is_number and abs(right) <= MAX_EXPONENT):
            raise SceneError(where, f"exponent {right} is not a number of size at most {MAX_EXPONENT}")
        if isinstance(node.op, ast.Div) and right == 0:
            raise SceneError(where, "division by zero")
        return _BINARY[type(node.op)](left, right)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
        if node.keywords or len(node.args) != 1:
            raise SceneError(where, f"{node.func.id}() takes exactly one argument")
        return FUNCTIONS[node.func.id](_convert(node.args[0], parameters, where))
    text = type(node).__name__
    raise SceneError(where, f"{text} is not allowed in a stiffness expression")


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
    expr = _convert(tree, parameters, where)
    if expr.free_symbols - {S}:
        raise SceneError(where, f"{text!r} has free symbols {sorted(map(str, expr.free_symbols - {S}))}")
    return expr


class Profile:
    """A stiffness profile and its first derivatives, evaluated with numpy at any points."""

    def __init__(self, expr, text, where, orders=3):
        self.expr, self.text, self.where = expr, text, where
        self._functions = [lambdify(S, expr.diff(S, k), "numpy") for k in range(orders + 1)]
        self._mpmath = [lambdify(S, expr.diff(S, k), "mpmath") for k in range(orders + 1)]

    def __call__(self, points, order=0):
        points = numpy.asarray(points, dtype=float)
        with numpy.errstate(all="ignore"):
            values = numpy.asarray(self._functions[order](points), dtype=float)
        if values.shape == points.shape and values is not points:
            return values
        return numpy.broadcast_to(values, points.shape).copy()

    def high_precision(self, point, order=0):
        """Value at one point in the current mpmath precision."""
        return self._mpmath[order](point)

    def check_positive(self, length, samples=4001):
        """Raise the scene error if the profile is not finite and positive on [0, length]."""
        points = numpy.linspace(0.0, length, samples)
        values = self(points)
        bad = ~numpy.isfinite(values) | (values <= 0)
        if bad.any():
            first = points[numpy.argmax(bad)]
            kind = "not finite" if not numpy.isfinite(values[numpy.argmax(bad)]) else "not positive"
            raise SceneError(self.where, f"{self.text!r}: {kind} on [0, {length:g}] (first at s = {first:.6g})")


def linear_coefficients(profile):
    """(B(0), B') when the profile is constant or linear in s, else None (closed-form centerlines)."""
    expr = profile.expr
    if not expr.is_polynomial(S):
        return None
    polynomial = expr.as_poly(S)
    if polynomial is None or polynomial.degree() > 1:
        return None
    return float(expr.subs(S, 0)), float(expr.diff(S))
