"""High-precision end points x(L): composite Gauss-Legendre in mpmath, and closed forms.

On each panel the turning angle at the Gauss-Legendre points comes from the spectral
integration matrix of the Legendre interpolant of theta'; x(L) is the Gauss-Legendre sum of the
tangent. Panels are graded so that none is longer than four units, turns more than two
radians or sees log theta' change by more than one. Run twice with different numbers of points, the difference estimates the error.
"""
from dataclasses import dataclass
from functools import lru_cache

import mpmath
import numpy

from simulate.solvers.spectral import antiderivative

from .problems import tangent

GUARD = 15  # extra digits carried while computing a reference


@lru_cache(maxsize=None)
def legendre_rule(points, prec):
    """(nodes, weights, S) on [-1, 1] at `prec` bits; S[j][k] f_k integrates the interpolant from -1 to x_j."""
    with mpmath.workprec(prec + 20):
        def legendre(x):
            values = [mpmath.mpf(1), x]
            for n in range(1, points):
                values.append(((2 * n + 1) * x * values[n] - n * values[n - 1]) / (n + 1))
            return values

        nodes = []
        for i in range(1, points + 1):
            x = mpmath.cos(mpmath.pi * (i - mpmath.mpf(1) / 4) / (points + mpmath.mpf(1) / 2))
            for _ in range(200):
                values = legendre(x)
                derivative = points * (x * values[points] - values[points - 1]) / (x * x - 1)
                step = values[points] / derivative
                x -= step
                if abs(step) < mpmath.mpf(2) ** (-prec - 10):
                    break
            nodes.append(x)
        tables = [legendre(x) for x in nodes]  # tables[k][n] = P_n(x_k), n <= points
        weights = []
        for x, t in zip(nodes, tables):
            derivative = points * (x * t[points] - t[points - 1]) / (x * x - 1)
            weights.append(2 / ((1 - x * x) * derivative ** 2))
        S = [[weights[k] / 2 * ((nodes[j] + 1) + mpmath.fsum(tables[k][n] * (tables[j][n + 1] - tables[j][n - 1])
                                                             for n in range(1, points)))
              for k in range(points)] for j in range(points)]
    with mpmath.workprec(prec):
        return [+x for x in nodes], [+w for w in weights], [[+v for v in row] for row in S]


def graded_edges(problem, max_width=4.0, max_turn=2.0, max_log_change=1.0):
    """Panel edges on [0, L]: no panel longer than max_width, turning more than max_turn radians,
    or over which log theta' changes by more than max_log_change (sharp spikes, fast oscillation)."""
    theta = antiderivative(lambda s: numpy.abs(problem.turning_rate(s))[None, :], problem.length, 1e-6,
                           breakpoints=problem.breaks)
    fine = numpy.unique(numpy.concatenate([
        numpy.linspace(lo, hi, 17) for lo, hi in zip(theta.edges[:-1], theta.edges[1:])]))
    log_rate = numpy.log(numpy.maximum(numpy.abs(problem.turning_rate(fine)), 1e-300))
    variation = numpy.concatenate([[0.0], numpy.cumsum(numpy.abs(numpy.diff(log_rate)))])
    grading = fine / max_width + theta(fine)[0] / max_turn + variation / max_log_change
    count = max(1, int(numpy.ceil(grading[-1])))
    edges = numpy.interp(numpy.linspace(0.0, grading[-1], count + 1), grading, fine)
    edges[0], edges[-1] = 0.0, problem.length
    return edges


def end_point(problem, edges, points):
    """x(L) and theta(L) at the current precision, composite Gauss-Legendre on the given edges."""
    rate, alpha, x0, _ = problem.high_precision()
    nodes, weights, S = legendre_rule(points, mpmath.mp.prec)
    theta, x = mpmath.mpf(0), [mpmath.mpf(x0), mpmath.mpf(0), mpmath.mpf(0)]
    for lo, hi in zip(edges[:-1], edges[1:]):
        lo, hi = mpmath.mpf(lo), mpmath.mpf(hi)
        half = (hi - lo) / 2
        rates = [rate(lo + half * (node + 1)) for node in nodes]
        angles = [theta + half * mpmath.fdot(row, rates) for row in S]
        tangents = [tangent(angle, alpha) for angle in angles]
        for c in range(3):
            x[c] += half * mpmath.fdot(weights, [t[c] for t in tangents])
        theta += half * mpmath.fdot(weights, rates)
    return x, theta


def sampled(problem, samples, digits=25, points=28):
    """x at the given samples (sorted, in [0, L]) to about `digits` digits: mpmath rows (3, n).

    Closed forms where B is linear or constant; else composite Gauss-Legendre on the graded edges
    joined with the samples, the running sum read off at each sample.
    """
    with mpmath.workdps(digits + GUARD):
        if problem.linear:
            return [closed_form_end_point(problem, s) for s in samples]
        edges = numpy.union1d(graded_edges(problem), numpy.asarray(samples, dtype=float))
        found = dict(zip(edges, running_points(problem, edges, points)))
        return [[+v for v in found[s][:3]] for s in samples]


def periodic_sampled(problem, period, samples, digits=25, points=28):
    """x at the samples of a rod whose turning rate has period `period()` (a function, so that the
    period is computed at the working precision: `lambda: 50 * mpmath.pi`), from
    one period alone: theta(s + P) = theta(s) + Theta turns the tangent's (x, y) by Theta, so with
    q = exp(i Theta), D = int_0^P t and d(r) = int_0^r t (as complex x + i y), s = n P + r:
    x + i y = x0 + D (1 - q^n) / (1 - q) + q^n d(r), and z = cos(alpha) s."""
    with mpmath.workdps(digits + GUARD):
        P = mpmath.mpf(period())
        whole = [int(mpmath.floor(mpmath.mpf(s) / P)) for s in samples]
        rests = [mpmath.mpf(s) - n * P for s, n in zip(samples, whole)]
        rate, alpha, x0, _ = problem.high_precision()
        graded = [mpmath.mpf(e) for e in graded_edges(problem) if e < P]
        ends = sorted(set(graded) | set(rests) | {P})
        found = dict(zip(ends, running_points(problem, ends, points)))
        D = mpmath.mpc(found[P][0] - x0, found[P][1])
        q = mpmath.expj(found[P][3])
        result = []
        for s, n, r in zip(samples, whole, rests):
            d = mpmath.mpc(found[r][0] - x0, found[r][1])
            z = mpmath.mpf(x0) + D * (1 - q ** n) / (1 - q) + q ** n * d
            result.append([z.real, z.imag, mpmath.cos(alpha) * mpmath.mpf(s)])
        return result


def running_points(problem, edges, points):
    """x and theta at every edge (floats or mpmath numbers; composite Gauss-Legendre), at the
    current precision: rows (x, y, z, theta)."""
    """x at every edge (composite Gauss-Legendre), at the current precision."""
    rate, alpha, x0, _ = problem.high_precision()
    nodes, weights, S = legendre_rule(points, mpmath.mp.prec)
    theta, x = mpmath.mpf(0), [mpmath.mpf(x0), mpmath.mpf(0), mpmath.mpf(0)]
    found = [x + [theta]]
    ends = [mpmath.mpf(e) for e in edges]
    for lo, hi in zip(ends[:-1], ends[1:]):
        half = (hi - lo) / 2
        rates = [rate(lo + half * (node + 1)) for node in nodes]
        tangents = [tangent(theta + half * mpmath.fdot(row, rates), alpha) for row in S]
        x = [x[c] + half * mpmath.fdot(weights, [t[c] for t in tangents]) for c in range(3)]
        theta += half * mpmath.fdot(weights, rates)
        found.append(x + [theta])
    return found


def closed_form_end_point(problem, at=None):
    """x(L) (or x(at)) for B linear (theta = a log(1 + B' s / B(0))) or constant, at the current precision."""
    rate, alpha, x0, bending = problem.high_precision()
    b0, b1 = bending(0), bending(0, 1)
    L = mpmath.mpf(problem.length if at is None else at)
    sa, ca = mpmath.sin(alpha), mpmath.cos(alpha)
    if b1 == 0:
        r = rate(0)
        return [x0 - sa * (1 - mpmath.cos(r * L)) / r, sa * mpmath.sin(r * L) / r, ca * L]
    a = rate(0) * b0 / b1
    u = 1 + b1 * L / b0
    theta = a * mpmath.log(u)
    scale = b0 / b1 / (1 + a * a)
    sine = scale * (u * (mpmath.sin(theta) - a * mpmath.cos(theta)) + a)
    cosine = scale * (u * (mpmath.cos(theta) + a * mpmath.sin(theta)) - 1)
    return [x0 - sa * sine, sa * cosine, ca * L]


@dataclass
class Reference:
    point: list  # mpf x(L)
    digits: int
    error: float  # estimated error of the point
    method: str
    check: float = None  # closed form vs quadrature, when both exist


def reference(problem, digits=50, points=48, check=True, **grading):
    """x(L) to about `digits` digits, with an error estimate from two independent evaluations.

    For B linear the closed form is the reference; `check` then also compares it with the quadrature.
    `grading` goes to graded_edges.
    """
    with mpmath.workdps(digits + GUARD):
        if problem.linear:
            exact = closed_form_end_point(problem)
            rounding = mpmath.mpf(10) ** (-digits - GUARD + 2) * max(1, max(abs(v) for v in exact))
            difference = None
            if check:
                quadrature, _ = end_point(problem, graded_edges(problem, **grading), points + 16)
                difference = float(max(abs(a - b) for a, b in zip(exact, quadrature)))
            return Reference([+v for v in exact], digits, float(rounding), "closed form (B linear)", difference)
        edges = graded_edges(problem, **grading)
        first, _ = end_point(problem, edges, points)
        second, _ = end_point(problem, edges, points + 16)
        spread = max(abs(a - b) for a, b in zip(first, second))
        return Reference([+v for v in second], digits, float(spread),
                         f"Gauss-Legendre, {len(edges) - 1} panels of {points + 16} points (vs {points})")
