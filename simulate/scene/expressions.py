"""Stiffness profiles from scene text: the parsed tree (simulate.scene.formula) and its derivatives.

A profile evaluates B(s) from its tree with numpy, proves it positive over [0, L] by interval
arithmetic and says whether it is linear, and takes its derivatives B', B'', ... on the tree
(simulate.scene.formula.derivative), all without SymPy. `parse` and `S` give the SymPy view of a
scene expression for those who want it (the checks, the tests).
"""
import functools

import numpy
from mpmath import iv

from . import formula
from .errors import SceneError
from .formula import FUNCTIONS  # noqa: F401  (the parser's vocabulary, re-exported)
from .intervals import NotEnclosable, compile_interval, pieces_for, prove

MAX_OPERATIONS = 5000  # size of a derivative's tree (formula.size: nodes, the work of one evaluation)
REMEMBERED = 4096  # a profile keeps its values at the last points asked for when they are at most this many
KEPT = 1024  # trees whose derivatives and evaluators are kept: they depend on the formula alone


# What depends on a tree alone (its derivative, its numpy, mpmath and interval evaluators) is kept by the
# tree, so that every scene writing the same formula shares it; what a scene decides (where B is proved
# positive, on which [0, L]) stays with the scene's Profile.
_derivative_of = functools.lru_cache(maxsize=KEPT)(formula.derivative)
_numpy_of = functools.lru_cache(maxsize=KEPT)(formula.numpy_function)
_mpmath_of = functools.lru_cache(maxsize=KEPT)(formula.mpmath_function)
_size_of = functools.lru_cache(maxsize=KEPT)(formula.size)


@functools.lru_cache(maxsize=KEPT)
def _bounded_of(tree):
    """simulate.scene.rounding.bounded_function of the tree."""
    from .rounding import bounded_function

    return bounded_function(tree)


@functools.lru_cache(maxsize=KEPT)
def _interval_of(tree, precision):
    """compile_interval of the tree at this iv precision (its constants are enclosed at it)."""
    return compile_interval(tree)


def __getattr__(name):
    if name == "S":  # the SymPy symbol s, built when first asked for
        return formula.symbol()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def parse(text, parameters, where):
    """SymPy expression in s for `text`; `parameters` maps names to SymPy numbers."""
    nodes = {name: formula.from_sympy(value) for name, value in parameters.items()}
    return formula.to_sympy(formula.parse(text, nodes, where))


class Profile:
    """A stiffness profile and its first derivatives, evaluated with numpy at any points.

    `tree` is a simulate.scene.formula node (a SymPy expression is accepted and converted).
    """

    def __init__(self, tree, text, where, orders=3, symbol="B"):
        self.tree = tree if isinstance(tree, tuple) else formula.from_sympy(tree)
        self.text, self.where, self.symbol, self.orders = text, where, symbol, orders
        self._trees, self._derivatives, self._functions, self._mpmath = {0: self.tree}, {}, {}, {}
        self._enclosures, self._proved, self._last = {}, set(), {}
        self.decided = {}  # what the scene decided once about this profile, by what it was asked (simulate.scene.variation)

    @property
    def expr(self):
        """The profile as a SymPy expression."""
        return self.derivative(0)

    def derivative(self, order):
        """The order-th derivative as a SymPy expression (the SymPy view of its tree)."""
        if order not in self._derivatives:
            self._derivatives[order] = formula.to_sympy(self._tree(order))
        return self._derivatives[order]

    def _tree(self, order):
        """The order-th derivative's tree, taken on the tree (formula.derivative), refused when it grows too large."""
        if order not in self._trees:
            if order > self.orders:
                raise ValueError(f"{self.symbol} has derivatives up to order {self.orders} only")
            value = _derivative_of(self._tree(order - 1))
            if _size_of(value) > MAX_OPERATIONS:
                raise SceneError(self.where, f"{self.text!r}: {self.derivative_name(order)} grows to more than "
                                             f"{MAX_OPERATIONS} operations; write the profile more simply")
            self._trees[order] = value
        return self._trees[order]

    def _numeric(self, order):
        if order not in self._functions:
            self._functions[order] = _numpy_of(self._tree(order))
        return self._functions[order]

    def __call__(self, points, order=0):
        """Values at `points` (float64; extended precision kept when the points are numpy.longdouble).

        The values at the last (at most REMEMBERED) points asked for are kept, per order: the fields of a
        family ask for B at the same points several times (k_F, tau, their derivatives, A of the Jacobi
        equations), and each gets a copy."""
        dtype = numpy.longdouble if getattr(points, "dtype", None) == numpy.longdouble else float
        points = numpy.asarray(points, dtype=dtype)
        key = (points.dtype, points.shape, points.tobytes()) if points.size <= REMEMBERED else None
        last = self._last.get(order)
        if key is not None and last is not None and last[0] == key:
            return last[1].copy()
        with numpy.errstate(all="ignore"):
            values = numpy.asarray(self._numeric(order)(points), dtype=dtype)
        if not (values.shape == points.shape and values is not points):
            values = numpy.broadcast_to(values, points.shape).copy()
        if key is not None:
            self._last[order] = key, values.copy()
        return values

    def rounding_bound(self, points, order=0):
        """A bound on the rounding error of the float64 values at `points` (simulate.scene.rounding)."""
        if ("bound", order) not in self._functions:
            self._functions["bound", order] = _bounded_of(self._tree(order))
        points = numpy.asarray(points, dtype=float)
        with numpy.errstate(all="ignore"):
            return numpy.broadcast_to(self._functions["bound", order](points)[1], points.shape).copy()

    def high_precision(self, point, order=0):
        """Value at one point in the current mpmath precision."""
        if order not in self._mpmath:
            self._mpmath[order] = _mpmath_of(self._tree(order))
        import mpmath

        return self._mpmath[order](mpmath.mpmathify(point))

    def derivative_name(self, order):
        return self.symbol + "'" * order

    def _enclosure(self, order):
        if order not in self._enclosures:
            try:
                self._enclosures[order] = _interval_of(self._tree(order), iv.prec)
            except (NotEnclosable, formula.NotATree) as error:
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
        outcome = prove(self._enclosure(order), length, positive, pieces_for(_size_of(self._tree(order))))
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
    if formula.degree(profile.tree) not in (0, 1):
        return None
    import mpmath

    with mpmath.workdps(30):
        at = formula.mpmath_function(profile.tree)
        value, slope = at(mpmath.mpf(0)), at(mpmath.mpf(1)) - at(mpmath.mpf(0))
    return float(value), float(slope)
