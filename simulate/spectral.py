"""Adaptive piecewise-Chebyshev antiderivatives: spectral accuracy, an error estimate, a budget."""
from dataclasses import dataclass

import numpy
from numpy.polynomial import chebyshev

DEGREES = (16, 32, 64, 128)
TAIL = 3  # coefficients whose size estimates the truncation error
ROUNDING_FLOOR = 64 * numpy.finfo(float).eps


def chebyshev_coefficients(values):
    """Coefficients of the interpolant through values at the N first-kind Chebyshev points (last axis)."""
    n = values.shape[-1]
    k = numpy.arange(n)
    basis = numpy.cos(numpy.pi * numpy.outer(k, k + 0.5) / n)  # [j, k]
    coefficients = 2.0 / n * values @ basis.T
    coefficients[..., 0] /= 2
    return coefficients


def chebyshev_points(n):
    return numpy.cos(numpy.pi * (numpy.arange(n) + 0.5) / n)


@dataclass
class Antiderivative:
    """F(s) = F(a) + int_a^s f, piecewise Chebyshev; `error` bounds |F - exact| estimated from the tails."""
    edges: numpy.ndarray
    series: list  # per panel: coefficients (components, degree) of the antiderivative on [-1, 1]
    error: float
    evaluations: int
    converged: bool

    def __call__(self, points):
        points = numpy.asarray(points, dtype=float)
        panel = numpy.clip(numpy.searchsorted(self.edges, points, side="right") - 1, 0, len(self.series) - 1)
        out = numpy.empty((self.series[0].shape[0],) + points.shape)
        for index in numpy.unique(panel):
            mask = panel == index
            lo, hi = self.edges[index], self.edges[index + 1]
            x = (2 * points[mask] - lo - hi) / (hi - lo)
            out[:, mask] = chebyshev.chebval(x, self.series[index].T)
        return out


def antiderivative(integrand, length, tolerance, start=None, max_panels=4096, panel_length=8.0):
    """Antiderivative on [0, length] of a vectorised integrand returning shape (components, n).

    Panels are refined (degree up to 128, then bisection) until each panel's coefficient tail,
    times its width, is below its share of `tolerance`. `converged` is False when the panel budget
    ran out first or a panel's tail reached the rounding floor of its values; `error` is then the
    estimate reached, larger than asked.
    """
    count = max(1, int(numpy.ceil(length / panel_length)))
    pending = [(length * i / count, length * (i + 1) / count) for i in range(count)]
    accepted, evaluations, converged = [], 0, True
    while pending:
        lo, hi = pending.pop()
        half = (hi - lo) / 2
        share = tolerance * (hi - lo) / length
        for degree in DEGREES:
            values = numpy.atleast_2d(integrand(lo + half * (chebyshev_points(degree) + 1)))
            evaluations += degree
            coefficients = chebyshev_coefficients(values)
            tail = float(numpy.max(numpy.abs(coefficients[:, -TAIL:]))) * 2 * half
            if tail < share:
                break
        # at the rounding floor of this panel's values, bisecting cannot lower the tail any more
        floor = ROUNDING_FLOOR * float(numpy.max(numpy.abs(coefficients))) * 2 * half
        refinable = tail > floor and half > length * 1e-12
        if tail >= share and refinable and len(accepted) + len(pending) + 2 <= max_panels:
            pending += [(lo + half, hi), (lo, lo + half)]
            continue
        converged = converged and tail < share
        accepted.append((lo, hi, coefficients, tail))
    accepted.sort(key=lambda panel: panel[0])
    components = accepted[0][2].shape[0]
    running = numpy.zeros(components) if start is None else numpy.asarray(start, dtype=float)
    edges, series, error = [accepted[0][0]], [], 0.0
    for lo, hi, coefficients, tail in accepted:
        integral = chebyshev.chebint(coefficients.T, lbnd=-1).T * (hi - lo) / 2  # zero at the left end
        integral[:, 0] += running
        running = chebyshev.chebval(1.0, integral.T)
        series.append(integral)
        edges.append(hi)
        error += tail
    return Antiderivative(numpy.array(edges), series, error, evaluations, converged)
