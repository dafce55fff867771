"""Proofs over [0, L] by interval arithmetic: a profile is positive, or finite, everywhere, not at samples.

A parsed profile (a simulate.scene.formula node in s) is compiled once into a function of an mpmath `iv`
interval; its value on [a, b] is an enclosure of every value the expression takes there (outward
rounding). Bisection splits [0, L] until every piece is proved, or a point refutes the claim, or
the pieces get too narrow or too many, in which case the claim is refused rather than assumed.
Magnitudes are capped at LIMIT before exp and powers are taken, so no enclosure costs unbounded
time or memory.
"""
import math
from dataclasses import dataclass

import mpmath
from mpmath import iv
from mpmath.libmp import from_float, fzero, mpf_abs, mpf_le, mpf_lt

from .formula import numeric_constant
LIMIT = 1e300  # beyond this a value is not usable in float64 kernels
EXP_LIMIT = math.log(LIMIT)
MAX_PIECES = 4000
WORK = 200_000  # operations evaluated per proof (about 5 s of iv arithmetic): pieces = WORK / size, at most MAX_PIECES
UNBOUNDED = None  # the enclosure of a piece where the expression is undefined or beyond LIMIT
_LIMIT = from_float(LIMIT)  # the end points below are compared exactly on mpmath's raw binary numbers


class NotEnclosable(ValueError):
    """The expression holds a function that has no interval form here (its text is the message)."""


@dataclass(frozen=True)
class Outcome:
    proved: bool
    point: float = None  # the first point found where the claim fails, or where it could not be decided
    value: str = ""  # what was found there
    decided: bool = True  # False: neither proved nor refuted (the enclosures stayed too wide)
    pieces: int = 0


def _interval(low, high):
    return iv.mpf([low, high])


def _bounded(x):
    if x is UNBOUNDED:
        return UNBOUNDED
    low, high = x._mpi_  # exact end points (a NaN compares false: unbounded)
    if not (mpf_lt(mpf_abs(low), _LIMIT) and mpf_lt(mpf_abs(high), _LIMIT)):
        return UNBOUNDED
    return x


def _above_zero(x):
    """Every value of the enclosure x is > 0 (its lower end point, exactly)."""
    return mpf_lt(fzero, x._mpi_[0])


def _at_most_zero(x):
    """Every value of the enclosure x is <= 0 (its upper end point, exactly)."""
    return mpf_le(x._mpi_[1], fzero)


def _monotone(function, increasing=True):
    """Enclosure of a monotone function from its values at the end points (rounded outward)."""
    def apply(x):
        low, high = function(iv.mpf(x.a)), function(iv.mpf(x.b))
        return _interval(low.a, high.b) if increasing else _interval(high.a, low.b)
    return apply


def _exp(x):
    if x.b > EXP_LIMIT:
        return UNBOUNDED
    return iv.exp(x)


def _log(x):
    return iv.log(x) if x.a > 0 else UNBOUNDED


def _tan(x):
    # tan is finite on an interval that holds no odd multiple of pi/2
    turns = iv.mpf(x) / iv.pi - 0.5
    if math.floor(float(turns.a)) != math.floor(float(turns.b)) or not (abs(x.a) < 1e15 and abs(x.b) < 1e15):
        return UNBOUNDED
    return _monotone(iv.tan)(x)


def _sinh(x):
    if max(abs(x.a), abs(x.b)) > EXP_LIMIT:
        return UNBOUNDED
    return _monotone(lambda y: (iv.exp(y) - iv.exp(-y)) / 2)(x)


def _cosh(x):
    if max(abs(x.a), abs(x.b)) > EXP_LIMIT:
        return UNBOUNDED
    value = lambda y: (iv.exp(y) + iv.exp(-y)) / 2
    top = max(value(iv.mpf(x.a)).b, value(iv.mpf(x.b)).b)
    bottom = 1 if x.a <= 0 <= x.b else min(value(iv.mpf(x.a)).a, value(iv.mpf(x.b)).a)
    return _interval(bottom, top)


def _tanh(x):
    clamp = lambda y: iv.mpf(max(min(y, 40), -40))  # tanh is +-1 to rounding beyond 40
    exact = lambda y: (1 - iv.exp(-2 * clamp(y))) / (1 + iv.exp(-2 * clamp(y)))
    return _interval(min(exact(x.a).a, 1), max(exact(x.b).b, -1))


def _abs(x):
    return abs(x)


def _sign(x):
    if x.a > 0:
        return iv.mpf(1)
    if x.b < 0:
        return iv.mpf(-1)
    return UNBOUNDED  # a jump: derivatives of abs are not defined there


def _delta(x):
    return iv.mpf(0) if (x.a > 0 or x.b < 0) else UNBOUNDED


def _heaviside(x):
    return iv.mpf(1) if x.a > 0 else iv.mpf(0) if x.b < 0 else UNBOUNDED


UNARY = {"sin": iv.sin, "cos": iv.cos, "tan": _tan, "exp": _exp, "log": _log, "sinh": _sinh, "cosh": _cosh, "tanh": _tanh,
         "abs": _abs, "sign": _sign, "heaviside": _heaviside}


def _power(exponent):
    """Enclosure of x ** exponent, for a constant exponent node (simulate.scene.formula)."""
    if exponent[0] == "number" and exponent[1].denominator == 1:
        n = int(exponent[1])
        def integer_power(x):
            if n < 0 and x.a <= 0 <= x.b:
                return UNBOUNDED
            magnitude = max(abs(x.a), abs(x.b))
            if magnitude > 0 and abs(n) * math.log(float(magnitude)) > EXP_LIMIT:
                return UNBOUNDED
            if n < 0 and abs(n) * -math.log(float(min(abs(x.a), abs(x.b)))) > EXP_LIMIT:
                return UNBOUNDED
            return x ** n
        return integer_power
    value = numeric_constant(exponent)
    def real_power(x):
        if x.a < 0 or (value < 0 and x.a <= 0):
            return UNBOUNDED  # not real, or infinite at 0
        if x.a == 0 and x.b == 0:
            return iv.mpf(0)
        magnitude = max(abs(x.a), abs(x.b))
        if abs(value) * abs(math.log(float(magnitude))) > EXP_LIMIT or (x.a > 0 and abs(value * math.log(float(x.a))) > EXP_LIMIT):
            return UNBOUNDED
        if x.a == 0:
            return _interval(0, (iv.mpf(x.b) ** iv.mpf(value)).b)
        return x ** iv.mpf(value)
    return real_power


def compile_interval(node):
    """A function interval -> enclosure (or UNBOUNDED) of a simulate.scene.formula node in s."""
    kind = node[0]
    if kind == "s":
        return lambda x: x
    if kind == "number":
        constant = iv.mpf(node[1].numerator) / node[1].denominator
        return lambda x: constant
    if kind == "float":
        constant = iv.mpf(node[1])
        return lambda x: constant
    if kind in ("pi", "E"):  # enclosed from 40 digits, widened by 1e-30
        with mpmath.workdps(40):
            value = +mpmath.pi if kind == "pi" else +mpmath.e
        constant = _interval(value - abs(value) * mpmath.mpf("1e-30"), value + abs(value) * mpmath.mpf("1e-30"))
        return lambda x: constant
    if kind in ("add", "mul"):
        parts = [compile_interval(n) for n in node[1]]
        combine = (lambda a, b: a + b) if kind == "add" else (lambda a, b: a * b)
        def combined(x):
            total = None
            for part in parts:
                value = part(x)
                if value is UNBOUNDED:
                    return UNBOUNDED
                total = value if total is None else _bounded(combine(total, value))
                if total is UNBOUNDED:
                    return UNBOUNDED
            return total
        return combined
    if kind == "pow":
        base, power = compile_interval(node[1]), _power(node[2])
        def powered(x):
            value = base(x)
            return UNBOUNDED if value is UNBOUNDED else _bounded(power(value))
        return powered
    if kind == "delta":
        inner = compile_interval(node[1])
        return lambda x: UNBOUNDED if inner(x) is UNBOUNDED else _delta(inner(x))
    if kind == "apply" and node[1] in UNARY:
        enclose, inner = UNARY[node[1]], compile_interval(node[2])
        def applied(x):
            value = inner(x)
            return UNBOUNDED if value is UNBOUNDED else _bounded(enclose(value))
        return applied
    raise NotEnclosable(str(node[1]) if kind == "apply" else kind)


def _describe(value):
    if value is UNBOUNDED:
        return "undefined or beyond 1e300"
    low, high = float(value.a), float(value.b)
    if high - low <= 1e-3 * max(abs(low), abs(high)):
        return f"{(low + high) / 2:.6g}"
    return f"in [{low:.6g}, {high:.6g}]"


def _fails(enclose, point, positive):
    at = enclose(iv.mpf(point))
    return at is UNBOUNDED or (positive and _at_most_zero(at)), at


def _search(enclose, start, end, positive, budget):
    """Left-first bisection of [start, end]: Outcome of the first piece that is not proved."""
    pieces, stack = 0, [(start, end)]
    resolution = 1e-9 * abs(end)  # relative: a length unit changes nothing
    while stack:
        a, b = stack.pop()
        pieces += 1
        value = enclose(_interval(a, b))
        if value is not UNBOUNDED and (not positive or _above_zero(value)):
            continue
        for point in (a, (a + b) / 2, b):
            failed, at = _fails(enclose, point, positive)
            if failed:
                return Outcome(False, point, _describe(at), True, pieces)
        if b - a < resolution or pieces >= budget:
            return Outcome(False, (a + b) / 2, f"enclosed {_describe(value)} on [{a:.9g}, {b:.9g}]", False, pieces)
        middle = (a + b) / 2
        stack += [(middle, b), (a, middle)]
    return Outcome(True, pieces=pieces)


def pieces_for(operations):
    """How many pieces a proof of an expression of this size may bisect into."""
    return int(min(MAX_PIECES, max(16, WORK // max(1, operations))))


def prove(enclose, length, positive, budget=MAX_PIECES):
    """Prove that `enclose` (from compile_interval) is finite (and positive) on [0, length].

    A refutation is narrowed to the first failing point: everything left of the piece it was
    found in is proved, and the piece is bisected down to the resolution.
    """
    outcome = _search(enclose, 0.0, float(length), positive, budget)
    if outcome.proved or not outcome.decided:
        return outcome
    low, high, found, pieces = 0.0, outcome.point, outcome, outcome.pieces
    resolution = 1e-12 * float(length)
    while high - low > resolution and pieces < budget:
        middle = (low + high) / 2
        failed, at = _fails(enclose, middle, positive)
        if failed:
            high, found = middle, Outcome(False, middle, _describe(at), True, pieces)
            continue
        left = _search(enclose, low, middle, positive, budget - pieces)
        pieces += left.pieces
        if left.proved:
            low = middle
        elif left.decided:
            high, found = left.point, left
        else:
            break
    return Outcome(False, found.point, found.value, True, pieces)
