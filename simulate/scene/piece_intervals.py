"""Enclosures of a formula tree over many pieces at once: numpy arrays of lower and upper ends.

The same interval arithmetic as simulate.scene.intervals (every value the expression takes on a piece
lies in its enclosure), vectorised over the pieces [a_i, b_i] and in float64: each operation's result
is widened outward by one unit in the last place (+, -, *, / are rounded correctly), two for the
functions (numpy's exp, log, sin, ... are within one). A piece where the expression is undefined has
NaN ends (UNBOUNDED), which every later operation keeps; one that overflows has infinite ends.
"""
import functools
import math

import numpy

from .formula import numeric_constant
from .intervals import LIMIT, NotEnclosable

WIDEN = 4 * 2.0 ** -52  # relative margin around the extrema of sin and cos
EXP_LIMIT = math.log(LIMIT)
TWO_PI = 2 * math.pi
_DOWN, _UP = -numpy.inf, numpy.inf


def _out(low, high, ulps=1):
    """The pair widened outward by `ulps` units in the last place (numpy rounds +, - and * correctly, and
    exp, log, sin, cos, tanh, ... to within one unit: two are taken for them)."""
    for _ in range(ulps):
        low, high = numpy.nextafter(low, _DOWN), numpy.nextafter(high, _UP)
    return low, high


def _constant(node):
    """A constant's enclosure as two floats: exact where the float is the constant, else one unit wider each way."""
    try:
        value = float(node[1]) if node[0] in ("number", "float") else math.pi if node[0] == "pi" else math.e
    except OverflowError:  # beyond float64: nothing finite encloses it
        return -math.inf, math.inf
    if node[0] == "number" and value == node[1]:
        return value, value
    return float(numpy.nextafter(value, _DOWN)), float(numpy.nextafter(value, _UP))


def _add(x, y):
    return _out(x[0] + y[0], x[1] + y[1])


def _scaled(c, x):
    """The exact constant c times the enclosure x."""
    return _out(c * x[0], c * x[1]) if c >= 0 else _out(c * x[1], c * x[0])


def _mul(x, y):
    if isinstance(y[0], float) and y[0] == y[1]:
        return _scaled(y[0], x)
    if isinstance(x[0], float) and x[0] == x[1]:
        return _scaled(x[0], y)
    p, q, r, t = x[0] * y[0], x[0] * y[1], x[1] * y[0], x[1] * y[1]
    return _out(numpy.minimum(numpy.minimum(p, q), numpy.minimum(r, t)), numpy.maximum(numpy.maximum(p, q), numpy.maximum(r, t)))


def _monotone(function, x, increasing=True):
    low, high = function(x[0]), function(x[1])
    return _out(low, high, 2) if increasing else _out(high, low, 2)


def _periodic(function, x, top, bottom):
    """sin or cos on each piece: the ends' values, and +-1 where a maximum (top + 2 k pi) or a minimum
    (bottom + 2 k pi) lies in the piece, or near enough to it that rounding could hide it."""
    low, high = numpy.minimum(function(x[0]), function(x[1])), numpy.maximum(function(x[0]), function(x[1]))
    margin = 8 * WIDEN * numpy.maximum(numpy.abs(x[0]), numpy.abs(x[1])) + 1e-15
    for extreme, value in ((top, 1.0), (bottom, -1.0)):
        k = numpy.ceil((x[0] - margin - extreme) / TWO_PI)
        inside = extreme + k * TWO_PI <= x[1] + margin
        if value > 0:
            high = numpy.where(inside, 1.0, high)
        else:
            low = numpy.where(inside, -1.0, low)
    wide = ~(x[1] - x[0] < TWO_PI)
    low, high = numpy.where(wide, -1.0, low), numpy.where(wide, 1.0, high)
    low, high = _out(low, high, 2)
    unbounded = x[0] - x[0] + (x[1] - x[1])  # NaN where the argument is not finite, else 0
    return numpy.maximum(low, -1.0) + unbounded, numpy.minimum(high, 1.0) + unbounded


def _unbounded_where(mask, x):
    if numpy.any(mask):
        return numpy.where(mask, numpy.nan, x[0]), numpy.where(mask, numpy.nan, x[1])
    return x


def _exp(x):
    return _unbounded_where(~(x[1] <= EXP_LIMIT), _monotone(numpy.exp, (numpy.minimum(x[0], EXP_LIMIT), numpy.minimum(x[1], EXP_LIMIT))))


def _log(x):
    positive = x[0] > 0
    safe = numpy.where(positive, x[0], 1.0), numpy.where(positive, x[1], 1.0)
    return _unbounded_where(~positive, _monotone(numpy.log, safe))


def _tan(x):
    branch = numpy.floor(x[0] / math.pi - 0.5) != numpy.floor(x[1] / math.pi - 0.5)
    far = ~((numpy.abs(x[0]) < 1e15) & (numpy.abs(x[1]) < 1e15))
    return _unbounded_where(branch | far, _monotone(numpy.tan, x))


def _hyperbolic(function):
    def apply(x):
        large = ~(numpy.maximum(numpy.abs(x[0]), numpy.abs(x[1])) <= EXP_LIMIT)
        clipped = numpy.clip(x[0], -EXP_LIMIT, EXP_LIMIT), numpy.clip(x[1], -EXP_LIMIT, EXP_LIMIT)
        return _unbounded_where(large, function(clipped))
    return apply


def _cosh(x):
    ends = numpy.cosh(x[0]), numpy.cosh(x[1])
    low = numpy.where((x[0] <= 0) & (x[1] >= 0), 1.0, numpy.minimum(*ends))
    return _out(low, numpy.maximum(*ends), 2)


def _tanh(x):
    low, high = _monotone(numpy.tanh, x)
    return numpy.maximum(low, -1.0), numpy.minimum(high, 1.0)


def _abs(x):
    low = numpy.where(x[0] >= 0, x[0], numpy.where(x[1] <= 0, -x[1], 0.0))
    return low, numpy.maximum(numpy.abs(x[0]), numpy.abs(x[1]))


def _step(x, above, below):
    """A function constant on each side of 0 (sign, heaviside): UNBOUNDED on a piece that holds 0."""
    value = numpy.where(x[0] > 0, above, below)
    return _unbounded_where(~((x[0] > 0) | (x[1] < 0)), (value, value))


UNARY = {"sin": lambda x: _periodic(numpy.sin, x, math.pi / 2, -math.pi / 2),
         "cos": lambda x: _periodic(numpy.cos, x, 0.0, math.pi),
         "tan": _tan, "exp": _exp, "log": _log,
         "sinh": _hyperbolic(lambda x: _monotone(numpy.sinh, x)), "cosh": _hyperbolic(_cosh), "tanh": _tanh,
         "abs": _abs, "sign": lambda x: _step(x, 1.0, -1.0), "heaviside": lambda x: _step(x, 1.0, 0.0)}


def _integer_power(x, n):
    """x ** n for an integer n, on each piece."""
    m = abs(n)
    if m == 2:  # the common case (a Gaussian's argument), without the general case's work
        p, q = x[0] * x[0], x[1] * x[1]
        low, high = numpy.where((x[0] <= 0) & (x[1] >= 0), 0.0, numpy.minimum(p, q)), numpy.maximum(p, q)
        return _out(low, high) if n > 0 else _unbounded_where(low == 0, _out(1.0 / high, 1.0 / low, 2))
    holds_zero = (x[0] <= 0) & (x[1] >= 0)
    if m % 2:  # odd: monotone
        low, high = x[0] ** m, x[1] ** m
    else:
        magnitude = numpy.maximum(numpy.abs(x[0]), numpy.abs(x[1]))
        smallest = numpy.where(holds_zero, 0.0, numpy.minimum(numpy.abs(x[0]), numpy.abs(x[1])))
        low, high = smallest ** m, magnitude ** m
    if n < 0:
        low, high = _out(low, high, 2)
        return _unbounded_where(holds_zero, _out(1.0 / high, 1.0 / low))
    return _out(low, high, 2)


def _real_power(x, value):
    """x ** value for a non-integer constant: real for x >= 0 (and x > 0 when value < 0)."""
    allowed = x[0] > 0 if value < 0 else x[0] >= 0
    safe = numpy.where(allowed, x[0], 1.0), numpy.where(allowed, x[1], 1.0)
    low, high = safe[0] ** value, safe[1] ** value
    return _unbounded_where(~allowed, _out(low, high, 2) if value > 0 else _out(high, low, 2))


def compile_pieces(node):
    """A function (a, b) -> (low, high) enclosing the node on each piece [a_i, b_i] (NaN: UNBOUNDED, inf: beyond
    float64), numpy's floating-point warnings silenced; `memo` (a dict) may be shared by the trees evaluated on the
    same pieces, so that a subtree common to B, B' and B'' is enclosed once."""
    compiled = _compiled(node)

    def enclose(a, b, memo=None):
        with numpy.errstate(all="ignore"):
            return compiled(a, b, {} if memo is None else memo)
    return enclose


def _kept(function):
    """The function, its value kept in the evaluation's memo under the function itself (equal subtrees compile to
    one function: _compiled is kept by the node)."""
    def kept(a, b, memo):
        found = memo.get(kept)
        if found is None:
            found = memo[kept] = function(a, b, memo)
        return found
    return kept


@functools.lru_cache(maxsize=4096)
def _compiled(node):
    """compile_pieces's function of (a, b, memo), for one node."""
    kind = node[0]
    if kind == "s":
        return lambda a, b, memo: (a, b)
    if kind in ("number", "float", "pi", "E"):
        value = _constant(node)
        return lambda a, b, memo: value
    if kind in ("add", "mul"):
        parts = [_compiled(n) for n in node[1]]
        combine = _add if kind == "add" else _mul

        def combined(a, b, memo):
            total = parts[0](a, b, memo)
            for part in parts[1:]:
                total = combine(total, part(a, b, memo))
            return total
        return _kept(combined)
    if kind == "pow":
        base, exponent = _compiled(node[1]), node[2]
        if exponent[0] == "number" and exponent[1].denominator == 1:
            n = int(exponent[1])
            return _kept(lambda a, b, memo: _integer_power(base(a, b, memo), n))
        value = numeric_constant(exponent)
        return _kept(lambda a, b, memo: _real_power(base(a, b, memo), value))
    if kind == "delta":
        inner = _compiled(node[1])
        return lambda a, b, memo: _step(inner(a, b, memo), 0.0, 0.0)
    if kind == "apply" and node[1] in UNARY:
        enclose, inner = UNARY[node[1]], _compiled(node[2])
        return _kept(lambda a, b, memo: enclose(inner(a, b, memo)))
    raise NotEnclosable(str(node[1]) if kind == "apply" else kind)
