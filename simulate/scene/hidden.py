"""How far B can depart, on stretches narrower than the scan's fine spacing, from what a polynomial there is.

On a stretch of width l, any B with |B^(k)| <= M_k is within 2 (l / 4)^k M_k / k! of a polynomial of
degree below k (the Chebyshev interpolant's remainder). So, on a piece where the enclosure of B^(k)
bounds |B^(k)| by M_k, every stretch of width l = min(h, fine spacing) of it is B within `deviation` of a
polynomial; a bump or a dip narrower than the fine spacing is exactly such a departure, so no part of
B that sampling at the fine spacing can miss exceeds it there. The orders TRIED are asked (the
least bound is kept): small, slowly varying high derivatives (a smooth curve) give a tiny bound on long
pieces; a narrow feature (a large B^(k) on a small piece) a large one, which `variation` cuts down.

Where a derivative has no enclosure (a kink, abs(s - 3)), B itself is within half its enclosure's
width of a constant (k = 0).
"""
import functools
import math

import numpy

from .expressions import _derivative_of as derivative, _size_of as size
from .piece_intervals import compile_pieces

TRIED = (2, 3, 5, 8, 12)  # the orders enclosed (each shrinks the bound on a smooth curve by about l / 4)
FIRST = (8, 12, 5, 3, 2)  # the order in which they are asked
MAX_SIZE = 5000  # a derivative's tree larger than this (expressions.MAX_OPERATIONS) is not enclosed, nor any above it


def enclosers(profile):
    """The enclosures of B^(k) for k in TRIED (shared by the profiles of one formula)."""
    return _orders_of(profile.tree)


@functools.lru_cache(maxsize=256)
def _orders_of(tree):
    """[(k, enclosure of B^(k))] for k in TRIED while the trees stay below MAX_SIZE, in the order FIRST (a
    smooth curve's pieces mostly pass at order 8; order 12, whose tree is the largest, only where 8 does not)."""
    found, order = [], 0
    for wanted in TRIED:
        while order < wanted and tree is not None:
            tree, order = derivative(tree), order + 1
            tree = tree if size(tree) <= MAX_SIZE else None
        if tree is None:
            break
        found.append((order, compile_pieces(tree)))
    return sorted(found, key=lambda pair: FIRST.index(pair[0]))


def deviation(found, value, a, b, reach, enough):
    """Per piece [a, b]: a bound on |B - p| over every stretch of width min(b - a, reach), p a polynomial (module
    text); the orders are tried in turn, each on the pieces whose bound is not yet below `enough` (per piece)."""
    stretch = numpy.minimum(b - a, reach) / 4
    best = numpy.full(a.size, numpy.inf)
    left = numpy.arange(a.size)
    for order, enclose in found:
        low, high = enclose(a[left], b[left])
        with numpy.errstate(all="ignore"):
            bound = 2 * stretch[left] ** order * numpy.maximum(numpy.abs(low), numpy.abs(high)) / math.factorial(order)
        best[left] = numpy.fmin(best[left], numpy.where(numpy.isfinite(bound), bound, numpy.inf))
        left = left[~(best[left] <= enough[left])]
        if not left.size:
            break
    unbounded = ~numpy.isfinite(best)
    if unbounded.any():  # a kink: half the width of B's own enclosure
        low, high = value(a[unbounded], b[unbounded])
        with numpy.errstate(invalid="ignore"):
            half = numpy.broadcast_to((high - low) / 2, (int(unbounded.sum()),))
        best[unbounded] = numpy.where(numpy.isfinite(half), half, numpy.inf)
    return best * (1 + 2.0 ** -40)  # the rounding of the bound itself, outward
