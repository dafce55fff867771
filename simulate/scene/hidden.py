"""How far B can depart, on stretches narrower than the scan's fine spacing, from what a polynomial there is.

On a stretch of width l, any B with |B^(k)| <= M_k is within 2 (l / 4)^k M_k / k! of a polynomial of
degree below k (the Chebyshev interpolant's remainder). So, on a piece where the enclosure of B^(k)
bounds |B^(k)| by M_k, every stretch of width l = min(h, REACH) of it is B within `deviation` of a
polynomial; a bump or a dip narrower than the fine spacing is exactly such a departure, so no part of
B that sampling at the fine spacing can miss exceeds it there. The orders 2..ORDERS are all tried (the
least bound is kept): small, slowly varying high derivatives (a smooth curve) give a tiny bound on long
pieces; a narrow feature (a large B^(k) on a small piece) a large one, which `variation` cuts down.

Where a derivative has no enclosure (a kink, abs(s - 3)), B itself is within half its enclosure's
width of a constant (k = 0).
"""
import math

import numpy

from .expressions import _derivative_of as derivative, _size_of as size
from .piece_intervals import compile_pieces

ORDERS = 12  # the highest derivative enclosed (each order shrinks the bound on a smooth curve by about l / 4)
MAX_SIZE = 5000  # a derivative's tree larger than this (expressions.MAX_OPERATIONS) is not enclosed, nor any above it


def enclosers(profile):
    """[(k, enclosure of B^(k))] for k = 2.. while the trees stay below MAX_SIZE (kept on the profile)."""
    key = ("hidden enclosers",)
    if key not in profile.decided:
        found, tree = [], profile.tree
        for order in range(1, ORDERS + 1):
            tree = derivative(tree)
            if size(tree) > MAX_SIZE:
                break
            if order >= 2:
                found.append((order, compile_pieces(tree)))
        profile.decided[key] = found
    return profile.decided[key]


def deviation(found, value, a, b, reach, enough):
    """Per piece [a, b]: a bound on |B - p| over every stretch of width min(b - a, reach), p a polynomial (module
    text); the orders are tried upward, each on the pieces whose bound is not yet below `enough` (per piece)."""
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
